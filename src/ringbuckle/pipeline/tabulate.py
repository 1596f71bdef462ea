"""The analysis rules as the workflow runs them (``workflow/scripts/tabulate.py``).

Most rules go to :func:`ringbuckle.analysis.rules.run_rule` (run files -> tables). The
rules here are the ones that make the build's serial tail short:

* ``tabulate_mode_prediction`` reads no run file: the linear prediction of every
  seed of the mode-statistics ensemble is a function of the run specs
  (:func:`ringbuckle.analysis.mode_statistics.prediction_json`), so it runs beside the
  simulations and ``tabulate_mode_statistics`` only reads it;
* ``tabulate_runs`` needs each run's meta and times, not its frames: :func:`read_runs`
  checks every file as :func:`ringbuckle.io.load_run` does (zip CRC of every member, the
  SHA-256 digest of the arrays, the meta, the shapes: :func:`ringbuckle.io.verify_run`,
  streaming in 1 MiB blocks) and keeps only the meta and ``t``, so memory stays flat
  instead of holding every run's frames at once. It also writes the metas it checked
  (intermediate ``run_metas.json``), which ``write_provenance`` reads instead of opening
  every run file a second time: Snakemake reruns ``tabulate_runs`` whenever a run file
  is newer than its outputs, so the metas in provenance.json are always those of a
  digest-checked read of the current run files.
"""

from __future__ import annotations

import contextlib
import json
import os
import sys
from pathlib import Path
from types import SimpleNamespace

from ..analysis.runs import Run


def _write(outputs, result):
    from .. import io
    from ..analysis import rules

    for key, path in outputs.items():
        value = result[key]
        if isinstance(value, str):
            io.write_text_atomic(path, value)
        else:
            rules.write_table(value, path, exact=key in rules.EXACT_TABLES)
        print(f"analysis: wrote {path}", file=sys.stderr)


def _mode_prediction(inputs, outputs, specs, config):
    from ..analysis import mode_statistics

    _write(outputs, {"prediction": mode_statistics.prediction_json(specs, config)})


def _mode_statistics(inputs, outputs, specs, config):
    from ..analysis import mode_statistics, rules
    from ..analysis.runs import as_list

    runs = rules._load_runs(specs, as_list(inputs["runs"]))
    prediction = mode_statistics.read_prediction(Path(inputs["prediction"]).read_text())
    _write(outputs, mode_statistics.tabulate_mode_statistics(runs, config, prediction))


class _ViewStream:
    """A read-only stream over a memoryview, so :func:`ringbuckle.io.npy_header` reads a mapped
    member's header without copying its data."""

    def __init__(self, view):
        self.view, self.pos = view, 0

    def read(self, n=-1):
        end = len(self.view) if n is None or n < 0 else min(len(self.view), self.pos + n)
        out, self.pos = bytes(self.view[self.pos:end]), end
        return out


def _npy(member):
    """``(dtype, fortran, shape, data offset)`` of the .npy bytes ``member`` (:func:`ringbuckle.io.npy_header`,
    numpy's own header reader); None if not a version 1/2 header (the caller then reads the file the slow way)."""
    from .. import io

    stream = _ViewStream(member)
    try:
        head = io.npy_header(stream)
    except ValueError:
        return None
    if head is None:
        return None
    shape, fortran, dtype = head
    return dtype, fortran, shape, stream.pos


def checked_meta(path):
    """``(meta, t)`` of a run file, checked as :func:`ringbuckle.io.load_run` checks it.

    The file is memory-mapped and each array's bytes go once through SHA-256, without a
    copy: the digest of the arrays (``meta['arrays_sha256']``, :func:`ringbuckle.io.arrays_digest`)
    is compared, and then the meta and the shapes (:func:`ringbuckle.io._check_run`, the
    checks of every reader). The zip CRC is checked for ``meta`` (not covered by the digest)
    and not again for the arrays, whose every byte the SHA-256 digest already covers (a
    stronger check than a CRC-32 of the same bytes). A file without a digest, compressed or
    in a layout this reader does not know goes through :func:`ringbuckle.io.verify_run` (every CRC).
    """
    import mmap
    import zipfile

    from .. import io

    path = io._open_checked(path)
    try:
        with open(path, "rb") as fh:
            mm = mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ)
            try:
                read = _read_mapped(path, zipfile.ZipFile(fh), memoryview(mm))
            finally:
                with contextlib.suppress(BufferError):   # views still held by a traceback: freed with it
                    mm.close()
    except io.RunFileError:
        raise
    except (*io._READ_ERRORS, IndexError) as exc:
        raise io._unreadable(path, exc) from None
    if read is None:
        return _slow(path)
    meta, digest, shapes, t = read
    return io._check_run(path, meta, digest, shapes), t


def _read_mapped(path, zf, view):
    """``(meta, digest, shapes, t)`` of a mapped run file, or None where :func:`_slow` must read it."""
    import hashlib
    import io as io_
    import zlib
    import zipfile

    import numpy as np

    from .. import io

    infos = {i.filename[:-4]: i for i in zf.infolist() if i.filename.endswith(".npy")}
    io._check_members(path, infos)
    members = {k: _member(view, i) for k, i in infos.items()}
    if zlib.crc32(members["meta"]) != infos["meta"].CRC:
        raise zipfile.BadZipFile("Bad CRC-32 for file 'meta.npy'")
    meta = json.loads(str(np.lib.format.read_array(io_.BytesIO(bytes(members["meta"])), allow_pickle=False)))
    heads = {k: _npy(v) for k, v in members.items() if k != "meta"}
    if (not isinstance(meta, dict) or io.DIGEST_KEY not in meta
            or any(h is None or (h[1] and len(h[2]) > 1) or h[0].hasobject for h in heads.values())):
        return None
    h = hashlib.sha256()
    for name in sorted(heads):
        dtype, _, shape, offset = heads[name]
        io._digest_header(h, name, dtype, shape)
        h.update(members[name][offset:])
    dtype, _, shape, offset = heads["t"]
    t = np.frombuffer(members["t"][offset:], dtype=dtype).copy()
    shapes = {k: v[2] for k, v in heads.items()}
    shapes["meta"] = ()
    return meta, h.hexdigest(), shapes, t


def _member(view, info):
    """The stored (uncompressed) bytes of one zip member, a view into the mapped file."""
    import zipfile

    if info.compress_type != zipfile.ZIP_STORED:
        raise NotImplementedError("compressed member")
    head = view[info.header_offset:info.header_offset + 30]
    if bytes(head[:4]) != b"PK\x03\x04":
        raise zipfile.BadZipFile(f"bad local header of {info.filename}")
    start = info.header_offset + 30 + int.from_bytes(head[26:28], "little") + int.from_bytes(head[28:30], "little")
    if start + info.file_size > len(view):
        raise EOFError(f"{info.filename} is truncated")
    return view[start:start + info.file_size]


def _slow(path):
    """``(meta, t)`` through :func:`ringbuckle.io.verify_run` (every member streamed through its CRC)."""
    import numpy as np

    from .. import io

    meta = io.verify_run(path)
    with np.load(path, allow_pickle=False) as data:
        return meta, data["t"]


class MetaRun(Run):
    """A run as ``tabulate_runs`` reads it: plan id, spec, and ``result`` with only ``meta`` and ``t``
    (the whole file checked first, :func:`checked_meta`)."""

    def __init__(self, rid, spec, path):
        meta, t = checked_meta(path)
        self.rid, self.spec, self.path = rid, spec, path
        self.result = SimpleNamespace(meta=meta, t=t, status=meta.get("status", "unknown"))


def read_runs(specs, paths) -> list:
    """:class:`MetaRun` of every ``(run id, spec)`` and file, paired as :func:`ringbuckle.analysis.runs.load_runs`
    pairs them; a corrupt file is moved aside and named as by the other analysis rules."""
    if len(specs) != len(paths):
        raise ValueError(f"{len(specs)} specs but {len(paths)} run files")
    wrong = [(path, rid) for (rid, _), path in zip(specs, paths) if Path(path).stem != rid]
    if wrong:
        raise ValueError("run file {} does not match plan id {}".format(*wrong[0]))
    return [_meta_run(rid, spec, path) for (rid, spec), path in zip(specs, paths)]


def _meta_run(rid, spec, path):
    from .. import io

    try:
        return MetaRun(rid, spec, path)
    except io.RunFileError as exc:
        if not Path(path).is_file():
            raise
        aside = Path(path).with_name(f".{Path(path).stem}.corrupt.npz")
        os.replace(path, aside)
        raise io.RunFileError(f"{exc} [moved it aside to {aside}; run snakemake again to recompute it]") from None


def _tabulate_runs(inputs, outputs, specs, config):
    from ..analysis.runs import as_list
    from ..analysis.tables import tabulate_runs

    runs = read_runs(specs, as_list(inputs["runs"]))
    metas = json.dumps({r.rid: r.result.meta for r in runs}, sort_keys=True) + "\n"
    _write(outputs, {**tabulate_runs(runs, config), "metas": metas})


def _write_provenance(inputs, outputs, specs, config):
    from .. import io
    from ..analysis.provenance import write_provenance
    from ..analysis.runs import as_list

    metas = json.loads(Path(inputs["metas"]).read_text())
    if sorted(metas) != sorted(rid for rid, _ in specs):
        raise ValueError(f"{inputs['metas']} does not list the runs of the plan: rerun tabulate_runs")
    runs = [SimpleNamespace(rid=rid, result=SimpleNamespace(meta=metas[rid])) for rid, _ in specs]
    io.write_text_atomic(outputs["provenance"], write_provenance(runs, config, as_list(inputs["tables"])))


#: rule -> how the workflow runs it, where not :func:`ringbuckle.analysis.rules.run_rule`
RULES = {"tabulate_mode_prediction": _mode_prediction, "tabulate_mode_statistics": _mode_statistics,
         "tabulate_runs": _tabulate_runs, "write_provenance": _write_provenance}


def run_rule(rule, inputs, outputs, specs, config):
    """Entry point of ``workflow/scripts/tabulate.py``: compute and write a rule's outputs."""
    if rule not in RULES:
        from ..analysis import rules

        return rules.run_rule(rule, inputs=inputs, outputs=outputs, specs=specs, config=config)
    print(f"analysis: {rule} ({len(specs)} runs)", file=sys.stderr)
    return RULES[rule](inputs, outputs, specs, config)
