"""Dense output against the fixed steps it replaces, at a converged reference.

For a sample of the paper plan's dense runs (``solver.dense_output``: the noise runs that save a
frame every dt, every K-th in run-id order, plus the runs named with ``--runs``), each run is
made three times in this process: as planned (error-controlled, rtol 1e-2, steps up to
``dense_dt_max`` dt, frames interpolated: :meth:`ringbuckle.integrate.bdf2.BDF2Stepper.dense`),
at the fixed dt the pipeline used before, and at fixed dt / 4 (the reference: the fixed run's
own time-discretisation error is what the comparison needs to beat). Per run: status, lobe count
and time at first visibility (``mode_statistics.observe``, Fig. 4's definition, threshold 0.02),
contact time, the dense run's largest length error (`eq:elltj`), steps, Newton iterations and
factorisations per step, and solver CPU seconds of the dense and fixed runs.

``check``: ``same`` when the dense and fixed runs give the same lobe count; otherwise
``dense=ref`` or ``fixed=ref`` (which of the two the reference backs), or ``neither``.

Writes ``results/benchmarks/dense.csv``. Usage:
``python benchmarks/dense.py [--every 8] [--runs ID,ID] [--out FILE]``
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from ringbuckle import pipeline
from ringbuckle.analysis import measure
from ringbuckle.analysis.mode_statistics import observe
from ringbuckle.integrate.run import simulate
from ringbuckle.pipeline.specs import run_params

from benchtable import write_table  # benchmarks/benchtable.py (scripts run from benchmarks/)

ROOT = Path(__file__).resolve().parent.parent
THRESHOLD = 0.02          # mode_selection.visible_threshold of the paper config


class _Run:                # what observe() reads: a run with a .result
    def __init__(self, result):
        self.result = result


def dense_specs(cfg, every, named):
    """Every ``every``-th dense spec of the plan (by run id) and the ``named`` ones."""
    runs = {rid: s for rid, s in pipeline.all_runs(pipeline.plan(cfg)).items() if s.get("dense")}
    ids = sorted(runs)[::every] if every else []
    ids += [rid for rid in named if rid in runs and rid not in ids]
    missing = [rid for rid in named if rid not in runs]
    if missing:
        raise SystemExit(f"dense.py: not dense runs of the plan: {', '.join(missing)}")
    return [(rid, runs[rid]) for rid in ids]


def one(spec, solver):
    t0 = time.process_time()
    r = simulate(run_params(spec, solver)[0], progress=False)
    cpu = time.process_time() - t0
    tv, nv = observe(_Run(r), [THRESHOLD])[THRESHOLD]
    nw = r.meta["newton"]
    ct = r.meta.get("contact_time")
    return dict(status=str(r.meta["status"]), n=int(nv), t_visible=float(tv),
                contact=float("nan") if ct is None else float(ct),
                length=float(np.max(measure.length_error(r.x, r.y))), cpu=cpu, steps=nw["steps"],
                it=nw["iterations"] / nw["steps"], lu=nw["factorizations"] / nw["steps"])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--every", type=int, default=8, help="take every K-th dense run (0: only --runs)")
    ap.add_argument("--runs", default="", help="comma-separated run ids to add (e.g. the runs that flipped)")
    ap.add_argument("--config", default=str(ROOT / "workflow" / "config" / "paper.yaml"))
    ap.add_argument("--out", default=str(ROOT / "results" / "benchmarks" / "dense.csv"))
    args = ap.parse_args(argv)
    cfg = yaml.safe_load(open(args.config))
    solver = cfg["solver"]
    rows = []
    for rid, spec in dense_specs(cfg, args.every, [r for r in args.runs.split(",") if r]):
        fixed_spec = {k: v for k, v in spec.items() if k not in ("rtol", "dense", "dt_max")}
        fine_spec = {**fixed_spec, "dt": spec["dt"] / 4, "save_every": 4 * spec["save_every"]}
        d, f, ref = one(spec, solver), one(fixed_spec, solver), one(fine_spec, solver)
        check = ("same" if d["n"] == f["n"] else "dense=ref" if d["n"] == ref["n"]
                 else "fixed=ref" if f["n"] == ref["n"] else "neither")
        rel = lambda a, b: abs(a - b) / b if np.isfinite(a) and np.isfinite(b) else float("nan")  # noqa: E731
        rows.append(dict(run=rid, status_dense=d["status"], status_fixed=f["status"], status_ref=ref["status"],
                         n_dense=d["n"], n_fixed=f["n"], n_ref=ref["n"],
                         t_visible_dense_vs_ref=rel(d["t_visible"], ref["t_visible"]),
                         t_visible_fixed_vs_ref=rel(f["t_visible"], ref["t_visible"]),
                         contact_dense_vs_ref=rel(d["contact"], ref["contact"]),
                         contact_fixed_vs_ref=rel(f["contact"], ref["contact"]),
                         length_error_dense=d["length"], steps_dense=d["steps"], steps_fixed=f["steps"],
                         it_per_step_dense=d["it"], it_per_step_fixed=f["it"],
                         lu_per_step_dense=d["lu"], lu_per_step_fixed=f["lu"],
                         cpu_dense_s=d["cpu"], cpu_fixed_s=f["cpu"], check=check))
        print(f"{check:9s} {rid}: n {d['n']}/{f['n']}/{ref['n']} (dense/fixed/ref), steps {d['steps']}/{f['steps']}, "
              f"it {d['it']:.2f}/{f['it']:.2f}, LU {d['lu']:.2f}/{f['lu']:.2f}", flush=True)
    sums = {k: sum(r[k] for r in rows) for k in ("cpu_dense_s", "cpu_fixed_s", "steps_dense", "steps_fixed")}
    print(f"{len(rows)} runs: {sum(r['check'] == 'same' for r in rows)} same lobe count; steps "
          f"{sums['steps_fixed']} -> {sums['steps_dense']}, solver CPU {sums['cpu_fixed_s']:.2f} -> "
          f"{sums['cpu_dense_s']:.2f} s ({sums['cpu_dense_s'] / sums['cpu_fixed_s']:.2f})")
    write_table(args.out, rows, list(rows[0]),
                note=f"every {args.every}th dense run of the paper plan (+ named): dense vs fixed dt vs fixed dt/4")
    return 0


if __name__ == "__main__":
    sys.exit(main())
