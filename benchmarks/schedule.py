"""The schedule of a Snakemake build, read from its log: which job ran when, and the serial tail.

Usage: ``python benchmarks/schedule.py LOG [LOG ...]`` (``.snakemake/log/*.snakemake.log`` or
the captured output of ``snakemake -j2``). For each log it prints every job's start and end
(seconds from the first start), the wall of the build, the job time summed over jobs, the
lower bound ``job time / cores`` (the wall with no idle core), the end of the last
``simulate_ring`` job and the *tail* after it (the analysis and plot jobs that could not run
beside a simulation), and when ``verify_solver`` ran. Snakemake's log stamps have a
resolution of one second.

Used to weigh job priorities (``verify_solver`` first; the longest chain first) with a
smoke-size build (``snakemake -j2 --configfile workflow/config/smoke.yaml --forceall``) and a
replay of the paper build, instead of a full rebuild.

``python benchmarks/schedule.py --replay DAG.dot TIMES`` replays a build instead: the job graph
of ``snakemake --forceall --dag`` (dot), the job times of ``TIMES`` (lines ``rule seconds``;
the ``simulate_ring_<group>_<i>`` jobs share the ``simulate_ring`` total in proportion to the
plan's cost estimate, ``pipeline.batches``), list-scheduled on 2 cores: a free core takes the
ready job of highest priority, ties broken in a random order (Snakemake's order among ready
jobs of equal priority is not documented), 500 orders with no priority, with ``verify_solver``
first, with the longest chain first (a job's priority: the longest path of job time from
it to the end, from the measured times) and with the priorities the workflow gives its jobs
(``ringbuckle.pipeline.priorities``: the same rule on estimated times); prints the wall's
minimum, median and maximum.
"""

from __future__ import annotations

import re
import sys
from datetime import datetime

STAMP = re.compile(r"^\[(\w{3} \w{3} +\d+ \d\d:\d\d:\d\d \d{4})\]$")
START = re.compile(r"^(?:local)?rule (\S+):$")
JOBID = re.compile(r"^\s+jobid: (\d+)$")
END = re.compile(r"^Finished jobid: (\d+) \(Rule: (\S+)\)$")


def parse(path):
    """``[(rule, start_s, end_s)]`` from a Snakemake log, times from the first start."""
    stamp, pending, starts, jobs = None, None, {}, []
    for line in open(path, encoding="utf-8", errors="replace"):
        line = line.rstrip("\n")
        m = STAMP.match(line)
        if m:
            stamp = datetime.strptime(m.group(1), "%a %b %d %H:%M:%S %Y")
            continue
        m = START.match(line)
        if m:
            pending = (m.group(1), stamp)
            continue
        m = JOBID.match(line)
        if m and pending is not None:
            starts[m.group(1)] = pending
            pending = None
            continue
        m = END.match(line)
        if m and m.group(1) in starts:
            rule, t0 = starts.pop(m.group(1))
            jobs.append((rule, t0, stamp))
    if not jobs:
        raise ValueError(f"{path}: no finished jobs found")
    origin = min(t0 for _, t0, _ in jobs)
    return [(r, (a - origin).total_seconds(), (b - origin).total_seconds()) for r, a, b in jobs]


def summary(jobs, cores=2):
    wall = max(e for _, _, e in jobs)
    busy = sum(e - s for _, s, e in jobs)
    sim_end = max((e for r, _, e in jobs if r.startswith("simulate_ring")), default=0.0)
    ver = [(s, e) for r, s, e in jobs if r == "verify_solver"]
    order = [r for r, _, _ in sorted(jobs, key=lambda j: j[1])]
    return dict(wall=wall, job_time=busy, bound=busy / cores, last_simulate_end=sim_end, tail=wall - sim_end,
                verify=ver[0] if ver else None,
                verify_rank=order.index("verify_solver") + 1 if "verify_solver" in order else None,
                jobs=len(jobs))


def read_dag(path):
    """``(labels, parents)`` of a Snakemake ``--dag`` dot file."""
    labels, parents = {}, {}
    for line in open(path, encoding="utf-8"):
        m = re.match(r"\s*(\d+)\[label = \"([^\"]+)\"", line)
        if m:
            labels[m.group(1)] = m.group(2)
            parents.setdefault(m.group(1), set())
        m = re.match(r"\s*(\d+) -> (\d+)", line)
        if m:
            parents.setdefault(m.group(2), set()).add(m.group(1))
    return labels, parents


def simulate_costs(labels, total):
    """Seconds of each ``simulate_ring_*`` job: ``total`` shared by the plan's cost estimate."""
    from ringbuckle import pipeline
    import yaml

    from pathlib import Path

    import importlib

    plan_mod = importlib.import_module("ringbuckle.pipeline.plan")   # (the package exports plan, a function)

    cfg = yaml.safe_load(Path(__file__).resolve().parents[1].joinpath("workflow/config/paper.yaml").read_text())
    groups = pipeline.plan(cfg)
    specs = pipeline.all_runs(groups)
    jobs = pipeline.batches(groups, cfg["solver"]["steps_per_job"])
    cost = {f"simulate_ring_{name}": sum(plan_mod.run_cost(specs[rid]) for rid in rids)
            for name, rids in jobs.items()}
    norm = total / sum(cost.values())
    return {k: v * norm for k, v in cost.items()}


def pipeline_priorities():
    """The priorities the workflow gives its jobs (:func:`ringbuckle.pipeline.jobs.priorities`), paper config."""
    from pathlib import Path

    import yaml

    from ringbuckle import pipeline

    cfg = yaml.safe_load(Path(__file__).resolve().parents[1].joinpath("workflow/config/paper.yaml").read_text())
    groups = pipeline.plan(cfg)
    jobs = pipeline.batches(groups, cfg["solver"]["steps_per_job"])
    return pipeline.priorities(groups, jobs, pipeline.TABLE_RULES, pipeline.FIGURE_RULES, pipeline.ANIMATION_RULES)


def replay(labels, parents, seconds, priority, cores=2, rng=None):
    """The wall of one list schedule (module docstring)."""
    order = {j: rng.random() for j in labels}
    done, running, t = set(), [], 0.0
    todo = set(labels)
    while todo or running:
        ready = [j for j in todo if parents[j] <= done]
        ready.sort(key=lambda j: (-priority.get(labels[j], 0), order[j]))
        while ready and len(running) < cores:
            j = ready.pop(0)
            todo.discard(j)
            running.append((t + seconds.get(labels[j], 0.0), j))
        running.sort()
        t, j = running.pop(0)
        done.add(j)
    return t


def main_replay(dag, times, rounds=500):
    import random

    labels, parents = read_dag(dag)
    seconds = {}
    for line in open(times, encoding="utf-8"):
        if line.strip() and not line.startswith("#"):
            rule, sec = line.split()[:2]
            seconds[rule] = float(sec)
    seconds.update(simulate_costs(labels, seconds.pop("simulate_ring")))
    busy = sum(seconds.get(l, 0.0) for l in labels.values())
    print(f"{len(labels)} jobs, job time {busy:.0f} s, bound with 2 busy cores {busy / 2:.0f} s")
    # the longest chain first (HLFET list scheduling): a job's priority is the longest path of
    # job time from its start to the end of the build
    children = {j: set() for j in labels}
    for j, ps in parents.items():
        for q in ps:
            children[q].add(j)
    level = {}

    def lvl(j):
        if j not in level:
            level[j] = seconds.get(labels[j], 0.0) + max((lvl(c) for c in children[j]), default=0.0)
        return level[j]

    chain = {labels[j]: round(lvl(j)) for j in labels}
    print(f"longest chain {max(chain.values())} s")
    for name, prio in (("no priority", {}), ("verify_solver first", {"verify_solver": 1}),
                       ("longest chain first", chain), ("pipeline's priorities", pipeline_priorities())):
        rng = random.Random(0)
        walls = sorted(replay(labels, parents, seconds, prio, rng=rng) for _ in range(rounds))
        print(f"{name:>20}: wall min {walls[0]:.0f} s, median {walls[len(walls) // 2]:.0f} s, max {walls[-1]:.0f} s")
    return 0


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--replay"] and len(argv) == 3:
        return main_replay(argv[1], argv[2])
    if not argv:
        print(__doc__.splitlines()[2], file=sys.stderr)
        return 2
    for path in argv:
        try:
            jobs = parse(path)
        except (OSError, ValueError) as exc:
            print(f"schedule: {exc}", file=sys.stderr)
            return 2
        for rule, s, e in sorted(jobs, key=lambda j: j[1]):
            print(f"{s:7.0f} {e:7.0f} {e - s:6.0f}  {rule}")
        m = summary(jobs)
        v = m["verify"]
        print(f"{path}: {m['jobs']} jobs, wall {m['wall']:.0f} s, job time {m['job_time']:.0f} s "
              f"(bound with 2 busy cores {m['bound']:.0f} s), last simulate job ends at "
              f"{m['last_simulate_end']:.0f} s, tail {m['tail']:.0f} s"
              + (f"; verify_solver started {m['verify_rank']}th, {v[0]:.0f}-{v[1]:.0f} s" if v else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
