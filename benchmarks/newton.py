"""Newton's cost and the physics under the two stopping rules, side by side in one process.

For a smoke-size set of the pipeline's kinds of error-controlled run (noise runs at a few
P, the seeded growth case at two tolerances, a seeded α0 = 0.01 run, a ramped load), each
run is made twice, interleaved in one process: with Newton to the rounding floor (the rule
of fixed-step runs, ``newton.TOLERANCE_RULE = False``) and with the tolerance rule of
:mod:`ringbuckle.integrate.newton`. Per run and rule it records the Newton iterations and
factorisations per step, the accepted steps, the wall time of the run (the fastest of
``--repeat`` interleaved rounds), and what the tables read: status, contact time, lobe count
at the first visible instant and at the end, the growth rate (cosh fit of αnum for seeded
runs, `eqn:AlphaNum`; of the observed mode for noise runs), the largest relative change of
α(t), and the largest length error ``|l - 2 pi| / 2 pi`` (`eq:elltj`).

The ``check`` column says whether the tolerance rule left the physics where it was, at the
run's own tolerance: same status, same lobe counts; σ, the contact time and the visible
time changed by no more than the floor rule's own error at that tolerance (its difference
from the floor rule at ``rtol / 10``, a third run, in the ``ref_*`` columns), or than
``rtol`` σ, ``dt`` and a save interval; α(t) within ``10 rtol`` of its own size; the length
error ≤ 1e-12.

Writes ``results/benchmarks/newton.csv`` (a ``# `` provenance line, then the table) and
prints it. Usage: ``python benchmarks/newton.py [--repeat 3] [--quick] [--out FILE]``
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

from ringbuckle.analysis import measure as dg
from ringbuckle.integrate import newton
from ringbuckle.integrate.run import RunParams, simulate
from ringbuckle.theory import linear

from benchtable import write_table  # benchmarks/benchtable.py (scripts run from benchmarks/)

N = 256
VISIBLE = 0.02          # the pipeline's visible_threshold (workflow/config/paper.yaml)
DT = 1e-3               # the first step, and the largest step near a contact (run.simulate)


def noise(P, seed=0, t_sigma=12.0):
    t_end = round(t_sigma / float(linear.sigma_max(P)), 3)
    return dict(pressure=P, nodes=N, seed=seed, eps=5e-3, rtol=1e-2, save_dt=0.01, t_end=t_end)


CASES = {
    "noise P=8": noise(8.0),
    "noise P=32 seed 1": noise(32.0, seed=1),
    "noise P=128": noise(128.0),
    "growth rtol=1e-4": dict(pressure=8.7, nodes=N, init="mode", mode=3, alpha0=1e-4, rtol=1e-4,
                             save_dt=0.01, t_end=2.0),
    "growth rtol=1e-5": dict(pressure=8.7, nodes=N, init="mode", mode=3, alpha0=1e-4, rtol=1e-5,
                             save_dt=0.01, t_end=2.0),
    "seeded n=2 P=3.5": dict(pressure=3.5, nodes=N, init="mode", mode=2, alpha0=0.01, rtol=1e-5,
                             save_dt=0.01, t_end=6.0),
    "ramp P=20 tau=0.5": dict(pressure=20.0, nodes=N, seed=2, eps=5e-3, rtol=1e-2, save_dt=0.01,
                              t_end=1.2, ramp_time=0.5),
}
QUICK = ("noise P=32 seed 1", "growth rtol=1e-5")


def run_once(spec, tolerance_rule):
    newton.TOLERANCE_RULE = tolerance_rule
    try:
        t0 = time.perf_counter()
        r = simulate(RunParams(**spec), progress=False)
        wall = time.perf_counter() - t0
    finally:
        newton.TOLERANCE_RULE = True
    return r, wall


def physics(spec, r):
    """What the tables read from a run."""
    tv, nv = dg.visible_time(r.t, r.x, r.y, r.s, threshold=VISIBLE)
    out = dict(status=r.meta["status"], t_contact=r.meta.get("contact_time"), t_visible=tv,
               n_visible=nv, n_final=int(dg.lobe_count(r.x[-1], r.y[-1])),
               length_error=float(np.max(dg.length_error(r.x, r.y))))
    if spec.get("init") == "mode":
        alpha = dg.alpha_num(r.x, r.y, r.s, spec["mode"])
        out["alpha"] = alpha
        out["sigma"] = dg.growth_rate_fit(r.t, alpha)
        out["sigma_theory"] = float(linear.growth_rate(spec["mode"], spec["pressure"]))
    else:
        out["alpha"] = None
        out["sigma"] = dg.mode_growth_rate(r.t, r.x, r.y, nv, VISIBLE / 4) if nv > 0 else float("nan")
        out["sigma_theory"] = float(linear.growth_rate(nv, spec["pressure"])) if nv > 0 else float("nan")
    return out


def same_physics(spec, a, b, ref):
    """The tolerance rule's run ``b`` against the floor rule's ``a`` (module docstring).

    ``ref`` is the floor rule at rtol / 10: a change of σ or of a time no larger than the
    floor rule's own error at its tolerance (``|a - ref|``) is within the run's tolerance.
    """
    rtol = spec["rtol"]
    ok = a["status"] == b["status"] and a["n_visible"] == b["n_visible"] and a["n_final"] == b["n_final"]
    for key, floor in (("sigma", rtol * abs(a["sigma"])), ("t_contact", DT), ("t_visible", spec["save_dt"])):
        if (a[key] is None) != (b[key] is None):
            ok = False
        elif a[key] is not None and np.isfinite(a[key]):
            own = abs(a[key] - ref[key]) if ref[key] is not None and np.isfinite(ref[key]) else 0.0
            ok &= bool(abs(b[key] - a[key]) <= max(own, floor))
    if a["alpha"] is not None:
        m = min(a["alpha"].size, b["alpha"].size)
        ok &= bool(np.max(np.abs(b["alpha"][:m] - a["alpha"][:m]) / np.abs(a["alpha"][:m])) <= 10 * rtol)
    ok &= b["length_error"] <= 1e-12
    return bool(ok)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="interleaved rounds (the fastest wall is kept)")
    ap.add_argument("--quick", action="store_true", help=f"only {', '.join(QUICK)}")
    ap.add_argument("--out", default="../results/benchmarks/newton.csv")
    args = ap.parse_args(argv)
    cases = {k: v for k, v in CASES.items() if not args.quick or k in QUICK}
    load = os.getloadavg()[0]
    simulate(RunParams(**{**CASES["growth rtol=1e-5"], "t_end": 0.05}), progress=False)   # compile
    best = {}
    for _ in range(args.repeat):
        for name, spec in cases.items():
            for rule in (False, True):
                r, wall = run_once(spec, rule)
                key = (name, rule)
                if key not in best or wall < best[key][1]:
                    best[key] = (r, wall)
    rows = []
    for name, spec in cases.items():
        ph = {}
        for rule in (False, True):
            r, wall = best[(name, rule)]
            nw = r.meta["newton"]
            ph[rule] = physics(spec, r)
            p = ph[rule]
            rows.append(dict(case=name, rule="tolerance" if rule else "floor", rtol=spec["rtol"],
                             steps=nw["steps"], it_per_step=nw["mean_iterations"],
                             lu_per_step=nw["factorizations"] / nw["steps"], wall_s=wall,
                             status=p["status"], t_contact=p["t_contact"], t_visible=p["t_visible"],
                             n_visible=p["n_visible"], n_final=p["n_final"], sigma=p["sigma"],
                             sigma_theory=p["sigma_theory"], length_error=p["length_error"],
                             alpha_rel_change="", check=""))
        a, b = ph[False], ph[True]
        ref_r, _ = run_once({**spec, "rtol": spec["rtol"] / 10}, False)
        ref = physics(spec, ref_r)
        rows[-1].update(ref_sigma=ref["sigma"], ref_t_contact=ref["t_contact"], ref_t_visible=ref["t_visible"])
        if a["alpha"] is not None:
            m = min(a["alpha"].size, b["alpha"].size)
            rows[-1]["alpha_rel_change"] = float(np.max(np.abs(b["alpha"][:m] - a["alpha"][:m]) / np.abs(a["alpha"][:m])))
        rows[-1]["check"] = "same" if same_physics(spec, a, b, ref) else "DIFFERS"
        f, t = rows[-2], rows[-1]
        t["saved_it"] = 1.0 - t["it_per_step"] * t["steps"] / (f["it_per_step"] * f["steps"])
        t["speedup"] = f["wall_s"] / t["wall_s"]
    keys = ["case", "rule", "rtol", "steps", "it_per_step", "lu_per_step", "wall_s", "saved_it", "speedup",
            "status", "t_contact", "t_visible", "n_visible", "n_final", "sigma", "sigma_theory",
            "alpha_rel_change", "length_error", "ref_sigma", "ref_t_contact", "ref_t_visible", "check"]
    note = (f"N = {N}; wall = fastest of {args.repeat} interleaved rounds; load average at start "
            f"{load:.2f}, at end {os.getloadavg()[0]:.2f}")
    write_table(args.out, rows, keys, note)
    for r in rows:
        print(" | ".join(f"{r.get(k, '')!s:.10}" if not isinstance(r.get(k), float) else f"{r[k]:.4g}"
                         for k in keys))
    return 0 if all(r["check"] != "DIFFERS" for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
