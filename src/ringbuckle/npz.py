"""A run file's ``.npz`` members read in place: each array read once, straight into its own memory.

:func:`ringbuckle.io.load_run` and the meta reader of ``tabulate_runs``
(:func:`ringbuckle.pipeline.tabulate.checked_meta`) read a run file with :func:`read`: the zip's
central directory says where each stored member lies, each array's bytes are read with one
``readinto`` into a fresh aligned array (or, for an array the caller does not keep, in blocks
through a scratch buffer) and pass once through SHA-256 for the digest of the arrays
(:func:`ringbuckle.io.arrays_digest`). The zip CRC is checked for ``meta`` (outside the digest)
and not again for the arrays, whose every byte the SHA-256 digest covers (a stronger check of the
same bytes than a CRC-32). ``np.load`` instead reads each member through :mod:`zipfile` in
small pieces, checks its CRC and copies it: measured on 200 paper run files (716 MB, page cache
warm), 3.0 s against 0.7 s here.

A layout this reader does not know (a compressed member, a member that is not ``.npy``, a
.npy version other than 1.0 and 2.0, a Fortran-ordered or object array) or a file without a digest
gives ``None``: the caller then reads the file the slow way, checking every CRC.
"""

from __future__ import annotations

import hashlib
import io as io_
import json
import zipfile
import zlib

import numpy as np

__all__ = ["npy_header", "digest_header", "members", "read"]

_BLOCK = 1 << 20          # bytes per read of an array that is only digested


def npy_header(fh):
    """``(shape, fortran_order, dtype)`` of the .npy array that starts at ``fh``'s position (the
    stream is left at its data); None for a .npy format version other than 1.0 and 2.0."""
    version = np.lib.format.read_magic(fh)
    if version == (1, 0):
        return np.lib.format.read_array_header_1_0(fh)
    if version == (2, 0):
        return np.lib.format.read_array_header_2_0(fh)
    return None


def digest_header(h, name, dtype, shape):
    """Feed one array's name, dtype and shape to the digest ``h`` (then its C-ordered bytes)."""
    h.update(f"{name}:{np.dtype(dtype).str}:{tuple(int(n) for n in shape)};".encode())


def members(fh) -> dict:
    """``name -> ZipInfo`` of the ``.npy`` members of the archive open as ``fh`` (name without
    ``.npy``); a member of another kind is listed under its full name."""
    return {(i.filename[:-4] if i.filename.endswith(".npy") else i.filename): i
            for i in zipfile.ZipFile(fh).infolist()}


_HEADERS: dict = {}       # .npy header bytes -> (shape, fortran_order, dtype): a build's files share a few


def _header(fh):
    """:func:`npy_header` of the array at ``fh``'s position, parsed once per distinct header
    (numpy parses the header's dict with ``ast.literal_eval``, 0.1 ms, once per array otherwise)."""
    lead = fh.read(12)
    if len(lead) < 10 or lead[:6] != b"\x93NUMPY" or (lead[6], lead[7]) not in ((1, 0), (2, 0)):
        fh.seek(-len(lead), 1)
        return npy_header(fh)            # numpy's own error, or None for another version
    size = 10 if lead[6] == 1 else 12
    fh.seek(size - len(lead), 1)
    key = lead[:size] + fh.read(int.from_bytes(lead[8:size], "little"))
    if key not in _HEADERS:
        _HEADERS[key] = npy_header(io_.BytesIO(key))
    return _HEADERS[key]


def _data_start(fh, info) -> int:
    """Offset in the file of a stored member's first byte (after its local header)."""
    fh.seek(info.header_offset)
    head = fh.read(30)
    if len(head) != 30 or head[:4] != b"PK\x03\x04":
        raise zipfile.BadZipFile(f"bad local header of {info.filename}")
    return info.header_offset + 30 + int.from_bytes(head[26:28], "little") + int.from_bytes(head[28:30], "little")


def _read_into(fh, view, what):
    got = 0
    while got < len(view):
        n = fh.readinto(view[got:])
        if not n:
            raise EOFError(f"{what} is truncated")
        got += n


def read(fh, infos, digest_key, keep=None):
    """``(meta, digest, shapes, arrays)`` of a run file open (unbuffered) as ``fh``, or None.

    ``infos`` is :func:`members`' answer, ``digest_key`` the meta key of the written digest;
    ``meta`` the decoded JSON, ``digest`` the SHA-256 (hex) of the arrays as read (as
    :func:`ringbuckle.io.arrays_digest` computes it), ``shapes`` every member's shape, ``arrays``
    the arrays named in ``keep`` (every array if None; ``meta`` is never among them). None
    where the caller must read the file the slow way (see the module docstring).

    Raises zipfile.BadZipFile (the meta's CRC, a local header), EOFError (truncated),
    ValueError (a .npy header, a member whose size does not match its header).
    """
    if any(not i.filename.endswith(".npy") or i.compress_type != zipfile.ZIP_STORED for i in infos.values()):
        return None
    info = infos["meta"]
    fh.seek(_data_start(fh, info))
    raw = fh.read(info.file_size)
    if len(raw) != info.file_size:
        raise EOFError("meta.npy is truncated")
    if zlib.crc32(raw) != info.CRC:
        raise zipfile.BadZipFile("Bad CRC-32 for file 'meta.npy'")
    meta = json.loads(str(np.lib.format.read_array(io_.BytesIO(raw), allow_pickle=False)))
    if not isinstance(meta, dict) or digest_key not in meta:
        return None
    h = hashlib.sha256()
    shapes, arrays, scratch = {"meta": ()}, {}, None
    for name in sorted(k for k in infos if k != "meta"):
        info = infos[name]
        start = _data_start(fh, info)
        fh.seek(start)
        head = _header(fh)
        if head is None or (head[1] and len(head[0]) > 1) or head[2].hasobject:
            return None
        shape, _, dtype = head
        nbytes = dtype.itemsize * int(np.prod(shape, dtype=np.int64))
        if fh.tell() - start + nbytes != info.file_size:
            raise ValueError(f"{name}.npy: {info.file_size} bytes stored, its header says {nbytes} of data")
        shapes[name] = tuple(shape)
        digest_header(h, name, dtype, shape)
        if keep is None or name in keep:
            buf = np.empty(nbytes, dtype=np.uint8)
            _read_into(fh, memoryview(buf), f"{name}.npy")
            h.update(buf)
            arrays[name] = buf.view(dtype).reshape(shape)
            continue
        scratch = np.empty(_BLOCK, dtype=np.uint8) if scratch is None else scratch
        for pos in range(0, nbytes, _BLOCK):
            view = memoryview(scratch)[:min(_BLOCK, nbytes - pos)]
            _read_into(fh, view, f"{name}.npy")
            h.update(view)
    return meta, h.hexdigest(), shapes, arrays
