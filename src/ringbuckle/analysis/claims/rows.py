"""The row format of ``claims.csv`` and its verdicts: what every claim builder, of every study, writes.

A row's verdict is a :class:`Verdict` made from measured numbers and a bound
(:func:`at_most`, :func:`within`, :func:`overlaps`, ...), from which
:func:`claim_row` computes ``holds``; a literal ``True`` is refused. Rows that
report a measurement the paper gives no number for carry :func:`measurement`
(``holds`` NA) and are left out of "N of M claims hold". The tolerances of the
paper's rows (:data:`TOL`) and why each is what it is (:data:`WHY`) are fixed
here, once. This module imports nothing of the studies.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

#: One reading of the paper's qualitative words, used by every row that needs it: "agrees well",
#: "quantitatively", "very favourably", "≈" mean within 10 % (of the quantity's own scale, stated
#: per row). A convention fixed once, before any measurement, so that no row picks its own.
WELL = 0.10

#: Tolerances are fixed here, each with where it comes from (the paper's words, a measured
#: numerical error, or a stated convention), never tuned to pass.
TOL = {
    "length": 1e-12,          # App. A: "remains less than 1e-12 throughout"
    "mode_error": 1,          # §III.A: "for large n ... an error in n of 1"
    "experiment_P": 0.5,      # Fig. 2 caption: "P ≈ 105", a number printed to the integer
    "experiment_t_star": 0.005,  # Fig. 2 caption: "t* ≈ 0.31 s", printed to 2 decimals
    "well": WELL,             # the reading of "agrees well", "quantitatively", "≈" (above)
    "alpha_early": 0.05,      # Fig. 8: "early times" read as alpha <= 0.05, alpha^2 <= 1/400 of order 1
    "half_integer": 0.5,      # a power law's exponent read to the half-integer: 2 vs 1 or 3, 4 vs 3 or 5
    "slope_scaling": 0.25,    # "t ≪ -1/2 log mu": onset slope 1 in -1/2 log mu; mu^-1/4, mu^-1 give 0.5, 2
    "area_c2_ratio": (0.625, 1.5),  # c2(N_coarse)/c2(N) within these factors of (N/N_coarse)^2 (2.5-6 for 2x)
    "closed_form": 1e-8,      # the printed and the real closed forms are the same function: agree to
                              # rounding amplified by the elliptic integrals near the peak (measured 1e-12)
    "departure": 0.01,        # Fig. 5: "departs from cosh" read as a 1 % relative departure
}

#: why each tolerance is what it is (the ``why_tolerance`` column)
WHY = {
    "length": "the paper's own bound (App. A: 'remains less than 1e-12 throughout')",
    "mode_error": "the paper's words (§III.A: 'an error in n of 1' for large n)",
    "experiment_P": "the printed precision of 'P ≈ 105' (to the integer)",
    "experiment_t_star": "the printed precision of 't* ≈ 0.31 s' (to 2 decimals)",
    "well": "convention: 'agrees well', 'quantitatively', 'very favourably' and '≈' all read as "
            "within 10 % (WELL, fixed once for every row)",
    "half_integer": "convention: an exponent read to the half-integer, so that the neighbouring "
                    "integer powers are excluded",
    "slope_scaling": "convention: a scaling with -1/2 log mu read as slope 1 +- 0.25 (mu^-1/4 and "
                     "mu^-1 would give 0.5 and 2)",
    "closed_form": "measured rounding: both forms are evaluated in double precision; the elliptic "
                   "integrals amplify rounding near the turning point (1e-12 measured), 1e-8 leaves "
                   "four digits of margin and still fails any formula error",
    "sign": "a sign or an ordering: no tolerance",
    "discretisation": "measured numerical error: the O(N^-2) discretisation error estimated from the "
                      "two grids (Richardson), see the note",
    "area_law": "theory truncation + measured discretisation: the second-order shape's own O(alpha^4) "
                "remainder at alpha = 0.05 (area of eq:yst by quadrature) plus the discretisation "
                "error c2 predicted from the coarser grid as N^-2",
    "area_c2": "measured: c2 must fall as N^-2 (factor 4 per doubling), read within 0.625-1.5 of it",
    "area_growth": "measured numerical error: the growth rate's grid error at this N (Richardson, from the "
                   "alpha fits of the two grids) plus what the linear law neglects over the window alpha <= 0.005 "
                   "(the cosh fit's bias on eq:ampEq's alpha(t), the area law's O(alpha^2) remainder)",
    "interval": "the sampling of Fig. 9 (instants dt = 1/4 apart): one interval",
    "ensemble_mode": "the paper's words (§III.A: 'an error in n of 1'), applied to the typical outcome: the "
                     "median over the seed ensemble with its distribution-free 95 % interval (order statistics); "
                     "the row holds when that interval meets +-1 (the data do not contradict it)",
    "sigma_dim": "convention: '≈' read as within 10 % (WELL); what eqn:sigmaDim itself neglects at these P "
                 "(eq:Sigma's sigma_max/(P/2) - 1, -1/P to leading order: -2.1 % at P = 80) and the measured "
                 "rate's own error against eq:Sigma (grid O((n ds)^2) and fit) are both given per P in the note",
    "verification": "measured numerical error: the discretisation error of mode 2's growth rate at the "
                    "same N (verification.csv), the grid error the frequency shares",
}

# ------------------------------------------------------------------------- verdicts
class Verdict:
    """A claim's verdict, computed from measured numbers and a bound: never a literal.

    Made only by the constructors below (:func:`at_most`, :func:`at_least`, :func:`below`,
    :func:`above`, :func:`within`, :func:`between`, :func:`overlaps`, :func:`all_of`,
    :func:`measurement`); :attr:`holds` is computed from the operands, so a claim builder
    cannot hand :func:`claim_row` a ``True`` it did not measure. Operands must be real
    numbers (a bool is refused: it is a verdict in disguise); a NaN operand (a
    measurement that could not be made) gives ``holds = False``. A :func:`measurement`
    has no verdict (``pd.NA``) and is left out of "N of M claims hold".
    """

    __slots__ = ("op", "args")

    def __init__(self, op, *args, _key=None):
        if _key is not _KEY:
            raise TypeError("a Verdict is made by claims.at_most/at_least/within/... from numbers, "
                            "not constructed directly")
        self.op, self.args = op, args

    @property
    def holds(self):
        """True/False from the operands; ``pd.NA`` for a measurement."""
        op, a = self.op, self.args
        if op == "measurement":
            return pd.NA
        if op == "all":
            vs = [v.holds for v in a]
            return bool(all(v is True for v in vs))
        x = a[0]
        if not np.isfinite(x) or any(not np.isfinite(b) for b in a[1:] if not np.isinf(b)):
            return False
        return bool({"<=": lambda: x <= a[1], ">=": lambda: x >= a[1], "<": lambda: x < a[1],
                     ">": lambda: x > a[1], "within": lambda: abs(x - a[1]) <= a[2],
                     "between": lambda: a[1] <= x <= a[2],
                     "overlaps": lambda: a[0] <= a[3] and a[2] <= a[1]}[op]())

    def __repr__(self):
        return f"Verdict({self.op}, {self.args!r}) -> {self.holds}"


_KEY = object()


def _number(x, what="operand"):
    """A real number (numpy scalars included), never a bool: a bool is a verdict, not a measurement."""
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, (int, float, np.integer, np.floating)):
        raise TypeError(f"a verdict's {what} must be a measured number, got {type(x).__name__} {x!r}")
    return float(x)


def at_most(value, bound):
    """Holds when ``value <= bound``."""
    return Verdict("<=", _number(value), _number(bound, "bound"), _key=_KEY)


def at_least(value, bound):
    """Holds when ``value >= bound``."""
    return Verdict(">=", _number(value), _number(bound, "bound"), _key=_KEY)


def below(value, bound):
    """Holds when ``value < bound``."""
    return Verdict("<", _number(value), _number(bound, "bound"), _key=_KEY)


def above(value, bound):
    """Holds when ``value > bound``."""
    return Verdict(">", _number(value), _number(bound, "bound"), _key=_KEY)


def within(value, target, tolerance):
    """Holds when ``|value - target| <= tolerance``."""
    return Verdict("within", _number(value), _number(target, "target"), _number(tolerance, "tolerance"),
                   _key=_KEY)


def between(value, lo, hi):
    """Holds when ``lo <= value <= hi``."""
    return Verdict("between", _number(value), _number(lo, "bound"), _number(hi, "bound"), _key=_KEY)


def overlaps(lo, hi, a, b):
    """Holds when the measured interval [lo, hi] meets [a, b] (the data do not contradict [a, b])."""
    return Verdict("overlaps", _number(lo), _number(hi), _number(a, "bound"), _number(b, "bound"), _key=_KEY)


def all_of(*verdicts):
    """Holds when every verdict holds (none given: does not hold)."""
    if not verdicts or not all(isinstance(v, Verdict) for v in verdicts):
        raise TypeError("all_of takes one or more Verdicts")
    return Verdict("all", *verdicts, _key=_KEY)


def measurement():
    """No verdict: the row reports a measured value the paper gives no number for."""
    return Verdict("measurement", _key=_KEY)


def _claim(claim, source, expected, measured, tolerance, verdict, why, note=""):
    """One row of claims.csv; ``why`` is a key of :data:`WHY` (a misspelt key is an error)."""
    if why not in WHY:
        raise KeyError(f"no tolerance reason {why!r} in claims.WHY (keys: {', '.join(sorted(WHY))})")
    return claim_row(claim, source, expected, measured, tolerance, verdict, WHY[why], note)


def claim_row(claim, source, expected, measured, tolerance, verdict, why_tolerance, note=""):
    """One row of claims.csv (the one layout every claim builder, of every study, writes).

    ``verdict`` is a :class:`Verdict` (from :func:`at_most`, :func:`within`, ...): ``holds``
    is computed from it, never passed; a bool or anything else is a TypeError.
    """
    if not isinstance(verdict, Verdict):
        raise TypeError(f"claim {claim!r}: the verdict must be a claims.Verdict computed from measured "
                        f"numbers (at_most, within, ...), got {type(verdict).__name__} {verdict!r}")
    if not str(why_tolerance).strip():
        raise ValueError(f"claim {claim!r}: empty why_tolerance")
    return {"claim": claim, "source": source, "expected": expected, "measured": measured,
            "tolerance": tolerance, "holds": verdict.holds, "why_tolerance": why_tolerance, "note": note}
