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
from .runs import as_list, load_runs

#: rule name -> the module whose ``TABLE_BUILDERS`` has it. A job imports only that module (and
#: the claims or provenance only for their rules): importing every study's module cost each
#: tabulate job about 0.6 s (scipy.optimize, numba's kernels through the loading-rate
#: prediction, the claims registry). tests/test_analysis.py checks it against the modules.
BUILDER_OF = {
    **dict.fromkeys(("tabulate_runs", "tabulate_modes", "tabulate_zoology", "tabulate_experiment",
                     "tabulate_growth", "tabulate_amplitude", "tabulate_area", "tabulate_lambda",
                     "tabulate_shapes", "tabulate_length", "tabulate_amplitude_equation"), "tables"),
    "verify_solver": "verification",
    "tabulate_mode_statistics": "mode_statistics",
    "tabulate_coarsening": "coarsening",
    "tabulate_loading_rate": "loading_rate", "tabulate_loading_prediction": "loading_rate",
    "tabulate_long_time": "long_time",
    "tabulate_schemes": "mode_schemes",
}
#: the modules of table builders, each with its ``TABLE_BUILDERS``
BUILDER_MODULES = tuple(dict.fromkeys(BUILDER_OF.values()))


def builder(rule: str):
    """The table builder of ``rule``, its module imported now; ``ValueError`` if there is none."""
    import importlib

    if rule not in BUILDER_OF:
        raise ValueError(f"no table builder for rule {rule!r}")
    return importlib.import_module(f".{BUILDER_OF[rule]}", __package__).TABLE_BUILDERS[rule]


def __getattr__(name):
    """``TABLE_BUILDERS``: rule name -> builder over every module (imports them all; for tests and tools)."""
    if name == "TABLE_BUILDERS":
        return {rule: builder(rule) for rule in BUILDER_OF}
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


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
        from .claims import tabulate_claims

        tables = {k: read_table(v) for k, v in inputs.items()}
        result = tabulate_claims(tables, config)
    elif rule == "write_provenance":
        from .provenance import write_provenance

        runs = _load_runs(specs, as_list(inputs["runs"]))
        io.write_text_atomic(outputs["provenance"],
                             write_provenance(runs, config, as_list(inputs["tables"])))
        return
    else:
        runs = _load_runs(specs, as_list(inputs.get("runs", [])))
        bad = [r.rid for r in runs if r.status == io.RunStatus.FAILED]
        if bad:
            print(f"analysis: {len(bad)} failed run(s) kept with status 'failed': {bad}", file=sys.stderr)
        result = builder(rule)(runs, config)
    for key, path in outputs.items():
        value = result[key]
        if isinstance(value, str):
            io.write_text_atomic(path, value)
        else:
            write_table(value, path, exact=key in EXACT_TABLES)
        print(f"analysis: wrote {path}", file=sys.stderr)
