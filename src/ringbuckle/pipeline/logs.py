"""What a workflow job leaves behind: its log (:func:`logged`), and the per-rule timing of a
build from Snakemake's benchmark files (:func:`timing`)."""

from __future__ import annotations

import contextlib
import logging
import os
import socket
import sys
import traceback
from pathlib import Path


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
