"""The analysis rules' entry point: compute a rule's tables and write them.

``workflow/scripts/tabulate.py`` calls :func:`run_rule` with the rule's name;
``tabulate_claims`` reads tables, ``write_provenance`` reads runs and tables,
every other rule is a builder of :data:`~ringbuckle.analysis.tables.TABLE_BUILDERS`.
"""

from __future__ import annotations

import io as io_
import os
import sys
from pathlib import Path

import pandas as pd

from .. import io
from .claims import tabulate_claims
from .provenance import write_provenance
from .runs import as_list, load_runs
from .tables import TABLE_BUILDERS as _PAPER_TABLES
from .coarsening import TABLE_BUILDERS as _COARSENING_TABLES
from .loading_rate import TABLE_BUILDERS as _LOADING_RATE_TABLES
from .long_time import TABLE_BUILDERS as _LONG_TIME_TABLES
from .mode_statistics import TABLE_BUILDERS as _STATISTICS_TABLES
from .mode_schemes import TABLE_BUILDERS as _SCHEME_TABLES
from .verification import TABLE_BUILDERS as _VERIFICATION_TABLES

#: rule name -> table builder, over every module of builders (one line per study module)
TABLE_BUILDERS = {**_PAPER_TABLES,
                  **_VERIFICATION_TABLES,
                  **_STATISTICS_TABLES,
                  **_COARSENING_TABLES,
                  **_LOADING_RATE_TABLES,
                  **_LONG_TIME_TABLES,
                  **_SCHEME_TABLES}

FLOAT_FORMAT = "%.10g"
#: tables written with every digit (claims are measured from them at that precision)
EXACT_TABLES = ("amplitude_equation",)


def write_table(df: pd.DataFrame, path, exact: bool = False) -> None:
    """Write a tidy table atomically (fixed float format, so reruns are bit-identical)."""
    io.write_text_atomic(path, df.to_csv(index=False, float_format="%.17g" if exact else FLOAT_FORMAT,
                                         lineterminator="\n"))


def read_table(path) -> pd.DataFrame:
    """A table of ``results/``, skipping leading ``#`` lines (the commit stamp of verification.csv)."""
    return pd.read_csv(io_.StringIO(io.table_text(path)))


def _load_runs(specs, paths):
    """:func:`load_runs`; a corrupt run file is moved aside (so the next build recomputes it) and named.

    Without this, a damaged run file fails every table rule that reads it,
    build after build, with nothing saying which file to delete. Moved (to
    ``.NAME.corrupt.npz`` beside it), not deleted: it can still be looked at.
    """
    try:
        return load_runs(specs, paths)
    except io.RunFileError as exc:
        path = exc.path
        if path is None or not Path(path).is_file():
            raise
        aside = Path(path).with_name(f".{Path(path).stem}.corrupt.npz")
        os.replace(path, aside)
        raise io.RunFileError(f"{exc} [moved it aside to {aside}; run snakemake again to recompute it]") from None


def run_rule(rule, inputs, outputs, specs, config):
    """Entry point of ``workflow/scripts/tabulate.py``: compute and write a rule's outputs."""
    print(f"analysis: {rule} ({len(specs)} runs)", file=sys.stderr)
    if rule == "tabulate_claims":
        tables = {k: read_table(v) for k, v in inputs.items()}
        result = tabulate_claims(tables, config)
    elif rule == "write_provenance":
        runs = _load_runs(specs, as_list(inputs["runs"]))
        io.write_text_atomic(outputs["provenance"],
                             write_provenance(runs, config, as_list(inputs["tables"])))
        return
    else:
        runs = _load_runs(specs, as_list(inputs.get("runs", [])))
        bad = [r.rid for r in runs if r.status == io.RunStatus.FAILED]
        if bad:
            print(f"analysis: {len(bad)} failed run(s) kept with status 'failed': {bad}", file=sys.stderr)
        if rule not in TABLE_BUILDERS:
            raise ValueError(f"no table builder for rule {rule!r}")
        result = TABLE_BUILDERS[rule](runs, config)
    for key, path in outputs.items():
        value = result[key]
        if isinstance(value, str):
            io.write_text_atomic(path, value)
        else:
            write_table(value, path, exact=key in EXACT_TABLES)
        print(f"analysis: wrote {path}", file=sys.stderr)
