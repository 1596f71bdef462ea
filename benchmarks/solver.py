"""Per-step cost of the solver (the speed table of the README), and the paper's approach for comparison.

Writes ``results/benchmarks/solver.csv``: for N = 64 ... 4096 at P = 8 and P = 128
(noise start, dt = 1e-3), the median and mean wall time per step and the Newton
iterations and factorisations per step, measured after a short warm-up; and, at
N = 64 and 128, one step solved the way the paper did it (``scipy.optimize.fsolve``
with a finite-difference Jacobian, MATLAB's ``fsolve`` analogue) from the same state.

Usage: ``python benchmarks/solver.py [--quick] [--out results/benchmarks/solver.csv]``
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.optimize import fsolve

from ringbuckle.model.initial import initial_state
from benchtable import write_table  # benchmarks/benchtable.py (scripts run from benchmarks/)
from ringbuckle.model.physics import DiscreteRing
from ringbuckle.integrate.bdf2 import BDF2Stepper


def time_stepper(P, N, dt=1e-3, warmup=20, steps=200):
    ring = DiscreteRing(N, P)
    st = BDF2Stepper(ring, initial_state(ring, "noise", eps=5e-3, seed=0), dt)
    for _ in range(warmup):
        st.step()
    it0, f0 = st.stats.iterations, st.stats.factorizations
    times = np.empty(steps)
    for k in range(steps):
        t0 = time.perf_counter()
        st.step()
        times[k] = time.perf_counter() - t0
    return dict(method="banded-newton", P=P, N=N, dt=dt, steps=steps,
                median_ms=1e3 * np.median(times), mean_ms=1e3 * times.mean(),
                newton_iter_per_step=(st.stats.iterations - it0) / steps,
                lu_per_step=(st.stats.factorizations - f0) / steps), st


def time_fsolve(P, N, dt=1e-3, warmup=20):
    """One BDF2 step as a dense fsolve (finite-difference Jacobian), from the stepper's state."""
    row, st = time_stepper(P, N, dt, warmup=warmup, steps=1)
    ring = st.ring
    a_coef, hx, hy = st._coefficients(dt)         # the acceleration a = a_coef x + h of the step
    guess = st._predict(dt).ravel()
    f = lambda z: ring.residual(z.reshape(6, N), a_coef, hx, hy).ravel()
    t0 = time.perf_counter()
    sol, info, ier, msg = fsolve(f, guess, full_output=True, xtol=1e-13)
    el = time.perf_counter() - t0
    t1 = time.perf_counter()
    st.step()
    ours = time.perf_counter() - t1
    return dict(method="fsolve-fd-jacobian", P=P, N=N, dt=dt, steps=1, median_ms=1e3 * el, mean_ms=1e3 * el,
                newton_iter_per_step=info["nfev"], lu_per_step=float("nan"),
                speedup_vs_ours=el / ours, max_diff_vs_ours=float(np.max(np.abs(sol.reshape(6, N) - st.z))))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="N up to 1024 only, fewer steps")
    ap.add_argument("--out", default="results/benchmarks/solver.csv")
    args = ap.parse_args()
    Ns = [64, 128, 256, 512, 1024] + ([] if args.quick else [2048, 4096])
    rows = []
    for P in (8.0, 128.0):
        for N in Ns:
            steps = 100 if (args.quick or N >= 2048) else 300
            row, _ = time_stepper(P, N, steps=steps)
            rows.append(row)
            print(f"P={P:5g} N={N:5d}: median {row['median_ms']:.3f} ms/step, "
                  f"{row['newton_iter_per_step']:.2f} it/step, {row['lu_per_step']:.3f} LU/step", flush=True)
    for N in (64, 128):
        row = time_fsolve(8.0, N)
        rows.append(row)
        print(f"fsolve N={N}: {row['median_ms']:.0f} ms for one step, {row['speedup_vs_ours']:.0f}x slower; "
              f"max |diff| {row['max_diff_vs_ours']:.1e}", flush=True)
    keys = ["method", "P", "N", "dt", "steps", "median_ms", "mean_ms", "newton_iter_per_step", "lu_per_step",
            "speedup_vs_ours", "max_diff_vs_ours"]
    write_table(args.out, rows, keys)


if __name__ == "__main__":
    main()
