"""The registry of claim builders, and ``claims.csv`` / ``claims.md`` built from it.

Each builder takes the tables (DataFrames keyed by table name) and the config
and returns rows of ``claims.csv`` (:func:`~ringbuckle.analysis.claims.rows.claim_row`);
:func:`tabulate_claims` runs them all. A builder that raises fails the build: a
claim that cannot be evaluated is a defect to fix, not a claim that does not hold.

Every module of builders has a ``CLAIM_BUILDERS`` tuple, its rows in order, and is
listed once below, as the table builders' modules are in
:data:`ringbuckle.analysis.rules.TABLE_BUILDERS`: a new study's claims are one
module plus one line here. No builder module imports this one.
"""

from __future__ import annotations

import pandas as pd

from ... import columns
from . import area, geometric, lam, loading_rate, long_time, merge, modes, solver, statistics, weakly_nonlinear

#: the modules of the paper's claims, in the order of their rows in claims.csv
PAPER_MODULES = (solver,             # the length constraint, eq:Sigma, Hoppe's frequency, BDF2's order
                 modes,              # the selected mode, eqn:sigmaDim, the experiment of Fig. 2
                 weakly_nonlinear,   # the closed form (Fig. 5), the shapes (Fig. 6), alpha(t) (Fig. 7)
                 area,               # the area law (Fig. 8)
                 lam,                # lambda (Fig. 9)
                 merge)              # the crests of the P = 256 run (Fig. 3)
#: the modules of the studies beyond the paper, after the paper's rows
STUDY_MODULES = (statistics,         # mode selection as statistics, coarsening
                 loading_rate,       # the loading-rate study
                 long_time,          # the long-time study (both time schemes)
                 geometric)          # RATTLE's orbit against eq:ampEq and BDF2's (integrate/rattle.py)

#: the paper's claim builders
CLAIM_BUILDERS = tuple(build for m in PAPER_MODULES for build in m.CLAIM_BUILDERS)


def claim_builders() -> tuple:
    """Every claim builder: the paper's (:data:`CLAIM_BUILDERS`) and those of the study modules."""
    return CLAIM_BUILDERS + tuple(build for m in STUDY_MODULES for build in m.CLAIM_BUILDERS)


def tabulate_claims(tables, config):
    """claims.csv: every quantitative claim of the paper, measured, with its tolerance and why."""
    rows = []
    for build in claim_builders():
        rows += build(tables, config)
    df = pd.DataFrame(rows)
    return {"claims": df, "claims_md": claims_markdown(df)}


def claims_markdown(df) -> str:
    """The claims table as Markdown, for the README."""
    lines = ["| claim | source | expected | measured | tolerance | why the tolerance | holds | note |",
             "|---|---|---|---|---|---|---|---|"]
    for r in df.itertuples():
        # numbers to the digits declared for their column (ringbuckle/columns.yaml)
        tolerance = columns.format_value("claims.csv", "tolerance", r.tolerance)
        cells = [r.claim, r.source, r.expected, r.measured, tolerance, r.why_tolerance,
                 "n/a (measurement)" if pd.isna(r.holds) else "yes" if r.holds else "**no**", r.note]
        lines.append("| " + " | ".join(str(c).replace("|", "/") for c in cells) + " |")
    judged = df[df["holds"].notna()]
    held = int((judged["holds"] == True).sum())  # noqa: E712  (object column: True, False, NA)
    lines.append("")
    lines.append(f"{held} of {len(judged)} claims hold" + (f" ({len(df) - len(judged)} measurements without a "
                 "verdict not counted)." if len(judged) < len(df) else "."))
    return "\n".join(lines) + "\n"
