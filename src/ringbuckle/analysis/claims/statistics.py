r"""Claims of the statistics study: mode selection restated as statistics, and the coarsening.

Registered in :func:`ringbuckle.analysis.claims.claim_builders`. Each row
names its source in the paper, the numeric reading of the phrase, and a
tolerance with its reason (:data:`TOL`). Proportions carry a 95 % Wilson
interval (:func:`ringbuckle.analysis.mode_statistics.wilson`), a mean a
Student-t interval (with the percentile bootstrap in the note). One rule for
every row: a claim *holds* when its 95 % interval is compatible with the
numeric reading (for "fraction >= x": the upper end reaches x; for "|bias| <
b": the interval meets [-b, b]), i.e. the data do not contradict it at 95 %;
the note says whether the interval also *establishes* it (lies entirely on
the reading's side).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ...model.initial import LOWPASS_KMAX
from ...theory.linear import LARGE_P
from ..mode_statistics import bootstrap_interval, t_interval, wilson

#: Tolerances fixed with their reasons, never tuned to pass.
TOL = {
    # §III.A "for large n ... an error in n of 1": read as |n_obs - n*| <= 1 in at least 95 %
    # of runs at P > 32 (a statement about typical runs, not every one of hundreds)
    "within_1": 0.95,
    # Fig. 4 "the numerics follow n*" at low P (n* <= 4 for P <= 32): n* in a majority of runs
    "exact_low": 0.5,
    # the linear prediction of a seed is "right" if it agrees with the solver in at least 75 %
    # of runs (the predictor's first check: 15 of 18 for the first three seeds)
    "agreement": 0.75,
    # "an error in n of 1" does not say which way: no bias means |mean(n_obs - n*)| < 0.5
    # (half a mode, the resolution of an integer count) and the interval contains 0 or stays inside
    "bias": 0.5,
    # the N-sensitivity runs repeat a main run on another grid from the same (resampled) noise:
    # the same lobe count in at least 75 % of seeds (the bar of "agreement": a per-seed comparison
    # whose misses are seeds near a tie of two modes)
    "nodes_check": 0.75,
}

#: why the N-check row's tolerance is what it is (its own, not :data:`WHY`)
WHY_NODES = ("the two runs of a seed start from the same noise (resampled; the initial shapes agree to "
             "O(eps ds^2)), but the grid moves the discrete growth rates by O((n ds)^2) (2 % at n = 3, "
             "N = 128, growth_rates.csv), which at large n is comparable to the gaps between sigma(n*) and "
             "sigma(n* +- 1): a seed near a tie of two modes may flip, so not every seed can be required to "
             "keep its count; read as at least 75 % of the paired seeds, the bar of the prediction-vs-solver "
             "agreement (also per seed, also missed near ties), held when the 95 % Wilson interval "
             "reaches it")
#: §III.A's "large n": the one definition of the code base, theory.linear.LARGE_P (P > 32, n* >= 5)
P_SPLIT = LARGE_P


#: where every tolerance of this module comes from (one rule for all rows)
WHY = ("the measured quantity's 95 % interval (Wilson for fractions, Student-t for means) is its "
       "sampling error over the seed ensemble; the row holds when that interval is compatible with "
       "the numeric reading of the paper's phrase given under 'expected'")


def _verdicts():
    """The verdict constructors of :mod:`ringbuckle.analysis.claims.rows` (at_least, overlaps, measurement, ...).

    Every verdict here is computed from a measured number and its bound by these, never
    written as a literal.
    """
    from . import rows

    return rows


def _row(claim, source, expected, measured, tolerance, verdict, note="", why=WHY):
    from .rows import claim_row

    return claim_row(claim, source, expected, measured, tolerance, verdict, why, note)


def converged_rows(df):
    """Per (P, seed) the visible row of the finest grid: main or an ``N=M`` variant with M above it.

    The converged-ensemble runs (``mode_statistics.converged``: the P >= 105 ensembles on
    the N their sigma_h justifies, the same resampled noise) replace their main runs seed by
    seed; coarser N-check rows never do. Adds ``N`` as the grid each row was read on.
    """
    main = df[df["variant"] == "main"]
    if not len(main):
        return main
    n0 = int(main["N"].iloc[0])
    fine = df[df["variant"].str.startswith("N=") & (df["N"] > n0)]
    both = pd.concat([main, fine])
    both = both[both["n_observed"] > 0].sort_values(["P", "seed", "N"], kind="stable")
    return both.groupby(["P", "seed"], sort=True).tail(1).reset_index(drop=True)


def _main(tables):
    df = tables["mode_statistics"]
    return df[(df["variant"] == "main") & (df["n_observed"] > 0)]


def _verdict(lo, hi, x):
    """How a 95 % interval [lo, hi] stands to the reading 'fraction >= x'."""
    if lo >= x:
        return f"established (lower end >= {x})"
    if hi >= x:
        return f"compatible (upper end >= {x}), not established"
    return f"contradicted (upper end < {x})"


def _fmt_p(k, n):
    lo, hi = wilson(k, n)
    return f"{k}/{n} = {k / n:.3f} [{lo:.3f}, {hi:.3f}]" if n else "no runs"


def claims_mode_statistics(tables, config):
    """Fraction within ±1 (P > LARGE_P), exact (P <= LARGE_P), per-seed agreement, bias and its origin.

    The large-P rows read the converged ensembles (:func:`converged_rows`: each seed on the
    finest grid it was run on), the N of every pressure stated in the note.
    """
    v = _verdicts()
    if "mode_statistics" not in tables or not len(tables["mode_statistics"]):
        return []
    df = tables["mode_statistics"]
    main = _main(tables)
    hi = converged_rows(df)
    hi = hi[hi["P"] > P_SPLIT]
    grids = "; N per P: " + ", ".join(f"{P:g}: " + "/".join(str(int(x)) for x in sorted(set(g["N"])))
                                      for P, g in hi.groupby("P"))
    err = (hi["n_observed"] - hi["n_star"]).to_numpy(int)
    unseen = int(((df["variant"] == "main") & (df["n_observed"] <= 0)).sum())
    return ([_within_one(v, hi, err, unseen, grids), _exact_low(v, main), _agreement(v, main)]
            + _bias_rows(v, tables, main, hi, err, grids))


def _within_one(v, hi, err, unseen, grids):
    k, n = int((np.abs(err) <= 1).sum()), int(err.size)
    lo_w, hi_w = wilson(k, n)
    return _row(f"for large n (P > {P_SPLIT:g}) the observed mode is within 1 of n* (statistics over seeds)",
                "§III.A ('an error in n of 1'), Fig. 4", f"fraction |n_obs - n*| <= 1 >= {TOL['within_1']}",
                _fmt_p(k, n), TOL["within_1"], v.all_of(v.above(n, 0), v.at_least(hi_w, TOL["within_1"])),
                f"95 % Wilson interval; {hi['P'].nunique()} pressures; "
                f"{_verdict(lo_w, hi_w, TOL['within_1'])}; never visible (all P, main grid): {unseen}; worst "
                f"|n - n*| = {int(np.abs(err).max()) if n else '-'}" + grids)


def _exact_low(v, main):
    low = main[main["P"] <= P_SPLIT]
    k0, n0 = int((low["n_observed"] == low["n_star"]).sum()), len(low)
    lo0, hi0 = wilson(k0, n0)
    per = ", ".join(f"{P:g}: {int((g['n_observed'] == g['n_star']).sum())}/{len(g)}"
                    for P, g in low.groupby("P"))
    return _row(f"for P <= {P_SPLIT:g} the observed mode is n* (statistics over seeds)",
                "Fig. 4, Fig. 3 (P = 32 forms mode 4)", f"fraction n_obs = n* > {TOL['exact_low']}",
                _fmt_p(k0, n0), TOL["exact_low"], v.all_of(v.above(n0, 0), v.above(hi0, TOL["exact_low"])),
                f"95 % Wilson interval, {_verdict(lo0, hi0, TOL['exact_low'])}; per P: {per}")


def _agreement(v, main):
    both = main[main["n_predicted"] > 0]
    ka, na = int((both["n_observed"] == both["n_predicted"]).sum()), len(both)
    loa, hia = wilson(ka, na)
    worst = both.groupby("P").apply(lambda g: float((g["n_observed"] == g["n_predicted"]).mean()),
                                    include_groups=False)
    grid_note = ""
    if "n_predicted_grid" in both:
        bg = main[main["n_predicted_grid"] > 0]
        kg = int((bg["n_observed"] == bg["n_predicted_grid"]).sum())
        grid_note = f"; with the grid's rates sigma_h (model.dispersion): {_fmt_p(kg, len(bg))}"
    return _row("the linear evolution of the same initial noise predicts each seed's lobe count",
                "measured here (not in the paper: eq:Sigma applied per seed, eq:Init_Conditions)",
                f"agreement >= {TOL['agreement']}", _fmt_p(ka, na), TOL["agreement"],
                v.all_of(v.above(na, 0), v.at_least(hia, TOL["agreement"])),
                f"95 % Wilson interval, {_verdict(loa, hia, TOL['agreement'])}; lowest per P: "
                + (f"{worst.min():.2f} at P = {worst.idxmin():g}" if len(worst) else "-") + grid_note)


def _predicted_bias(tables, hi):
    """The linear theory's mean n - n* of the same seeds (eq:Sigma, sigma_h) and over many seeds (note text)."""
    seen = hi[hi["n_predicted"] > 0]
    pred = float((seen["n_predicted"] - seen["n_star"]).mean()) if len(seen) else float("nan")
    pred_h = float("nan")
    if "n_predicted_grid" in hi:
        sg = hi[hi["n_predicted_grid"] > 0]
        pred_h = float((sg["n_predicted_grid"] - sg["n_star"]).mean()) if len(sg) else float("nan")
    many = ""
    dist = tables.get("mode_statistics_distribution")
    if dist is not None and len(dist):
        dd = dist[dist["P"] > P_SPLIT]
        c = ((dd["n"] - dd["n_star"]) * dd["predicted_fraction"]).groupby(dd["P"]).sum().mean()
        many = (f"; over {int(dd['prediction_seeds'].iloc[0])} seeds per P (main grid, P pooled): "
                f"continuum {c:+.3f}")
        if "predicted_grid_fraction" in dd:
            cg = ((dd["n"] - dd["n_star"]) * dd["predicted_grid_fraction"]).groupby(dd["P"]).sum().mean()
            many += f", grid {cg:+.3f}"
    return pred, pred_h, many


def _bias_rows(v, tables, main, hi, err, grids):
    """The mean error in n, its sign, and the grid's share of the mismatches."""
    n = int(err.size)
    m, lo, hi_ = t_interval(err)
    _, blo, bhi = bootstrap_interval(err)
    per_p = ", ".join(f"{P:g}: {(g['n_observed'] - g['n_star']).mean():+.2f}" for P, g in hi.groupby("P"))
    out = [_row(f"for large n the error in n is below one lobe on average (mean n_obs - n* over P > {P_SPLIT:g})",
                "§III.A ('an error in n of 1'), Fig. 4", f"95 % interval inside (-{TOL['bias']}, {TOL['bias']})",
                f"{m:+.3f} [{lo:+.3f}, {hi_:+.3f}]", TOL["bias"],
                v.all_of(v.above(n, 1), v.above(lo, -TOL["bias"]), v.below(hi_, TOL["bias"])),
                f"Student-t 95 % interval over {n} runs (runs treated as independent; P pooled), judged on "
                "the interval, not the point estimate: "
                + ("inside ±0.5" if max(abs(lo), abs(hi_)) < TOL["bias"] else "it reaches ±0.5, not established")
                + f"; per P mean: {per_p}; percentile bootstrap [{blo:+.3f}, {bhi:+.3f}]" + grids)]
    # the paper's "perhaps because one lobe disappears" implies a bias towards fewer lobes: is it
    # there, and how much of it is already in the linear growth from the noise (continuum, grid)?
    pred, pred_h, many = _predicted_bias(tables, hi)

    def share(x):
        return f"{x / m:.0%}" if np.isfinite(x) and m != 0 else "-"

    out.append(_row("the error in n at large n is biased towards fewer lobes (mean n_obs - n* < 0)",
                    "§III.A ('an error in n of 1, perhaps because one lobe disappears'), Fig. 4",
                    "95 % interval below 0", f"{m:+.3f} [{lo:+.3f}, {hi_:+.3f}]", 0.0,
                    v.all_of(v.above(n, 1), v.below(hi_, 0.0)),
                    "the paper's 'one lobe disappears' reads as fewer lobes than n*; Student-t interval as the "
                    f"row above; the linear theory of the same seeds' noise predicts {pred:+.3f} with eq:Sigma "
                    f"({share(pred)} of the bias) and {pred_h:+.3f} with the grid's sigma_h ({share(pred_h)})"
                    + many + grids))
    if "n_predicted_grid" in main:
        bg = hi[(hi["n_predicted"] > 0) & (hi["n_predicted_grid"] > 0)]
        miss = bg[bg["n_observed"] != bg["n_predicted"]]
        fixed = int((miss["n_observed"] == miss["n_predicted_grid"]).sum())
        fewer = int((miss["n_observed"] < miss["n_predicted"]).sum())
        out.append(_row(f"the grid's share of the mismatches between simulation and linear prediction (P > {P_SPLIT:g})",
                        "measured here (model.dispersion: the box scheme's sigma_h against eq:Sigma)",
                        "a measurement: mismatches of the eq:Sigma prediction that sigma_h predicts",
                        f"{fixed} of {len(miss)} mismatches", "", v.measurement(),
                        f"{fewer} of the {len(miss)} mismatches have fewer lobes than predicted; the shift of the "
                        f"predicted mean n - n* from eq:Sigma to sigma_h: {pred_h - pred:+.3f}; a measurement "
                        "row: no verdict" + grids))
    return out


def claims_nodes_check(tables, config):
    """Per seed, the N-sensitivity run gives the lobe count of the main run of the same seed."""
    v = _verdicts()
    df = tables.get("mode_statistics")
    if df is None or not len(df) or "noise_nodes" not in df:
        return []
    main = df[df["variant"] == "main"]
    if not len(main):
        return []
    main_nodes = int(main["N"].iloc[0])
    out = []
    for variant, g in df[df["variant"].str.startswith("N=")].groupby("variant", sort=True):
        resampled = bool((g["noise_nodes"] == main_nodes).all())
        paired = g[(g["n_observed"] > 0) & (g["n_observed_main"] > 0)]
        k, n = int((paired["n_observed"] == paired["n_observed_main"]).sum()), len(paired)
        lo, hi = wilson(k, n)
        per = ", ".join(f"{P:g}: {int((h['n_observed'] == h['n_observed_main']).sum())}/{len(h)}"
                        for P, h in paired.groupby("P"))
        # the consistent start keeps modes |k| <= min(N/4, 32): the same on both grids only for N >= 128
        nodes = int(g["N"].iloc[0])
        kmax, kmain = (min(n // 4, LOWPASS_KMAX) for n in (nodes, main_nodes))
        band = ("" if kmax == kmain else f"; the consistent start keeps modes <= {kmax} at N = {nodes} and "
                f"<= {kmain} at N = {main_nodes}, so the initial shapes also differ in modes {kmax + 1}-{kmain}")
        out.append(_row(f"the lobe count does not depend on the grid: per seed, {variant} gives the "
                        f"count of N = {main_nodes} (the same noise, resampled)",
                        "Appendix A (the discretisation), Fig. 4",
                        f"fraction same count >= {TOL['nodes_check']}", _fmt_p(k, n), TOL["nodes_check"],
                        v.all_of(v.at_least(float(g["noise_nodes"].eq(main_nodes).sum()), len(g)), v.above(n, 0),
                                 v.at_least(hi, TOL["nodes_check"])),
                        f"95 % Wilson interval, {_verdict(lo, hi, TOL['nodes_check'])}; per P: {per}; "
                        f"seeds not visible in one of the two runs: {len(g) - n}" + band
                        + ("" if resampled else "; the N runs do not start from the main runs' noise "
                           "(noise_nodes), so the comparison is not a discretisation check"), why=WHY_NODES))
    return out


def claims_coarsening(tables, config):
    """Mergers at P = 256, the coarsening time scale in growth times, lobes at contact vs n*."""
    v = _verdicts()
    if "coarsening" not in tables or not len(tables["coarsening"]):
        return []
    df = tables["coarsening"]
    out = []
    ex = config["coarsening"]["example"]
    P0 = float(ex["pressure"])
    g = df[np.isclose(df["P"], P0)]
    panel = g[g["seed"] == ex["seed"]]
    if len(g):
        k = int((g["mergers"] > 0).sum())
        m0 = int(panel["mergers"].iloc[0]) if len(panel) else 0
        out.append(_row(f"crests merge at P = {P0:g} (Fig. 3's panel, seed {ex['seed']}) before the first self-contact",
                        "§III.D ('several events in which two crests merge into a single crest'), Fig. 3",
                        ">= 2 mergers in the panel's run", f"{m0} mergers; runs with a merger: {_fmt_p(k, len(g))}",
                        2, v.at_least(m0, 2),
                        f"mergers per seed: {', '.join(str(int(v)) for v in g['mergers'])}; statuses "
                        + ";".join(f"{a}:{b}" for a, b in g["status"].value_counts().items())
                        + "; 'several' read as at least 2"))
    merged = df[df["mergers"] > 0]
    if len(merged):
        x = merged["sigma_dt_first_merger"].to_numpy(float)
        m, lo, hi = t_interval(x)
        per = ", ".join(f"{P:g}: {h['sigma_dt_first_merger'].median():.1f}" for P, h in merged.groupby("P"))
        out.append(_row("time from first visibility to the first merger, in growth times 1/sigma_max",
                        "§III.D, conclusion ('the time scale of this coarsening remains to be understood')",
                        "O(1) growth times (a measurement; the paper gives no value)",
                        f"{m:.2f} [{lo:.2f}, {hi:.2f}], sd {np.std(x, ddof=1) if x.size > 1 else float('nan'):.2f}",
                        "", v.measurement(), f"Student-t 95 % interval over {x.size} runs with a merger (of {len(df)}); "
                        f"median per P: {per}; a measurement row: no verdict"))
    c = df[df["status"] == "contact"]
    for col, what, rows in (("sigma_dt_first_merger", "first visibility to the first merger", merged),
                            ("sigma_dt_contact", "first visibility to the first self-contact", c)):
        fit = power_law(rows["P"], rows[col])
        if fit is None:
            continue
        b, lo, hi, rho, p = fit
        verdict = (f"a scaling P^{b:.2f}" if p < 0.01 and lo * hi > 0
                   else "no significant dependence on P (no scaling claimed)")
        out.append(_row(f"coarsening time scale: {what}, in growth times, against P",
                        "§III.D, conclusion ('the time scale of this coarsening remains to be understood')",
                        "a measurement: exponent b of sigma_max dt ~ P^b", f"b = {b:+.3f} [{lo:+.3f}, {hi:+.3f}]",
                        "", v.measurement(), f"least squares in log-log over {len(rows)} runs, Student-t 95 % interval "
                        f"of the slope; Spearman rho = {rho:+.2f} (p = {p:.2g}): {verdict}; a measurement row"))
    if len(c):
        d = (c["crests_end"] - c["n_star"]).to_numpy(float)
        m, lo, hi = t_interval(d)
        out.append(_row("crests at the first self-contact vs n* (coarsening lowers the count)",
                        "§III.D, conclusion ('lobes progressively disappear with time')",
                        "mean(crests at contact - n*) < 0", f"{m:+.2f} [{lo:+.2f}, {hi:+.2f}]", 0,
                        v.below(hi, 0.0),
                        f"Student-t 95 % interval over {len(c)} contact runs; per P mean: "
                        + ", ".join(f"{P:g}: {(h['crests_end'] - h['n_star']).mean():+.1f}" for P, h in c.groupby("P"))))
    return out


def power_law(P, y):
    """(b, lo, hi, rho, p): slope of log y on log P with its 95 % t interval, and Spearman's test."""
    from scipy import stats

    P, y = np.asarray(P, float), np.asarray(y, float)
    ok = np.isfinite(P) & np.isfinite(y) & (P > 0) & (y > 0)
    if ok.sum() < 3 or np.unique(P[ok]).size < 2:
        return None
    r = stats.linregress(np.log(P[ok]), np.log(y[ok]))
    half = float(stats.t.ppf(0.975, ok.sum() - 2) * r.stderr)
    sp = stats.spearmanr(P[ok], y[ok])
    return float(r.slope), float(r.slope - half), float(r.slope + half), float(sp.statistic), float(sp.pvalue)


CLAIM_BUILDERS = (claims_mode_statistics, claims_nodes_check, claims_coarsening)
