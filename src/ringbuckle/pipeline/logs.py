"""What a workflow job leaves behind: its log and its timing (:func:`logged`), and the per-rule
timing of a build from those files (:func:`timing`)."""

from __future__ import annotations

import contextlib
import logging
import os
import socket
import sys
import traceback
from pathlib import Path


#: the columns of a job's timing file: Snakemake's benchmark columns that the job can measure itself
TIMING_COLUMNS = ("s", "h:m:s", "max_rss", "cpu_time")


def _process_seconds() -> float | None:
    """Seconds since this process started (Linux ``/proc``), or None elsewhere."""
    try:
        with open("/proc/self/stat") as fh:
            start_ticks = int(fh.read().rsplit(")", 1)[1].split()[19])
        with open("/proc/uptime") as fh:
            uptime = float(fh.read().split()[0])
        return max(0.0, uptime - start_ticks / os.sysconf("SC_CLK_TCK"))
    except (OSError, ValueError, IndexError):
        return None


def write_timing(path, entered: float) -> None:
    """Write the job's timing as one row of Snakemake's benchmark format (tab-separated, :data:`TIMING_COLUMNS`).

    Wall seconds since the process started (at least since ``entered``, a ``time.perf_counter()``:
    where ``/proc`` is missing or its uptime is a container's), CPU seconds (user + system, this process and its children) and the
    peak resident set in MB, from ``getrusage``: what Snakemake's ``benchmark:`` sampler
    measures, without it. That sampler reads every job process's ``/proc/PID/smaps_rollup``
    twice a second from the main snakemake process: 19 s of its CPU in a full build (py-spy),
    on a machine with two cores for everything.
    """
    import resource
    import time

    own, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    # never less than the block's own wall: /proc/uptime can be a container's, younger than the process
    wall = max(_process_seconds() or 0.0, time.perf_counter() - entered)
    cpu = own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime
    rss_mb = max(own.ru_maxrss, kids.ru_maxrss) / 1024.0        # ru_maxrss is in KiB on Linux
    hms = time.strftime("%H:%M:%S", time.gmtime(wall))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\t".join(TIMING_COLUMNS) + "\n" + f"{wall:.4f}\t{hms}\t{rss_mb:.2f}\t{cpu:.2f}\n")


@contextlib.contextmanager
def logged(path, timing=None):
    """Send stderr (warnings, progress, tracebacks) of a workflow script to its log.

    A failing script leaves its traceback in the log and exits non-zero. With
    ``timing`` (a path), the job's timing is written there on the way out, failed or
    not (:func:`write_timing`).
    """
    import time

    entered = time.perf_counter()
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
        except SystemExit:                        # the script's own exit status: no traceback
            raise
        except BaseException:
            traceback.print_exc(file=log)
            raise
        finally:
            logging.captureWarnings(False)
            sys.stderr = old
            if timing is not None:
                with contextlib.suppress(OSError):      # a timing that cannot be written fails nothing
                    write_timing(timing, entered)


def timing(root="."):
    """Per-rule job count and wall time from the timing files of a build (``logs/benchmarks/``:
    written by the script jobs themselves, :func:`write_timing`, and by Snakemake's ``benchmark:``
    for the shell rules).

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
