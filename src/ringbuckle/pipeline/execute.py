"""Running the simulations of one job of the plan (the log of a workflow script and the timing
of a build: :mod:`.logs`).

The status policy of the pipeline: a run that ends ``completed`` or
``contact`` is a result; a run that ends ``failed`` is a result too (it is
kept, and shown with its status in every table and figure that uses it); only
an ``interrupted`` run, or no file at all, makes the rule fail. An interrupted
run is kept beside the output as a partial file and resumed by the next
invocation, so no computed work is lost.

A simulate job runs several runs in turn (:func:`simulate_batch`). Snakemake
deletes every output of a job that fails, the finished runs too; so each
finished run is also hard-linked to a kept copy (:func:`kept_path`, no extra
disk space), which the next attempt of the job takes instead of recomputing it
(if it was made by the same clean commit with the same parameters), and which
is removed once the whole job has succeeded.
"""

from __future__ import annotations

import contextlib
import os
import sys
import traceback
from pathlib import Path

from .jobs import write_job_index
from .specs import run_params, simulate_argv


def partial_path(out) -> Path:
    """Where an interrupted run waits to be resumed (beside the output, hidden)."""
    out = Path(out)
    return out.with_name(f".{out.stem}.partial.npz")


def kept_path(out) -> Path:
    """Where a finished run of a job that has not yet succeeded is kept (beside the output, hidden)."""
    out = Path(out)
    return out.with_name(f".{out.stem}.kept.npz")


def _same_params(meta_params: dict, want) -> bool:
    """True if a run was made with every result-changing parameter of ``want`` (a :class:`RunParams`).

    Compares :meth:`RunParams.result_hash` (every parameter but
    ``checkpoint_seconds``: solver options such as ``continue_after_contact``
    and ``contact_distance`` included) of the run's ``meta['params']`` and of ``want``.
    """
    from dataclasses import fields

    from ..integrate.params import RunParams

    try:
        names = {f.name for f in fields(RunParams)}
        old = RunParams(**{k: v for k, v in meta_params.items() if k in names}).validate()
    except Exception:                       # an unreadable or old partial is not resumable
        return False
    return old.result_hash() == want.result_hash()


def _final_run(path, want):
    """The run in ``path`` if it is a final run (completed, contact, failed) of these parameters, else None."""
    from .. import io

    try:
        run = io.load_run(path)
    except io.RunFileError:
        return None
    final = run.status in ("completed", "contact", "failed") and _same_params(run.params, want)
    return run if final else None


def _finished(out, want) -> bool:
    """True if ``out`` already holds a final run of these parameters (written by an orphaned job)."""
    return _final_run(out, want) is not None


def simulate(spec: dict, out, cfg_solver: dict | None = None, log=sys.stderr) -> int:
    """Run ``spec`` into ``out`` with the solver; return an exit status (that of ``ringbuckle simulate``).

    Writes into :func:`partial_path` first and renames it to ``out`` once the
    run has a final status (``completed``, ``contact`` or ``failed``). A partial
    file left by an interrupted earlier attempt with the same parameters is
    resumed (as ``ringbuckle simulate --resume``) instead of starting again.
    The parameters come from the spec (:func:`~ringbuckle.pipeline.specs.run_params`);
    the equivalent command line is only logged.

    Holds the lock of ``out`` (:func:`ringbuckle.io.output_lock`) throughout,
    waiting for it if another job has it: after ``kill -9`` of snakemake its
    jobs run on as orphans, and the rerun's job for the same output waits for
    the orphan and keeps its result instead of racing it.
    """
    from .. import io

    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    cfg_solver = cfg_solver or {}
    try:
        params, physical = run_params(spec, cfg_solver)
    except ValueError as exc:                 # as the command line: one line, status 2
        print(f"pipeline: ringbuckle simulate: error: {exc}", file=log)
        return 2

    def waiting():
        print(f"pipeline: waiting for another process writing {out} (an orphaned job?)", file=log, flush=True)

    with io.output_lock(out, wait=True, on_wait=waiting):
        if _finished(out, params):
            print(f"pipeline: {out} was completed by another process; kept", file=log)
            return 0
        job = _Job(spec, params, physical, cfg_solver, log)
        return _simulate_locked(job, out, log)


class _Job:
    """One run of a simulate job: its parameters, physical ring and how it is logged."""

    def __init__(self, spec, params, physical, cfg_solver, log):
        self.argv = simulate_argv(spec, cfg_solver)
        self.params, self.physical = params, physical
        self.quiet = bool(cfg_solver.get("quiet", False))
        self.log = log

    def run(self, partial, resume_it: bool):
        """Run (or resume) into ``partial``; returns ``(status code, result or None)``."""
        from ..cli.simulate import _report
        from ..integrate import checks, run
        from ..io import RunFileError

        argv = ["simulate", "--resume", str(partial)] if resume_it else self.argv + ["--out", str(partial)]
        print("pipeline: ringbuckle " + " ".join(argv + (["--quiet"] if self.quiet else [])),
              file=self.log, flush=True)
        try:
            if resume_it:
                result = run.resume(partial, progress=not self.quiet, log=self.log)
            else:
                checks.check_resources(self.params)
                extra = {"physical": self.physical} if self.physical else None
                result = run.simulate(self.params, out=partial, progress=not self.quiet, extra_meta=extra,
                                      log=self.log)
        except (RunFileError, ValueError) as exc:      # as the command line: one line, status 2
            print(f"ringbuckle simulate: error: {exc}", file=self.log)
            return 2, None
        except (OSError, MemoryError) as exc:          # full disk, ...: one line, status 1
            print(f"ringbuckle simulate: error: {exc.__class__.__name__}: {exc}", file=self.log)
            return 1, None
        return _report(result, partial, log=self.log), result


def _simulate_locked(job, out, log) -> int:
    from .. import io

    partial = partial_path(out)
    resumable = False
    if partial.is_dir():                 # not ours to delete: say what is in the way, fail this run
        print(f"pipeline: {partial} is a directory where the run's partial file goes: move it away "
              "and run snakemake again", file=log)
        return 1
    if partial.exists():
        try:
            old = io.load_run(partial)
            resumable = old.status == "interrupted" and _same_params(old.params, job.params)
        except io.RunFileError as exc:
            print(f"pipeline: ignoring unusable partial file: {exc}", file=log)
            resumable = False
        if resumable:
            print(f"pipeline: resuming {partial} from t = {old.t[-1]:.6g}", file=log)
        else:
            partial.unlink()
    code, _ = job.run(partial, resumable)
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


def _restore_kept(out, argv, commit) -> bool:
    """Put back a kept copy of ``out`` if it is a final run of these parameters by this clean commit.

    The copy is read by :func:`ringbuckle.io.load_run`, so its zip CRCs and the
    digest of its arrays (``meta['arrays_sha256']``) are checked; a copy without a
    digest (older than the digest) or that is not a regular file is not trusted:
    the run is recomputed.
    """
    from .. import io

    kept = kept_path(out)
    if not kept.is_file() or not _clean(commit):
        return False
    run = _final_run(kept, argv)
    if run is None or run.meta.get("git_commit") != commit or io.DIGEST_KEY not in run.meta:
        return False
    tmp = out.with_name(f".{out.stem}.restore.npz")
    tmp.unlink(missing_ok=True)
    os.link(kept, tmp)
    os.replace(tmp, out)
    return True


def _remove_kept(out, log) -> None:
    """Remove the kept copy of ``out``; anything else under its name (a directory) is left, with a note."""
    kept = kept_path(out)
    if kept.is_dir() and not kept.is_symlink():
        print(f"pipeline: note: {kept} is a directory, not a kept copy; left alone", file=log)
        return
    try:
        kept.unlink(missing_ok=True)
    except OSError as exc:                   # the job's runs are all there: not a reason to fail it
        print(f"pipeline: note: cannot remove {kept} ({exc.strerror}); left behind", file=log)


def _flock_holders() -> dict:
    """``{inode: pid}`` of every ``flock`` lock on this machine (Linux ``/proc/locks``; empty elsewhere)."""
    holders = {}
    try:
        with open("/proc/locks") as fh:
            for line in fh:
                parts = line.split()
                if len(parts) >= 6 and parts[1] == "FLOCK" and parts[4].isdigit():
                    holders[int(parts[5].rsplit(":", 1)[-1])] = int(parts[4])
    except (OSError, ValueError):
        pass
    return holders


def _snakemake_ancestor(pid: int, exclude=()) -> int | None:
    """The pid of the nearest ancestor of ``pid`` (itself included) running snakemake, if any."""
    for _ in range(64):
        if pid <= 1:
            return None
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as fh:
                argv = fh.read().split(b"\0")
            with open(f"/proc/{pid}/stat") as fh:
                ppid = int(fh.read().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            return None
        # a snakemake command (`snakemake ...`, `python -m snakemake ...`), not one of its job
        # processes (`--target-jobs`) nor a script it runs (.snakemake/scripts/tmp*.py)
        head = [os.path.basename(a) for a in argv[:3]]
        is_snakemake = b"snakemake" in head[:2] or (b"-m" in head and b"snakemake" in head)
        if pid not in exclude and is_snakemake and b"--target-jobs" not in argv:
            return pid
        pid = ppid
    return None


def live_writers(runs_dir) -> list:
    """``(run file, pid of the writer, pid of its snakemake)`` for every run being written by a live build.

    A run file's lock (:func:`ringbuckle.io.output_lock`) is held by the live
    process writing it; ``/proc/locks`` names that process, and its ancestors say
    whether a snakemake (other than this one) started it. An orphan (its
    snakemake killed) has none: the next build's job waits for it, which is safe.
    """
    runs_dir = Path(runs_dir)
    if not runs_dir.is_dir():
        return []
    holders = _flock_holders()
    if not holders:
        return []
    mine, pid = set(), os.getpid()
    for _ in range(64):                   # this process and its ancestors are not "another build"
        mine.add(pid)
        try:
            with open(f"/proc/{pid}/stat") as fh:
                pid = int(fh.read().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            break
        if pid <= 1:
            break
    found = []
    for lock in runs_dir.glob(".*.lock"):
        try:
            writer = holders.get(lock.stat().st_ino)
        except OSError:
            continue
        if writer is None or writer in mine:
            continue
        build = _snakemake_ancestor(writer, exclude=mine)
        if build is not None:
            found.append((str(lock.parent / lock.name[1:-len(".lock")]), writer, build))
    return found


def refuse_live_writers(runs_dir) -> None:
    """Raise ``RuntimeError`` (one line) if another live snakemake build is writing a run of ``runs_dir``.

    Called when the Snakefile is read by the main snakemake process: so
    ``snakemake --unlock`` and a second build are refused while a build runs
    (two builds would delete each other's outputs), and allowed after that
    build has ended or was killed (an orphaned job is waited for).
    """
    found = live_writers(runs_dir)
    if found:
        run, writer, build = found[0]
        raise RuntimeError(f"another snakemake build (pid {build}) is running: its job (pid {writer}) is "
                           f"writing {run}{f' and {len(found) - 1} more' if len(found) > 1 else ''}; "
                           "wait for it to finish (or stop it) before --unlock or a new build")


def _clean(commit: str) -> bool:
    return commit not in ("", "unknown") and not commit.endswith("-dirty")


def simulate_batch(specs, outs, cfg_solver: dict | None = None, log=sys.stderr, index=None) -> int:
    """Run every ``(spec, out)`` of one simulate job in turn; return an exit status.

    Each run as :func:`simulate`. A run whose kept copy (:func:`kept_path`)
    was made by this clean commit with the same parameters is restored instead
    of recomputed. Each finished run is kept (a hard link) until every run of
    the job has a result; then the kept copies are removed and, if ``index``
    is given, the job's index is written (:func:`~ringbuckle.pipeline.jobs.write_job_index`).
    A run that raises is logged and the job goes on with the next run; the status
    is 0 only if every run gave a result, else the first non-zero status.
    """
    import time

    from .. import io

    cfg_solver = cfg_solver or {}
    commit = io.git_commit()
    outs = [Path(o) for o in outs]
    t0 = time.perf_counter()
    with io.known_commit(commit):                # the stamp of every run: git asked once per job
        status = _run_batch(specs, outs, cfg_solver, commit, log)
    if status == 0:
        for out in outs:
            _remove_kept(out, log)
        if index is not None:
            write_job_index(index, outs)
    print(f"pipeline: {len(outs)} runs in {time.perf_counter() - t0:.1f} s, job status {status}",
          file=log, flush=True)
    return status


def _run_batch(specs, outs, cfg_solver, commit, log) -> int:
    """The loop of :func:`simulate_batch`: each run in turn, its kept copy made; the first bad status."""
    import time

    status = 0
    for i, (spec, out) in enumerate(zip(specs, outs), 1):
        t = time.perf_counter()
        out.parent.mkdir(parents=True, exist_ok=True)
        print(f"pipeline: [{i}/{len(outs)}] {out.name}", file=log, flush=True)
        try:
            if _restore_kept(out, run_params(spec, cfg_solver)[0], commit):
                print(f"pipeline: restored {out} from its kept copy", file=log)
                code = 0
            else:
                code = simulate(spec, out, cfg_solver, log=log)
        except Exception:                       # one broken run does not cost the others
            traceback.print_exc(file=log)
            code = 1
        if code == 0 and _clean(commit) and out.exists() and not kept_path(out).exists():
            with contextlib.suppress(OSError):  # no hard links here: the run is just not kept
                os.link(out, kept_path(out))
        status = status or code
        print(f"pipeline: [{i}/{len(outs)}] status {code} after {time.perf_counter() - t:.2f} s",
              file=log, flush=True)
    return status
