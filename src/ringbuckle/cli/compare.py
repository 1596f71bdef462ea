"""``ringbuckle compare DIR_A DIR_B``: do two result folders agree within tolerance?"""

from __future__ import annotations

import argparse
import math

from ..analysis import compare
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


def _compare(args):
    try:
        reports = compare.compare_dirs(args.dir_a, args.dir_b, rtol=args.rtol, atol=args.atol,
                                       ignore_patterns=args.ignore, cost_patterns=args.cost_columns,
                                       strict_cost=args.strict_cost, strip_run_id=args.strip_run_id)
    except compare.CompareError as exc:
        raise UsageError(str(exc)) from None
    for line in compare.format_report(reports, args.rtol, args.atol, args.strict_cost, show=args.show):
        print(line)
    return 0 if all(r.ok for r in reports) else 1


def register(sub):
    p = sub.add_parser(
        "compare", help="compare two result folders table by table (exit 0 agree, 1 differ, 2 bad input)",
        description="Compare every *.csv (recursively; leading '#' lines skipped) and *.json of two result "
                    "folders. Rows are matched by the identifier columns run/claim/check/source (else "
                    "by method/code/n/N/P/dt/... parameters) plus the sample coordinates t/t_tilde/s, else "
                    "by position; then "
                    "by order within the key. Numeric "
                    "cells agree when |a-b| <= atol + rtol*|b| (NaN equals NaN), others when identical. "
                    "Exit 0 when the folders agree, 1 when not, 2 on bad input.")
    p.add_argument("dir_a", metavar="DIR_A", help="first result folder (A)")
    p.add_argument("dir_b", metavar="DIR_B", help="second result folder (B, the reference of rtol)")
    p.add_argument("--rtol", type=_tolerance, default=compare.DEFAULT_RTOL,
                   help=f"relative tolerance (default {compare.DEFAULT_RTOL:g}: rebuilds on other CPUs "
                        "moved values by <= 1.3e-7 relative)")
    p.add_argument("--atol", type=_tolerance, default=compare.DEFAULT_ATOL,
                   help=f"absolute tolerance (default {compare.DEFAULT_ATOL:g}: round-off next to exact zeros)")
    p.add_argument("--cost-columns", type=_patterns, default=compare.COST_PATTERNS, metavar="PATTERNS",
                   help="comma-separated glob patterns of cost columns/keys, reported but not failing "
                        f"(default {','.join(compare.COST_PATTERNS)})")
    p.add_argument("--strict-cost", action="store_true", help="cost columns count like any other")
    p.add_argument("--ignore", type=_patterns, default=compare.IGNORE_PATTERNS, metavar="PATTERNS",
                   help="comma-separated glob patterns of JSON keys (leaf or dotted path) reported but not "
                        f"failing; replaces the default {','.join(compare.IGNORE_PATTERNS)}")
    p.add_argument("--strip-run-id", default=None, metavar="REGEX",
                   help="remove matches of REGEX from the run ids of both folders before matching rows, "
                        "e.g. '_rtol[^_]*' to compare an adaptive build with a fixed-step one")
    p.add_argument("--show", type=int, default=3, help="differing columns listed per file (default 3)")
    p.set_defaults(handler=_compare)
