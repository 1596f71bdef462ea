"""The fixed-step Newton rule of noise runs against the floor, at the run's own discretisation error.

For a sample of the paper plan's fixed-step noise runs (every K-th of them in run-id order:
the mode-statistics ensembles, the coarsening, loading-rate, Fig. 3 and Fig. 10 runs), each
run is made three times in this process: with the fixed-step rule of
:class:`ringbuckle.integrate.control.StepError` (Newton to 1 % of each step's local error),
with Newton to the rounding floor (``newton.TOLERANCE_RULE = False``, the rule of every
fixed-step run before), and at the floor with Δt / 2 (the reference of the run's own time
discretisation error). Per run: status, lobe count and time at first visibility
(`measure.visible_time`, Fig. 4's definition), contact time, the largest length error
(`eq:elltj`), Newton iterations and factorisations per step, and the solver seconds of the
two rules.

``check`` is ``ok`` when the rule gives the floor's status and lobe count and moves the
visible and contact times by less than the floor's Δt vs Δt/2 difference (or than a tenth
of a step, whichever is larger), with the length error below 1e-12.

Writes ``results/benchmarks/newton_fixed.csv``. Usage:
``python benchmarks/newton_fixed.py [--every 12] [--out FILE]``
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from ringbuckle import pipeline
from ringbuckle.pipeline.specs import run_params
from ringbuckle.analysis import measure
from ringbuckle.integrate import newton
from ringbuckle.integrate.run import simulate

from benchtable import write_table  # benchmarks/benchtable.py (scripts run from benchmarks/)

ROOT = Path(__file__).resolve().parent.parent


def fixed_noise_specs(cfg, every):
    """Every ``every``-th fixed-step noise spec of the plan (by run id), with its run id."""
    runs = {rid: s for rid, s in pipeline.all_runs(pipeline.plan(cfg)).items()
            if s.get("init") == "noise" and s.get("rtol") is None and s.get("scheme", "bdf2") == "bdf2"}
    return [(rid, runs[rid]) for rid in sorted(runs)[::every]]


def one(params, rule: bool):
    newton.TOLERANCE_RULE = rule
    t0 = time.process_time()
    r = simulate(params, progress=False)
    cpu = time.process_time() - t0
    newton.TOLERANCE_RULE = True
    tv, nv = measure.visible_time(r.t, r.x, r.y, r.s, threshold=0.02)
    nw = r.meta["newton"]
    return dict(status=str(r.meta["status"]), n=int(nv), t_visible=float(tv),
                contact=float("nan") if r.meta.get("contact_time") is None else float(r.meta["contact_time"]),
                length=float(np.max(measure.length_error(r.x, r.y))), cpu=cpu,
                it=nw["iterations"] / nw["steps"], lu=nw["factorizations"] / nw["steps"])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--every", type=int, default=12, help="take every K-th fixed-step noise run")
    ap.add_argument("--config", default=str(ROOT / "workflow" / "config" / "paper.yaml"))
    ap.add_argument("--out", default=str(ROOT / "results" / "benchmarks" / "newton_fixed.csv"))
    args = ap.parse_args(argv)
    cfg = yaml.safe_load(open(args.config))
    rows = []
    for rid, spec in fixed_noise_specs(cfg, args.every):
        params = run_params(spec, cfg["solver"])[0]
        rule, floor = one(params, True), one(params, False)
        fine_spec = {**spec, "dt": spec["dt"] / 2, "save_every": 2 * spec["save_every"]}
        half = one(run_params(fine_spec, cfg["solver"])[0], False)
        slack = 0.1 * spec["dt"]
        d_vis, ref_vis = abs(rule["t_visible"] - floor["t_visible"]), abs(half["t_visible"] - floor["t_visible"])
        d_con, ref_con = abs(rule["contact"] - floor["contact"]), abs(half["contact"] - floor["contact"])
        same_contact = np.isnan(rule["contact"]) == np.isnan(floor["contact"])
        ok = (rule["status"] == floor["status"] and rule["n"] == floor["n"] and same_contact
              and d_vis <= max(ref_vis, slack) and (np.isnan(d_con) or d_con <= max(ref_con, slack))
              and rule["length"] < 1e-12)
        rows.append(dict(run=rid, status=rule["status"], n_rule=rule["n"], n_floor=floor["n"], n_half_dt=half["n"],
                         t_visible_change=d_vis, t_visible_dt_change=ref_vis, contact_change=d_con,
                         contact_dt_change=ref_con, length_error=rule["length"],
                         it_per_step_rule=rule["it"], it_per_step_floor=floor["it"],
                         lu_per_step_rule=rule["lu"], lu_per_step_floor=floor["lu"],
                         cpu_rule_s=rule["cpu"], cpu_floor_s=floor["cpu"], check="ok" if ok else "CHANGED"))
        print(f"{rows[-1]['check']:7s} {rid}: n {rule['n']}/{floor['n']}/{half['n']}, t_vis change {d_vis:.2e} "
              f"(dt/2: {ref_vis:.2e}), it {floor['it']:.2f} -> {rule['it']:.2f}, LU {floor['lu']:.2f} -> "
              f"{rule['lu']:.2f}", flush=True)
    bad = sum(r["check"] != "ok" for r in rows)
    cpu_rule, cpu_floor = sum(r["cpu_rule_s"] for r in rows), sum(r["cpu_floor_s"] for r in rows)
    print(f"{len(rows)} runs, {bad} changed; solver CPU {cpu_floor:.2f} s at the floor, {cpu_rule:.2f} s with "
          f"the rule ({cpu_rule / cpu_floor:.2f})")
    write_table(args.out, rows, list(rows[0]),
                note=f"every {args.every}th fixed-step noise run of the paper plan: rule vs floor vs floor at dt/2")
    return 0


if __name__ == "__main__":
    sys.exit(main())
