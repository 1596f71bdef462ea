"""Median predicted mode under a pressure ramp P_f min(t/tau, 1), the crossover, the experimenter's time.

For P_f in (32, 128, 256): the median (over 16 seeds, N = 256, eps = 5e-3) of the mode predicted by
:func:`ringbuckle.analysis.ramp.predicted_ramp_modes` (exact Airy evolution, and WKB) on the 13-point grid
tau*sigma_max = 1e-2 .. 1e2, two slower ramps (1e3, 1e4) towards the quasi-static limit, the
:func:`ringbuckle.analysis.ramp.crossover` value, and for the paper's ring (units.ring_parameters with the
paper.yaml experiment values) the physical loading time below which the sudden-load mode is expected.

Usage: ``python benchmarks/loading.py`` (about a minute).
"""

from __future__ import annotations

import time

import numpy as np

from ringbuckle.analysis import predict as noise_predict
from ringbuckle.analysis import ramp as loading
from ringbuckle.theory import linear, units

SEEDS = range(16)
NODES, EPS = 256, 5e-3


def main():
    for P in (32.0, 128.0, 256.0):
        t0 = time.perf_counter()
        sig = float(linear.most_unstable_mode(P)[1])
        c = np.array([noise_predict.initial_modes(P, NODES, EPS, s) for s in SEEDS])
        m0 = loading.median_mode(P, 0.0, NODES, EPS, SEEDS, coeffs=c)
        print(f"P_f={P:g}  n*={linear.most_unstable_mode(P)[0]}  sudden median={m0:g}")
        print("  tau*sigma_max   median(exact)  median(wkb)  modes(exact)")
        for x in list(loading.TAU_SIGMA_GRID) + [1e3, 1e4]:
            # beyond the report grid, frames every tau/4000 (the default spacing would mean 1e5-1e6 frames)
            kw = {"times": np.linspace(0, x / sig, 4001)} if x > 100 else {}
            r = loading.predicted_ramp_modes(P, x / sig, NODES, EPS, SEEDS, coeffs=c, **kw)
            w = loading.predicted_ramp_modes(P, x / sig, NODES, EPS, SEEDS, coeffs=c, method="wkb", **kw)
            print(f"  {x:12.4g}   {np.median(r['n']):12g}  {np.median(w['n']):11g}  {sorted(r['n'].tolist())}")
        xf = loading.crossover(P, NODES, EPS, SEEDS, which="first")
        xl = loading.crossover(P, NODES, EPS, SEEDS, which="last")
        print(f"  crossover tau*sigma_max: first {xf:.4g}, last {xl:.4g}  ({time.perf_counter() - t0:.1f} s)")
    exp = units.ring_parameters(youngs=42000.0, density=1000.0, radius=0.024, section="square",
                                thickness=1e-3, tension=0.0265)
    P, t_star = exp["P"], exp["t_star"]
    for which in ("first", "last"):
        xc = loading.crossover(P, NODES, EPS, SEEDS, which=which)
        t_load = loading.sudden_load_time_seconds(P, t_star, crossover_value=xc)
        print(f"paper's ring: P={P:.2f}  t*={t_star:.4f} s  sigma_max={exp['sigma_max']:.2f}  "
              f"crossover ({which})={xc:.4g}  sudden-load time < {t_load * 1e3:.2f} ms")


if __name__ == "__main__":
    main()
