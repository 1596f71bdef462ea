"""Compare two result folders (e.g. ``results/`` of two rebuilds) table by table.

Every ``*.csv`` under either folder (recursively) and every ``*.json`` is compared:

* **Declared tables** (every table the pipeline writes, in ``ringbuckle/columns.yaml``,
  :mod:`ringbuckle.columns`) are judged column by column as declared: keys, counts
  (lobes, crests), categories (statuses) and verdicts (``holds``) exactly; a float column
  at its declared tolerance, ``exact``, a fixed relative tolerance, or ``run``: the rtol of
  the row's run (``params.rtol`` in the reference's ``provenance.json``, else the ``rtol``
  column of its ``runs.csv``; a fixed-step run at ``fixed_step_rtol`` = 1e-6), so a column
  of adaptive noise runs (rtol 1e-2) is judged at 1e-2 and one of fixed-step runs at 1e-6.
  Cells agree when ``|a - b| <= atol + rtol |b|`` (NaN equals NaN, equal infinities
  equal). Columns of runs chaotic by design are judged the same way; their differences
  are marked as such, not loosened.
* **Undeclared tables** (``benchmarks/*.csv``): a column is numeric when every non-empty
  cell in both parses as a float; numbers within ``DEFAULT_RTOL``, ``DEFAULT_ATOL``,
  other cells identical; leading ``#`` lines (provenance comments) are skipped.
* ``exact=True`` (``--exact``): zero tolerance everywhere, cost columns included: the two
  builds must be bit-identical in every table cell and every JSON number.
  ``rtol``/``atol`` given: that one tolerance for every float column instead.
* **Row matching.**  Rows are matched by a key, then by order of occurrence within the
  key: the identifier columns present (:data:`ID_COLUMNS`) or, in a table without any,
  its parameter columns (:data:`PARAM_COLUMNS`), plus the sample coordinates present
  (:data:`COORD_COLUMNS`, to 9 significant digits); a table with none is matched by
  position. A dropped sample is named as a missing row, a changed value (``status``
  included) is a difference, not a missing plus an extra row.
* **Cost columns** (declared ``cost``, or :data:`COST_PATTERNS` in undeclared tables:
  Newton iterations, step counts, wall times) differ between machines by design: reported,
  failing only with ``strict_cost`` or ``exact``.
* **JSON** files are flattened to dotted keys and compared leaf by leaf (numbers at
  ``DEFAULT_RTOL``/``DEFAULT_ATOL``, or exactly); keys matching :data:`IGNORE_PATTERNS`
  (timings, host, platform, versions, commits, table hashes: the tables themselves are
  compared) are reported but do not fail. Other files (``claims.md``, figures) are not
  compared. Two folders with no table or JSON file in common are bad input.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import columns as _columns
from ._cells import (COORD_COLUMNS, ID_COLUMNS, KEY_DIGITS, PARAM_COLUMNS, CompareError,  # noqa: F401
                     _close, _flatten, _label, _matches, _rel, _row_keys, _to_float, key_columns,
                     read_table)

COST_PATTERNS = ("newton*", "*iterations*", "*factorizations*", "lu_per_step", "retries", "*wall*",
                 "*_seconds", "median_ms", "mean_ms", "min_ms", "max_ms", "speedup*")
IGNORE_PATTERNS = ("wall_time", "*_s", "*_seconds", "host", "hostname", "platform", "date",
                   "timestamp", "git_commit", "tables.*", "python", "numpy", "scipy", "pandas",
                   "snakemake", "package_version")
DEFAULT_RTOL, DEFAULT_ATOL = 1e-6, 1e-12


@dataclass
class Diff:
    """The worst difference of one column (or JSON key)."""

    column: str
    row: str
    a: str
    b: str
    rel: float
    ratio: float  # |a - b| / (atol + rtol |b|); > 1 fails (inf for a string mismatch)
    count: int = 1  # cells of this column out of tolerance
    cost: bool = False
    tol: str = ""  # the tolerance it was judged at, in words
    chaotic: bool = False


@dataclass
class FileReport:
    name: str
    kind: str  # "table", "json", "missing", "extra"
    rows: int = 0
    problems: list = field(default_factory=list)  # structural: missing/extra rows, columns, keys
    diffs: list = field(default_factory=list)  # worst difference per column, failing ones first
    ignored: list = field(default_factory=list)  # differing ignored/cost entries (do not fail)
    declared: bool = False  # judged by its columns.yaml declaration

    @property
    def ok(self):
        return not self.problems and not any(d.ratio > 1 and not d.cost for d in self.diffs)


@dataclass(frozen=True)
class Settings:
    """How cells are judged: declared (default), one uniform tolerance, or exact."""

    rtol: float | None = None  # None: as declared (undeclared tables: DEFAULT_RTOL)
    atol: float | None = None
    exact: bool = False
    strict_cost: bool = False
    cost_patterns: tuple = COST_PATTERNS
    ignore_patterns: tuple = IGNORE_PATTERNS
    strip_run_id: str | None = None
    meta: object = None  # a columns.Metadata; None: no declarations (every table undeclared)

    @property
    def uniform(self):
        return self.rtol is not None or self.atol is not None

    def default_tol(self):
        if self.exact:
            return 0.0, 0.0
        return (DEFAULT_RTOL if self.rtol is None else self.rtol,
                DEFAULT_ATOL if self.atol is None else self.atol)

    def describe(self):
        if self.exact:
            return "exact: zero tolerance in every cell (bit-identical), cost columns included"
        if self.uniform:
            r, a = self.default_tol()
            return f"uniform tolerance |a-b| <= {a:g} + {r:g}|b| for every float column"
        r, a = self.default_tol()
        return (f"declared tolerances ({self.meta.source if self.meta else 'none'}); undeclared tables "
                f"|a-b| <= {a:g} + {r:g}|b|")


def _strip(value, rx):
    return rx.sub("", value) if rx is not None else value


def _strip_run_ids(header, rows, rx):
    """Remove the matches of ``rx`` from the ``run`` column (e.g. the ``_rtol...`` suffix)."""
    if rx is None or "run" not in header:
        return rows
    j = header.index("run")
    return [r[:j] + [rx.sub("", r[j])] + r[j + 1:] for r in rows]


def run_rtols(folder, rx=None):
    """{run id: rtol or None} from ``provenance.json`` (else ``runs.csv``) of a result folder."""
    folder = Path(folder)
    out = {}
    prov = folder / "provenance.json"
    if prov.is_file():
        try:
            runs = json.loads(prov.read_text()).get("runs", {})
        except (OSError, ValueError, AttributeError):
            runs = {}
        if isinstance(runs, dict):
            for rid, rec in runs.items():
                params = rec.get("params", {}) if isinstance(rec, dict) else {}
                rtol = params.get("rtol") if isinstance(params, dict) else None
                out[_strip(rid, rx)] = float(rtol) if isinstance(rtol, (int, float)) else None
    if not out and (folder / "runs.csv").is_file():
        header, rows = read_table(folder / "runs.csv")
        if "run" in header and "rtol" in header:
            i, j = header.index("run"), header.index("rtol")
            for r in rows:
                try:
                    out[_strip(r[i], rx)] = float(r[j]) if r[j].strip() else None
                except ValueError:
                    out[_strip(r[i], rx)] = None
    return out


def _judgement(spec, col, settings, run_cells, rtols):
    """(numeric, rtol (scalar or per row), atol, words) for one column."""
    if settings.exact:
        return True, 0.0, 0.0, "exact"
    if spec is None:  # an undeclared table: the uniform default
        r, a = settings.default_tol()
        return True, r, a, f"rtol {r:g}"
    if spec.kind in ("category", "verdict", "text"):
        return False, 0.0, 0.0, "exact"
    if spec.kind == "key" and col in COORD_COLUMNS:  # matched to 9 digits, judged so
        return True, 10.0 ** (1 - KEY_DIGITS), 0.0, f"rtol 1e-{KEY_DIGITS - 1} (a sample coordinate)"
    if spec.kind in ("key", "count") or spec.tol == "exact":
        return True, 0.0, 0.0, "exact"
    meta = settings.meta
    atol = meta.atol if spec.atol is None else spec.atol
    if settings.uniform:
        r, a = settings.default_tol()
        return True, r, a, f"rtol {r:g} (uniform)"
    if spec.tol != "run":
        return True, float(spec.tol), atol, f"rtol {spec.tol:g}"
    fixed = meta.fixed_step_rtol
    if run_cells is None:  # no run column: the largest rtol of the build
        known = [v for v in rtols.values() if v is not None]
        r = spec.factor * max(known + [fixed])
        return True, r, atol, f"{spec.factor:g} x the build's largest run rtol = {r:g}"
    per_row = np.array([fixed if rtols.get(c) is None else rtols[c] for c in run_cells], dtype=float)
    return True, spec.factor * per_row, atol, spec.describe(fixed)


def _diff_of(col, ca, cb, labels, spec, settings, run_cells, rtols):
    """The worst :class:`Diff` of one column (None if every cell agrees)."""
    numeric, rtol, atol, words = _judgement(spec, col, settings, run_cells, rtols)
    fa, fb = (_to_float(ca), _to_float(cb)) if numeric else (None, None)
    if spec is None:
        cost = _matches(col, settings.cost_patterns)
    else:
        cost = spec.cost or spec.report_only
    cost = cost and not (settings.strict_cost or settings.exact)
    chaotic = bool(spec and spec.chaotic)
    if fa is not None and fb is not None:
        ratio = _close(fa, fb, rtol, atol)
        if not ratio.size or ratio.max() == 0:
            return None
        j = int(np.argmax(ratio))
        return Diff(col, labels[j], ca[j], cb[j], _rel(fa[j], fb[j]), float(ratio[j]),
                    int(np.sum(ratio > 1)), cost, words, chaotic)
    bad = [j for j, (x, y) in enumerate(zip(ca, cb)) if x != y]
    if not bad:
        return None
    j = bad[0]
    return Diff(col, labels[j], ca[j], cb[j], math.inf, math.inf, len(bad), cost, "exact", chaotic)


def match_columns(header, declared=None, other=None):
    """The columns rows are matched on: :func:`key_columns` present in both headers, and in a
    declared table only those declared keys (a measured crest position ``s`` is a value to
    judge, not a sample coordinate: a moved merger is then a difference, not two rows)."""
    cols = key_columns(header)
    if declared:
        cols = [c for c in cols if c in declared and declared[c].kind == "key"]
        if not any(c in header for c in ID_COLUMNS):  # a summary table: all its declared keys
            coords = [c for c in cols if c in COORD_COLUMNS]
            cols = [c for c in header if c in declared and declared[c].kind == "key" and c not in coords] + coords
    return [c for c in cols if other is None or c in other]


def compare_tables(name, path_a, path_b, settings=None, rtols=None):
    """Compare two CSV tables; a :class:`FileReport`.

    ``settings.strip_run_id``: a regular expression removed from the ``run`` column of both
    tables before rows are matched, so that runs differing only in a solver setting that is
    part of their id (``_rtol1e-05``: adaptive against fixed steps) are paired.
    """
    settings = settings or Settings()
    rtols = rtols or {}
    rx = re.compile(settings.strip_run_id) if settings.strip_run_id else None
    declared = settings.meta.columns(name) if settings.meta is not None else {}
    rep = FileReport(name, "table", declared=bool(declared))
    ha, ra = read_table(path_a)
    hb, rb = read_table(path_b)
    ra, rb = _strip_run_ids(ha, ra, rx), _strip_run_ids(hb, rb, rx)
    rep.rows = len(rb)
    for cols, where in (([c for c in hb if c not in ha], "B"), ([c for c in ha if c not in hb], "A")):
        if cols:
            rep.problems.append(f"columns only in {where}: {', '.join(cols)}")
    common = [c for c in hb if c in ha]
    key_cols = match_columns(hb, declared, ha)
    ka, kb = _row_keys(ha, ra, key_cols), _row_keys(hb, rb, key_cols)
    pos_a = {k: i for i, k in enumerate(ka)}
    pos_b = {k: i for i, k in enumerate(kb)}
    for keys, where in (([k for k in kb if k not in pos_a], "B"), ([k for k in ka if k not in pos_b], "A")):
        if keys:
            shown = "; ".join(_label(key_cols, k) for k in keys[:2])
            more = f" (+{len(keys) - 2} more)" if len(keys) > 2 else ""
            chaos = " [chaotic by design]" if settings.meta and name in settings.meta.chaotic_tables else ""
            rep.problems.append(f"{len(keys)} row(s) only in {where}: {shown}{more}{chaos}")
    both = [k for k in kb if k in pos_a]
    ia, ib = [pos_a[k] for k in both], [pos_b[k] for k in both]
    labels = [_label(key_cols, k) for k in both]
    run_cells = [rb[i][hb.index("run")] for i in ib] if "run" in common else None
    for col in common:
        ja, jb = ha.index(col), hb.index(col)
        spec = declared.get(col) if declared else None
        if declared and spec is None:
            rep.problems.append(f"column {col} not declared in {settings.meta.source}")
        d = _diff_of(col, [ra[i][ja] for i in ia], [rb[i][jb] for i in ib], labels, spec, settings,
                     run_cells, rtols)
        if d is not None:
            (rep.ignored if d.cost and d.ratio > 1 else rep.diffs).append(d)
    rep.diffs.sort(key=lambda d: -d.ratio)
    return rep


def compare_json(name, path_a, path_b, settings=None):
    """Compare two JSON files key by key; a :class:`FileReport`."""
    settings = settings or Settings()
    rtol, atol = settings.default_tol()
    rep = FileReport(name, "json")
    try:
        da = _flatten(json.loads(Path(path_a).read_text()))
        db = _flatten(json.loads(Path(path_b).read_text()))
    except (OSError, ValueError) as exc:
        raise CompareError(f"cannot read JSON {name}: {exc}") from None
    rep.rows = len(db)
    strict = settings.strict_cost or settings.exact

    def soft(k):
        return _matches(k, settings.ignore_patterns) or (_matches(k, settings.cost_patterns) and not strict)

    for keys, where in (([k for k in db if k not in da], "B"), ([k for k in da if k not in db], "A")):
        hard = [k for k in keys if not soft(k)]
        if hard:
            more = f" (+{len(hard) - 3} more)" if len(hard) > 3 else ""
            rep.problems.append(f"{len(hard)} key(s) only in {where}: {', '.join(hard[:3])}{more}")
    for k in (k for k in db if k in da):
        a, b = da[k], db[k]
        num = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (a, b))
        if num:
            ratio = float(_close(np.array([a], float), np.array([b], float), rtol, atol)[0])
            if ratio == 0:
                continue
            d = Diff(k, "", repr(a), repr(b), _rel(float(a), float(b)), ratio, tol=f"rtol {rtol:g}")
        elif a == b:
            continue
        else:
            d = Diff(k, "", json.dumps(a), json.dumps(b), math.inf, math.inf, tol="exact")
        d.cost = soft(k)
        (rep.ignored if d.cost and d.ratio > 1 else rep.diffs).append(d)
    rep.diffs.sort(key=lambda d: -d.ratio)
    return rep


def _files(root):
    return {p.relative_to(root).as_posix() for p in root.rglob("*")
            if p.is_file() and p.suffix in (".csv", ".json")}


def _check_settings(s):
    for name, v in (("rtol", s.rtol), ("atol", s.atol)):
        if v is not None and not (v >= 0 and math.isfinite(v)):  # also rejects NaN
            raise CompareError(f"tolerances must be finite and >= 0 ({name}={v})")
    if s.strip_run_id is not None:
        try:
            re.compile(s.strip_run_id)
        except re.error as exc:
            raise CompareError(f"--strip-run-id is not a regular expression: {exc}") from None


def compare_dirs(dir_a, dir_b, settings=None):
    """Compare every ``*.csv`` and ``*.json`` under two folders; a list of :class:`FileReport`.

    ``dir_b`` is the reference: the tolerance of a relative difference is taken of its
    values, and the runs' rtol from its ``provenance.json`` (else from ``dir_a``'s).
    """
    settings = settings or Settings()
    a, b = Path(dir_a), Path(dir_b)
    for d in (a, b):
        if not d.exists():
            raise CompareError(f"no such folder: {d}")
        if not d.is_dir():
            raise CompareError(f"not a folder: {d}")
    _check_settings(settings)
    fa, fb = _files(a), _files(b)
    if not fa and not fb:
        raise CompareError(f"no *.csv or *.json files in {a} or {b}: nothing to compare")
    if not fa & fb:
        raise CompareError(f"{a} and {b} have no *.csv or *.json file in common: not two result folders")
    rx = re.compile(settings.strip_run_id) if settings.strip_run_id else None
    rtols = run_rtols(b, rx) or run_rtols(a, rx)
    reports = []
    for name in sorted(fa | fb):
        if name not in fa:
            reports.append(FileReport(name, "missing", problems=["only in B"]))
        elif name not in fb:
            reports.append(FileReport(name, "extra", problems=["only in A"]))
        elif name.endswith(".csv"):
            reports.append(compare_tables(name, a / name, b / name, settings, rtols))
        else:
            reports.append(compare_json(name, a / name, b / name, settings))
    return reports


def default_settings(**kw):
    """:class:`Settings` with the package's column metadata (``columns.yaml``)."""
    kw.setdefault("meta", _columns.default())
    return Settings(**kw)


from .summary import format_report  # noqa: E402,F401  (the summary of compare_dirs' reports)
