"""The run file: atomic writes, loading with clear errors, provenance.

A run is stored as one ``.npz`` archive holding

``t`` (T,), ``s`` (N,), ``x``, ``y``, ``theta``, ``kappa``, ``Fx``, ``Fy``,
``lam`` (T, N)
    the saved snapshots, t = 0 included;
``meta``
    a JSON string: every parameter, ``status`` (``completed``, ``contact``,
    ``failed``, ``interrupted``), contact time, Newton statistics, wall time,
    package version, git commit;
``state_*``
    (only for resumable runs) the solver's BDF2 history, so that
    ``ringbuckle simulate --resume`` continues bit for bit.

Every file the package writes goes through :func:`atomic_write` (write to a
temporary name in the same directory, fsync, rename), so a killed process never
leaves a truncated file under the final name.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import subprocess
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import __version__

FIELDS = ("x", "y", "theta", "kappa", "Fx", "Fy", "lam")
STATUSES = ("completed", "contact", "failed", "interrupted")


class RunFileError(ValueError):
    """A run file that is missing, truncated or not a ringbuckle run."""


@contextlib.contextmanager
def atomic_write(path, mode="wb"):
    """Open a temporary file beside ``path``; rename it over ``path`` on success.

    On any exception the temporary file is removed and ``path`` is untouched.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)            # mkstemp makes 0600; give the usual mode
    try:
        with os.fdopen(fd, mode) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_text_atomic(path, text: str) -> None:
    """Write ``text`` to ``path`` atomically."""
    with atomic_write(path, "w") as fh:
        fh.write(text)


#: What a build's numbers depend on: the dirty flag of :func:`git_commit` looks only here, never
#: at results/ or figures/, which every build rewrites (a tree dirty only there is clean source).
SOURCE_PATHS = ("src", "workflow", "Snakefile", "environment.txt", "pyproject.toml", "benchmarks")


def git_commit(cwd=None) -> str:
    """The current git commit, with ``-dirty`` if a source path (:data:`SOURCE_PATHS`) differs from it.

    A modified or untracked (not ignored) file below a source path makes the tree dirty;
    changes to ``results/``, ``figures/`` or ``notes/`` do not.  ``unknown`` outside git.
    """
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
    """Package version and git commit of the code that is running."""
    return {"package_version": __version__, "git_commit": git_commit()}


@dataclass
class RunResult:
    """A (possibly partial) trajectory with its parameters, status and cost.

    Attributes
    ----------
    t : (T,) array
    s : (N,) array, arc-length of the nodes, ``s_i = i * 2 pi / N``
    x, y, theta, kappa, Fx, Fy, lam : (T, N) arrays
    meta : dict (``params``, ``status``, ``message``, ``contact_time``,
        ``newton``, ``wall_time``, ``package_version``, ``git_commit``, ...)
    state : dict of arrays, the solver history needed to resume (may be empty)
    """

    t: np.ndarray
    s: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    kappa: np.ndarray
    Fx: np.ndarray
    Fy: np.ndarray
    lam: np.ndarray
    meta: dict = field(default_factory=dict)
    state: dict = field(default_factory=dict)

    @property
    def status(self) -> str:
        return self.meta.get("status", "unknown")

    @property
    def params(self) -> dict:
        return self.meta.get("params", {})

    def save(self, path) -> None:
        """Save atomically to ``path`` (``.npz``)."""
        arrays = {k: np.asarray(getattr(self, k)) for k in ("t", "s") + FIELDS}
        arrays["meta"] = np.array(json.dumps(self.meta, sort_keys=True, default=_json_default))
        for k, v in self.state.items():
            arrays["state_" + k] = np.asarray(v)
        with atomic_write(path) as fh:
            np.savez(fh, **arrays)


def _json_default(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def load_run(path) -> RunResult:
    """Load a run file; raise :class:`RunFileError` naming the file if it is unusable."""
    path = Path(path)
    if not path.is_file():
        raise RunFileError(f"{path}: no such run file")
    try:
        with np.load(path, allow_pickle=False) as data:
            missing = [k for k in ("t", "s", "meta") + FIELDS if k not in data.files]
            if missing:
                raise RunFileError(f"{path}: not a ringbuckle run (missing {', '.join(missing)})")
            arrays = {k: data[k] for k in ("t", "s") + FIELDS}
            meta = json.loads(str(data["meta"]))
            state = {k[len("state_"):]: data[k] for k in data.files if k.startswith("state_")}
    except RunFileError:
        raise
    except (zipfile.BadZipFile, EOFError, OSError, ValueError, KeyError) as exc:
        raise RunFileError(f"{path}: unreadable or truncated run file ({exc.__class__.__name__}: {exc})") from None
    n_t = arrays["t"].shape[0]
    for k in FIELDS:
        if arrays[k].shape != (n_t, arrays["s"].shape[0]):
            raise RunFileError(f"{path}: inconsistent array shape for {k}: {arrays[k].shape}")
    return RunResult(**arrays, meta=meta, state=state)
