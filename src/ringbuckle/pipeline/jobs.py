"""Simulate jobs: the runs of a plan packed into jobs, each job's time limit, and the index a job writes."""

from __future__ import annotations

import math
import os
from pathlib import Path

__all__ = ["run_cost", "batches", "job_runtime_minutes", "write_job_index", "job_index_runs"]


def run_cost(spec: dict) -> float:
    """A run's cost in N = 256-equivalent fixed steps, ``(t_end / dt) (N / 256)``.

    Only for packing runs into jobs (:func:`batches`) and sizing their SLURM
    time limit: an error-controlled run (``rtol``) takes fewer steps, and a
    run that reaches self-contact stops early, so this is an upper bound.
    """
    return (spec["t_end"] / spec["dt"]) * (spec["nodes"] / 256.0)


def batches(groups: dict, steps_per_job: int) -> dict:
    """Pack the runs of the plan into simulate jobs: ``job name -> [run id, ...]``.

    Each run is simulated once, in the job of the first plan group that lists
    it. A group's runs, sorted by id, are cut into consecutive pieces of about
    ``steps_per_job`` (:func:`run_cost`) each, balanced to equal cost; the job
    names are ``<group>_<index>``. ``steps_per_job = 0`` gives one job per run.

    Why: a job is a fresh Python process (about 2 s of start-up and imports)
    and a run at high P costs a fraction of a second, so one job per run spent
    three quarters of a rebuild starting processes. A job is the unit of
    rerunning: a run added to a group reruns that group's jobs whose pieces
    moved, never another group's.
    """
    if steps_per_job < 0:
        raise ValueError("solver.steps_per_job must be >= 0")
    seen, out = set(), {}
    for group, items in groups.items():
        rids = sorted({rid for rid, _ in items} - seen)
        seen.update(rids)
        if not rids:
            continue
        specs = dict(items)
        if steps_per_job == 0:
            pieces = [[rid] for rid in rids]
        else:
            costs = [run_cost(specs[rid]) for rid in rids]
            total = sum(costs)
            k = max(1, min(len(rids), math.ceil(total / steps_per_job)))
            pieces, acc = [[] for _ in range(k)], 0.0
            for rid, c in zip(rids, costs):
                # the piece whose share of the total the run's midpoint falls in
                j = min(k - 1, int((acc + 0.5 * c) / total * k)) if total > 0 else 0
                pieces[j].append(rid)
                acc += c
            pieces = [p for p in pieces if p]
        width = len(str(len(pieces) - 1))
        out.update({f"{group}_{i:0{width}d}": p for i, p in enumerate(pieces)})
    return out


def job_runtime_minutes(specs, ms_per_step: float = 10.0) -> int:
    """A SLURM time limit for one simulate job: 10 ms per :func:`run_cost` step (about 10x
    this machine's 1 ms at N = 256) plus 5 minutes of start-up and queue slack."""
    return 5 + math.ceil(sum(run_cost(s) for s in specs) * ms_per_step / 1000.0 / 60.0)


#: seconds per N = 256-equivalent fixed step of a simulate job (:func:`run_cost`), and the estimates
#: of the other jobs (this machine: a fresh Python and its imports ~1.5 s, ~10 ms per run file read,
#: ~20 ms per seed predicted); only for ordering the jobs, never for a result
SECONDS_PER_STEP = 1e-3
JOB_START = 1.5
SECONDS_PER_RUN_READ = 0.01
SECONDS_PER_SPEC_PREDICTED = 0.02
PLOT_SECONDS = 2.5


def priorities(groups: dict, jobs: dict, table_rules, figure_rules, animation_rules=()) -> dict:
    """``rule or job name -> priority`` for Snakemake: the longest chain first.

    A job's priority is the length (in estimated seconds, x10) of the longest path of jobs from
    its start to the end of the build (HLFET list scheduling, as ``benchmarks/schedule.py
    --replay`` weighs it): so the simulate jobs whose tables and figures take longest, and the
    prediction that needs no run at all, start first, and the build's serial tail is short.

    A table rule that reads no run file (``specs_only``, or a rule of the config alone) can run
    at any time; by its own path it would start after the simulate jobs that rank above it and
    end up in the tail. Its priority is raised above every other job's (keeping their order
    among themselves), so it starts at once, beside the first simulations.
    """
    table_rules, figure_rules = tuple(table_rules), tuple(figure_rules)
    size = {g: len(items) for g, items in groups.items()}
    n_runs = len({rid for items in groups.values() for rid, _ in items})
    level = {"write_provenance": JOB_START}
    level["tabulate_claims"] = JOB_START + level["write_provenance"]
    by_table = {}
    for f in figure_rules:
        level[f.rule] = PLOT_SECONDS
        for _, name in f.inputs:
            by_table.setdefault(name, []).append(level[f.rule])
    for a in animation_rules:
        level[a.rule] = PLOT_SECONDS
    done = {}

    def table_level(rule):
        if rule.rule not in done:
            reads = n_runs if rule.groups == ("*",) else sum(size.get(g, 0) for g in rule.groups)
            own = JOB_START + reads * (SECONDS_PER_SPEC_PREDICTED if rule.specs_only else SECONDS_PER_RUN_READ)
            after = [level["tabulate_claims"] if name.endswith(".csv") else level["write_provenance"]
                     for key, name in rule.outputs if key not in rule.intermediates]
            after += [m for _, name in rule.outputs for m in by_table.get(name, ())]
            after += [table_level(r) for r in table_rules
                      if {n for _, n in r.inputs} & {n for _, n in rule.outputs}]
            done[rule.rule] = own + max(after, default=0.0)
        return done[rule.rule]

    for rule in table_rules:
        level[rule.rule] = table_level(rule)
    for name, rids in jobs.items():
        mine = set(rids)
        used = {g for g, items in groups.items() if mine & {rid for rid, _ in items}}
        specs = {rid: spec for items in groups.values() for rid, spec in items if rid in mine}
        after = [level[r.rule] for r in table_rules if r.groups == ("*",) or (used & set(r.groups) and not r.specs_only)]
        after += [level[a.rule] for a in animation_rules if a.group in used]
        level[f"simulate_ring_{name}"] = (JOB_START + SECONDS_PER_STEP * sum(run_cost(s) for s in specs.values())
                                          + max(after, default=0.0))
    free = [r.rule for r in table_rules if not r.inputs and (r.specs_only or not (r.groups or r.reads_tables))]
    top = max((v for k, v in level.items() if k not in free), default=0.0)
    level.update({rule: top + level[rule] for rule in free})
    return {k: int(round(10 * v)) for k, v in level.items()}


def write_job_index(path, outs) -> None:
    """Write a simulate job's index (:meth:`~ringbuckle.pipeline.layout.Layout.job_index`): its run
    files, in order, each with the SHA-256 of its ``meta`` member.

    Written after every run of the job has a result, so it is newer than all of them. The
    meta holds the digest of the run's arrays (``arrays_sha256``) and its commit stamp, so
    the index changes exactly when a run's content does: Snakemake 9 takes a newer input
    under 1 MB as changed only if its checksum changed, and an index of names alone, the
    same bytes after any rerun, left every table stale behind a recomputed job (helper
    review, session 7). The same run files give the same bytes; a recomputed run differs at
    least in its meta's wall time, so the tables that read it rerun, as when they read the
    run files themselves.
    """
    import hashlib
    import json
    import zipfile

    from .. import io

    rows = []
    for out in outs:
        with zipfile.ZipFile(out) as zf:
            meta = zf.read("meta.npy")
        rows.append([os.path.basename(str(out)), hashlib.sha256(meta).hexdigest()])
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    io.write_text_atomic(path, json.dumps({"runs": rows}, indent=0) + "\n")


def job_index_runs(path) -> set:
    """The run file names an index of :func:`write_job_index` lists; ``ValueError`` (or ``OSError``)
    if it cannot be read as one."""
    import json

    try:
        return {name for name, _ in json.loads(Path(path).read_text())["runs"]}
    except (KeyError, TypeError) as exc:
        raise ValueError(f"{path}: not a job index") from exc
