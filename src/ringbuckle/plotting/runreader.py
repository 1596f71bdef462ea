"""A run file read lazily, a row at a time: what :mod:`~ringbuckle.plotting.animation` draws from.

The snapshot arrays of an ``.npz`` written by :meth:`ringbuckle.io.RunResult.save` are stored
uncompressed, so a frame reads only its own row straight out of the zip archive
(:class:`RowReader`; not a memory map, whose touched pages would add up in the resident set
over a long run).
"""

from __future__ import annotations

import os
import struct
import zipfile
from pathlib import Path

import numpy as np

from ..io import FIELDS, RunFileError, npy_header, verify_run

_CHUNK = 512      # rows per block when scanning a whole field (bounded temporary memory)


class LazyRun:
    """A run file's ``t``, ``s``, ``meta`` in memory and its (T, N) fields memory-mapped.

    Attributes
    ----------
    path : Path
    t, s : ndarray
    meta : dict
    fields : dict of (T, N) array-likes (:class:`RowReader` where possible)
    """

    def __init__(self, path, t, s, meta, fields, extra):
        self.path, self.t, self.s, self.meta, self.fields, self.extra = path, t, s, meta, fields, extra

    def __getattr__(self, name):
        try:
            return self.__dict__["fields"][name]
        except KeyError:
            raise AttributeError(name) from None

    @property
    def status(self):
        return self.meta.get("status", "unknown")

    @property
    def physical(self):
        return self.meta.get("physical")

    def field_range(self, name):
        """``(min, max)`` of the finite values of a field over the whole run, read in blocks of rows.

        ``(inf, -inf)`` if the field has no finite value.
        """
        a = self.fields[name]
        lo, hi = np.inf, -np.inf
        for i in range(0, a.shape[0], _CHUNK):
            block = np.asarray(a[i:i + _CHUNK])
            block = block[np.isfinite(block)]
            if block.size:
                lo, hi = min(lo, float(block.min())), max(hi, float(block.max()))
        return lo, hi

    def field_percentiles(self, name, q=(1.0, 99.0), max_rows=256):
        """Robust colour limits: percentiles ``q`` of a field over up to ``max_rows`` evenly spaced snapshots.

        Min/max would let a start-up transient or the contact spike set the
        scale (lambda jumps by an order of magnitude in the first step from
        rest), leaving the rest of the run in one colour; the sample bounds
        the memory for long runs.
        """
        a = self.fields[name]
        rows = np.unique(np.linspace(0, a.shape[0] - 1, min(max_rows, a.shape[0])).round().astype(int))
        sample = np.stack([np.asarray(a[int(k)]) for k in rows])
        sample = sample[np.isfinite(sample)]
        if not sample.size:
            return 0.0, 1.0
        lo, hi = np.percentile(sample, q)
        return float(lo), float(hi)


class RowReader:
    """Rows of a C-ordered 2-D array stored at ``offset`` in a file, read on demand.

    ``reader[k]`` (one row) and ``reader[i:j]`` (a block) read just those
    bytes with ``os.pread``; nothing stays resident between reads, unlike a
    memory map whose touched pages count towards the resident set.
    """

    def __init__(self, path, offset, shape, dtype):
        self.path, self.offset, self.shape, self.dtype = str(path), int(offset), tuple(shape), np.dtype(dtype)
        self._row = self.shape[1] * self.dtype.itemsize

    def _read(self, i, j):
        with open(self.path, "rb") as fh:
            buf = os.pread(fh.fileno(), (j - i) * self._row, self.offset + i * self._row)
        if len(buf) != (j - i) * self._row:
            raise RunFileError(f"{self.path}: truncated run file")
        return np.frombuffer(buf, dtype=self.dtype).reshape(j - i, self.shape[1])

    def __len__(self):
        return self.shape[0]

    def __getitem__(self, key):
        if isinstance(key, (int, np.integer)):
            k = int(key) + (self.shape[0] if key < 0 else 0)
            if not 0 <= k < self.shape[0]:
                raise IndexError(key)
            return self._read(k, k + 1)[0]
        if isinstance(key, slice) and key.step in (None, 1):
            i, j, _ = key.indices(self.shape[0])
            return self._read(i, max(i, j))
        raise TypeError("RowReader supports an integer or a contiguous slice")

    def __array__(self, dtype=None, copy=None):
        a = self._read(0, self.shape[0])
        return a if dtype is None else a.astype(dtype)


def _member_rows(path, zf, info):
    """A :class:`RowReader` on an uncompressed ``.npy`` member of a zip file; None if it cannot be."""
    if info.compress_type != zipfile.ZIP_STORED:
        return None
    with open(path, "rb") as fh:
        fh.seek(info.header_offset)
        local = fh.read(30)
        if local[:4] != b"PK\x03\x04":
            return None
        name_len, extra_len = struct.unpack("<HH", local[26:30])
        start = info.header_offset + 30 + name_len + extra_len
        fh.seek(start)
        header = npy_header(fh)
        if header is None:
            return None
        shape, fortran, dtype = header
        data_offset = fh.tell()
    if dtype.hasobject or fortran or len(shape) != 2:
        return None
    if data_offset - start + int(np.prod(shape)) * dtype.itemsize > info.file_size:
        raise RunFileError(f"{path}: truncated run file ({info.filename})")
    return RowReader(path, data_offset, shape, dtype)


def open_run_lazy(path, fields=("x", "y", "kappa", "lam"), extra=()):
    """Open a run file without reading its snapshot arrays into memory.

    Parameters
    ----------
    path : path-like
    fields : names of the (T, N) fields to map (any of :data:`ringbuckle.io.FIELDS`)
    extra : names of optional arrays to read if present (e.g. ``energy``)

    Raises
    ------
    RunFileError
        No such file, not a zip/npz, missing arrays, inconsistent shapes, a
        member that fails its CRC, arrays that fail the digest, bad meta: the
        whole file is checked first by :func:`ringbuckle.io.verify_run`
        (streaming, flat memory), since the rows are read lazily afterwards.
    """
    path = Path(path)
    meta = verify_run(path)
    try:
        with zipfile.ZipFile(path) as zf:
            names = {n[:-4]: zf.getinfo(n) for n in zf.namelist() if n.endswith(".npy")}
            missing = [k for k in ("t", "s", "meta") + FIELDS if k not in names]
            if missing:
                raise RunFileError(f"{path}: not a ringbuckle run (missing {', '.join(missing)})")
            with np.load(path, allow_pickle=False) as data:
                t = np.asarray(data["t"], dtype=float)
                s = np.asarray(data["s"], dtype=float)
                got = {}
                for k in fields:
                    m = _member_rows(path, zf, names[k])
                    got[k] = m if m is not None else data[k]
                ext = {k: data[k] for k in extra if k in names}
    except RunFileError:
        raise
    except (zipfile.BadZipFile, EOFError, OSError, ValueError, KeyError) as exc:
        raise RunFileError(f"{path}: unreadable or truncated run file ({exc.__class__.__name__}: {exc})") from None
    for k, a in got.items():
        if a.shape != (t.shape[0], s.shape[0]):
            raise RunFileError(f"{path}: inconsistent array shape for {k}: {a.shape}")
    if t.size == 0:
        raise RunFileError(f"{path}: run file has no snapshots")
    return LazyRun(path, t, s, meta, got, ext)
