"""Where the time of one step goes: the N = 256 noise step, piece by piece.

Every piece is timed where it runs, inside :meth:`BDF2Stepper.step` and the run loop's
contact check, by wrapping the compiled kernels and the stepper's methods with
``time.perf_counter`` accumulators (about 0.2 µs per call of wrapper, included).
The remainder of the measured step is Python overhead not attributed to a piece
(Newton's loop, the snapshot/restore of the history, the load, the step log).

Usage: ``python benchmarks/profile_step.py [--pressure 32] [--nodes 256] [--dt 1e-3] [--steps 500]``
"""

from __future__ import annotations

import argparse
import time
from collections import defaultdict

from ringbuckle.integrate import newton
from ringbuckle.integrate.bdf2 import BDF2Stepper
from ringbuckle.model import contact
from ringbuckle.model.initial import equilibrium_force, initial_state
from ringbuckle.model.physics import DiscreteRing

ACC = defaultdict(float)
CALLS = defaultdict(int)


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
    nk.band_lu = timed("band LU (band_lu)", nk.band_lu)
    mk.jacobian_band = timed("Jacobian assembly (jacobian_band)", mk.jacobian_band)
    nk.newton_update = timed("band solve + permutations + update (newton_update)", nk.newton_update)
    mk.residual = timed("residual (kernel)", mk.residual)
    nk.scaled_max = timed("residual norm (scaled_max)", nk.scaled_max)
    nk.row_scales = timed("row scales (row_scales)", nk.row_scales)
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
    print(f"N={args.nodes} P={args.pressure:g} dt={args.dt:g}: {(st.stats.iterations - it0) / n:.2f} Newton "
          f"iterations, {(st.stats.factorizations - lu0) / n:.3f} factorisations per step")
    print("| piece | µs/call | calls/step | µs/step | share |\n|---|---|---|---|---|")
    acc = 0.0
    for name in sorted(ACC, key=ACC.get, reverse=True):
        per_step = ACC[name] / args.steps
        acc += per_step
        print(f"| {name} | {1e6 * ACC[name] / CALLS[name]:.1f} | {CALLS[name] / args.steps:.2f} | "
              f"{1e6 * per_step:.1f} | {100 * per_step / total:.1f} % |")
    print(f"| Python overhead (remainder) | | | {1e6 * (total - acc):.1f} | {100 * (total - acc) / total:.1f} % |")
    print(f"| whole step (mean) | | | {1e6 * total:.1f} | 100 % |")


if __name__ == "__main__":
    main()
