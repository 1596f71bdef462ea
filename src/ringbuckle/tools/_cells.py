"""Reading and matching the cells of two tables (the mechanics of :mod:`ringbuckle.tools.compare`)."""

from __future__ import annotations

import csv
import fnmatch
import io as _io
import math

import numpy as np

from ..files import table_text

ID_COLUMNS = ("run", "claim", "check", "source")
COORD_COLUMNS = ("t", "t_tilde", "s")
# exact inputs, never computed values: a key that differs in its 10th digit would turn a
# within-tolerance difference into a missing plus an extra row
PARAM_COLUMNS = ("method", "code", "n", "N", "P", "dP", "dt", "nodes", "mode", "seed", "mu_tilde")
KEY_DIGITS = 9  # sample coordinates are keyed (and, outside --exact, judged) to 9 digits


class CompareError(ValueError):
    """Bad input (not a folder, unreadable table, nothing in common): exit status 2."""


def _matches(name, patterns):
    leaf = name.rsplit(".", 1)[-1]
    return any(fnmatch.fnmatchcase(name, p) or fnmatch.fnmatchcase(leaf, p) for p in patterns)


def read_table(path):
    """(header, rows) of a CSV, skipping leading ``#`` lines (:func:`ringbuckle.files.table_text`)."""
    try:
        text = table_text(path)
    except (OSError, UnicodeDecodeError) as exc:
        raise CompareError(f"cannot read {path}: {exc}") from None
    try:
        rows = list(csv.reader(_io.StringIO(text)))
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


def key_columns(header):
    """The columns rows are matched on: identifiers (else parameters), plus sample coordinates."""
    ids = [c for c in ID_COLUMNS if c in header] or [c for c in PARAM_COLUMNS if c in header]
    return ids + [c for c in COORD_COLUMNS if c in header]


def _norm_key(value, digits):
    if digits is None:  # an identifier: the string itself
        return value
    try:  # 17 digits: the value itself, shown in its shortest form
        if digits >= 17:
            text = repr(float(value))
            return text[:-2] if text.endswith(".0") else text
        return format(float(value), f".{digits}g")
    except ValueError:
        return value


def _row_keys(header, rows, key_cols):
    idx = [header.index(c) for c in key_cols]
    # sample coordinates (t, s) are keyed to 9 significant digits: the same sample, not the same bits
    digits = [KEY_DIGITS if c in COORD_COLUMNS else None if c in ID_COLUMNS else 17 for c in key_cols]
    seen, keys = {}, []
    for r in rows:
        base = tuple(_norm_key(r[i], g) for i, g in zip(idx, digits))
        k = seen.get(base, 0)
        seen[base] = k + 1
        keys.append(base + (k,))
    return keys


def _label(key_cols, key):
    parts = [f"{c}={v}" for c, v in zip(key_cols, key[:-1])]
    if not parts:
        return f"row {key[-1] + 1}"
    return ", ".join(parts + ([f"#{key[-1]}"] if key[-1] else []))  # #k: the k-th row of the same key


def _close(a, b, rtol, atol):
    """Elementwise |a-b| / (atol + rtol|b|) (0 where equal, NaN == NaN, equal infinities equal).

    ``rtol`` may be an array (one tolerance per row). With zero tolerance any difference is inf.
    """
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
