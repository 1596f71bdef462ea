"""Compare two result folders (e.g. ``results/`` of two rebuilds) table by table.

Every ``*.csv`` under either folder (recursively) and every ``*.json`` is compared:

* **Tables.**  Leading lines starting with ``#`` (the provenance line of
  ``benchmarks/*.py`` outputs) are skipped.  A column is *numeric* when every
  non-empty cell in both tables parses as a float (empty cells are NaN); numeric
  cells agree when ``|a - b| <= atol + rtol |b|`` (NaN equals NaN, ``inf`` equals
  ``inf``), other cells when the strings are identical.
* **Row matching.**  Rows are matched by a key, then by order of occurrence within the
  key: the key is the identifier columns present (:data:`ID_COLUMNS`: ``run``,
  ``claim``, ``check``, ``source``) or, in a table without any, its parameter columns
  (:data:`PARAM_COLUMNS`: ``method``, ``code``, ``n``, ``N``, ``P``, ``dt``, ``mu_tilde``,
  ...), plus the sample coordinates present (:data:`COORD_COLUMNS`: ``t``, ``t_tilde``,
  ``s``, to 9 significant digits); a table with none of these is matched by position.
  So the time series of a run are matched sample by sample, a dropped sample is named as
  a missing row, and a changed value (including ``status``) is a difference, not a
  missing plus an extra row.
* **Cost columns** (:data:`COST_PATTERNS`: Newton iterations, factorisations, wall
  times, ms per step ...) differ between machines by design: they are reported but do
  not fail unless ``strict_cost``.
* **JSON** files are flattened to dotted keys and compared leaf by leaf (numbers with the
  same tolerance); keys matching :data:`IGNORE_PATTERNS` (timings, host, platform,
  commits, table hashes: the tables themselves are compared) and the cost patterns are
  reported but do not fail.  Other files (``claims.md``, figures) are not compared.

Default tolerances ``rtol = 1e-6``, ``atol = 1e-12``: a rebuild on another CPU moved
values by at most 1.3e-7 relative (sigma in ``growth_rates.csv``; 5e-8 in
``amplitude.csv``, 1e-9 in ``lambda.csv``/``mode_selection.csv``) and 1.4e-16 absolute
(``length_error.csv``, 0 vs 1.4e-16), so ``rtol`` keeps a margin of ~8 and ``atol``
absorbs round-off-level values next to exact zeros; Newton counts (5 % between CPUs) are
cost columns.
"""

from __future__ import annotations

import csv
import fnmatch
import io as _io
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ID_COLUMNS = ("run", "claim", "check", "source")
COORD_COLUMNS = ("t", "t_tilde", "s")
# exact inputs, never computed values: a key that differs in its 10th digit would turn a
# within-tolerance difference into a missing plus an extra row
PARAM_COLUMNS = ("method", "code", "n", "N", "P", "dP", "dt", "nodes", "mode", "seed", "mu_tilde")
COST_PATTERNS = ("newton*", "*iterations*", "*factorizations*", "lu_per_step", "retries", "*wall*",
                 "*_seconds", "median_ms", "mean_ms", "min_ms", "max_ms", "speedup*")
IGNORE_PATTERNS = ("wall_time", "*_s", "*_seconds", "host", "hostname", "platform", "date",
                   "timestamp", "git_commit", "tables.*")
DEFAULT_RTOL, DEFAULT_ATOL = 1e-6, 1e-12


def _matches(name, patterns):
    leaf = name.rsplit(".", 1)[-1]
    return any(fnmatch.fnmatchcase(name, p) or fnmatch.fnmatchcase(leaf, p) for p in patterns)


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


@dataclass
class FileReport:
    name: str
    kind: str  # "table", "json", "missing", "extra", "error"
    rows: int = 0
    problems: list = field(default_factory=list)  # structural: missing/extra rows, columns, keys
    diffs: list = field(default_factory=list)  # worst difference per column, failing ones first
    ignored: list = field(default_factory=list)  # differing ignored/cost entries (do not fail)

    @property
    def ok(self):
        return not self.problems and not any(d.ratio > 1 and not d.cost for d in self.diffs)


class CompareError(ValueError):
    """Bad input (not a folder, unreadable table): exit status 2."""


def read_table(path):
    """(header, rows) of a CSV, skipping leading ``#`` lines."""
    try:
        text = Path(path).read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise CompareError(f"cannot read {path}: {exc}") from None
    lines = text.splitlines(keepends=True)
    k = 0
    while k < len(lines) and lines[k].startswith("#"):
        k += 1
    try:
        rows = list(csv.reader(_io.StringIO("".join(lines[k:]))))
    except csv.Error as exc:
        raise CompareError(f"cannot parse {path}: {exc}") from None
    if not rows:
        return [], []
    header, body = rows[0], [r for r in rows[1:] if r]
    bad = [i for i, r in enumerate(body) if len(r) != len(header)]
    if bad:
        raise CompareError(f"{path}: row {bad[0] + 1} has {len(body[bad[0]])} fields, header {len(header)}")
    return header, body


def _to_float(cells):
    """float array of the cells, or None if some non-empty cell is not a number."""
    if {"True", "False"}.isdisjoint(cells):
        try:
            return np.array(cells, dtype=float)  # fast path: no empty cells
        except ValueError:
            pass
    out = np.empty(len(cells))
    for i, c in enumerate(cells):
        c = c.strip()
        if c == "":
            out[i] = np.nan
            continue
        if c in ("True", "False"):
            return None
        try:
            out[i] = float(c)
        except ValueError:
            return None
    return out


def _key_columns(header):
    ids = [c for c in ID_COLUMNS if c in header] or [c for c in PARAM_COLUMNS if c in header]
    return ids + [c for c in COORD_COLUMNS if c in header]


def _norm_key(value, digits):
    if digits is None:  # an identifier: the string itself
        return value
    try:
        return format(float(value), f".{digits}g")
    except ValueError:
        return value


def _row_keys(header, rows, key_cols):
    idx = [header.index(c) for c in key_cols]
    # sample coordinates (t, s) are keyed to 9 significant digits: the same sample, not the same bits
    digits = [9 if c in COORD_COLUMNS else None if c in ID_COLUMNS else 17 for c in key_cols]
    seen, keys = {}, []
    for r in rows:
        base = tuple(_norm_key(r[i], g) for i, g in zip(idx, digits))
        k = seen.get(base, 0)
        seen[base] = k + 1
        keys.append(base + (k,))
    return keys


def _label(key_cols, key):
    parts = [f"{c}={v}" for c, v in zip(key_cols, key[:-1])]
    return ", ".join(parts + [f"#{key[-1]}"]) if parts else f"row {key[-1] + 1}"


def _close(a, b, rtol, atol):
    """Elementwise |a-b| <= atol + rtol|b|, NaN == NaN, equal infinities equal; and the ratio."""
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        both_nan = np.isnan(a) & np.isnan(b)
        same = (a == b) | both_nan
        diff = np.where(same, 0.0, np.abs(a - b))
        diff = np.where(np.isnan(diff), np.inf, diff)  # NaN vs number, inf vs -inf
        ratio = diff / (atol + rtol * np.where(np.isfinite(b), np.abs(b), 0.0))
    ratio = np.where(same, 0.0, np.where(np.isnan(ratio), np.inf, ratio))
    return ratio


def _rel(a, b):
    if a == b or (math.isnan(a) and math.isnan(b)):
        return 0.0
    if not (math.isfinite(a) and math.isfinite(b)):
        return math.inf
    return abs(a - b) / abs(b) if b != 0 else math.inf


def _strip_run_ids(header, rows, pattern):
    """Remove the matches of ``pattern`` from the ``run`` column (e.g. the ``_rtol...`` suffix)."""
    if pattern is None or "run" not in header:
        return rows
    import re

    j, rx = header.index("run"), re.compile(pattern)
    return [r[:j] + [rx.sub("", r[j])] + r[j + 1:] for r in rows]


def compare_tables(name, path_a, path_b, rtol=DEFAULT_RTOL, atol=DEFAULT_ATOL,
                   cost_patterns=COST_PATTERNS, strict_cost=False, strip_run_id=None):
    """Compare two CSV tables; a :class:`FileReport`.

    ``strip_run_id``: a regular expression removed from the ``run`` column of both
    tables before rows are matched, so that runs differing only in a solver setting
    that is part of their id (``_rtol1e-05``: adaptive against fixed steps) are paired.
    """
    rep = FileReport(name, "table")
    ha, ra = read_table(path_a)
    hb, rb = read_table(path_b)
    ra, rb = _strip_run_ids(ha, ra, strip_run_id), _strip_run_ids(hb, rb, strip_run_id)
    rep.rows = len(rb)
    missing_cols = [c for c in hb if c not in ha]
    extra_cols = [c for c in ha if c not in hb]
    if missing_cols:
        rep.problems.append(f"columns only in B: {', '.join(missing_cols)}")
    if extra_cols:
        rep.problems.append(f"columns only in A: {', '.join(extra_cols)}")
    common = [c for c in hb if c in ha]
    key_cols = [c for c in _key_columns(hb) if c in ha]
    ka, kb = _row_keys(ha, ra, key_cols), _row_keys(hb, rb, key_cols)
    pos_a = {k: i for i, k in enumerate(ka)}
    pos_b = {k: i for i, k in enumerate(kb)}
    only_b = [k for k in kb if k not in pos_a]
    only_a = [k for k in ka if k not in pos_b]
    for keys, where in ((only_b, "B"), (only_a, "A")):
        if keys:
            shown = "; ".join(_label(key_cols, k) for k in keys[:3])
            more = f" (+{len(keys) - 3} more)" if len(keys) > 3 else ""
            rep.problems.append(f"{len(keys)} row(s) only in {where}: {shown}{more}")
    both = [k for k in kb if k in pos_a]
    ia = [pos_a[k] for k in both]
    ib = [pos_b[k] for k in both]
    for col in common:
        ja, jb = ha.index(col), hb.index(col)
        ca = [ra[i][ja] for i in ia]
        cb = [rb[i][jb] for i in ib]
        fa, fb = _to_float(ca), _to_float(cb)
        cost = _matches(col, cost_patterns) and not strict_cost
        if fa is not None and fb is not None:
            ratio = _close(fa, fb, rtol, atol)
            if not ratio.size or ratio.max() == 0:
                continue
            j = int(np.argmax(ratio))
            d = Diff(col, _label(key_cols, both[j]), ca[j], cb[j], _rel(fa[j], fb[j]), float(ratio[j]),
                     int(np.sum(ratio > 1)), cost)
        else:
            bad = [j for j, (x, y) in enumerate(zip(ca, cb)) if x != y]
            if not bad:
                continue
            j = bad[0]
            d = Diff(col, _label(key_cols, both[j]), ca[j], cb[j], math.inf, math.inf, len(bad), cost)
        (rep.ignored if cost and d.ratio > 1 else rep.diffs).append(d)
    rep.diffs.sort(key=lambda d: -d.ratio)
    return rep


def _flatten(obj, prefix=""):
    if isinstance(obj, dict):
        out = {}
        for k, v in obj.items():
            out.update(_flatten(v, f"{prefix}.{k}" if prefix else str(k)))
        return out
    if isinstance(obj, list):
        out = {}
        for i, v in enumerate(obj):
            out.update(_flatten(v, f"{prefix}[{i}]"))
        return out or {prefix: []}
    return {prefix: obj}


def compare_json(name, path_a, path_b, rtol=DEFAULT_RTOL, atol=DEFAULT_ATOL,
                 ignore_patterns=IGNORE_PATTERNS, cost_patterns=COST_PATTERNS, strict_cost=False):
    """Compare two JSON files key by key; a :class:`FileReport`."""
    rep = FileReport(name, "json")
    try:
        da = _flatten(json.loads(Path(path_a).read_text()))
        db = _flatten(json.loads(Path(path_b).read_text()))
    except (OSError, ValueError) as exc:
        raise CompareError(f"cannot read JSON {name}: {exc}") from None
    rep.rows = len(db)

    def soft(k):
        return _matches(k, ignore_patterns) or (_matches(k, cost_patterns) and not strict_cost)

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
            d = Diff(k, "", repr(a), repr(b), _rel(float(a), float(b)), ratio)
        elif a == b:
            continue
        else:
            d = Diff(k, "", json.dumps(a), json.dumps(b), math.inf, math.inf)
        d.cost = soft(k)
        (rep.ignored if d.cost and d.ratio > 1 else rep.diffs).append(d)
    rep.diffs.sort(key=lambda d: -d.ratio)
    return rep


def _files(root):
    return {p.relative_to(root).as_posix() for p in root.rglob("*")
            if p.is_file() and p.suffix in (".csv", ".json")}


def compare_dirs(dir_a, dir_b, rtol=DEFAULT_RTOL, atol=DEFAULT_ATOL, ignore_patterns=IGNORE_PATTERNS,
                 cost_patterns=COST_PATTERNS, strict_cost=False, strip_run_id=None):
    """Compare every ``*.csv`` and ``*.json`` under two folders; a list of :class:`FileReport`."""
    a, b = Path(dir_a), Path(dir_b)
    for d in (a, b):
        if not d.exists():
            raise CompareError(f"no such folder: {d}")
        if not d.is_dir():
            raise CompareError(f"not a folder: {d}")
    if not (rtol >= 0 and atol >= 0):  # also rejects NaN
        raise CompareError(f"tolerances must be >= 0 (rtol={rtol}, atol={atol})")
    if strip_run_id is not None:
        import re

        try:
            re.compile(strip_run_id)
        except re.error as exc:
            raise CompareError(f"--strip-run-id is not a regular expression: {exc}") from None
    fa, fb = _files(a), _files(b)
    reports = []
    for name in sorted(fa | fb):
        if name not in fa:
            reports.append(FileReport(name, "missing", problems=["only in B"]))
        elif name not in fb:
            reports.append(FileReport(name, "extra", problems=["only in A"]))
        elif name.endswith(".csv"):
            reports.append(compare_tables(name, a / name, b / name, rtol, atol, cost_patterns, strict_cost,
                                          strip_run_id))
        else:
            reports.append(compare_json(name, a / name, b / name, rtol, atol, ignore_patterns, cost_patterns,
                                        strict_cost))
    return reports


def _fmt_diff(d):
    rel = "mismatch" if d.rel == math.inf and d.ratio == math.inf else f"rel {d.rel:.2e}"
    where = f" at {d.row}" if d.row else ""
    n = f" ({d.count} cells)" if d.count > 1 else ""
    return f"{d.column}{where}: A={d.a} B={d.b} {rel}{n}"


def format_report(reports, rtol, atol, strict_cost=False, show=3):
    """Human-readable lines: one per file, then its problems and worst differences."""
    lines = [f"tolerance |a-b| <= {atol:g} + {rtol:g}|b|; cost columns "
             f"{'count' if strict_cost else 'reported only'}"]
    for r in reports:
        status = "ok  " if r.ok else "FAIL"
        what = {"table": f"{r.rows} rows", "json": f"{r.rows} keys"}.get(r.kind, r.kind)
        worst = [d for d in r.diffs if d.ratio > 1 and not d.cost]
        head = f"{status} {r.name} ({what})"
        if r.ok and r.diffs:
            head += f"; worst {_fmt_diff(r.diffs[0])}"
        elif r.ok:
            head += "; identical" if r.kind in ("table", "json") else ""
        lines.append(head)
        lines += [f"     {p}" for p in r.problems]
        lines += [f"     differs: {_fmt_diff(d)}" for d in worst[:show]]
        if len(worst) > show:
            lines.append(f"     ... {len(worst) - show} more column(s) differ")
        lines += [f"     (not failing) {_fmt_diff(d)}" for d in r.ignored[:show]]
    bad = [r.name for r in reports if not r.ok]
    lines.append(f"{'DIFFER' if bad else 'AGREE'}: {len(reports) - len(bad)} of {len(reports)} files agree"
                 + (f"; failing: {', '.join(bad)}" if bad else ""))
    return lines
