"""Files the package writes and reads as text: atomic writes, output locks, output checks, table text.

Every file the package writes goes through :func:`atomic_write` (or, for a
writer that opens the file itself, :func:`atomic_path`): written to a
temporary name in the same directory, fsynced, renamed, so a killed process
never leaves a truncated file under the final name. :func:`output_lock` keeps
one writer per output; :func:`check_output` refuses a bad output path before
anything is computed. :func:`table_text` is the one reader of the text of a
result table (leading ``#`` lines, the commit stamp of ``verification.csv``,
skipped), shared by the analysis rules and ``ringbuckle compare``.

A leaf: standard library only, so :mod:`ringbuckle.tools` may import it
without the solver. The names are re-exported by :mod:`ringbuckle.io`.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import re
import tempfile
import zipfile
from pathlib import Path

__all__ = ["RunFileError", "OutputError", "OutputLockedError", "atomic_write", "atomic_path", "lock_path",
           "output_lock", "check_output", "write_text_atomic", "table_text"]


class RunFileError(ValueError):
    """A run file that is missing, truncated or not a ringbuckle run (``path``: the file, if known)."""

    path = None


class OutputError(OSError):
    """A file could not be written (full disk, read-only directory, ...): one line naming it."""

    def __str__(self):
        return self.strerror


class OutputLockedError(RunFileError):
    """Another process holds the lock of the output file."""


def _output_error(path, exc) -> OutputError:
    reason = exc.strerror or exc.__class__.__name__
    return OutputError(exc.errno, f"cannot write {path}: {reason}", str(path))


def _temporary(path: Path, suffix: str = ".tmp"):
    """``(fd, name)`` of a new temporary file beside ``path``: ``.NAME.XXXXXXXX<suffix>`` (mkstemp)."""
    try:
        return tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=path.parent)
    except OSError as exc:
        raise _output_error(path, exc) from None


def _publish(tmp, path: Path) -> None:
    """Give ``tmp`` the usual mode (mkstemp makes 0600) and rename it over ``path``."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    os.replace(tmp, path)


def _discard(tmp, path: Path, exc: BaseException):
    """Remove ``tmp`` after ``exc``; an ``OSError`` becomes a one-line :class:`OutputError`."""
    with contextlib.suppress(FileNotFoundError):
        os.unlink(tmp)
    if isinstance(exc, OSError) and not isinstance(exc, OutputError):
        raise _output_error(path, exc) from None
    raise exc


@contextlib.contextmanager
def atomic_write(path, mode="wb"):
    """Open a temporary file beside ``path``; rename it over ``path`` on success.

    On any exception the temporary file is removed and ``path`` is untouched;
    an ``OSError`` (full disk, read-only directory) becomes an
    :class:`OutputError` whose message is one line naming ``path``.
    """
    path = Path(path)
    fd, tmp = _temporary(path)
    try:
        with os.fdopen(fd, mode) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        _publish(tmp, path)
    except BaseException as exc:
        _discard(tmp, path, exc)


@contextlib.contextmanager
def atomic_path(path):
    """A temporary *name* beside ``path``, renamed over it on success (as :func:`atomic_write`).

    For writers that open the file themselves (``ffmpeg``): the name ends in
    ``.tmp`` plus the suffix of ``path``, from which such a writer picks its format.
    """
    path = Path(path)
    fd, tmp = _temporary(path, ".tmp" + path.suffix)
    os.close(fd)
    try:
        yield tmp
        _publish(tmp, path)
    except BaseException as exc:
        _discard(tmp, path, exc)


def _temporaries(path: Path):
    """The temporary files :func:`atomic_write` makes for ``path`` (mkstemp: 8 random characters)."""
    pattern = re.compile(rf"\.{re.escape(path.name)}\.[A-Za-z0-9_]{{8}}\.tmp({re.escape(path.suffix)})?")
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


def _is_run_file(path) -> bool:
    """True if ``path`` is an existing ``.npz`` archive holding a ``meta`` array (a run file)."""
    try:
        with zipfile.ZipFile(path) as zf:
            return "meta.npy" in zf.namelist()
    except (OSError, zipfile.BadZipFile, ValueError):
        return False


def check_output(path, label: str = "--out", inputs=()) -> Path:
    """The output file ``path`` if it can be written, else ``ValueError`` with one line.

    Refuses a directory (or a name ending in ``/``), a parent that is missing,
    not a directory or not writable: checked before any computing, so nothing
    is lost to a bad path. ``label`` names the flag in the message.

    ``inputs``: the files the command reads. For a command that writes a
    figure or an animation (``inputs`` given), also refuses an output that
    resolves (symlinks, ``..``) to one of the inputs, to a name ending in
    ``.npz`` or to an existing run file, so it can never overwrite a run.
    """
    text = os.fspath(path)
    if "\0" in text:
        raise ValueError(f"{label} {text!r}: a file name cannot contain a NUL character")
    out = Path(text)
    if out.name:
        try:
            name_max = os.pathconf(out.parent if out.parent.is_dir() else ".", "PC_NAME_MAX")
        except (OSError, ValueError):
            name_max = 255
        room = name_max - len(".") - len(".XXXXXXXX.tmp")     # the temporary file of atomic_write
        if len(os.fsencode(out.name)) > room:
            raise ValueError(f"{label} {text[:40]}...: file name too long ({len(os.fsencode(out.name))} bytes; "
                             f"at most {room} here)")
    if inputs:
        real = os.path.realpath(out)
        for src in inputs:
            if real == os.path.realpath(src):
                raise ValueError(f"{label} {text} is the input file {os.fspath(src)}; "
                                 "give another output name (the input is never overwritten)")
        if real.lower().endswith(".npz") or _is_run_file(out):
            raise ValueError(f"{label} {text} is a run file (.npz); give another output name "
                             "(a run file is never overwritten by a figure)")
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


def table_text(path) -> str:
    """The text of a result table without its leading ``#`` lines (a commit stamp)."""
    lines = Path(path).read_text().splitlines(keepends=True)
    k = 0
    while k < len(lines) and lines[k].startswith("#"):
        k += 1
    return "".join(lines[k:])
