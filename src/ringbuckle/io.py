"""The run file: atomic writes, loading with clear errors, provenance.

A run is stored as one ``.npz`` archive holding

``t`` (T,), ``s`` (N,), ``x``, ``y``, ``theta``, ``kappa``, ``Fx``, ``Fy``, ``lam`` (T, N)
    the saved snapshots, t = 0 included;
``kinetic``, ``bending``, ``area``, ``energy`` (T,)
    the energy of every saved step (:mod:`ringbuckle.model.energy`); absent
    from run files written before they existed, which still load (the
    attributes are then ``None``);
``meta``
    a JSON string: every parameter, ``status`` (:class:`RunStatus`), contact time, Newton statistics, wall time,
    package version, git commit;
``state_*``
    (only for resumable runs) the solver's BDF2 history, so that
    ``ringbuckle simulate --resume`` continues bit for bit.

The integrity of a run file: ``meta['arrays_sha256']`` is a SHA-256 digest of
every other array (name, dtype, shape and bytes, :func:`arrays_digest`),
computed by :meth:`RunResult.save` from the arrays it writes. Every reader
checks it: :func:`load_run` (the API, ``plot``, ``--resume``, the pipeline's
kept-copy restore, the tabulate rules) and :func:`verify_run` (``animate``,
which reads rows lazily and so checks the whole file first, streaming, in flat
memory). Both go through :func:`_check_run`: the digest, the types of the meta
fields the readers use, the shapes; :func:`verify_run` also checks the zip CRC of
every member, :func:`load_run` that of ``meta`` only (outside the digest), reading
each array once into place (:mod:`ringbuckle.npz`: the digest covers every byte a
CRC of the array would, and is the stronger check). A file whose
arrays were changed after writing (right meta, other numbers) is refused in
one line. **Files without a digest** (written before it existed) are read as
before, checked by the zip CRC of every member (``np.load``); the pipeline never restores a kept copy
without a digest (it recomputes the run instead).

Every file the package writes goes through :func:`~ringbuckle.files.atomic_write`
(:mod:`ringbuckle.files`: atomic writes, output locks and checks); the code's stamp
in ``meta`` comes from :mod:`ringbuckle.stamp`. Both are re-exported here, so
``io.X`` works for every name that was once defined in this module.
"""

from __future__ import annotations

import enum
import hashlib
import json
import re
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

# the file helpers and the stamp live in their own modules; `io.X` keeps working for each
from . import npz
from .files import (OutputError, OutputLockedError, RunFileError, atomic_path, atomic_write,  # noqa: F401
                    check_output, lock_path, output_lock, table_text, write_text_atomic, _temporaries)
from .model.energy import ENERGY_FIELDS
from .npz import digest_header as _digest_header, npy_header  # noqa: F401 (io.npy_header: the plot reader's)
from .stamp import SOURCE_PATHS, git_commit, known_commit, provenance, stable_hash  # noqa: F401

FIELDS = ("x", "y", "theta", "kappa", "Fx", "Fy", "lam")


class RunStatus(enum.StrEnum):
    """How a run ended: ``meta['status']`` of its file and the ``status`` column of every table.

    A ``str`` enum, so a member is its own string (``RunStatus.CONTACT == "contact"``) and
    run files, JSON and tables hold the same bytes as before the enum existed.
    """

    COMPLETED = "completed"       # reached t_end
    CONTACT = "contact"           # stopped at the first self-contact
    FAILED = "failed"             # Newton did not converge (the run so far is kept)
    INTERRUPTED = "interrupted"   # SIGINT/SIGTERM or a checkpoint: resumable


#: every status a run file may hold
STATUSES = tuple(RunStatus)


#: the meta key of the digest of a run file's arrays (:func:`arrays_digest`)
DIGEST_KEY = "arrays_sha256"
_DIGEST_CHUNK = 1 << 20          # bytes per read when streaming a member through the digest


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
        # C order throughout, so the digest of the bytes written is the digest of the arrays
        arrays = {k: np.asarray(getattr(self, k), order="C") for k in ("t", "s") + FIELDS}
        arrays.update({k: np.asarray(getattr(self, k), order="C") for k in ENERGY_FIELDS
                       if getattr(self, k) is not None})
        for k, v in self.state.items():
            arrays["state_" + k] = np.asarray(v, order="C")
        meta = {**self.meta, DIGEST_KEY: arrays_digest(arrays)}
        arrays["meta"] = np.array(json.dumps(meta, sort_keys=True, default=_json_default))
        with atomic_write(path) as fh:
            np.savez(fh, **arrays)


def _json_default(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def arrays_digest(arrays: dict) -> str:
    """SHA-256 (hex) of a run file's arrays but ``meta``: for each name in sorted order, its
    name, dtype, shape and C-ordered bytes. Written into ``meta`` by :meth:`RunResult.save`."""
    h = hashlib.sha256()
    for name in sorted(arrays):
        if name == "meta":
            continue
        a = np.asarray(arrays[name], order="C")
        _digest_header(h, name, a.dtype, a.shape)
        h.update(memoryview(a).cast("B") if a.ndim and a.size else a.tobytes())
    return h.hexdigest()


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _check_meta(path, meta) -> dict:
    """``meta`` if it is a run's meta (a JSON object whose fields the readers use have their types)."""
    if not isinstance(meta, dict):
        raise RunFileError(f"{path}: not a ringbuckle run (its meta is a JSON {type(meta).__name__}, "
                           "not an object)")

    def bad(key, value, want):
        raise RunFileError(f"{path}: corrupt meta: {key} is {value!r}, expected {want}")

    status = meta.get("status", "unknown")
    if status not in STATUSES + ("unknown",):
        bad("status", status, "one of " + ", ".join(STATUSES))
    for key in ("params", "newton"):
        if key in meta and not isinstance(meta[key], dict):
            bad(key, meta[key], "an object")
    ct = meta.get("contact_time")
    if ct is not None and not (_is_number(ct) and abs(ct) < float("inf")):
        bad("contact_time", ct, "a finite number or null")
    if meta.get("message") is not None and not isinstance(meta["message"], str):
        bad("message", meta["message"], "a string")
    for key in ("pressure", "dt", "t_end", "eps", "alpha0", "save_dt", "ramp_time"):
        v = meta.get("params", {}).get(key)
        if v is not None and not _is_number(v):
            bad(f"params.{key}", v, "a number")
    for key in ("nodes", "save_every", "mode", "seed"):
        v = meta.get("params", {}).get(key)
        if v is not None and not (isinstance(v, int) and not isinstance(v, bool)):
            bad(f"params.{key}", v, "an integer")
    phys = meta.get("physical")
    if phys is not None:
        if not isinstance(phys, dict):
            bad("physical", phys, "an object")
        for key in ("radius", "t_star"):
            v = phys.get(key)
            if not (_is_number(v) and v > 0 and v < float("inf")):
                bad(f"physical.{key}", v, "a positive number")
        inputs = phys.get("inputs", {})
        if not isinstance(inputs, dict):
            bad("physical.inputs", inputs, "an object")
        for key, v in inputs.items():
            if key != "section" and v is not None and not _is_number(v):
                bad(f"physical.inputs.{key}", v, "a number")
    digest = meta.get(DIGEST_KEY)
    if digest is not None and not (isinstance(digest, str) and re.fullmatch(r"[0-9a-f]{64}", digest)):
        bad(DIGEST_KEY, digest, "64 hex digits")
    return meta


def _check_run(path, meta, digest, shapes) -> dict:
    """The checks every reader makes once the arrays are read (zip CRC passed): meta, digest, shapes.

    ``digest`` is the SHA-256 of the arrays as read (:func:`arrays_digest`), ``shapes`` maps
    array name -> shape. Returns the meta.
    """
    meta = _check_meta(path, meta)
    written = meta.get(DIGEST_KEY)
    if written is not None and written != digest:
        raise RunFileError(f"{path}: its arrays do not match the digest written with them "
                           f"(meta {DIGEST_KEY}): the file was changed after it was written; "
                           "delete it and compute the run again")
    n_t, n_s = shapes["t"][0] if len(shapes["t"]) == 1 else -1, shapes["s"][0] if len(shapes["s"]) == 1 else -1
    if n_t < 0 or n_s < 0:
        raise RunFileError(f"{path}: inconsistent array shape for t or s: {shapes['t']}, {shapes['s']}")
    for k in FIELDS:
        if shapes[k] != (n_t, n_s):
            raise RunFileError(f"{path}: inconsistent array shape for {k}: {shapes[k]}")
    for k in ENERGY_FIELDS:
        if k in shapes and shapes[k] != (n_t,):
            raise RunFileError(f"{path}: inconsistent array shape for {k}: {shapes[k]}")
    if n_t == 0:
        raise RunFileError(f"{path}: run file has no snapshots (not even t = 0)")
    return meta


def _open_checked(path):
    """``path`` if it is an existing file starting like a zip archive, else :class:`RunFileError`."""
    path = Path(path)
    try:
        is_file = path.is_file()
    except OSError as exc:                   # a name too long for the file system, ...
        raise RunFileError(f"{str(path)[:60]}: cannot read ({exc.strerror})") from None
    if not is_file:
        raise RunFileError(f"{path}: no such run file" + (" (it is a directory)" if path.is_dir() else ""))
    try:
        with open(path, "rb") as fh:
            magic = fh.read(4)
    except OSError as exc:
        raise RunFileError(f"{path}: cannot read ({exc.strerror})") from None
    if magic != b"PK\x03\x04":
        raise RunFileError(f"{path}: not a ringbuckle run file (not an .npz archive)")
    return path


def _unreadable(path, exc):
    return RunFileError(f"{path}: unreadable or truncated run file ({exc.__class__.__name__}: {exc})")


_READ_ERRORS = (zipfile.BadZipFile, EOFError, OSError, ValueError, KeyError, UnicodeDecodeError,
                json.JSONDecodeError, RuntimeError, NotImplementedError)


def _naming(reader):
    """Set ``RunFileError.path`` to the file a reader was given (the pipeline acts on it)."""
    import functools

    @functools.wraps(reader)
    def wrapped(path, *args, **kw):
        try:
            return reader(path, *args, **kw)
        except RunFileError as exc:
            exc.path = Path(path)
            raise

    return wrapped


@_naming
def verify_run(path) -> dict:
    """Check a run file without keeping its arrays in memory; return its meta.

    Streams every member through the zip CRC and the digest (:func:`arrays_digest`)
    in blocks of 1 MiB, then makes the checks of :func:`load_run` (:func:`_check_run`).
    For readers that read rows lazily (``ringbuckle animate``).

    Raises
    ------
    RunFileError
        Missing, truncated, foreign, corrupt (CRC) or changed (digest) file, bad meta.
    """
    path = _open_checked(path)
    h = hashlib.sha256()
    shapes, meta = {}, None
    try:
        with zipfile.ZipFile(path) as zf:
            names = {n[:-4]: n for n in zf.namelist() if n.endswith(".npy")}
            _check_members(path, names)
            for name in sorted(names):
                if name == "meta":
                    with zf.open(names[name]) as fh:
                        a = np.lib.format.read_array(fh, allow_pickle=False)
                    shapes[name], meta = a.shape, json.loads(str(a))
                    continue
                with zf.open(names[name]) as fh:
                    header = npy_header(fh)
                    if header is None:
                        raise RunFileError(f"{path}: unsupported .npy version of array {name}")
                    shape, fortran, dtype = header
                    if dtype.hasobject:
                        raise RunFileError(f"{path}: not a ringbuckle run (array {name} holds Python objects)")
                    shapes[name] = tuple(shape)
                    _digest_header(h, name, dtype, shape)
                    if fortran and len(shape) > 1:          # not written by RunResult.save: hash C order
                        a = np.frombuffer(fh.read(), dtype=dtype).reshape(shape[::-1]).T
                        h.update(np.asarray(a, order="C").tobytes())
                        continue
                    while chunk := fh.read(_DIGEST_CHUNK):   # reading to the end checks the CRC
                        h.update(chunk)
    except RunFileError:
        raise
    except _READ_ERRORS as exc:
        raise _unreadable(path, exc) from None
    return _check_run(path, meta, h.hexdigest(), shapes)


def _check_members(path, names):
    missing = [k for k in ("t", "s", "meta") + FIELDS if k not in names]
    if missing:
        raise RunFileError(f"{path}: not a ringbuckle run (missing {', '.join(missing)})")


@_naming
def load_run(path, fields=None) -> RunResult:
    """Load a run file; raise :class:`RunFileError` naming the file if it is unusable.

    Checks the digest of the arrays (``meta['arrays_sha256']``; see the module docstring), the
    zip CRC of ``meta``, the meta fields the readers use and the shapes (:func:`_check_run`).
    Each array is read once into its own memory (:func:`ringbuckle.npz.read`); a file without
    a digest, or in a layout that reader does not know, is read by ``np.load``, every member's
    CRC checked.

    ``fields``: the names of :data:`FIELDS` to keep (default all); the others are checked
    (digested) like every array but not kept, and are None in the result, so a reader that
    needs only ``x`` and ``y`` does not hold seven (T, N) arrays per run (``t``, ``s``, the
    energies and the solver state are always kept).
    """
    path = _open_checked(path)
    if fields is not None and not set(fields) <= set(FIELDS):
        raise ValueError(f"fields must be among {', '.join(FIELDS)}, got {sorted(fields)}")
    keep = None if fields is None else {"t", "s", *ENERGY_FIELDS, *fields}
    try:
        with open(path, "rb", buffering=0) as fh:
            infos = npz.members(fh)
            _check_members(path, infos)
            if keep is not None:
                keep |= {k for k in infos if k.startswith("state_")}
            read = npz.read(fh, infos, DIGEST_KEY, keep=keep)
        if read is None:
            with np.load(path, allow_pickle=False) as data:
                everything = {k: data[k] for k in data.files}
            meta = json.loads(str(everything.pop("meta")))
            digest, shapes = arrays_digest(everything), {k: v.shape for k, v in everything.items()}
        else:
            meta, digest, shapes, everything = read
    except RunFileError:
        raise
    except _READ_ERRORS as exc:
        raise _unreadable(path, exc) from None
    meta = _check_run(path, meta, digest, shapes)
    arrays = {k: everything.get(k) if keep is None or k in keep else None for k in ("t", "s") + FIELDS}
    arrays.update({k: everything[k] for k in ENERGY_FIELDS if k in everything})
    state = {k[len("state_"):]: v for k, v in everything.items() if k.startswith("state_")}
    return RunResult(**arrays, meta=meta, state=state)
