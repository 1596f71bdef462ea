"""Simulate jobs: the runs of a plan packed into jobs, and each job's time limit."""

from __future__ import annotations

import math

__all__ = ["run_cost", "batches", "job_runtime_minutes"]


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
