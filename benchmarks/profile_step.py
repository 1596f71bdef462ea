"""Where the time of one step goes (issue 10): the N = 256 noise step, piece by piece.

Times each piece of :meth:`BDF2Stepper.step` in isolation on the state of a warmed-up
run (noise start, P, N, dt as given), multiplies it by how often a step calls it
(Newton iterations and factorisations per step, counted over the timed steps), and
prints a table whose last line compares the sum with the measured whole step (the
remainder is Python overhead not attributed to a piece).

Usage: ``python benchmarks/profile_step.py [--pressure 32] [--nodes 256] [--dt 1e-3] [--steps 300]``
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from ringbuckle.integrate import _kernels as ik
from ringbuckle.integrate.bdf2 import BDF2Stepper
from ringbuckle.model import _kernels as mk
from ringbuckle.model import contact
from ringbuckle.model.initial import equilibrium_force, initial_state
from ringbuckle.model.physics import DiscreteRing


def per_call(fn, reps=2000):
    """Median over 5 batches of the time per call (s)."""
    fn()
    out = []
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(reps):
            fn()
        out.append((time.perf_counter() - t0) / reps)
    return float(np.median(out))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pressure", type=float, default=32.0)
    ap.add_argument("--nodes", type=int, default=256)
    ap.add_argument("--dt", type=float, default=1e-3)
    ap.add_argument("--steps", type=int, default=300)
    args = ap.parse_args()
    ring = DiscreteRing(args.nodes, args.pressure)
    z0 = initial_state(ring, "noise", eps=5e-3, seed=0)
    z0[4:] = equilibrium_force(z0[2], ring.pressure, ring.nodes)
    st = BDF2Stepper(ring, z0, args.dt)
    for _ in range(30):
        st.step()
    it0, lu0, s0 = st.stats.iterations, st.stats.factorizations, st.stats.steps
    times = np.empty(args.steps)
    watch = contact.ContactWatch()
    for k in range(args.steps):
        t0 = time.perf_counter()
        st.step()
        watch(st.z[0], st.z[1])                  # the run loop's contact check, part of a step
        times[k] = time.perf_counter() - t0
    n = st.stats.steps - s0
    it_per = (st.stats.iterations - it0) / n
    lu_per = (st.stats.factorizations - lu0) / n
    nw = st.newton
    z = st.z.copy()
    a_coef, hx, hy = st._coefficients(args.dt)
    P = ring.pressure
    R = nw.residual(z, a_coef, hx, hy, P).copy()
    sc = nw.scales(z)
    ab = nw._ab
    mk.jacobian_band(z, a_coef, P, ring.ds, ring._flat_2d, nw._ab_flat)
    ab_copy = ab.copy(order="F")                 # the Jacobian, before factorisation
    b = ring.residual_to_vector(R)
    piv = np.zeros(ring.size, dtype=np.int64)

    def lu_only():
        ab[:] = ab_copy
        ik.band_lu(ab, ring.kl, ring.ku, piv)

    copy_only = per_call(lambda: ab.__setitem__(slice(None), ab_copy))
    nw.factor(z, a_coef, P, count=False)
    rows = [
        ("Jacobian assembly (jacobian_band)", per_call(lambda: mk.jacobian_band(z, a_coef, P, ring.ds, ring._flat_2d, nw._ab_flat)), lu_per),
        ("band LU (band_lu)", per_call(lu_only) - copy_only, lu_per),
    ]
    nw.factor(z, a_coef, P, count=False)
    bb = b.copy()

    def solve_only():
        bb[:] = b
        ik.band_solve(nw._lu, ring.kl, ring.ku, nw._piv, bb)

    bcopy = per_call(lambda: bb.__setitem__(slice(None), b))
    rows += [
        ("residual (kernel)", per_call(lambda: mk.residual(z, a_coef, hx, hy, P, ring.ds, nw._r)), it_per),
        ("residual norm (scaled_max)", per_call(lambda: nw.error(R, sc)), it_per),
        ("band solve (band_solve)", per_call(solve_only) - bcopy, it_per - 1),
        ("permutations (to/from band order)", per_call(lambda: ring.unknowns_from_vector(ring.residual_to_vector(R))), it_per - 1),
        ("update z = z - dz", per_call(lambda: z - R), it_per - 1),
        ("row scales (scales)", per_call(lambda: nw.scales(z)), 1.0),
        ("history: coefficients + predictor", per_call(lambda: (st._coefficients(args.dt), st._predict(args.dt))), 1.0),
        ("contact sweep (in_contact)", per_call(lambda: contact.in_contact(z[0], z[1]), reps=500),
         watch.sweeps / args.steps),
        ("contact watch: node motion bound", per_call(lambda: mk.max_displacement(z[0], z[1], z[0], z[1])), 1.0),
    ]
    total_measured = float(np.median(times))
    print(f"N={args.nodes} P={args.pressure:g} dt={args.dt:g}: {it_per:.2f} Newton iterations, "
          f"{lu_per:.3f} factorisations, {watch.sweeps / args.steps:.2f} contact sweeps per step")
    print(f"{'piece':38s} {'us/call':>9s} {'calls/step':>10s} {'us/step':>9s} {'share':>6s}")
    acc = 0.0
    for name, t, c in rows:
        acc += t * c
        print(f"{name:38s} {1e6 * t:9.2f} {c:10.2f} {1e6 * t * c:9.1f} {100 * t * c / total_measured:5.1f}%")
    rest = total_measured - acc
    print(f"{'Python overhead (remainder)':38s} {'':9s} {'':10s} {1e6 * rest:9.1f} {100 * rest / total_measured:5.1f}%")
    print(f"{'whole step (median, measured)':38s} {'':9s} {'':10s} {1e6 * total_measured:9.1f} 100.0%")


if __name__ == "__main__":
    main()
