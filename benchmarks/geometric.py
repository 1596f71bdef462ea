"""Cost per unit simulated time at equal sigma accuracy: RATTLE (``--scheme rattle``) beside BDF2 and PyElastica.

One process, the runs interleaved, CPU time (``process_time``). The answer judged is the
growth rate sigma of eq:Sigma: a mode-n seed (alpha0 = 1e-4, eqn:WNA_IC) at pressure P,
sigma fitted to alpha(t) over [0, T] by ``measure.growth_rate_fit`` (the cosh from
rest), the same estimator for every scheme, compared with eq:Sigma. Both spatial
discretisations converge as N^-2 (the box scheme of Appendix A for BDF2, the chord chain
for RATTLE), so each scheme is run on a ladder of N (and, for BDF2, of dt, fixed or
error-controlled); for each accuracy target the table then names each scheme's cheapest
configuration that meets it.

PyElastica (a Cosserat rod, nearly inextensible, position Verlet at its stability limit
dt = 5e-5; ``benchmarks/_pyelastica_worker.py``, the peer benchmark's worker, on the same
seeded node positions) runs in the same ladder, interleaved with the other two at every N,
and its sigma is measured by the same estimator from its sampled node positions; its CPU
time is the worker's stepping loop (numba compilation excluded, as the others' warm-up).
PyElastica is no dependency of ringbuckle: the worker runs under this python if it imports
``elastica``, else under the peer benchmark's venv (``peer_pyelastica.ensure_venv``).

RATTLE's step is set by its stability limit (h <= COURANT ds^2, substeps of the macro
step ``dt``), not by accuracy: its time error (sigma h)^2/24 is then far below its
space error. The orbit rows are the long-time use: the n = 2 and n = 3 weakly nonlinear
orbits (Delta P = 0.1, alpha0 = 0.01) for 100 periods, each scheme's energy drift, orbit
period and peak against eq:ampEq, and contact time if any.

Writes ``results/benchmarks/geometric.csv`` (a provenance comment line first).
Usage: ``python benchmarks/geometric.py [--quick] [--out ...]`` (run from the repository root
or benchmarks/).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from benchtable import write_table  # noqa: E402  (benchmarks/benchtable.py)

from ringbuckle.analysis import measure as dg  # noqa: E402
from ringbuckle.integrate.run import RunParams, simulate  # noqa: E402
from ringbuckle.theory import linear  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
#: PyElastica's step: the stability limit of its r = 0.01 a rod (measured: 1e-4 blows up at N = 128;
#: benchmarks/peer_pyelastica.py PE_DT)
PE_DT = 5e-5
CASE = dict(pressure=12.0, mode=3, alpha0=1e-5, t_end=1.2)     # sigma = 5.37: cosh(6.4) = 300, alpha <= 3e-3
TARGETS = (3e-2, 1e-2, 3e-3, 1e-3)


def run(scheme, nodes, dt, rtol=None, case=CASE):
    kw = dict(pressure=case["pressure"], nodes=nodes, dt=dt, t_end=case["t_end"], init="mode",
              mode=case["mode"], alpha0=case["alpha0"], scheme=scheme,
              save_every=max(1, int(round(0.01 / dt))))
    if rtol is not None:
        kw.update(rtol=rtol, save_dt=0.01)
        del kw["save_every"]
    t0 = time.process_time()
    r = simulate(RunParams(**kw), progress=False)
    cpu = time.process_time() - t0
    return r, cpu


def sigma_row(scheme, nodes, dt, rtol=None):
    r, cpu = run(scheme, nodes, dt, rtol)
    a = dg.alpha_num(r.x, r.y, r.s, CASE["mode"])
    sig = dg.growth_rate_fit(r.t, a, window=(0.0, CASE["t_end"]))
    th = float(linear.growth_rate(CASE["mode"], CASE["pressure"]))
    steps = r.meta["newton"]["steps"]
    row = dict(case="sigma", scheme=scheme, nodes=nodes, dt=dt, rtol="" if rtol is None else rtol,
               inner_steps=steps, sigma=sig, rel_error=(sig - th) / th, cpu_s=cpu,
               cpu_per_unit_t=cpu / r.meta["t_reached"], status=r.meta["status"])
    print(row, flush=True)
    return row


def pyelastica_python():
    """A python that imports ``elastica``: this one, else the peer benchmark's venv (created on first use)."""
    try:
        import elastica  # noqa: F401
        return sys.executable, _version()
    except ImportError:
        from peer_pyelastica import ensure_venv

        py, version = ensure_venv()
        return str(py), version


def _version():
    from importlib.metadata import version

    return version("pyelastica")


def pyelastica_row(py, nodes, dt=PE_DT, case=CASE):
    """PyElastica on CASE's seeded node positions: sigma by the same fit, CPU of its stepping loop."""
    from ringbuckle.model.initial import initial_state
    from ringbuckle.model.physics import DiscreteRing

    ring = DiscreteRing(nodes, case["pressure"])
    z = initial_state(ring, "mode", mode=case["mode"], alpha0=case["alpha0"])
    env = dict(os.environ, PYTHONPATH="")
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
        env[var] = "1"                          # one thread, as ringbuckle's runs
    with tempfile.TemporaryDirectory() as tmp:
        inp, out = os.path.join(tmp, "in.npz"), os.path.join(tmp, "out.npz")
        np.savez(inp, x0=z[0], y0=z[1], P=case["pressure"], dt=dt, t_end=case["t_end"], sample_dt=0.01)
        subprocess.run([py, os.path.join(HERE, "_pyelastica_worker.py"), inp, out], check=True, env=env)
        d = dict(np.load(out))
    finite = bool(d["finite"])
    s = 2.0 * np.pi * np.arange(nodes) / nodes
    a = dg.alpha_num(d["x"], d["y"], s, case["mode"])
    sig = dg.growth_rate_fit(d["t"], a, window=(0.0, case["t_end"])) if finite else float("nan")
    th = float(linear.growth_rate(case["mode"], case["pressure"]))
    cpu = float(d["loop_cpu"])
    row = dict(case="sigma", scheme="pyelastica", nodes=nodes, dt=dt, rtol="", inner_steps=int(d["steps"]),
               sigma=sig, rel_error=(sig - th) / th, cpu_s=cpu, cpu_per_unit_t=cpu / case["t_end"],
               status="completed" if finite else "failed")
    print(row, flush=True)
    return row


def orbit_row(scheme, n, delta_pressure, nodes, dt, orbits, alpha0=0.01, save_dt=0.05):
    """The WNA orbit (eqn:WNA_IC seed) with the scheme's own energy, stepped directly (no run file).

    Energy: RATTLE's :meth:`~ringbuckle.integrate.rattle.RattleStepper.energies`, BDF2's
    :func:`ringbuckle.model.energy.energies` (the box scheme's); drift = mean over the last
    orbit minus mean over the first (``measure.energy_drift``); the orbit's peaks and
    period from ``measure.orbit`` against eq:ampEq; stops at self-contact.
    """
    from ringbuckle.analysis import long_time as lt
    from ringbuckle.integrate.run import SCHEMES
    from ringbuckle.model import contact
    from ringbuckle.model import energy as energy_mod
    from ringbuckle.model.initial import equilibrium_force, initial_state
    from ringbuckle.model.physics import DiscreteRing

    pressure = n * n - 1 + delta_pressure
    a_th, T_th = lt.orbit_theory(n, pressure, alpha0)
    ring = DiscreteRing(nodes, pressure)
    z0 = initial_state(ring, "mode", mode=n, alpha0=alpha0, pressure=pressure)
    guess = z0.copy()
    guess[4:] = equilibrium_force(z0[2], pressure, nodes)
    st = SCHEMES[scheme](ring, guess, dt)
    every = max(1, int(round(save_dt / dt)))
    own = getattr(st, "energies", None)

    def level():
        work = pressure * float(energy_mod.polygon_area(st.z[0], st.z[1]))
        e = own(work) if own else energy_mod.energies(st.z, st.v, work)
        return e["energy"]

    t, E, X, Y = [0.0], [level()], [z0[0]], [z0[1]]
    n_steps = int(round(orbits * T_th / dt))
    t_contact = None
    t0 = time.process_time()
    for j in range(n_steps):
        st.step(t_target=(j + 1) * dt)
        if (j + 1) % every == 0:
            t.append(st.t)
            E.append(level())
            X.append(st.z[0].copy())
            Y.append(st.z[1].copy())
            if contact.in_contact(st.z[0], st.z[1]):
                t_contact = st.t
                break
    cpu = time.process_time() - t0
    t, E = np.array(t), np.array(E)
    alpha = dg.alpha_num(np.array(X), np.array(Y), ring.s, n)
    tp, ap = dg.orbit(t, alpha, T_th)
    period = float(np.mean(np.diff(tp))) if tp.size > 1 else float("nan")
    row = dict(case=f"orbit n={n} dP={delta_pressure}", scheme=scheme, nodes=nodes, dt=dt, rtol="",
               inner_steps=st.stats.steps, sigma="", rel_error="", cpu_s=cpu, cpu_per_unit_t=cpu / st.t,
               status="contact" if t_contact is not None else "completed",
               t_end=st.t, t_contact=t_contact if t_contact is not None else "",
               energy_drift=dg.energy_drift(t, E, T_th), energy_max_dev=float(np.abs(E - E[0]).max()),
               period=period, period_theory=T_th, peak_first=float(ap[0]) if ap.size else float("nan"),
               peak_last=float(ap[-1]) if ap.size else float("nan"), peak_theory=a_th, peaks=int(ap.size))
    print(row, flush=True)
    return row


def cheapest(rows):
    out = []
    for tol in TARGETS:
        for scheme in ("bdf2", "bdf2-adaptive", "rattle", "pyelastica"):
            ok = [r for r in rows if r["case"] == "sigma" and abs(r["rel_error"]) <= tol
                  and (r["scheme"] + ("-adaptive" if r["rtol"] != "" else "")) == scheme]
            best = min(ok, key=lambda r: r["cpu_per_unit_t"]) if ok else None
            out.append(dict(case=f"cheapest |err| <= {tol:g}", scheme=scheme,
                            nodes=best["nodes"] if best else "", dt=best["dt"] if best else "",
                            rtol=best["rtol"] if best else "", inner_steps=best["inner_steps"] if best else "",
                            sigma=best["sigma"] if best else "", rel_error=best["rel_error"] if best else "",
                            cpu_s=best["cpu_s"] if best else "",
                            cpu_per_unit_t=best["cpu_per_unit_t"] if best else "none in the ladder", status=""))
            print(out[-1], flush=True)
    return out


def warm_up():
    """Compile the kernels (numba caches) before anything is timed."""
    for scheme in ("rattle", "bdf2"):
        simulate(RunParams(pressure=12.0, nodes=32, dt=5e-3, t_end=0.02, init="mode", mode=3, scheme=scheme),
                 progress=False)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="N <= 128, orbits at N = 64 for 5 periods")
    ap.add_argument("--orbits", type=float, default=None,
                    help="orbit periods of the long-time rows (default 100 for n = 2 and 3; --quick: 5)")
    ap.add_argument("--out", default="results/benchmarks/geometric.csv")
    ap.add_argument("--no-pyelastica", action="store_true", help="leave PyElastica out of the ladder")
    args = ap.parse_args()
    ladder = (32, 64, 128) if args.quick else (32, 64, 128, 256)
    warm_up()
    pe = None if args.no_pyelastica else pyelastica_python()
    rows = []
    for nodes in ladder:                       # interleaved: every N runs all schemes back to back
        rows.append(sigma_row("rattle", nodes, 5e-3))      # inner steps at the stability limit
        for dt in (4e-3, 1e-3, 2.5e-4):
            rows.append(sigma_row("bdf2", nodes, dt))
        rows.append(sigma_row("bdf2", nodes, 1e-3, rtol=1e-5))
        if pe is not None:
            rows.append(pyelastica_row(pe[0], nodes))
    rows += cheapest(rows)
    orbits = args.orbits if args.orbits is not None else (5 if args.quick else 100)
    nodes = 64 if args.quick else 128
    for n, dp in ((2, 0.1), (3, 0.1)):
        for scheme in ("rattle", "bdf2"):
            rows.append(orbit_row(scheme, n, dp, nodes, 5e-3, orbits))
    keys = ["case", "scheme", "nodes", "dt", "rtol", "inner_steps", "sigma", "rel_error", "cpu_s",
            "cpu_per_unit_t", "status", "t_end", "t_contact", "energy_drift", "energy_max_dev", "period",
            "period_theory", "peak_first", "peak_last", "peak_theory", "peaks"]
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    write_table(args.out, rows, keys, f"CPU seconds (process_time), load average {load:.1f}; "
                f"sigma of mode {CASE['mode']} at P = {CASE['pressure']} against eq:Sigma; "
                + (f"PyElastica {pe[1]} (loop CPU of its worker); " if pe else "") + "orbit rows: "
                "each scheme's own energy, drift = last-orbit mean - first-orbit mean")


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
