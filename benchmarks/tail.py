"""The analysis rules' times, side by side: each rule alone, one fresh process per job, two versions of the code.

    git archive <commit> src | tar -x -C /tmp/before
    python benchmarks/tail.py --build /work/main --src before=/tmp/before/src --src after=src \\
        --out /tmp/tail --repeat 3 tabulate_mode_statistics tabulate_runs ...

For every repeat, rule and version in turn (so a change of the machine's load falls on both
versions alike), runs the rule as its pipeline job would
(:func:`ringbuckle.pipeline.tabulate.run_rule`, the entry point of ``workflow/scripts/tabulate.py``)
in a fresh Python with that version's code first on ``PYTHONPATH``, the build's run files as
inputs and the outputs in ``OUT/<version>/``. Reports per rule and version the median over the
repeats of the whole process's wall time (imports included, as a job's benchmark), of the
rule itself and of the process's CPU time, then compares every output of each version with
the first version's and with the build's (bytes; a table's leading ``#`` stamp line, which
names the commit, is left out). Intermediate inputs (``mode_prediction.json``) are read from
``OUT/<version>/`` when that version wrote them, else from the build. Exit status 1 if any
output differs. The build must not change meanwhile: measure on a snapshot of a build that
another process may rebuild (``cp -al BUILD/runs SNAP/runs; cp -a BUILD/results SNAP/``: hard
links, the pipeline replaces files, never writes into them).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _job(build: Path, out: Path, rule: str, config: dict, groups: dict) -> dict:
    """The inputs, outputs, specs and config sections of one rule's job, as the workflow gives them."""
    from ringbuckle import pipeline

    sys.path.insert(0, str(HERE))
    from rebuild_tables import rule_io

    spec = next(r for r in pipeline.TABLE_RULES if r.rule == rule)
    inputs, outputs, specs = rule_io(spec, groups, pipeline.all_runs(groups), build, out)
    for key, name in spec.outputs:
        if key in spec.intermediates:
            outputs[key] = str(out / name)
    for key, name in spec.inputs:
        own = out / name
        inputs[key] = str(own if own.is_file() else pipeline.Layout(str(build)).intermediate(name))
    if spec.specs_only:
        inputs.pop("runs", None)
    return {"rule": rule, "inputs": inputs, "outputs": outputs, "specs": specs,
            "config": pipeline.config_sections(config, spec.config)}


def _worker(job_file: Path) -> None:
    """Run one rule's job (in the process the parent started); print the rule's own wall time as JSON."""
    from ringbuckle import _platform

    _platform.reexec_if_needed()     # the pipeline's floating-point path, as in every job
    from ringbuckle.pipeline import tabulate

    job = json.loads(job_file.read_text())
    t0 = time.perf_counter()
    tabulate.run_rule(job["rule"], inputs=job["inputs"], outputs=job["outputs"], specs=job["specs"],
                      config=job["config"])
    print(json.dumps({"rule": time.perf_counter() - t0}))


def _children_cpu() -> float:
    """User + system CPU seconds of the finished children (less sensitive than wall time to
    another process on the same cores)."""
    import resource

    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def _body(path: Path) -> bytes:
    data = path.read_bytes()
    while data.startswith(b"#"):
        data = data.split(b"\n", 1)[1] if b"\n" in data else b""
    return data


def _outputs(rule: str):
    from ringbuckle import pipeline

    spec = next(r for r in pipeline.TABLE_RULES if r.rule == rule)
    return [(name, key in spec.intermediates) for key, name in spec.outputs]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", type=Path, default=Path("/work/main"), help="root of a finished build")
    ap.add_argument("--out", type=Path, help="folder for the outputs (one subfolder per version)")
    ap.add_argument("--src", action="append", default=[], metavar="LABEL=DIR",
                    help="a version of the code: its src/ folder (repeat; the first is the reference)")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--worker", type=Path, help=argparse.SUPPRESS)
    ap.add_argument("rules", nargs="*")
    args = ap.parse_args(argv)
    if args.worker:
        _worker(args.worker)
        return 0
    versions = [tuple(s.split("=", 1)) for s in args.src] or [("here", str(HERE.parent / "src"))]
    if any(len(v) != 2 for v in versions) or args.repeat < 1 or args.out is None or not args.rules:
        print("tail: needs --out, RULE..., --src LABEL=DIR and --repeat >= 1", file=sys.stderr)
        return 2
    from ringbuckle import pipeline

    config = json.loads((args.build / "results" / "provenance.json").read_text())["config"]
    groups = pipeline.plan(config)
    times = {}
    for _ in range(args.repeat):
        for rule in args.rules:
            for label, src in versions:
                out = args.out / label
                out.mkdir(parents=True, exist_ok=True)
                job = out / f"{rule}.job.json"
                job.write_text(json.dumps(_job(args.build.resolve(), out.resolve(), rule, config, groups)))
                env = {**os.environ, "PYTHONPATH": str(Path(src).resolve()), "OPENBLAS_NUM_THREADS": "1"}
                t0, cpu0 = time.perf_counter(), _children_cpu()
                proc = subprocess.run([sys.executable, __file__, "--worker", str(job)], env=env,
                                      capture_output=True, text=True)
                wall, cpu = time.perf_counter() - t0, _children_cpu() - cpu0
                if proc.returncode:
                    print(proc.stderr, file=sys.stderr)
                    return proc.returncode
                inner = json.loads(proc.stdout.strip().splitlines()[-1])
                times.setdefault((rule, label), []).append((wall, inner["rule"], cpu))
    print(f"load average at the end: {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f}")
    print("| rule | " + " | ".join(f"{lb}: process / rule / CPU (s)" for lb, _ in versions) + " |")
    print("|---|" + "---|" * len(versions))
    for rule in args.rules:
        cells = [" / ".join(f"{statistics.median(t[i] for t in times[(rule, lb)]):.2f}" for i in (0, 1, 2))
                 for lb, _ in versions]
        print(f"| {rule} | " + " | ".join(cells) + " |")
    differ = 0
    for rule in args.rules:
        for name, intermediate in _outputs(rule):
            ref = args.build / ("runs/analysis" if intermediate else "results") / name
            for label, _ in versions:
                mine = args.out / label / name
                same = {"first": _body(mine) == _body(args.out / versions[0][0] / name),
                        "build": ref.is_file() and _body(mine) == _body(ref)}
                differ += not all(same.values())
                print(f"{rule} {label} {name}: " + ", ".join(f"{k} {'same' if v else 'DIFFERS'}"
                                                            for k, v in same.items()))
    return 1 if differ else 0


if __name__ == "__main__":
    raise SystemExit(main())
