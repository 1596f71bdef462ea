"""Run part of the paper's mode-statistics / coarsening plan in one process and time it.

    PYTHONPATH=src python benchmarks/mode_statistics.py ROOT GROUP PMIN PMAX [--skip-seeds 0,1,2]

Runs every spec of plan group GROUP (``mode_statistics`` or ``coarsening``) of
workflow/config/paper.yaml with PMIN <= P <= PMAX that has no file yet in
ROOT/runs/simulate_ring/ (same file names as the pipeline), in this process
(no per-job start-up: the solver cost alone), and prints per run: steps,
status, solver seconds; at the end the totals. The pipeline's per-job
overhead (process start, imports, compiled-kernel load: ~1.3 s CPU for a
1-step run) comes on top of this in a Snakemake build.
"""

import argparse
import importlib
import time
from pathlib import Path

import yaml

from ringbuckle.integrate.run import RunParams, simulate

plan = importlib.import_module("ringbuckle.pipeline.plan")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("root")
    ap.add_argument("group")
    ap.add_argument("pmin", type=float)
    ap.add_argument("pmax", type=float)
    ap.add_argument("--skip-seeds", default="")
    ap.add_argument("--config", default="workflow/config/paper.yaml")
    a = ap.parse_args()
    cfg = yaml.safe_load(open(a.config))
    skip = {int(s) for s in a.skip_seeds.split(",") if s}
    out = Path(a.root) / "runs" / "simulate_ring"
    out.mkdir(parents=True, exist_ok=True)
    total_s = total_steps = n = 0
    for rid, s in plan.plan(cfg)[a.group]:
        if not a.pmin <= s["pressure"] <= a.pmax or s["seed"] in skip or (out / f"{rid}.npz").exists():
            continue
        p = RunParams(pressure=s["pressure"], nodes=s["nodes"], dt=s["dt"], t_end=s["t_end"], init="noise",
                      eps=s["eps"], seed=s["seed"], save_every=s["save_every"], start=s["start"]).validate()
        t0 = time.perf_counter()
        r = simulate(p, out=out / f"{rid}.npz", progress=False)
        dt = time.perf_counter() - t0
        steps = int(r.meta.get("steps_done") or 0)
        total_s += dt
        total_steps += steps
        n += 1
        print(f"{rid} {r.status} {steps} steps {dt:.2f} s", flush=True)
    if n:
        print(f"TOTAL {n} runs {total_steps} steps {total_s:.1f} s solver "
              f"({1e3 * total_s / max(total_steps, 1):.2f} ms/step)", flush=True)


if __name__ == "__main__":
    main()
