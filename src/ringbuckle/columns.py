"""The column metadata of the result tables (``columns.yaml`` beside this module).

One machine-readable declaration per column of every table the pipeline writes: its kind,
how it responds to the runs' tolerance, how many digits it can be trusted to, and whether
its runs are chaotic by design. Read by ``ringbuckle compare`` (how each column is judged),
by the human-facing tables (:func:`format_value`: no more digits than the column deserves)
and by the tests (every column of every table declared).

A YAML file rather than a Python registry: it carries a comment per entry, any tool (or a
reader of the docs) can read it without importing the package, and ``ringbuckle compare
--columns FILE`` can judge two old builds with the metadata of their own version. This
module is a leaf: it imports nothing of the package.

Run ``python -m ringbuckle.columns DIR`` to check that every column of every declared table
in ``DIR`` is declared, and nothing else (exit 1 and a list otherwise).
"""

from __future__ import annotations

import csv
import math
import sys
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import yaml

PATH = Path(__file__).with_name("columns.yaml")
KINDS = ("key", "count", "category", "verdict", "float", "text")
NUMERIC_KINDS = ("count", "float")
_FIELDS = {"kind", "tol", "factor", "atol", "digits", "cost", "report_only", "chaotic", "why"}


@dataclass(frozen=True)
class Column:
    """The declaration of one column of one table."""

    table: str
    name: str
    kind: str
    tol: object = "exact"        # "exact", "run" or a relative tolerance (float)
    factor: float = 1.0          # multiplies the run's rtol (tol == "run")
    atol: float | None = None    # absolute floor; None: the file's default
    digits: int | None = None    # significant digits trusted; None: an exact input
    cost: bool = False
    chaotic: bool = False
    why: str = ""
    report_only: bool = False    # restates a judged column in words: reported, never failing

    def describe(self, fixed_rtol) -> str:
        """The tolerance in words, for the compare summary."""
        if self.kind != "float" or self.tol == "exact":
            return "exact"
        if self.tol == "run":
            f = f"{self.factor:g} x " if self.factor != 1 else ""
            return f"{f}rtol of the run (fixed step: {self.factor * fixed_rtol:g})"
        return f"rtol {self.tol:g}"


class Metadata:
    """The parsed ``columns.yaml``: :meth:`get` a column, :meth:`tables` declared."""

    def __init__(self, data: dict, source: str = "columns.yaml"):
        if not isinstance(data, dict) or not isinstance(data.get("tables"), dict):
            raise ValueError(f"{source}: no 'tables' mapping")
        self.source = source
        self.fixed_step_rtol = float(data.get("fixed_step_rtol", 1e-6))
        self.atol = float(data.get("atol", 1e-12))
        common = data.get("common") or {}
        self._tables: dict[str, dict[str, Column]] = {}
        self.chaotic_tables = set()
        self.opt_in_tables = set()   # built by a named target only (snakemake geometric): may be absent
        for table, body in data["tables"].items():
            if not isinstance(body, dict) or not isinstance(body.get("columns"), dict):
                raise ValueError(f"{source}: table {table} has no 'columns' mapping")
            chaotic = bool(body.get("chaotic", False))
            if chaotic:
                self.chaotic_tables.add(table)
            if body.get("opt_in", False):
                self.opt_in_tables.add(table)
            cols = {}
            for name, spec in body["columns"].items():
                if spec is None:
                    if name not in common:
                        raise ValueError(f"{source}: {table}:{name} is '~' but not in common")
                    spec = common[name]
                cols[name] = self._column(table, name, spec, chaotic)
            self._tables[table] = cols

    def _column(self, table, name, spec, chaotic) -> Column:
        where = f"{self.source}: {table}:{name}"
        if not isinstance(spec, dict) or spec.get("kind") not in KINDS:
            raise ValueError(f"{where}: needs a kind among {', '.join(KINDS)}")
        unknown = set(spec) - _FIELDS
        if unknown:
            raise ValueError(f"{where}: unknown field(s) {', '.join(sorted(unknown))}")
        tol = spec.get("tol", "exact")
        if spec["kind"] == "float":
            if "tol" not in spec:
                raise ValueError(f"{where}: a float column needs tol (exact, run or a number)")
            if not (tol in ("exact", "run") or (isinstance(tol, float) and tol > 0)):
                raise ValueError(f"{where}: tol must be exact, run or a positive number, not {tol!r}")
        elif "tol" in spec:
            raise ValueError(f"{where}: only float columns have a tol ({spec['kind']} is exact)")
        digits = spec.get("digits")
        if digits is not None and not (isinstance(digits, int) and 1 <= digits <= 17):
            raise ValueError(f"{where}: digits must be an integer 1..17 or ~")
        return Column(table, name, spec["kind"], tol, float(spec.get("factor", 1.0)),
                      None if spec.get("atol") is None else float(spec["atol"]), digits,
                      bool(spec.get("cost", False)), bool(spec.get("chaotic", chaotic)),
                      str(spec.get("why", "")), bool(spec.get("report_only", False)))

    def tables(self) -> tuple:
        return tuple(self._tables)

    def columns(self, table: str) -> dict:
        """The declared columns of a table ({} if the table is not declared)."""
        return self._tables.get(table, {})

    def get(self, table: str, column: str) -> Column | None:
        return self.columns(table).get(column)

    def undeclared(self, table: str, header) -> tuple[list, list]:
        """(columns of ``header`` not declared, declared columns not in ``header``)."""
        cols = self.columns(table)
        return [c for c in header if c not in cols], [c for c in cols if c not in header]


def load(path=None) -> Metadata:
    """The metadata in ``path`` (default: the package's ``columns.yaml``)."""
    p = Path(path) if path is not None else PATH
    try:
        data = yaml.safe_load(p.read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise ValueError(f"cannot read column metadata {p}: {exc}".splitlines()[0]) from None
    return Metadata(data, p.name)


@lru_cache(maxsize=1)
def default() -> Metadata:
    """The package's metadata, parsed once."""
    return load()


def round_sig(value: float, digits: int) -> str:
    """``value`` to ``digits`` significant digits, in the shorter of fixed and exponent form."""
    if not math.isfinite(value) or value == 0:
        return f"{value:g}"
    return f"{value:.{digits}g}"


def format_value(table: str, column: str, value, meta: Metadata | None = None) -> str:
    """A cell for a human-facing table: a number rounded to the column's declared digits.

    Text that is not a bare number, and columns without declared digits, are returned as
    they are (``str(value)``); the CSVs themselves keep full precision.
    """
    spec = (meta or default()).get(table, column)
    if spec is None or spec.digits is None or isinstance(value, bool):
        return str(value)
    try:
        number = float(value)
    except (TypeError, ValueError):
        return str(value)
    if isinstance(value, str) and value.strip().lower() in ("nan", "inf", "-inf", ""):
        return value
    if isinstance(value, float) and math.isnan(value):
        return str(value)
    if isinstance(value, str) and significant_digits(value) <= spec.digits:
        return value  # already printed to no more digits than it deserves: kept as written
    return round_sig(number, spec.digits)


def significant_digits(text: str) -> int:
    """Significant digits of a number as written (``"1.12e-03"``: 3, ``"0.00064"``: 2, ``"120"``: 2, trailing zeros of an integer not counted)."""
    mantissa = text.strip().lstrip("+-").lower().split("e")[0]
    digits = mantissa.replace(".", "").lstrip("0")
    if "." not in mantissa:
        digits = digits.rstrip("0") or digits
    return max(len(digits), 1)


def display_frame(table: str, df, meta: Metadata | None = None):
    """A copy of a pandas DataFrame of ``table`` with every cell a display string, numbers
    rounded to their column's declared digits (:func:`format_value`); empty cells stay empty."""
    meta = meta or default()
    out = df.astype(object).copy()
    for col in out.columns:
        out[col] = [("" if _missing(v) else format_value(table, col, v, meta)) for v in out[col]]
    return out


def _missing(value) -> bool:
    return value is None or (isinstance(value, float) and math.isnan(value)) or str(value) in ("<NA>", "nan")


def _header(path: Path) -> list:
    with open(path, newline="") as fh:
        for row in csv.reader(fh):
            if row and not row[0].startswith("#"):
                return row
    return []


def check_folder(folder, meta: Metadata | None = None) -> list:
    """Problems (one line each) of the declared tables in ``folder``: undeclared or stale columns."""
    meta = meta or default()
    problems = []
    for table in meta.tables():
        path = Path(folder) / table
        if not path.is_file():
            if table not in meta.opt_in_tables:
                problems.append(f"{table}: declared, not in {folder}")
            continue
        extra, stale = meta.undeclared(table, _header(path))
        if extra:
            problems.append(f"{table}: column(s) not declared in columns.yaml: {', '.join(extra)}")
        if stale:
            problems.append(f"{table}: declared column(s) not in the table: {', '.join(stale)}")
    for path in sorted(Path(folder).glob("*.csv")):
        if path.name not in meta.tables():
            problems.append(f"{path.name}: table not declared in columns.yaml")
    return problems


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1 or not Path(argv[0]).is_dir():
        print("usage: python -m ringbuckle.columns RESULTS_DIR", file=sys.stderr)
        return 2
    problems = check_folder(argv[0])
    for p in problems:
        print(p)
    if not problems:
        print(f"{argv[0]}: every column of {len(default().tables())} tables declared")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
