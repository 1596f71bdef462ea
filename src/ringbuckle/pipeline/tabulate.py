"""The analysis rules as the workflow runs them (``workflow/scripts/tabulate.py``).

Most rules go to :func:`ringbuckle.analysis.rules.run_rule` (run files -> tables). The
rules here are the ones that make the build's serial tail short:

* ``tabulate_mode_prediction`` reads no run file: the linear prediction of every
  seed of the mode-statistics ensemble is a function of the run specs
  (:func:`ringbuckle.analysis.mode_statistics.prediction_json`), so it runs beside the
  simulations and ``tabulate_mode_statistics`` only reads it;
* ``tabulate_runs`` needs each run's meta and times, not its frames: :func:`read_runs`
  checks every file as :func:`ringbuckle.io.load_run` does (the SHA-256 digest of the arrays,
  the meta's CRC, the meta, the shapes: :func:`checked_meta`, the arrays read in 1 MiB
  blocks) and keeps only the meta and ``t``, so memory stays flat
  instead of holding every run's frames at once. It also writes the metas it checked
  (intermediate ``run_metas.json``), which ``write_provenance`` reads instead of opening
  every run file a second time: Snakemake reruns ``tabulate_runs`` whenever a run file
  is newer than its outputs, so the metas in provenance.json are always those of a
  digest-checked read of the current run files.
"""

from __future__ import annotations

import functools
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
    from ..analysis import mode_statistics
    from ..analysis.runs import as_list

    runs = read_runs(specs, as_list(inputs["runs"]), functools.partial(FieldsRun, fields=mode_statistics.FIELDS_READ))
    prediction = mode_statistics.read_prediction(Path(inputs["prediction"]).read_text())
    _write(outputs, mode_statistics.tabulate_mode_statistics(runs, config, prediction))


def checked_meta(path):
    """``(meta, t)`` of a run file, checked as :func:`ringbuckle.io.load_run` checks it.

    Every array's bytes pass once through SHA-256 in blocks, and only ``t`` is kept
    (:func:`ringbuckle.npz.read`): the digest of the arrays (``meta['arrays_sha256']``,
    :func:`ringbuckle.io.arrays_digest`) is compared, and then the meta and the shapes
    (:func:`ringbuckle.io._check_run`, the checks of every reader). The zip CRC is checked for
    ``meta`` (not covered by the digest) and not again for the arrays, whose every byte the
    SHA-256 digest already covers (a stronger check than a CRC-32 of the same bytes). A file
    without a digest, compressed or in a layout this reader does not know goes through
    :func:`ringbuckle.io.verify_run` (every CRC).
    """
    from .. import io, npz

    path = io._open_checked(path)
    try:
        with open(path, "rb", buffering=0) as fh:
            infos = npz.members(fh)
            io._check_members(path, infos)
            read = npz.read(fh, infos, io.DIGEST_KEY, keep=("t",))
    except io.RunFileError:
        raise
    except io._READ_ERRORS as exc:
        raise io._unreadable(path, exc) from None
    if read is None:
        return _slow(path)
    meta, digest, shapes, arrays = read
    return io._check_run(path, meta, digest, shapes), arrays["t"]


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


class FieldsRun(Run):
    """A run with only some of its (T, N) arrays in memory (``io.load_run(path, fields)``; the whole
    file checked), for a table builder that reads only those."""

    def __init__(self, rid, spec, path, fields):
        from .. import io

        self.rid, self.spec, self.path = rid, spec, path
        self.result = io.load_run(path, fields=fields)


def read_runs(specs, paths, reader=MetaRun) -> list:
    """``reader(rid, spec, path)`` (:class:`MetaRun`) of every ``(run id, spec)`` and file, paired as
    :func:`ringbuckle.analysis.runs.load_runs` pairs them; a corrupt file is moved aside and named as
    by the other analysis rules."""
    if len(specs) != len(paths):
        raise ValueError(f"{len(specs)} specs but {len(paths)} run files")
    wrong = [(path, rid) for (rid, _), path in zip(specs, paths) if Path(path).stem != rid]
    if wrong:
        raise ValueError("run file {} does not match plan id {}".format(*wrong[0]))
    return [_read_run(reader, rid, spec, path) for (rid, spec), path in zip(specs, paths)]


def _read_run(reader, rid, spec, path):
    from .. import io

    try:
        return reader(rid, spec, path)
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


#: glibc's ``mallopt`` parameters M_TRIM_THRESHOLD and M_MMAP_THRESHOLD (malloc.h)
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3


def keep_freed_memory(mmap_threshold=32 << 20, trim_threshold=256 << 20) -> bool:
    """Keep the memory an analysis job frees for its next arrays (glibc ``mallopt``; False elsewhere).

    glibc serves a block above its mmap threshold (128 KiB at start, raised as blocks are freed)
    with a fresh mapping and unmaps it on free, and gives the freed top of its heap back to the
    system once it passes the trim threshold (twice the largest block freed): either way the
    next array's pages are faulted in and zeroed anew. The mode prediction allocates and frees
    thousands of arrays of a few MB; this process-level setting takes its ``prediction_json``
    from 10.4-10.7 to 7.8-9.0 CPU s (alternating, one fresh process each, load ~2). Where arrays
    live does not change a number (every table bit-identical, benchmarks/tail.py); a job is a
    short process, so the memory it keeps until it exits costs nothing.
    """
    import ctypes
    import ctypes.util

    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        ok = libc.mallopt(_M_MMAP_THRESHOLD, int(mmap_threshold)) and libc.mallopt(_M_TRIM_THRESHOLD, int(trim_threshold))
    except (OSError, AttributeError):           # not glibc: nothing to set
        return False
    return bool(ok)


def rule_inputs(inputs: dict, runs) -> dict:
    """A table rule's inputs as its builder takes them: the job indexes replaced by the run files.

    The workflow gives a rule that reads runs the indexes of their simulate jobs as
    inputs (:meth:`~ringbuckle.pipeline.layout.Layout.job_index`) and the run files as
    ``params.runs``. A run file deleted after its job wrote its index is not something
    Snakemake sees when only a table is asked for: here the indexes that list a missing
    run are removed (so the next ``snakemake`` reruns those jobs, which restore it) and
    a ``FileNotFoundError`` names the run (``workflow/scripts/tabulate.py`` prints it as one line).
    """
    out = {k: v for k, v in inputs.items() if k != "jobs"}
    if not runs:
        return out
    runs = [str(r) for r in runs]
    missing = [r for r in runs if not os.path.isfile(r)]
    if missing:
        gone = {os.path.basename(r) for r in missing}
        from .jobs import job_index_runs

        for index in ([inputs["jobs"]] if isinstance(inputs.get("jobs"), str) else inputs.get("jobs", [])):
            try:
                listed = job_index_runs(index)
            except (OSError, ValueError):
                listed = gone                   # unreadable: remove it too, its job reruns
            if listed & gone:
                Path(index).unlink(missing_ok=True)
        raise FileNotFoundError(f"{len(missing)} run file(s) missing, e.g. {missing[0]}: run snakemake "
                                "again (the jobs that make them will rerun)")
    out["runs"] = runs
    return out


def run_rule(rule, inputs, outputs, specs, config):
    """Entry point of ``workflow/scripts/tabulate.py``: compute and write a rule's outputs."""
    keep_freed_memory()
    if rule not in RULES:
        from ..analysis import rules

        return rules.run_rule(rule, inputs=inputs, outputs=outputs, specs=specs, config=config)
    print(f"analysis: {rule} ({len(specs)} runs)", file=sys.stderr)
    return RULES[rule](inputs, outputs, specs, config)
