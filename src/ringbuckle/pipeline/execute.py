"""Running one simulation of the plan, logging a workflow script, timing a build.

The status policy of the pipeline: a run that ends ``completed`` or
``contact`` is a result; a run that ends ``failed`` is a result too (it is
kept, and shown with its status in every table and figure that uses it); only
an ``interrupted`` run, or no file at all, makes the rule fail. An interrupted
run is kept beside the output as a partial file and resumed by the next
invocation, so no computed work is lost.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import socket
import sys
import traceback
from pathlib import Path

from .plan import simulate_argv

def partial_path(out) -> Path:
    """Where an interrupted run waits to be resumed (beside the output, hidden)."""
    out = Path(out)
    return out.with_name(f".{out.stem}.partial.npz")


def _same_params(meta_params: dict, spec: dict) -> bool:
    keys = {"pressure": "pressure", "nodes": "nodes", "dt": "dt", "t_end": "t_end"}
    try:
        return (all(math.isclose(float(meta_params[k]), float(spec[v]), rel_tol=1e-12)
                    for k, v in keys.items())
                and float(meta_params.get("ramp_time", 0.0)) == float(spec.get("ramp_time", 0.0)))
    except (KeyError, TypeError, ValueError):
        return False


def simulate(spec: dict, out, cfg_solver: dict | None = None, log=sys.stderr) -> int:
    """Run ``ringbuckle simulate`` for ``spec`` into ``out``; return an exit status.

    Writes into :func:`partial_path` first and renames it to ``out`` once the
    run has a final status (``completed``, ``contact`` or ``failed``). A partial
    file left by an interrupted earlier attempt with the same parameters is
    resumed (``ringbuckle simulate --resume``) instead of starting again.
    """
    from .. import cli, io

    cfg_solver = cfg_solver or {}
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    partial = partial_path(out)
    argv = simulate_argv(spec, cfg_solver)
    if partial.exists():
        try:
            old = io.load_run(partial)
            resumable = old.status == "interrupted" and _same_params(old.params, spec)
        except io.RunFileError as exc:
            print(f"pipeline: ignoring unusable partial file: {exc}", file=log)
            resumable = False
        if resumable:
            print(f"pipeline: resuming {partial} from t = {old.t[-1]:.6g}", file=log)
            argv = ["simulate", "--resume", str(partial)]
        else:
            partial.unlink()
    if argv[1] != "--resume":
        argv += ["--out", str(partial)]
    if cfg_solver.get("quiet", False):
        argv.append("--quiet")
    print("pipeline: ringbuckle " + " ".join(argv), file=log, flush=True)
    old_stderr = sys.stderr
    sys.stderr = log
    try:
        code = cli.main(argv)
    except SystemExit as exc:  # argparse errors
        code = exc.code if isinstance(exc.code, int) else 2
    finally:
        sys.stderr = old_stderr
    if not partial.exists():
        print(f"pipeline: ringbuckle simulate exited with status {code} and wrote no run",
              file=log)
        return code or 1
    run = io.load_run(partial)
    print(f"pipeline: exit status {code}, run status {run.status!r}: {run.meta.get('message', '')}",
          file=log)
    if run.status == "interrupted":
        print(f"pipeline: interrupted; kept {partial} to resume next time", file=log)
        return code or 1
    if code == 2:
        return 2
    os.replace(partial, out)
    if run.status == "failed":
        print("pipeline: WARNING: run failed; kept, and reported with status 'failed'", file=log)
    return 0


@contextlib.contextmanager
def logged(path):
    """Send stderr (warnings, progress, tracebacks) of a workflow script to its log.

    A failing script leaves its traceback in the log and exits non-zero.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", buffering=1) as log:
        # where the job ran (a SLURM job records its id; .ci/slurm checks it)
        print(f"host={socket.gethostname()} SLURM_JOB_ID={os.environ.get('SLURM_JOB_ID', '-')}", file=log)
        old = sys.stderr
        sys.stderr = log
        logging.basicConfig(stream=log, level=logging.WARNING, force=True,
                            format="%(asctime)s %(name)s: %(message)s")
        logging.captureWarnings(True)
        try:
            yield log
        except BaseException:
            traceback.print_exc(file=log)
            raise
        finally:
            logging.captureWarnings(False)
            sys.stderr = old


def timing(root="."):
    """Per-rule job count and wall time from the benchmark files of a build.

    ``python -m ringbuckle.pipeline timing [ROOT]`` prints it (the README's table).
    """
    import pandas as pd

    rows = []
    for path in sorted(Path(root, "logs", "benchmarks").rglob("*.tsv")):
        rel = path.relative_to(Path(root, "logs", "benchmarks"))
        rule = rel.parts[0] if len(rel.parts) > 1 else rel.stem
        bench = pd.read_csv(path, sep="\t")
        rows.append({"rule": rule, "s": float(bench["s"].iloc[0])})
    df = pd.DataFrame(rows, columns=["rule", "s"])
    return (df.groupby("rule")["s"].agg(jobs="count", total_s="sum", max_s="max")
            .sort_values("total_s", ascending=False).reset_index())
