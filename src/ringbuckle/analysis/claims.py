"""Claims: every quantitative statement of the paper, measured from the tables.

Each builder takes the tables (DataFrames keyed by table name) and the config
and returns rows of ``claims.csv``; :func:`tabulate_claims` runs them all. A
builder that raises fails the build: a claim that cannot be evaluated is a
defect to fix, not a claim that does not hold.

A row's verdict is a :class:`Verdict` made from measured numbers and a bound
(:func:`at_most`, :func:`within`, :func:`overlaps`, ...), from which
:func:`claim_row` computes ``holds``; a literal ``True`` is refused. Rows that
report a measurement the paper gives no number for carry :func:`measurement`
(``holds`` NA) and are left out of "N of M claims hold".
"""

from __future__ import annotations


import numpy as np
import pandas as pd

from .. import columns
from . import diagnostics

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


def _statuses(df):
    counts = df.drop_duplicates("run")["status"].value_counts()
    return ", ".join(f"{k}: {v}" for k, v in sorted(counts.items()))


def _claims_length(tables, config):
    df = tables["length_error"]
    worst = df["rel_length_error"].max()
    bad = df[df["status"] == "failed"]["run"].unique()
    note = f"{df['run'].nunique()} runs ({_statuses(df)}), every saved step"
    if len(bad):
        note += f"; failed runs: {len(bad)}"
    return [_claim("ring length is conserved: |l - 2pi|/2pi < 1e-12 throughout",
                   "App. A, Fig. 10, eq:elltj", "< 1e-12", f"{worst:.3g}", TOL["length"],
                   all_of(below(worst, TOL["length"]), at_most(len(bad), 0)), "length", note)]


def _claims_growth(tables, config):
    """eq:Sigma against the Richardson extrapolation of the two finest grids.

    The N = 256 value alone carries an O(N^-2) discretisation error; its estimate
    |sigma_N - sigma_R| (Richardson, order 2) is the tolerance, so the row fails
    if the extrapolated rate misses eq:Sigma by more than the grid error itself.
    """
    df = tables["growth_rates"]
    out = []
    for (n, P), g in df.groupby(["n", "P"]):
        g = g[g["status"] != "failed"].sort_values(["N", "dt"], ascending=[False, True])
        best = g.iloc[0]
        coarse = g[(g["N"] < best["N"]) & np.isclose(g["dt"], best["dt"])]
        trend = ", ".join(f"N={int(r.N)}: {r.rel_error:.2e}" for r in g.itertuples())
        if not len(coarse):
            out.append(_claim(f"linear growth rate of mode {int(n)} at P = {P:g}", "eq:Sigma",
                              f"sigma = {best['sigma_theory']:.5g}",
                              f"{best['sigma_measured']:.5g} at N = {int(best['N'])} only (rel. error "
                              f"{best['rel_error']:.1e}): no coarser grid to estimate its discretisation error",
                              "n/a", at_most(np.nan, 0), "discretisation",
                              f"{best['status']}; add a coarser grid to growth"))
            continue
        c = coarse.iloc[0]
        q = (best["N"] / c["N"]) ** 2
        rich = (q * best["sigma_measured"] - c["sigma_measured"]) / (q - 1)
        tol = abs(best["sigma_measured"] - rich) / best["sigma_theory"]
        err = abs(rich - best["sigma_theory"]) / best["sigma_theory"]
        out.append(_claim(f"linear growth rate of mode {int(n)} at P = {P:g}",
                          "eq:Sigma", f"sigma = {best['sigma_theory']:.5g}",
                          f"{rich:.6g} extrapolated from N = {int(c['N'])}, {int(best['N'])} "
                          f"(rel. error {err:.1e})", f"{tol:.2e}", at_most(err, tol), "discretisation",
                          f"dt = {best['dt']:g}, {best['status']}; rel. error by N: {trend}; "
                          "tolerance = estimated discretisation error of the finest grid"))
    return out


def majority(values):
    """(value, count) of a strict majority (more than half) of ``values``, else (None, count)."""
    from collections import Counter

    if not len(values):
        return None, 0
    value, count = Counter(values).most_common(1)[0]
    return (value if 2 * count > len(values) else None), count


def _claims_modes(tables, config):
    df = tables["mode_selection"]
    seen = df.dropna(subset=["n_observed"])
    # "within 1 of n*" and "mode 4 at P = 32" are probabilities: measured over seed ensembles,
    # with intervals, in analysis.claims_statistics (three seeds per pressure cannot decide them)
    out = []
    med = seen.groupby("P").agg(n=("n_observed", "median"), tv=("t_visible", "median"),
                                n_c=("n_c", "first"))
    drops = int((np.diff(med["n"].to_numpy(float)) < 0).sum())
    out.append(_claim("the observed mode number increases with P", "Fig. 3 caption (i)",
                      "median n_obs non-decreasing in P", f"{drops} decreases over {len(med)} pressures",
                      0, all_of(at_most(drops, 0), above(len(med), 1)), "sign", "median over seeds"))
    rises = int((np.diff(med["tv"].to_numpy(float)) >= 0).sum())
    out.append(_claim("the instability develops faster for larger P", "Fig. 3 caption (ii)",
                      "median t_visible decreasing in P", f"{rises} non-decreases over {len(med)} pressures",
                      0, all_of(at_most(rises, 0), above(len(med), 1)), "sign",
                      f"visible = max radial deviation >= {config['mode_selection']['visible_threshold']}"))
    out += _claims_mode_ensembles(tables, config)
    return out


def median_interval(values, level=0.95):
    r"""Median of ``values`` and its distribution-free interval from order statistics.

    The interval is :math:`[x_{(k)}, x_{(m-k+1)}]` with the largest k whose coverage
    :math:`1 - 2 P(B \le k-1)`, B ~ Binomial(m, 1/2), is at least ``level`` (no
    assumption on the distribution: right for integer lobe counts). With too few
    samples for ``level`` (m < 6 at 95 %) it is [min, max] and the returned coverage
    says how much less it is. Returns ``(median, lo, hi, coverage)``.
    """
    from scipy.stats import binom

    x = np.sort(np.asarray(values, float))
    m = x.size
    if m == 0:
        return (float("nan"),) * 3 + (0.0,)
    k = 1
    while k + 1 <= (m + 1) // 2 and 1 - 2 * binom.cdf(k, m, 0.5) >= level:
        k += 1
    return float(np.median(x)), float(x[k - 1]), float(x[m - k]), float(1 - 2 * binom.cdf(k - 1, m, 0.5))


def _ensembles(tables):
    """The main variant's visible runs of mode_statistics.csv, by P: the seed ensembles of Fig. 12."""
    ms = tables.get("mode_statistics")
    if ms is None or not len(ms):
        raise KeyError("no mode_statistics table: the mode-selection claims are judged on its seed ensembles")
    main = ms[(ms["variant"] == "main") & (ms["n_observed"] > 0)]
    return main, int(main.groupby("P")["seed"].nunique().max())


def _claims_mode_ensembles(tables, config):
    """n_c (eq:ModeSelection) and (P/2)^(1/2) against the typical outcome of the seed ensembles.

    The typical outcome at each P is the median lobe count over the ensemble's seeds with
    its distribution-free 95 % interval (:func:`median_interval`); the paper's "an error in
    n of 1" (§III.A) is the tolerance. One rule with the statistics rows: a row holds when
    the interval meets [n - 1, n + 1] at every P (the data do not contradict it), and the
    note says where the interval lies inside (established) and where the point estimate misses.
    """
    from ..theory.linear import LARGE_P, asymptotic_mode, continuous_mode

    main, seeds = _ensembles(tables)
    out = []
    for label, name, source, sel, ref in (
            ("n_c of eq:ModeSelection 'gives a very good account of the numerical results'", "n_c",
             "§III.A (after eq:ModeSelection), Fig. 4", lambda P: True, continuous_mode),
            ("for P >> 1 the observed mode follows n_c ~ (P/2)^(1/2)", "(P/2)^(1/2)",
             "§III.A, Fig. 4 (dashed line), eqn:nDim", lambda P: P > LARGE_P, asymptotic_mode)):
        per = []
        for P, g in main.groupby("P"):
            if not sel(P):
                continue
            med, lo, hi, cov = median_interval(g["n_observed"].astype(float))
            per.append((float(P), med, lo, hi, cov, float(ref(P)), len(g)))
        if not per:
            continue
        tol = TOL["mode_error"]
        verdict = all_of(*(overlaps(lo, hi, r - tol, r + tol) for _, _, lo, hi, _, r, _ in per))
        worst = max(per, key=lambda q: abs(q[1] - q[5]))
        inside = [q for q in per if q[5] - tol <= q[2] and q[3] <= q[5] + tol]
        missed = [q for q in per if abs(q[1] - q[5]) > tol]
        cov = min(q[4] for q in per)
        out.append(_claim(label, source,
                          f"|typical n_obs - {name}| <= 1 at every P"
                          + (f" > {LARGE_P:g}" if name != "n_c" else "")
                          + ": the median's interval meets [" + name + " - 1, " + name + " + 1]",
                          f"worst median {worst[1]:g} [{worst[2]:g}, {worst[3]:g}] vs {worst[5]:.2f} at P = {worst[0]:g}; "
                          f"interval within +-1 at {len(inside)} of {len(per)} P; median off by more than 1 at "
                          + (", ".join(f"{q[0]:g} ({q[1] - q[5]:+.2f})" for q in missed) or "none"),
                          tol, verdict, "ensemble_mode",
                          f"{len(per)} pressures, up to {seeds} seeds each (mode_statistics.csv, main variant, N = "
                          f"{int(main['N'].iloc[0])}); median [order-statistic interval, coverage >= {cov:.3f}] vs "
                          f"{name}: " + ", ".join(f"{q[0]:g}: {q[1]:g} [{q[2]:g}, {q[3]:g}] vs {q[5]:.2f}" for q in per)
                          + (f"; 'P >> 1' read as P > {LARGE_P:g} (theory.linear.LARGE_P, n* >= 5)" if name != "n_c" else "")))
    return out


def _claims_sigma_dim(tables, config):
    """sigma_max ≈ P/2 for large P (eqn:sigmaDim) against the measured growth of the fastest mode.

    ``sigma_n_star_measured`` of mode_selection.csv is the cosh fit of |d_{n*}|, the
    Fourier coefficient of the fastest mode n*(P) of eq:Sigma, in every noise run,
    whichever mode the run ends up showing (:func:`ringbuckle.analysis.tables.tabulate_modes`).
    """
    from ..theory.linear import LARGE_P

    df = tables["mode_selection"]
    if "sigma_n_star_measured" not in df:
        raise KeyError("mode_selection.csv has no sigma_n_star_measured column (rebuild tabulate_modes)")
    g = df[df["P"] > LARGE_P].dropna(subset=["sigma_n_star_measured"])
    claim = "for P >> 1 the fastest growth rate is sigma_max ≈ P/2 (measured growth of the fastest mode n*)"
    if not len(g):
        return [_claim(claim, "eqn:sigmaDim, §III.A", "P/2",
                       f"not measured: no noise run with P > {LARGE_P:g} has a growth fit of mode n*", TOL["well"],
                       at_most(np.nan, TOL["well"]), "sigma_dim")]
    g = g.assign(rel=g["sigma_n_star_measured"] / (g["P"] / 2) - 1,
                 rel_sigma=g["sigma_n_star_measured"] / g["sigma_max"] - 1,
                 rel_th=g["sigma_max"] / (g["P"] / 2) - 1)
    per = g.groupby("P").agg(rel=("rel", "median"), rel_sigma=("rel_sigma", "median"), rel_th=("rel_th", "first"),
                             n_star=("n_star", "first"), seeds=("rel", "size"))
    w = per["rel"].abs().idxmax()
    return [_claim(claim, "eqn:sigmaDim, §III.A",
                   f"|sigma_n*,measured / (P/2) - 1| <= {TOL['well']:g} at every P > {LARGE_P:g} (median over seeds)",
                   f"worst median {per.loc[w, 'rel']:+.3f} at P = {w:g}", TOL["well"],
                   all_of(*(within(v, 0.0, TOL["well"]) for v in per["rel"])), "sigma_dim",
                   f"{len(g)} noise runs (mode_selection.csv), cosh fit of |d_n*| up to the end of the linear regime; "
                   "per P [n*, seeds]: measured/(P/2) - 1 (eq:Sigma's sigma_max/(P/2) - 1, measured/sigma_max - 1): "
                   + ", ".join(f"{P:g} [{int(r.n_star)}, {int(r.seeds)}]: {r.rel:+.3f} ({r.rel_th:+.3f}, {r.rel_sigma:+.3f})"
                               for P, r in per.iterrows())
                   + f"; 'P >> 1' read as P > {LARGE_P:g} (theory.linear.LARGE_P)")]


def _claims_experiment(tables, config):
    e = tables["experiment"].iloc[0]
    out = [_claim("the experiment of Fig. 2 has P ≈ 105", "Fig. 2 caption, eqn:Pdefn", "105",
                  f"{e['P']:.2f}", TOL["experiment_P"], within(e["P"], 105, TOL["experiment_P"]),
                  "experiment_P", "square section, line load gamma; a circular section would give P ≈ 110"),
           _claim("the experiment of Fig. 2 has t* ≈ 0.31 s", "Fig. 2 caption", "0.31 s",
                  f"{e['t_star']:.4f} s", TOL["experiment_t_star"],
                  within(e["t_star"], 0.31, TOL["experiment_t_star"]), "experiment_t_star", "rho = 1000 kg/m^3")]
    out.append(_claim_experiment_mode(tables, e, int(config['experiment']['seed'])))
    return out


def _claim_experiment_mode(tables, e, seed):
    """The P ≈ 105 ring's lobe count, judged on the seed ensemble at P = 105, and how typical Fig. 2's seed is."""
    n_star = int(e["n_star"])
    n_vis = int(e["n_visible"])
    n_obs = n_vis if n_vis > 0 else int(e["n_final"])
    main, _ = _ensembles(tables)
    P0 = float(round(float(e["P"])))
    g = main[np.isclose(main["P"], P0)]
    tol = TOL["mode_error"]
    claim = f"the simulated P ≈ 105 ring buckles into n*(105) = {n_star} lobes (±1): the typical outcome"
    shown = (f"Fig. 2's run (seed {seed}, P = {e['P']:.2f}, {e['status']}): "
             + (f"n = {n_obs} at first visibility t = {e['t_visible']:.3g}" if n_vis > 0
                else f"not visible by t/t* = {e['t_end']:g}, n = {n_obs} at the last frame"))
    if not len(g):
        return _claim(claim, "Fig. 2, Fig. 4", f"n = {n_star} +- 1",
                      f"not measured: no seed ensemble at P = {P0:g} in mode_statistics.csv", tol,
                      at_most(np.nan, tol), "ensemble_mode", shown)
    n = g["n_observed"].astype(int).to_numpy()
    med, lo, hi, cov = median_interval(n)
    k = int((np.abs(n - n_star) <= tol).sum())
    counts = ", ".join(f"{v}: {int((n == v).sum())}" for v in sorted(set(n)))
    typical = (f"; seeds of the ensemble with n <= {n_obs}: {int((n <= n_obs).sum())}/{len(n)}")
    dist = tables.get("mode_statistics_distribution")
    if dist is not None and len(dist):
        d = dist[np.isclose(dist["P"], P0)]
        if len(d):
            p_eq = float(d.loc[d["n"] == n_obs, "predicted_fraction"].sum())
            p_le = float(d.loc[d["n"] <= n_obs, "predicted_fraction"].sum())
            typical += (f"; linear prediction over {int(d['prediction_seeds'].iloc[0])} seeds: P(n = {n_obs}) = "
                        f"{p_eq:.3f}, P(n <= {n_obs}) = {p_le:.3f}")
    return _claim(claim, "Fig. 2, Fig. 4", f"n = {n_star} +- 1: the median's interval meets [{n_star - 1}, {n_star + 1}]",
                  f"median {med:g} [{lo:g}, {hi:g}] over {len(n)} seeds; within +-1 of n*: {k}/{len(n)}", tol,
                  overlaps(lo, hi, n_star - tol, n_star + tol), "ensemble_mode",
                  f"mode_statistics.csv, main variant at P = {P0:g} (N = {int(g['N'].iloc[0])}), order-statistic "
                  f"interval (coverage {cov:.3f}); counts {counts}; {shown}{typical}")


def amplitude_metrics(g):
    """Three errors of alpha_num against alpha_wna up to the first maximum of alpha_wna.

    Returns a dict: ``max`` (max |Δα| / peak), ``rms`` (rms Δα / peak), ``peak_time``
    (|t_peak,num - t_peak,wna| / t_peak,wna, the numerical peak searched up to 1.5
    t_peak,wna) and ``truncated`` (the run ended at or before the predicted peak).
    """
    g = g.sort_values("t")
    t = g["t"].to_numpy(float)
    an, aw = g["alpha_num"].to_numpy(float), g["alpha_wna"].to_numpy(float)
    k = int(np.argmax(aw))
    peak = aw[k]
    kn = int(np.argmax(an[: np.searchsorted(t, 1.5 * t[k], side="right")]))
    d = an[: k + 1] - aw[: k + 1]
    return {"max": float(np.abs(d).max() / peak), "rms": float(np.sqrt(np.mean(d * d)) / peak),
            "peak_time": float(abs(t[kn] - t[k]) / t[k]), "truncated": k == len(g) - 1}


_METRICS = {"max": "max |alpha_num - alpha_wna| / max alpha_wna",
            "rms": "rms (alpha_num - alpha_wna) / max alpha_wna",
            "peak_time": "|t_peak,num - t_peak,wna| / t_peak,wna"}


def _claims_amplitude(tables, config):
    df = tables["amplitude"]
    errs = {}
    for case in config["seeded"]["modes"]:
        n = case["n"]
        for dp in case["delta_pressures"]:
            g = df[(df["n"] == n) & np.isclose(df["dP"], dp)]
            if len(g) == 0:
                continue
            errs.setdefault(n, {})[round(float(dp), 10)] = (amplitude_metrics(g), g["status"].iloc[0])
    out = []
    if 2 in errs:
        per = errs[2]
        worst = max(m["max"] for m, _ in per.values())
        out.append(_claim("the amplitude equation captures alpha(t) of mode 2 quantitatively",
                          "Fig. 7a, §III.C", f"{_METRICS['max']} up to the first peak <= 0.1, every dP",
                          f"{worst:.3f}", TOL["well"], at_most(worst, TOL["well"]), "well",
                          "; ".join(f"dP={dp:g}: {m['max']:.3f}"
                                    f"{' (run ended before the peak)' if m['truncated'] else ''} [{st}]"
                                    for dp, (m, st) in per.items())))
    if 2 in errs and 3 in errs:
        common = sorted(set(errs[2]) & set(errs[3]))
        for key, words in _METRICS.items():
            if not common:
                out.append(_claim(f"the amplitude equation is only qualitative for mode 3: worse than for "
                                  f"mode 2 by {key.replace('_', ' ')} error", "Fig. 7b, §III.C",
                                  f"{words}: n = 3 > n = 2 at every common dP",
                                  "not comparable: no dP run for both modes", 0, at_least(0, 1), "sign"))
                continue
            worse = [errs[3][dp][0][key] > errs[2][dp][0][key] for dp in common]
            e3 = max(errs[3][dp][0][key] for dp in common)
            e2 = max(errs[2][dp][0][key] for dp in common)
            out.append(_claim(f"the amplitude equation is only qualitative for mode 3: worse than for "
                              f"mode 2 by {key.replace('_', ' ')} error",
                              "Fig. 7b, §III.C", f"{words}: n = 3 > n = 2 at every common dP",
                              f"worse at {sum(worse)} of {len(common)} dP (worst {e3:.3f} vs {e2:.3f})", 0,
                              at_least(sum(worse), len(common)), "sign",
                              "per dP (n=3 vs n=2): " + ", ".join(
                                  f"{dp:g}: {errs[3][dp][0][key]:.3f} vs {errs[2][dp][0][key]:.3f}"
                                  for dp in common)))
    return out


def _area_cases(config):
    return [(c["n"], c["shape_pressure"]) for c in config["seeded"]["modes"]]


def area_error_fit(g, lo, hi):
    """Fit the signed area-law error e(alpha) = dA/A_num - (n^2-1) alpha^2 / 2 on lo <= alpha <= hi.

    Returns ``(c2, slope, raw_slope, samples)``: c2 of the least-squares fit
    e = c2 alpha^2 + c4 alpha^4 + c6 alpha^6 (the continuum law is exact at
    O(alpha^2), so c2 is discretisation error), the log-log slope of
    |e - c2 alpha^2|, and the raw log-log slope of |e|.
    """
    f = g[(g["alpha"] >= lo) & (g["alpha"] <= hi)]
    a = f["alpha"].to_numpy(float)
    e = (f["dA_over_A_num"] - f["dA_over_A_wna"]).to_numpy(float)
    if a.size < 4:
        return float("nan"), float("nan"), float("nan"), int(a.size)
    coef = np.linalg.lstsq(np.column_stack([a**2, a**4, a**6]), e, rcond=None)[0]
    r = np.abs(e - coef[0] * a**2)
    keep = r > 0
    slope = float(np.polyfit(np.log(a[keep]), np.log(r[keep]), 1)[0])
    nz = np.abs(e) > 0
    raw = float(np.polyfit(np.log(a[nz]), np.log(np.abs(e[nz])), 1)[0])
    return float(coef[0]), slope, raw, int(a.size)


def wna_area_truncation(n, alpha, nodes=4096):
    """Relative O(alpha^4) remainder of the area law for the second-order shape eq:yst itself.

    ``((1 - A/pi) - k2 alpha^2) / (k2 alpha^2)`` with ``k2 = (n^2-1)/2`` and A the
    area of :func:`ringbuckle.theory.wna.shape` (shoelace on ``nodes`` points,
    whose polygon error ~(2 pi/nodes)^2 is below 1e-5 of it): the size of what the
    second-order theory leaves out, the scale at which numerics and law can agree.
    """
    from ..theory import wna
    s = np.linspace(0.0, 2 * np.pi, nodes, endpoint=False)
    x, y = wna.shape(s, alpha, n)
    k2 = (n * n - 1) / 2.0
    # compare with the polygon of the same nodes at alpha = 0, so the N-gon error cancels
    A0 = diagnostics.area(np.sin(s), -np.cos(s))
    return float(((1 - diagnostics.area(x, y) / A0) - k2 * alpha**2) / (k2 * alpha**2))


def area_error_exponent(g, lo, hi, exponents=np.arange(2.5, 7.0 + 1e-9, 0.01)):
    r"""Exponent p of the leading alpha-dependent error of the area law, profiled by least squares.

    The relative error of the law, :math:`r = e/\alpha^2` with :math:`e = \Delta A/A(0)_{\rm num}
    - (n^2-1)\alpha^2/2`, is fitted as :math:`r = c_2 + c_p\alpha^{p-2}` on ``lo <= alpha <= hi``
    for every p of ``exponents`` (c2: the grid's error of the law's coefficient, constant in
    alpha); the p of least residual is returned. A pure :math:`\alpha^3` or :math:`\alpha^5`
    error gives 3 or 5, an :math:`\alpha^4` one 4 (plus a small upward bias from an
    :math:`\alpha^6` tail). Unlike a log-log slope of :math:`e - c_2\alpha^2` after a
    :math:`\alpha^2, \alpha^4, \alpha^6` fit (:func:`area_error_fit`), whose even basis absorbs
    odd errors, this can tell the orders apart. Returns ``(p, rms)`` with ``rms`` the
    residual by p for the nested models of the note: a dict ``{"2": .., "2,3": .., "2,4": ..,
    "2,5": .., "2,4,6": ..}`` (rms of r about the least-squares fit with those powers of alpha).
    """
    f = g[(g["alpha"] >= lo) & (g["alpha"] <= hi)]
    a = f["alpha"].to_numpy(float)
    r = ((f["dA_over_A_num"] - f["dA_over_A_wna"]).to_numpy(float)) / a**2
    if a.size < 4:
        return float("nan"), {}

    def rss(powers):
        basis = np.column_stack([a ** (q - 2) for q in powers])
        res = r - basis @ np.linalg.lstsq(basis, r, rcond=None)[0]
        return float(np.sqrt(np.mean(res * res)))

    best = min(exponents, key=lambda q: rss((2, q)))
    nested = {",".join(str(q) for q in m): rss(m) for m in ((2,), (2, 3), (2, 4), (2, 5), (2, 4, 6))}
    return float(best), nested


def area_order_row(g, lo, hi, checks, n, P, nodes, status):
    """The row "the error of the area law is O(alpha^4)" from the growing phase ``g`` of a run.

    Holds when the profiled exponent (:func:`area_error_exponent`) is 4 to the half-integer
    (3 and 5 excluded) and the alpha^2 part of the error (the grid's) falls as N^-2 on every
    coarser grid of ``checks`` (``(N, c2_N, ratio, expected, ok)`` tuples).
    """
    k2 = (n * n - 1) / 2.0
    c2, slope, raw, m = area_error_fit(g, lo, hi)
    p, nested = area_error_exponent(g, lo, hi)
    n_ok = sum(int(c[-1]) for c in checks)
    note = (f"{status}; {m} samples with {lo:g} <= alpha <= {hi:g}; relative error e/alpha^2 fitted as "
            f"c2 + c alpha^(p-2) for 2.5 <= p <= 7: best p = {p:.2f}; rms residual of nested fits (powers of "
            "alpha): " + ", ".join(f"{{{k}}}: {v:.2e}" for k, v in nested.items())
            + f"; c2 = {c2:.3g} at N = {nodes} ({c2 / k2:.2e} of the law's coefficient); slope of "
            f"|e - c2 alpha^2| after an alpha^2, alpha^4, alpha^6 fit {slope:.2f} (cannot tell alpha^3 or alpha^5 "
            f"from alpha^4), raw slope of |e| {raw:.2f}")
    note += "".join(f"; c2 at N = {N}: {c:.3g}, ratio {r:.2f} (N^-2 predicts {x:.2f}: {'ok' if k else 'NOT'})"
                    for N, c, r, x, k in checks) if checks else "; no coarser run to show c2 -> 0 as N^-2"
    return _claim(f"the error of the area law is O(alpha^4) (n = {n}, P = {P:g}; A(0) = area of the discrete "
                  "N-gon of perimeter 2 pi (the paper writes pi))", "Fig. 8c ('most likely alpha^4')",
                  "exponent 4 of the leading alpha-dependent error (profiled fit; 3 and 5 excluded); its alpha^2 "
                  "part falls as N^-2", f"p = {p:.2f}", TOL["half_integer"],
                  all_of(within(p, 4, TOL["half_integer"]), above(len(checks), 0), at_least(n_ok, len(checks))),
                  "half_integer", note)


def _claim_area_growth(tables, n, P, nodes, status_seeded):
    """Fig. 8b's exp(2 sigma t) on the small-seed growth runs (growth_rates.csv's area fit).

    The tolerance is what the comparison cannot resolve: the growth rate's grid error at this
    N (its Richardson estimate from the two grids, plus the extrapolation's own residual
    against eq:Sigma, both from the alpha fits of growth_rates.csv: no area enters it), the
    cosh fit's bias on the amplitude equation's alpha(t) from the same alpha0 over the same
    window (eq:ampEq, nonlinearity), and the area law's O(alpha^2) remainder at the window's
    largest alpha (:func:`wna_area_truncation`).
    """
    from ..theory import wna

    claim = f"area change grows as exp(2 sigma t) at early times (n = {n}, P = {P:g})"
    gr = tables["growth_rates"]
    if "area_rate_measured" not in gr:
        raise KeyError("growth_rates.csv has no area_rate_measured column (rebuild tabulate_growth)")
    gr = gr[(gr["n"] == n) & np.isclose(gr["P"], P) & (gr["status"] != "failed")].sort_values(
        ["N", "dt"], ascending=[False, True])
    if not len(gr):
        return _claim(claim, "Fig. 8b, §IV", "2 sigma of eq:Sigma", "not measured: no growth run at this (n, P)",
                      "n/a", at_most(np.nan, 0), "area_growth", status_seeded)
    best = gr.iloc[0]
    sig = float(best["sigma_theory"])
    rate = float(best["area_rate_measured"])
    rel = abs(rate / (2 * sig) - 1)
    coarse = gr[(gr["N"] < best["N"]) & np.isclose(gr["dt"], best["dt"])]
    if len(coarse):
        c = coarse.iloc[0]
        q = (best["N"] / c["N"]) ** 2
        rich = (q * best["sigma_measured"] - c["sigma_measured"]) / (q - 1)
        grid = abs(best["sigma_measured"] - rich) / sig + abs(rich - sig) / sig
    else:
        grid = float("nan")
    a0, amax = float(best["alpha0"]), float(best["area_alpha_max"])
    t_end = float(np.arccosh(amax / a0)) / sig
    tt = np.linspace(0.0, t_end, 200)
    bias = abs(diagnostics.growth_rate_fit(tt, wna.amplitude(tt, n, P, a0)) / sig - 1)
    trunc = abs(wna_area_truncation(n, amax))
    tol = grid + bias + trunc
    return _claim(claim, "Fig. 8b, §IV", f"2 sigma = {2 * sig:.4g} (eq:Sigma)",
                  f"{rate:.5g} (rel. {rel:.2e})", f"{tol:.2g}", at_most(rel, tol), "area_growth",
                  f"growth run {best['run']} ({best['status']}, N = {int(best['N'])}, alpha0 = {a0:g}): cosh fit of "
                  f"(dA/A(0))^(1/2) over {int(best['area_samples'])} samples with alpha <= {amax:g}; tolerance = grid "
                  f"error of sigma at this N {grid:.2e} (Richardson from N = "
                  + (f"{int(coarse.iloc[0]['N'])}" if len(coarse) else "-")
                  + f", {int(best['N'])}, alpha fits) + fit bias on eq:ampEq's alpha(t) {bias:.1e} + area-law "
                  f"remainder at alpha = {amax:g} {trunc:.1e}; the same fit of alpha itself: rel. "
                  f"{float(best['rel_error']):.2e}")


def _growing(g):
    """Rows up to the first maximum of alpha (the growing phase)."""
    g = g.sort_values("t")
    return g.iloc[: int(np.argmax(g["alpha"].to_numpy())) + 1]


def _claims_area(tables, config):
    from ..theory import printed
    all_n = tables["area"]
    n_main = int(config["resolution"]["nodes"])
    df = all_n[all_n["N"] == n_main]
    out = []
    early = TOL["alpha_early"]
    amax = config["seeded"]["area_alpha_max"]
    lo = 2 * config["seeded"]["alpha0"]
    a0_def = "A(0) = area of the discrete N-gon of perimeter 2 pi (the paper writes pi)"
    for n, P in _area_cases(config):
        g = df[(df["n"] == n) & np.isclose(df["P"], P)]
        if not len(g):
            continue
        status = g["status"].iloc[0]
        g = _growing(g)
        k2 = (n * n - 1) / 2.0
        c2 = area_error_fit(g, lo, amax)[0]
        coarse = all_n[(all_n["n"] == n) & np.isclose(all_n["P"], P) & (all_n["N"] != n_main)]
        checks = []
        for N in sorted(set(coarse["N"])):
            c2_N = area_error_fit(_growing(coarse[coarse["N"] == N]), lo, amax)[0]
            expected = (n_main / N) ** 2
            ratio = c2_N / c2 if c2 != 0 else float("inf")
            lo_r, hi_r = TOL["area_c2_ratio"]
            checks.append((N, c2_N, ratio, expected, lo_r * expected <= ratio <= hi_r * expected))
        # first order: no O(alpha) area change; the measured dA/A rises as alpha^2
        e = g[(g["alpha"] >= lo) & (g["alpha"] <= early) & (g["dA_over_A_num"] > 0)]
        sl1 = float(np.polyfit(np.log(e["alpha"]), np.log(e["dA_over_A_num"]), 1)[0])
        out.append(_claim(f"the area is constant at first order: dA/A(0) rises as alpha^2, not alpha "
                          f"(n = {n}, P = {P:g}; {a0_def})", "§III.B (A = pi + O(eps^2))",
                          f"log-log slope 2 of dA/A(0) vs alpha for {lo:g} <= alpha <= {early}",
                          f"{sl1:.3f}", TOL["half_integer"], within(sl1, 2, TOL["half_integer"]),
                          "half_integer", f"{status}; {len(e)} samples"))
        # the naive O(eps^2) area of the linear solution grows; the numerics shrink
        naive = float(printed.naive_area_change(early, n))
        n_lo = int((g["alpha"] >= lo).sum())
        n_shrink = int((g.loc[g["alpha"] >= lo, "dA_over_A_num"] > 0).sum())
        shrink = n_shrink == n_lo
        out.append(_claim(f"the naive O(eps^2) area of the linear solution predicts growth, "
                          f"contradicted by the simulation (n = {n}, P = {P:g}; {a0_def})",
                          "§III.B, §IV", "naive (A - pi)/pi = +alpha^2/2 > 0; simulated A(t) < A(0)",
                          f"naive {naive:+.2e} at alpha = {early}; simulated dA/A(0) = "
                          f"{float(np.interp(early, g['alpha'], g['dA_over_A_num'])):+.2e} (decrease) "
                          f"{'at every' if shrink else 'NOT at every'} sample with alpha >= {lo:g}",
                          0, all_of(above(naive, 0), above(n_lo, 0), at_least(n_shrink, n_lo)), "sign",
                          f"{status}; naive: 1/2 int (1 + alpha sin ns)^2 ds (ringbuckle.theory.printed)"))
        # the law itself at early times, against the theory's own truncation + discretisation
        w = g[g["alpha"] <= early]
        rel = float(((w["dA_over_A_num"] - w["dA_over_A_wna"]).abs() / w["dA_over_A_wna"]).max())
        trunc = abs(wna_area_truncation(n, early))
        disc = max((abs(c) * (N / n_main) ** 2 / k2 for N, c, *_ in checks), default=float("nan"))
        tol = trunc + disc
        out.append(_claim(f"area change follows (n^2-1) alpha^2 / 2 at early times (n = {n}, P = {P:g}; "
                          f"{a0_def})", "eqn:DeltaAPredMSA, Fig. 8a",
                          f"max relative deviation for alpha <= {early}", f"{rel:.3g}", f"{tol:.2g}",
                          at_most(rel, tol), "area_law",
                          f"{status}; tolerance = O(alpha^4) remainder of eq:yst's area {trunc:.2g} "
                          f"+ discretisation c2/k2 predicted from N = "
                          + ", ".join(str(c[0]) for c in checks) + f" as N^-2: {disc:.2g}"))
        out.append(area_order_row(g, lo, amax, checks, n=n, P=P, nodes=n_main, status=status))
        out.append(_claim_area_growth(tables, n, P, n_main, status))
        # u2 uniform: the mean radius shrinks at second order, as eq:U2 predicts
        if "mean_radius" not in g:
            raise KeyError("area.csv has no mean_radius column (rebuild tabulate_area)")
        r = g[(g["alpha"] >= lo) & (g["alpha"] <= amax)]
        dr = (r["mean_radius"] - g["mean_radius"].iloc[0]).to_numpy(float)
        a = r["alpha"].to_numpy(float)
        a_init = float(g["alpha"].iloc[0])
        k_r = np.linalg.lstsq(np.column_stack([a**2 - a_init**2, a**4 - a_init**4]), dr, rcond=None)[0][0]
        k_wna = float(printed.mean_radius_change(1.0, n))
        e = r[r["alpha"] <= early]
        de = -(e["mean_radius"] - g["mean_radius"].iloc[0]).to_numpy(float)
        # the change from t = 0 is k2 (alpha^2 - alpha0^2): against (alpha^2 - alpha0^2)^(1/2) a
        # second-order shrinkage has slope exactly 2 (a first-order one would have 1)
        xa = np.sqrt(np.maximum(e["alpha"].to_numpy(float) ** 2 - a_init**2, 0.0))
        keep = (de > 0) & (xa > 0)
        sl = float(np.polyfit(np.log(xa[keep]), np.log(de[keep]), 1)[0]) if keep.sum() >= 3 else float("nan")
        out.append(_claim(f"the ring shrinks radially at second order: mean radius - 1 = "
                          f"-alpha^2 ((n^2-1)^2 - 1)/(4n^2) from the uniform u2 (n = {n}, P = {P:g})",
                          "§III.C after eq:U2 ('u2 is uniform'), eq:U2",
                          f"coefficient {k_wna:.4g} (eq:U2, eq:yst)",
                          f"{k_r:.4g} (rel. {abs(k_r / k_wna - 1):.2e}); log-log slope {sl:.2f} against "
                          f"(alpha^2 - alpha0^2)^(1/2) for {lo:g} <= alpha <= {early}", TOL["well"],
                          all_of(within(k_r / k_wna, 1, TOL["well"]), within(sl, 2, TOL["half_integer"])), "well",
                          f"{status}; fit of <r>(t) - <r>(0) = k2 (alpha^2 - alpha0^2) + k4 (alpha^4 - alpha0^4) "
                          f"over {lo:g} <= alpha <= {amax:g}; slope read to the half-integer"))
    return out


def _n_peaks(values):
    """Number of local maxima of a periodic signal with prominence >= 2 % of its range."""
    v = np.asarray(values, float)
    return int(diagnostics.periodic_peaks(v, 0.02 * np.ptp(v)).size)


def _asymmetry(v, lam0):
    """Up-down asymmetry (max + min)/(max - min) of lambda - lambda_0 (0 for sin ns)."""
    d = np.asarray(v, float) - lam0
    return float((d.max() + d.min()) / (d.max() - d.min()))


def _claims_lambda(tables, config):
    df = tables["lam"]
    if not len(df):
        return []
    n = int(df["n"].iloc[0])
    P = float(df["P"].iloc[0])
    status = df["status"].iloc[0]
    lam0 = -P - 1
    every = {float(t): float(np.linalg.norm(g["lam_num"] - g["lam_wna"]) / np.linalg.norm(g["lam_wna"] - lam0))
             for t, g in df.groupby("t")}
    times = sorted(every)
    listing = ", ".join(f"t={t:g}: {v:.3f}" for t, v in every.items())
    worst = max(every.values())
    out = [_claim(f"lambda(s,t) agrees well with the weakly nonlinear prediction over Fig. 9's times "
                  f"(P = {P:g})", "Fig. 9 caption ('agree well'), §III.D",
                  f"relative L2 error of lambda - lambda_0 <= 0.1 at every plotted instant "
                  f"({times[0]:g} <= t <= {times[-1]:g})", f"{worst:.3f}", TOL["well"], at_most(worst, TOL["well"]),
                  "well", f"{status}; {listing}"),
           _claim(f"the agreement of lambda is best at early times (P = {P:g})",
                  "§III.D ('very good, particularly at early times')",
                  f"error at the first plotted instant t = {times[0]:g} <= 0.1 and the smallest",
                  f"{every[times[0]]:.3f} (smallest: {min(every.values()):.3f})", TOL["well"],
                  all_of(at_most(every[times[0]], TOL["well"]), at_most(every[times[0]], min(every.values()))), "well",
                  "'early' read as the first instant of Fig. 9 (t = 1/2), fixed by the paper's sampling")]
    asym = {float(t): _asymmetry(g["lam_num"], lam0) for t, g in df.groupby("t")}
    asym_w = {float(t): _asymmetry(g["lam_wna"], lam0) for t, g in df.groupby("t")}
    t_last = times[-1]
    out.append(_claim(f"lambda is not up-down symmetric at t = O(1) (P = {P:g}, n = {n})",
                      "Fig. 9 caption, §III.D", "|max + min| / (max - min) of lambda - lambda_0 >= 0.1 "
                      f"at the last plotted instant t = {t_last:g}", f"{asym[t_last]:+.3f}", TOL["well"],
                      at_least(abs(asym[t_last]), TOL["well"]), "well",
                      "numerics " + ", ".join(f"t={t:g}: {v:+.3f}" for t, v in asym.items())))
    n_same = sum(int(np.sign(asym[t]) == np.sign(asym_w[t])) for t in times)
    same = n_same == len(times)
    dmax = max(abs(asym[t] - asym_w[t]) for t in times)
    out.append(_claim(f"the weakly nonlinear lambda predicts the up-down asymmetry (P = {P:g}, n = {n})",
                      "Fig. 9 caption ('predicted well by the weakly nonlinear analysis'), eq:U2",
                      "same sign at every instant; |asym_num - asym_wna| <= 0.1",
                      f"same sign: {'yes' if same else 'no'}; max difference {dmax:.3f}", TOL["well"],
                      all_of(at_least(n_same, len(times)), at_most(dmax, TOL["well"])), "well",
                      "WNA " + ", ".join(f"t={t:g}: {v:+.3f}" for t, v in asym_w.items())))
    counts = {float(t): _n_peaks(g.sort_values("s")["lam_num"]) for t, g in df.groupby("t")}
    counts_w = {float(t): _n_peaks(g.sort_values("s")["lam_wna"]) for t, g in df.groupby("t")}
    most = max(counts.values())
    listing = ("numerics " + ", ".join(f"t={t:g}: {c}" for t, c in counts.items())
               + "; WNA " + ", ".join(f"t={t:g}: {c}" for t, c in counts_w.items()))
    out.append(_claim(f"the crests of lambda split at t = O(1) (P = {P:g}, n = {n})", "Fig. 9, §III.D",
                      f"more than n = {n} maxima (up to 2n = {2 * n})", f"{most} maxima",
                      0, above(most, n), "sign", listing))
    split = [t for t in times if counts[t] > n]
    split_w = [t for t in times if counts_w[t] > n]
    step = float(np.min(np.diff(times))) if len(times) > 1 else float("nan")
    gap = abs(split[0] - split_w[0]) if split and split_w else float("nan")  # nan: never split, fails
    out.append(_claim(f"the weakly nonlinear lambda predicts the crest splitting (P = {P:g}, n = {n})",
                      "Fig. 9 caption, §III.D (lambda_2 ~ n^4 alpha^2 competes with lambda_1 ~ n^2 alpha)",
                      "WNA crests split within one plotted interval of the simulation's",
                      f"first split: numerics t = {split[0] if split else 'never'}, "
                      f"WNA t = {split_w[0] if split_w else 'never'}", f"{step:g}", at_most(gap, step + 1e-9),
                      "interval", listing))
    return out


def _claims_shapes(tables, config):
    """Fig. 6 "very favourable": max |r_num - r_wna| / max |r_wna - 1| at every plotted instant."""
    df = tables["shapes_wna"]
    out = []
    for (n, P), g in df.groupby(["n", "P"]):
        per = {}
        for t, h in g.groupby("t"):
            a = h[h["source"] == "numerics"].sort_values("s")
            b = h[h["source"] == "wna"].sort_values("s")
            ra = np.hypot(a["x"], a["y"]).to_numpy()
            rb = np.hypot(b["x"], b["y"]).to_numpy()
            per[float(t)] = float(np.max(np.abs(ra - rb)) / np.max(np.abs(rb - 1)))
        worst = max(per, key=per.get)
        out.append(_claim(f"the weakly nonlinear shapes compare 'very favourably' with the simulation "
                          f"(n = {int(n)}, P = {P:g})", "Fig. 6, §III.D ('Shape')",
                          "max_s |r_num - r_wna| / max_s |r_wna - 1| <= 0.1 at every plotted instant",
                          f"{per[worst]:.3f} at t = {worst:g}", TOL["well"], at_most(per[worst], TOL["well"]), "well",
                          f"{g['status'].iloc[0]}; " + ", ".join(f"t={t:g}: {v:.3f}" for t, v in per.items())))
    return out


def _claims_closed_form(tables, config):
    """The PRINTED eqn:EllipticIntegrals (complex, as printed) against the real dn form."""
    from ..theory import printed
    df = tables["amplitude_equation"]
    out = []
    worst_t, worst_im, worst_T = 0.0, 0.0, 0.0
    notes = []
    for mu, g in df.groupby("mu_tilde"):
        if not 0 < mu < 0.5:
            continue
        T = float(g["period"].iloc[0])
        h = g[(g["t_tilde"] > 0) & (g["t_tilde"] < 0.45 * T)]  # growing branch, clear of the turning point
        tp = printed.printed_time(h["alpha_closed"].to_numpy(float), mu)
        err = float(np.max(np.abs(tp.real - h["t_tilde"].to_numpy(float))))
        im = float(np.max(np.abs(tp.imag)))
        Tp = complex(printed.printed_period(mu))
        eT = abs(Tp.real - T) / T
        worst_t, worst_im, worst_T = max(worst_t, err), max(worst_im, im), max(worst_T, eT, abs(Tp.imag) / T)
        notes.append(f"mu={mu:g}: |dt| {err:.1e}, |Im| {im:.1e}, period {Tp.real:.6g} vs {T:.6g}")
    worst = max(worst_t, worst_im, worst_T)
    out.append(_claim("the printed closed form eqn:EllipticIntegrals, evaluated as printed (complex "
                      "arcsin, complex (mu-1)^(-1/2), F at complex amplitude), is the real solution of "
                      "eq:ampEq2, and so is the printed period", "eqn:EllipticIntegrals, Fig. 5",
                      "printed t(alpha) = t of the real dn form; printed period = 2K(m)/(1-mu)^(1/2)",
                      f"max |t_printed - t| {worst_t:.1e}, max |Im t_printed| {worst_im:.1e}, "
                      f"period rel. {worst_T:.1e}", TOL["closed_form"], at_most(worst, TOL["closed_form"]),
                      "closed_form", "; ".join(notes) + "; F by our Carlson R_F on the cut's inner side "
                      "(ringbuckle.theory.printed); alpha from ringbuckle.theory.wna.amplitude_rescaled"))
    rel = float(((df["alpha_closed"] - df["alpha_numeric"]).abs() / df["alpha_numeric"].abs()).max())
    out.append(_claim("the real (dn) closed form solves eq:ampEq2", "eq:ampEq2, Fig. 5",
                      "max relative difference from a DOP853 solve (rtol 1e-12) over a period",
                      f"{rel:.2e}", TOL["closed_form"], at_most(rel, TOL["closed_form"]), "closed_form",
                      "an independent integration of eq:ampEq2"))
    return out


def _departure_times(df, level):
    """Per mu_tilde, the first t_tilde with |alpha/cosh - 1| >= level (nan if never)."""
    out = {}
    for mu, g in df.groupby("mu_tilde"):
        g = g.sort_values("t_tilde")
        r = np.abs(g["alpha_closed"] / g["alpha_linear"] - 1).to_numpy()
        k = np.nonzero(r >= level)[0]
        out[float(mu)] = float(g["t_tilde"].iloc[k[0]]) if k.size else float("nan")
    return out


def _claims_fig5(tables, config):
    df = tables["amplitude_equation"]
    dep = _departure_times(df, TOL["departure"])
    mus = sorted(dep)
    times = [dep[m] for m in mus]
    rises = sum(int(b >= a) for a, b in zip(times, times[1:]))
    listing = ", ".join(f"mu={m:g}: t={dep[m]:.3f} (-1/2 log mu = {-0.5 * np.log(m):.3f})" for m in mus)
    out = [_claim("larger mu_tilde departs from the linear cosh earlier", "Fig. 5 caption",
                  "the time of a 1 % departure from cosh decreases with mu_tilde",
                  " > ".join(f"{t:.3f}" for t in times), 0, all_of(at_most(rises, 0), above(len(mus), 1)),
                  "sign", listing)]
    x = -0.5 * np.log(np.array(mus))
    slope = float(np.polyfit(x, times, 1)[0]) if len(mus) > 1 else float("nan")
    n_below = sum(int(dep[m] < np.arccosh(m ** -0.5)) for m in mus)
    before = n_below == len(mus)
    out.append(_claim("the nonlinearity is negligible while t_tilde << -1/2 log mu_tilde", "§III.C (after "
                      "eqn:EllipticIntegrals)", "1 % departure before t = cosh^-1(mu^-1/2) and shifting "
                      "as -1/2 log mu (slope 1)", f"slope {slope:.3f}; before the bound: {'yes' if before else 'no'}",
                      TOL["slope_scaling"], all_of(at_least(n_below, len(mus)), within(slope, 1, TOL["slope_scaling"])),
                      "slope_scaling",
                      listing))
    return out


def _claims_merge(tables, config):
    """Crests merge in the P = 256 run of Fig. 3: the lobe count falls after its maximum."""
    df = tables["shapes_zoology"]
    g = df[np.isclose(df["P"], 256.0)]
    if not len(g):
        return [_claim("in the P = 256 run crests merge: lobes progressively disappear", "§III.D, Fig. 3 "
                       "(P = 256 panel)", "lobe count falls after its maximum",
                       "not reached: no P = 256 run in this build", 0, at_least(0, 1), "sign")]
    counts = {}
    # from first visibility on: before it the profiles are noise, whose wiggles are no crests
    tv = float(g["t_visible"].iloc[0])
    for t, h in g[g["t"] >= tv].groupby("t") if np.isfinite(tv) else ():
        h = h.sort_values("s")
        # crests as drawn in Fig. 3 (the dominant Fourier mode misreads folded shapes)
        counts[float(t)] = diagnostics.crest_count(h["x"].to_numpy(), h["y"].to_numpy())
    ts = sorted(counts)
    if not ts:
        return [_claim("in the P = 256 run crests merge: lobes progressively disappear", "§III.D, Fig. 3 "
                       "(P = 256 panel)", "lobe count falls after its maximum",
                       "not reached: the P = 256 run never became visible", 0, at_least(0, 1), "sign")]
    peak = max(counts.values())
    t_peak = next(t for t in ts if counts[t] == peak)
    later = [counts[t] for t in ts if t > t_peak]
    merged = bool(later) and min(later) < peak
    status = g["status"].iloc[0]
    end = (f"run ends at t = {g['t_last'].iloc[0]:g} ({status}"
           + (f" at t = {g['contact_time'].iloc[0]:g})" if status == "contact" else ")"))
    measured = (f"lobes {peak} -> {min(later)}" if merged
                else f"not reached: lobes never fall below their maximum {peak}; {end}")
    return [_claim("in the P = 256 run crests merge: lobes progressively disappear", "§III.D, Fig. 3 "
                   "(P = 256 panel), §IV", "lobe count falls after its maximum", measured, 0,
                   below(min(later) if later else np.nan, peak), "sign",
                   f"{end}; lobe count per profile: " + ", ".join(f"t={t:.3g}: {counts[t]}" for t in ts))]


def _verification_row(df, prefix):
    hit = df[df["check"].astype(str).str.startswith(prefix)]
    if not len(hit):
        raise KeyError(f"verification.csv has no check starting with {prefix!r}")
    return hit.iloc[0]


def _claims_verification(tables, config):
    """Hoppe's frequencies and BDF2's second order, from verification.csv."""
    import re
    df = tables["verification"]
    r = _verification_row(df, "frequency, n = 2, P = 0")
    th, w = float(r["expected"]), float(r["measured"])
    # the same table's growth-rate check of mode 2 at the same N measures the grid's error
    n_ver = int(re.search(r"N = (\d+)", r["check"]).group(1))
    g = _verification_row(df, "growth rate, n = 2")
    tol = float(re.search(rf"{n_ver}: ([0-9.eE+-]+)", g["detail"]).group(1))
    rel = abs(w / th - 1)
    out = [_claim("an unloaded ring oscillates at Hoppe's frequency n(n^2-1)/(n^2+1)^(1/2) (n = 2)",
                  "§III.A (eq:Sigma at P = 0; Hoppe 1871)", f"{th:.5g}", f"{w:.5g} (rel. {rel:.1e})",
                  f"{tol:.2g}", at_most(rel, tol), "verification", f"{r['check']}; {r['detail']}")]
    r = _verification_row(df, "time order of BDF2")
    order = float(r["measured"])
    out.append(_claim("the time stepping is second order (BDF2)", "App. A (second-order BDF)", "2",
                      f"{order:.2f}", TOL["half_integer"], within(order, 2, TOL["half_integer"]),
                      "half_integer", f"{r['check']}; {r['detail']}"))
    return out


CLAIM_BUILDERS = (_claims_length, _claims_growth, _claims_verification, _claims_modes, _claims_sigma_dim,
                  _claims_experiment, _claims_closed_form, _claims_fig5, _claims_shapes, _claims_amplitude,
                  _claims_area, _claims_lambda, _claims_merge)


def claim_builders() -> tuple:
    """Every claim builder: the paper's (:data:`CLAIM_BUILDERS`) and those of the study modules."""
    from . import claims_statistics     # mode selection as statistics, coarsening
    from . import loading_rate          # the loading-rate study
    from . import long_time             # the long-time study (both time schemes)

    return (tuple(CLAIM_BUILDERS) + claims_statistics.CLAIM_BUILDERS + loading_rate.CLAIM_BUILDERS
            + long_time.CLAIM_BUILDERS)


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
