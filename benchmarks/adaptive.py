"""Cost per unit simulated time at equal accuracy: fixed Δt = 1e-3 against error control.

Two cases, each judged by its physical answer against the fixed-step run:

(a) growth: mode-3 seed alpha0 = 1e-4 at P = 8.7, N = 256, T = 2; the growth rate
    sigma fitted to alpha(t) (``measure.growth_rate_fit``) must agree to 0.05 %;
    also its error against eq:Sigma.
(b) noise: P = 32, seed 0, eps = 5e-3, N = 256, to the first self-contact; the lobe
    count at first visibility and at contact must agree and the contact time to 1 %.

Writes ``results/benchmarks/adaptive.csv`` (a provenance comment line first).
Usage: ``python benchmarks/adaptive.py [--rtol-growth 1e-5 ...] [--rtol-noise 1e-2 ...] [--out ...]``
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from ringbuckle.analysis import measure as dg
from ringbuckle.integrate.run import RunParams, simulate
from benchtable import write_table  # benchmarks/benchtable.py (scripts run from benchmarks/)
from ringbuckle.theory import linear

GROWTH = dict(pressure=8.7, nodes=256, dt=1e-3, t_end=2.0, init="mode", mode=3, alpha0=1e-4, save_every=50)
NOISE = dict(pressure=32.0, nodes=256, dt=1e-3, t_end=3.0, init="noise", eps=5e-3, seed=0, save_every=10)


def run(kw, rtol=None):
    extra = {} if rtol is None else {"rtol": rtol}
    t0 = time.process_time()
    r = simulate(RunParams(**kw, **extra), progress=False)
    cpu = time.process_time() - t0
    st = r.meta["steps"]
    return r, dict(rtol="fixed" if rtol is None else rtol, cpu_s=cpu, t_reached=r.meta["t_reached"],
                   cpu_per_unit_t=cpu / r.meta["t_reached"], steps=st["accepted"], rejected=st["rejected"],
                   h_min=st["h_min"], h_max=st["h_max"], ratio_max=st["ratio_max"],
                   newton_it_per_step=r.meta["newton"]["mean_iterations"],
                   lu_per_step=r.meta["newton"]["factorizations"] / max(1, r.meta["newton"]["steps"]))


def growth_case(rtols):
    rows, ref = [], None
    s_th = math.sqrt(linear.sigma2(GROWTH["mode"], GROWTH["pressure"]))
    for rtol in [None] + list(rtols):
        r, row = run(GROWTH, rtol)
        a = dg.alpha_num(r.x, r.y, r.s, GROWTH["mode"])
        sig = dg.growth_rate_fit(r.t, a, window=(0.0, GROWTH["t_end"]))
        ref = sig if ref is None else ref
        row.update(case="growth", answer=f"sigma={sig:.6f}", vs_fixed=f"{100 * (sig - ref) / ref:+.4f}%",
                   vs_theory=f"{100 * (sig - s_th) / s_th:+.3f}%", equal=abs(sig - ref) <= 5e-4 * abs(ref))
        rows.append(row)
        print(row, flush=True)
    return rows


def noise_case(rtols):
    rows, ref = [], None
    for rtol in [None] + list(rtols):
        r, row = run(NOISE, rtol)
        tc = r.meta["contact_time"]
        tv, nv = dg.visible_time(r.t, r.x, r.y, r.s, threshold=0.02)
        nc = dg.lobe_count(r.x[-1], r.y[-1])
        ref = (tc, nv, nc) if ref is None else ref
        same = tc is not None and ref[0] is not None and abs(tc - ref[0]) <= 0.01 * ref[0] \
            and nv == ref[1] and nc == ref[2]
        row.update(case="noise", answer=f"t_contact={tc}, n_visible={nv}, n_contact={nc}, t_visible={tv:.4f}",
                   vs_fixed="" if tc is None or ref[0] is None else f"{100 * (tc - ref[0]) / ref[0]:+.3f}%",
                   vs_theory=f"n*={linear.most_unstable_mode(NOISE['pressure'])[0]}", equal=same)
        rows.append(row)
        print(row, flush=True)
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rtol-growth", type=float, nargs="+", default=[1e-4, 1e-5, 1e-6])
    ap.add_argument("--rtol-noise", type=float, nargs="+", default=[1e-3, 1e-2, 3e-2])
    ap.add_argument("--out", default="results/benchmarks/adaptive.csv")
    args = ap.parse_args()
    rows = growth_case(args.rtol_growth) + noise_case(args.rtol_noise)
    keys = ["case", "rtol", "answer", "vs_fixed", "vs_theory", "equal", "cpu_s", "t_reached", "cpu_per_unit_t",
            "steps", "rejected", "h_min", "h_max", "ratio_max", "newton_it_per_step", "lu_per_step"]
    write_table(args.out, rows, keys, "CPU seconds (process_time); equal = same answer as the fixed "
                "dt=1e-3 run (sigma to 0.05 %; lobes, contact time to 1 %)")


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
