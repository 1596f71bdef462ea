"""Where the time of one step goes: the N = 256 noise step, piece by piece.

Every piece called from Python is timed where it runs, inside :meth:`BDF2Stepper.step`
and the run loop's contact check, by wrapping the kernels and the stepper's methods with
``time.perf_counter`` accumulators (about 0.2 µs per call of wrapper, included). Newton's
iterations between factorisations are one compiled call each (``newton_solve``: residual,
norm and band solves inside); those pieces are timed standalone afterwards, at the run's
last state, and multiplied by their calls per step from the solver's counters (rows
marked "in the Newton calls"). The remainder of the measured step is Python overhead not
attributed to a piece (the step's logic, the snapshot/restore of the history, the load,
the step log).

Usage: ``python benchmarks/profile_step.py [--pressure 32] [--nodes 256] [--dt 1e-3] [--steps 500]``
"""

from __future__ import annotations

import argparse
import time
from collections import defaultdict

import numpy as np

from ringbuckle.integrate import newton
from ringbuckle.integrate.bdf2 import BDF2Stepper
from ringbuckle.model import contact
from ringbuckle.model.initial import equilibrium_force, initial_state
from ringbuckle.model.physics import DiscreteRing

ACC = defaultdict(float)
CALLS = defaultdict(int)
RAW = {}
NEWTON_CALL = "Newton iterations, compiled (newton_solve, one call per factorisation + 1)"


def timed(name, fn):
    def wrapper(*a, **k):
        t0 = time.perf_counter()
        out = fn(*a, **k)
        ACC[name] += time.perf_counter() - t0
        CALLS[name] += 1
        return out
    return wrapper


def instrument():
    nk, mk = newton._kernels, newton._model_kernels
    RAW.update(band_lu=nk.band_lu, jacobian_band=mk.jacobian_band)      # for the standalone timings
    nk.band_lu = timed("band LU (band_lu)", nk.band_lu)
    mk.jacobian_band = timed("Jacobian assembly (jacobian_band)", mk.jacobian_band)
    nk.row_scales = timed("row scales (row_scales)", nk.row_scales)
    nk.newton_solve = timed(NEWTON_CALL, nk.newton_solve)
    for meth, name in (("_coefficients", "history: BDF coefficients"), ("_predict", "history: predictor"),
                       ("_accept", "history: accept")):
        setattr(BDF2Stepper, meth, timed(name, getattr(BDF2Stepper, meth)))
    contact.min_separation = timed("contact sweep (min_separation)", contact.min_separation)
    contact._kernels.max_displacement = timed("contact watch: node motion bound",
                                              contact._kernels.max_displacement)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pressure", type=float, default=32.0)
    ap.add_argument("--nodes", type=int, default=256)
    ap.add_argument("--dt", type=float, default=1e-3)
    ap.add_argument("--steps", type=int, default=500)
    args = ap.parse_args()
    ring = DiscreteRing(args.nodes, args.pressure)
    z0 = initial_state(ring, "noise", eps=5e-3, seed=0)
    z0[4:] = equilibrium_force(z0[2], ring.pressure, ring.nodes)
    st = BDF2Stepper(ring, z0, args.dt)
    watch = contact.ContactWatch()
    for _ in range(30):                      # warm-up (and numba's first calls)
        st.step()
        watch(st.z[0], st.z[1])
    instrument()
    s0, it0, lu0 = st.stats.steps, st.stats.iterations, st.stats.factorizations
    t0 = time.perf_counter()
    for _ in range(args.steps):
        st.step()
        watch(st.z[0], st.z[1])              # the run loop's contact check is part of a step
    total = (time.perf_counter() - t0) / args.steps
    n = st.stats.steps - s0
    its = (st.stats.iterations - it0) / n
    lus = (st.stats.factorizations - lu0) / n
    print(f"N={args.nodes} P={args.pressure:g} dt={args.dt:g}: {its:.2f} Newton "
          f"iterations, {lus:.3f} factorisations per step")
    print("| piece | µs/call | calls/step | µs/step | share |\n|---|---|---|---|---|")
    acc = 0.0
    for name in sorted(ACC, key=ACC.get, reverse=True):
        per_step = ACC[name] / args.steps
        acc += per_step
        print(f"| {name} | {1e6 * ACC[name] / CALLS[name]:.1f} | {CALLS[name] / args.steps:.2f} | "
              f"{1e6 * per_step:.1f} | {100 * per_step / total:.1f} % |")
        if name == NEWTON_CALL:
            inside = 0.0
            for piece, calls, us in inside_newton(st, its):
                inside += calls * us
                print(f"| · in the Newton calls: {piece} | {us:.1f} | {calls:.2f} | {calls * us:.1f} | "
                      f"{100 * 1e-6 * calls * us / total:.1f} % |")
            rest = 1e6 * per_step - inside
            print(f"| · in the Newton calls: the rest (permutations, loop logic) | | | {rest:.1f} | "
                  f"{100 * 1e-6 * rest / total:.1f} % |")
    print(f"| Python overhead (remainder) | | | {1e6 * (total - acc):.1f} | {100 * (total - acc) / total:.1f} % |")
    print(f"| whole step (mean) | | | {1e6 * total:.1f} | 100 % |")


def inside_newton(st, its, rounds=30, reps=20):
    """(piece, calls per step, µs per call) of the kernels inside ``newton_solve``, timed
    standalone at the stepper's current state: the pieces in turn, ``rounds`` rounds of
    ``reps`` calls each, the median round (each call with its Python call overhead of
    ~1 µs, absent inside the loop; under a varying load the rest can come out negative)."""
    nk, mk, ring, nw = newton._kernels, newton._model_kernels, st.ring, st.newton
    z = np.ascontiguousarray(st.z)
    a_coef, hx, hy = st._coefficients(st.dt)
    p = float(st.load(st.t))
    ab = np.zeros_like(nw._ab, order="F")
    flat = ab.reshape(-1, order="F")
    ipiv = np.zeros_like(nw._ipiv)
    r = np.empty_like(z)
    sc = nw.scales(z).reshape(-1)
    b = np.empty(ring.size)
    b0 = np.random.default_rng(0).standard_normal(ring.size)
    RAW["jacobian_band"](z, a_coef, p, ring.ds, ring._flat_2d, flat)

    def set_b():
        b[:] = b0

    RAW["band_lu"](ab, ring.kl, ring.ku, ipiv)        # factors for the solves
    pieces = {  # name: (calls per step, call, setup); every iteration but the converged one solves
        "band solve": (its - 1.0, lambda: nk.band_solve(ab, ring.kl, ring.ku, ipiv, b), set_b),
        "residual": (its, lambda: mk.residual(z, a_coef, hx, hy, p, ring.ds, r), None),
        "residual norm": (its, lambda: nk.scaled_max(r, sc), None),
    }
    times = {name: [] for name in pieces}
    for _ in range(rounds):
        for name, (_, fn, setup) in pieces.items():
            t = 0.0
            for _ in range(reps):
                if setup is not None:
                    setup()
                t0 = time.perf_counter()
                fn()
                t += time.perf_counter() - t0
            times[name].append(1e6 * t / reps)
    return [(name, calls, float(np.median(times[name]))) for name, (calls, _, _) in pieces.items()]


if __name__ == "__main__":
    main()
