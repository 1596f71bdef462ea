"""PyElastica side of ``benchmarks/peer_pyelastica.py`` (runs inside its own venv, never imports ringbuckle).

Usage: ``python _pyelastica_worker.py IN.npz OUT.npz``.  ``IN.npz`` holds the initial node
positions ``x0, y0`` (ringbuckle's seeded shape, node ``i`` at ``s_i = 2 pi i / N``), the
pressure ``P``, the step ``dt``, the final time ``t_end`` and the sampling interval
``sample_dt``.  ``OUT.npz`` receives the sampled times and node positions ``t, x, y``, the
wall and CPU time of the stepping loop ``loop_wall``, ``loop_cpu`` (numba compilation excluded: a throwaway
circle is stepped first) and the PyElastica version.

Units: ring radius a = 1 (rod length 2 pi), B = E I = 1, rho A = 1, so t* = 1 as in
ringbuckle.  A circular cross-section of radius ``r``: I = pi r^4 / 4, A = pi r^2, hence
E = 4 / (pi r^4) and density = 1 / (pi r^2); the stretch stiffness is E A = 4 / r^2
(4e4 for r = 0.01), so the rod is nearly, not exactly, inextensible.
"""

from __future__ import annotations

import sys
import time
from importlib.metadata import version

import numpy as np
import elastica as ea

RADIUS = 0.01  # cross-section radius / ring radius: stable steps dt <~ 5e-5 (measured)
E_MOD = 4.0 / (np.pi * RADIUS**4)  # B = E I = 1
DENSITY = 1.0 / (np.pi * RADIUS**2)  # rho A = 1


class Sim(ea.BaseSystemCollection, ea.Constraints, ea.Forcing, ea.CallBacks):
    pass


class FollowerPressure(ea.NoForces):
    """External pressure P as nodal forces F_i = (P/2) J (x_{i+1} - x_{i-1}) = -P dA/dx_i.

    J is the rotation by +90 degrees; recomputed from the current positions at every
    force evaluation (a follower load).
    """

    def __init__(self, pressure):
        super().__init__()
        self.half_p = 0.5 * float(pressure)

    def apply_forces(self, system, time=np.float64(0.0)):
        pos = system.position_collection
        d = np.roll(pos, -1, axis=1) - np.roll(pos, 1, axis=1)
        system.external_forces[0] -= self.half_p * d[1]
        system.external_forces[1] += self.half_p * d[0]

    def apply_torques(self, system, time=np.float64(0.0)):
        pass


class Recorder(ea.CallBackBaseClass):
    def __init__(self, every, store):
        super().__init__()
        self.every, self.store = every, store

    def make_callback(self, system, time, current_step):
        if current_step % self.every == 0:
            self.store.append((float(time), system.position_collection[0].copy(),
                               system.position_collection[1].copy()))


def make_rod(x, y, rest_kappa=None, rest_sigma=None):
    """A ring rod through the nodes (x_i, y_i, 0) with directors d1 = e_z, d3 = chord tangent."""
    n = x.size
    pos = np.vstack([x, y, np.zeros(n)])
    chord = np.roll(pos, -1, axis=1) - pos
    lengths = np.linalg.norm(chord, axis=0)
    tan = chord / lengths
    d1 = np.tile(np.array([[0.0], [0.0], [1.0]]), (1, n))
    d2 = np.cross(tan.T, d1.T).T  # PyElastica's convention d2 = d3 x d1 (checked on its own ring)
    directors = np.stack([d1, d2, tan])
    kw = {}
    if rest_kappa is not None:
        kw.update(rest_kappa=rest_kappa.copy(), rest_sigma=rest_sigma.copy())
    return ea.CosseratRod.ring_rod(n, np.zeros(3), np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0]),
                                   float(lengths.sum()),
                                   RADIUS, DENSITY, youngs_modulus=E_MOD, position=pos, directors=directors, **kw)


def build(x, y, pressure, rest=None, every=1, store=None):
    sim = Sim()
    rod = make_rod(x, y, *(rest if rest is not None else (None, None)))
    sim.append(rod)
    sim.add_forcing_to(rod).using(FollowerPressure, pressure)
    if store is not None:
        sim.collect_diagnostics(rod).using(Recorder, every=every, store=store)
    sim.finalize()
    return sim, rod


def main(inp, out):
    d = np.load(inp)
    x0, y0 = d["x0"], d["y0"]
    P, dt, t_end, sample_dt = (float(d[k]) for k in ("P", "dt", "t_end", "sample_dt"))
    n = x0.size
    ds = np.mean(np.hypot(np.roll(x0, -1) - x0, np.roll(y0, -1) - y0))
    # The rest state is the circle (the regular N-gon with the seeded shape's chord): an all-zero
    # rest_kappa would be replaced by the *initial* curvature in finalize(), making the seed the
    # natural shape.  Take the circle's rest curvature and strain from a circle rod.
    R = ds / (2.0 * np.sin(np.pi / n))
    s = 2.0 * np.pi * np.arange(n) / n
    circ, crod = build(R * np.sin(s), -R * np.cos(s), P)
    rest = (crod.rest_kappa.copy(), crod.rest_sigma.copy())
    stepper = ea.PositionVerlet()  # PEFRL applies external forces 2.5x per step in 1.0.0
    t = np.float64(0.0)
    for _ in range(20):  # numba compilation, outside the timed loop
        t = stepper.step(circ, t, np.float64(dt))

    every = max(1, int(round(sample_dt / dt)))
    store = [(0.0, x0.copy(), y0.copy())]
    sim, rod = build(x0, y0, P, rest=rest, every=every, store=store)
    if not (np.allclose(rod.rest_kappa, rest[0], rtol=0, atol=1e-12)
            and np.allclose(rod.rest_sigma, rest[1], rtol=0, atol=1e-12)):
        raise SystemExit("PyElastica replaced the rest curvature: the seed would be the natural shape")
    steps = int(round(t_end / dt))
    t = np.float64(0.0)
    t0 = time.perf_counter()
    c0 = time.process_time()
    for _ in range(steps):
        t = stepper.step(sim, t, np.float64(dt))
    loop_wall = time.perf_counter() - t0
    loop_cpu = time.process_time() - c0
    ts = np.array([r[0] for r in store])
    keep = np.concatenate([[True], np.diff(ts) > 0.5 * dt])  # finalize() may record t = 0 again
    np.savez(out, t=ts[keep], x=np.array([r[1] for r in store])[keep], y=np.array([r[2] for r in store])[keep],
             loop_wall=loop_wall, loop_cpu=loop_cpu, steps=steps, dt=dt, finite=bool(np.all(np.isfinite(rod.position_collection))),
             version=version("pyelastica"))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
