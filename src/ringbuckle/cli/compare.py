"""``ringbuckle compare DIR_A DIR_B``: do two result folders agree, column by column?"""

from __future__ import annotations

import argparse
import math

from .. import columns
from ..tools import compare
from . import UsageError


def _tolerance(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f"must be finite and >= 0: {text!r}")
    return value


def _patterns(text):
    return tuple(p.strip() for p in text.split(",") if p.strip())


def _show(text):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0: {text!r}")
    return value


def _compare(args):
    if args.exact and (args.rtol is not None or args.atol is not None):
        raise UsageError("--exact is zero tolerance: give it without --rtol/--atol")
    try:
        meta = columns.load(args.columns) if args.columns else columns.default()
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    settings = compare.Settings(rtol=args.rtol, atol=args.atol, exact=args.exact, strict_cost=args.strict_cost,
                                cost_patterns=args.cost_columns, ignore_patterns=args.ignore,
                                strip_run_id=args.strip_run_id, meta=meta)
    try:
        reports = compare.compare_dirs(args.dir_a, args.dir_b, settings)
    except compare.CompareError as exc:
        raise UsageError(str(exc)) from None
    for line in compare.format_report(reports, settings, show=args.show):
        print(line)
    return 0 if all(r.ok for r in reports) else 1


def register(sub):
    p = sub.add_parser(
        "compare", help="compare two result folders table by table (exit 0 agree, 1 differ, 2 bad input)",
        description="Compare every *.csv (recursively; leading '#' lines skipped) and *.json of two result "
                    "folders. Each column of the pipeline's tables is judged as declared in "
                    "ringbuckle/columns.yaml: keys, lobe counts, statuses and verdicts exactly, a float "
                    "column exactly, at a fixed rtol, or at the rtol of its row's run (from B's "
                    "provenance.json; fixed-step runs at 1e-6). Rows are matched by run/claim/check/source "
                    "(else by the table's declared keys, or the method/code/n/N/P/dt/... parameters) plus "
                    "the sample coordinates t/t_tilde/s. Exit 0 when the folders agree, 1 when not, 2 on bad input (also: no "
                    "table in common).")
    p.add_argument("dir_a", metavar="DIR_A", help="first result folder (A)")
    p.add_argument("dir_b", metavar="DIR_B", help="second result folder (B, the reference)")
    p.add_argument("--exact", action="store_true",
                   help="zero tolerance: every table cell and JSON number bit-identical, cost columns included")
    p.add_argument("--rtol", type=_tolerance, default=None,
                   help="one relative tolerance for every float column instead of the declared ones "
                        f"(undeclared tables: default {compare.DEFAULT_RTOL:g})")
    p.add_argument("--atol", type=_tolerance, default=None,
                   help=f"one absolute tolerance instead of the declared ones (default {compare.DEFAULT_ATOL:g})")
    p.add_argument("--columns", default=None, metavar="YAML",
                   help="column metadata to judge by (default: the package's ringbuckle/columns.yaml)")
    p.add_argument("--cost-columns", type=_patterns, default=compare.COST_PATTERNS, metavar="PATTERNS",
                   help="comma-separated glob patterns of cost columns of undeclared tables and JSON keys, "
                        f"reported but not failing (default {','.join(compare.COST_PATTERNS)})")
    p.add_argument("--strict-cost", action="store_true", help="cost columns count like any other")
    p.add_argument("--ignore", type=_patterns, default=compare.IGNORE_PATTERNS, metavar="PATTERNS",
                   help="comma-separated glob patterns of JSON keys (leaf or dotted path) reported but not "
                        f"failing; replaces the default {','.join(compare.IGNORE_PATTERNS)}")
    p.add_argument("--strip-run-id", default=None, metavar="REGEX",
                   help="remove matches of REGEX from the run ids of both folders before matching rows, "
                        "e.g. '_rtol[^_]*' to compare an adaptive build with a fixed-step one")
    p.add_argument("--show", type=_show, default=1, help="differing columns listed per file (default 1)")
    p.set_defaults(handler=_compare)
