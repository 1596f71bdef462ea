"""Provenance of what the package writes: the git commit, the one stable hash, the code's stamp.

:func:`provenance` goes into every run file's meta and into ``provenance.json``;
:func:`stable_hash` is the one hash of the project (a run's parameters, a
config). Re-exported by :mod:`ringbuckle.io`.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import subprocess
from pathlib import Path

from . import __version__

__all__ = ["SOURCE_PATHS", "git_commit", "stable_hash", "provenance"]


#: What a build's numbers depend on: the dirty flag of :func:`git_commit` looks only here, never
#: at results/ or figures/, which every build rewrites (a tree dirty only there is clean source).
SOURCE_PATHS = ("src", "workflow", "Snakefile", "environment.txt", "pyproject.toml", "benchmarks")


_KNOWN_COMMIT = None     # set by :func:`known_commit` for the runs of one job


@contextlib.contextmanager
def known_commit(commit: str):
    """Within the block, :func:`git_commit` (of this package) returns ``commit`` without asking git.

    For a process that stamps many runs (a pipeline job, ``pipeline.simulate_batch``): three
    git calls per run cost 13 ms, 12 s of a build's 940 runs. The commit read when the job
    started is also the more exact stamp: it is the code the process imported.
    """
    global _KNOWN_COMMIT
    before, _KNOWN_COMMIT = _KNOWN_COMMIT, str(commit)
    try:
        yield
    finally:
        _KNOWN_COMMIT = before


def git_commit(cwd=None) -> str:
    """The current git commit, with ``-dirty`` if a source path (:data:`SOURCE_PATHS`) differs from it.

    A modified or untracked (not ignored) file below a source path makes the tree dirty;
    changes to ``results/``, ``figures/`` or ``notes/`` do not.  ``unknown`` outside git.
    Inside :func:`known_commit` (and for this package's own tree) the commit given there.
    """
    if _KNOWN_COMMIT is not None and cwd is None:
        return _KNOWN_COMMIT
    cwd = cwd or Path(__file__).resolve().parent
    try:
        def git(*args):
            return subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True,
                                  timeout=5).stdout.strip()

        sha = git("rev-parse", "HEAD")
        if not sha:
            return "unknown"
        top = git("rev-parse", "--show-toplevel")
        paths = [f":(top){p}" for p in SOURCE_PATHS]
        dirty = git("-C", top, "status", "--porcelain", "--untracked-files=normal", "--", *paths) \
            if top else git("status", "--porcelain", "--untracked-files=no")
        return sha + ("-dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def stable_hash(obj) -> str:
    """A short (16 hex digits), key-order independent SHA-256 of a JSON-able object.

    The one hash of the project: a run's parameters (``meta['params_hash']``)
    and a pipeline config (``provenance.json``'s ``config_hash``).
    """
    blob = json.dumps(obj, sort_keys=True, default=str).encode()
    return hashlib.sha256(blob).hexdigest()[:16]


def provenance() -> dict:
    """Package version and git commit of the code that is running, and its floating-point path."""
    from . import _platform
    return {"package_version": __version__, "git_commit": git_commit(), "cpu_path": _platform.state()}
