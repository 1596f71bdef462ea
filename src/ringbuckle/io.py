"""The run file: atomic writes, loading with clear errors, provenance.

A run is stored as one ``.npz`` archive holding

``t`` (T,), ``s`` (N,), ``x``, ``y``, ``theta``, ``kappa``, ``Fx``, ``Fy``, ``lam`` (T, N)
    the saved snapshots, t = 0 included;
``kinetic``, ``bending``, ``area``, ``energy`` (T,)
    the energy of every saved step (:mod:`ringbuckle.model.energy`); absent
    from run files written before they existed, which still load (the
    attributes are then ``None``);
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
import fcntl
import hashlib
import json
import os
import re
import subprocess
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import __version__

FIELDS = ("x", "y", "theta", "kappa", "Fx", "Fy", "lam")
#: optional (T,) arrays: the energy of every saved step (older run files lack them)
ENERGY_FIELDS = ("kinetic", "bending", "area", "energy")
STATUSES = ("completed", "contact", "failed", "interrupted")


class RunFileError(ValueError):
    """A run file that is missing, truncated or not a ringbuckle run."""


class OutputError(OSError):
    """A file could not be written (full disk, read-only directory, ...): one line naming it."""

    def __str__(self):
        return self.strerror


class OutputLockedError(RunFileError):
    """Another process holds the lock of the output file."""


def _output_error(path, exc) -> OutputError:
    reason = exc.strerror or exc.__class__.__name__
    return OutputError(exc.errno, f"cannot write {path}: {reason}", str(path))


@contextlib.contextmanager
def atomic_write(path, mode="wb"):
    """Open a temporary file beside ``path``; rename it over ``path`` on success.

    On any exception the temporary file is removed and ``path`` is untouched;
    an ``OSError`` (full disk, read-only directory) becomes an
    :class:`OutputError` whose message is one line naming ``path``.
    """
    path = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise _output_error(path, exc) from None
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)            # mkstemp makes 0600; give the usual mode
    try:
        with os.fdopen(fd, mode) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        if isinstance(exc, OSError) and not isinstance(exc, OutputError):
            raise _output_error(path, exc) from None
        raise


def _temporaries(path: Path):
    """The temporary files :func:`atomic_write` makes for ``path`` (mkstemp: 8 random characters)."""
    pattern = re.compile(rf"\.{re.escape(path.name)}\.[A-Za-z0-9_]{{8}}\.tmp")
    with contextlib.suppress(OSError):
        for entry in os.scandir(path.parent):
            if pattern.fullmatch(entry.name):
                yield Path(entry.path)


def lock_path(path) -> Path:
    """The lock file of an output: ``.NAME.lock`` beside it."""
    path = Path(path)
    return path.with_name(f".{path.name}.lock")


@contextlib.contextmanager
def output_lock(path, wait=False, on_wait=None):
    """Hold an exclusive lock on the output ``path`` (``flock`` on :func:`lock_path`).

    One writer per output: a second process raises :class:`OutputLockedError`
    (or, with ``wait=True``, blocks until the first is done, calling
    ``on_wait()`` once). The kernel releases the lock when its holder dies,
    even by SIGKILL, so a lock is never stale. Under the lock, temporaries of
    ``path`` left by a killed writer are removed (no live writer can own
    them). The lock file is removed on release; a waiter that finds it gone
    or replaced locks the new one.
    """
    path = Path(path)
    lock = lock_path(path)
    while True:
        try:
            fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as exc:
            raise _output_error(lock, exc) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            if not wait:
                os.close(fd)
                raise OutputLockedError(f"{path}: another process is writing it (it holds {lock}); "
                                        "wait for it to finish or stop it") from None
            if on_wait is not None:
                on_wait()
                on_wait = None
            fcntl.flock(fd, fcntl.LOCK_EX)
        try:
            same = os.stat(lock).st_ino == os.fstat(fd).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)                 # the previous holder removed this lock file: take the new one
    try:
        for tmp in _temporaries(path):
            with contextlib.suppress(FileNotFoundError):
                tmp.unlink()
        yield lock
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(lock)
        os.close(fd)


def check_output(path, label: str = "--out") -> Path:
    """The output file ``path`` if it can be written, else ``ValueError`` with one line.

    Refuses a directory (or a name ending in ``/``), a parent that is missing,
    not a directory or not writable: checked before any computing, so nothing
    is lost to a bad path. ``label`` names the flag in the message.
    """
    text = os.fspath(path)
    out = Path(text)
    if text.endswith(("/", os.sep)) or out.is_dir():
        raise ValueError(f"{label} {text} is a directory; give a file name such as "
                         f"{text.rstrip('/')}/{'run.npz' if label == '--out' else 'out' + (out.suffix or '')}")
    parent = out.parent
    if parent.exists() and not parent.is_dir():
        raise ValueError(f"{label} {text}: {parent} is not a directory")
    if not parent.exists():
        raise ValueError(f"{label} {text}: directory {parent} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ValueError(f"{label} {text}: directory {parent} is not writable")
    return out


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
    """Package version and git commit of the code that is running, and its floating-point path."""
    from . import _platform
    return {"package_version": __version__, "git_commit": git_commit(), "cpu_path": _platform.state()}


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
    kinetic: np.ndarray | None = None
    bending: np.ndarray | None = None
    area: np.ndarray | None = None
    energy: np.ndarray | None = None

    @property
    def status(self) -> str:
        return self.meta.get("status", "unknown")

    @property
    def params(self) -> dict:
        return self.meta.get("params", {})

    def save(self, path) -> None:
        """Save atomically to ``path`` (``.npz``)."""
        arrays = {k: np.asarray(getattr(self, k)) for k in ("t", "s") + FIELDS}
        arrays.update({k: np.asarray(getattr(self, k)) for k in ENERGY_FIELDS
                       if getattr(self, k) is not None})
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
        with open(path, "rb") as fh:
            magic = fh.read(4)
    except OSError as exc:
        raise RunFileError(f"{path}: cannot read ({exc.strerror})") from None
    if magic != b"PK\x03\x04":
        raise RunFileError(f"{path}: not a ringbuckle run file (not an .npz archive)")
    try:
        with np.load(path, allow_pickle=False) as data:
            missing = [k for k in ("t", "s", "meta") + FIELDS if k not in data.files]
            if missing:
                raise RunFileError(f"{path}: not a ringbuckle run (missing {', '.join(missing)})")
            arrays = {k: data[k] for k in ("t", "s") + FIELDS}
            arrays.update({k: data[k] for k in ENERGY_FIELDS if k in data.files})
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
    for k in ENERGY_FIELDS:
        if k in arrays and arrays[k].shape != (n_t,):
            raise RunFileError(f"{path}: inconsistent array shape for {k}: {arrays[k].shape}")
    return RunResult(**arrays, meta=meta, state=state)
