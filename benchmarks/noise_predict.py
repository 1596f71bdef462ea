"""Predicted mode distribution P(n | P) over many noise seeds, its cost, and the per-seed check.

For each pressure, :func:`ringbuckle.analysis.predict.predicted_distribution` over ``--seeds`` seeds
(N = 256, eps = 5e-3, the pipeline's frames), the wall time per seed (split into the initial
state, i.e. low-pass + projection, and the rest), and for seeds 0-2 the agreement with the
solver's runs tabulated in ``results/mode_selection.csv`` (if given).

Usage: ``python benchmarks/noise_predict.py [--seeds 1000] [--observed results/mode_selection.csv]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from ringbuckle.analysis import predict as npd

PRESSURES = (16.0, 32.0, 64.0, 105.0, 128.0, 256.0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=1000)
    ap.add_argument("--nodes", type=int, default=256)
    ap.add_argument("--eps", type=float, default=5e-3)
    ap.add_argument("--observed", default=None, help="results/mode_selection.csv of a pipeline build")
    a = ap.parse_args(argv)
    obs = None
    if a.observed:
        import pandas as pd
        obs = pd.read_csv(a.observed)
    for P in PRESSURES:
        t0 = time.perf_counter()
        r = npd.predicted_distribution(P, a.nodes, a.eps, range(a.seeds))
        wall = (time.perf_counter() - t0) / a.seeds
        t0 = time.perf_counter()
        for s in range(50):
            npd.initial_modes(P, a.nodes, a.eps, s)
        t_init = (time.perf_counter() - t0) / 50
        freq = ", ".join(f"{m}:{p:.3f}" for m, p in zip(r["modes"], r["probability"]))
        print(f"P={P:g}  n*={r['n_star']}  frac(n*)={r['fraction_n_star']:.3f}  "
              f"median={np.median(r['n']):g}  {wall * 1e3:.2f} ms/seed (initial state {t_init * 1e3:.2f} ms)")
        print(f"   P(n): {freq}")
        if obs is not None:
            rows = obs[(obs.P == P) & (obs.N == a.nodes)]
            cells = []
            for _, row in rows.iterrows():
                s = int(row.seed)
                cells.append(f"seed {s}: pred {r['n'][s]} (t={r['t_visible'][s]:.4f}) "
                             f"sim {int(row.n_observed)} (t={row.t_visible:.4f})")
            print("   " + "; ".join(cells))


if __name__ == "__main__":
    main()
