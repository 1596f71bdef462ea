"""Claims on mode selection: the observed mode against eq:ModeSelection, eqn:sigmaDim, the experiment of Fig. 2.

Rows from ``mode_selection.csv``, ``experiment.csv`` and the seed ensembles of
``mode_statistics.csv`` (the typical outcome: the median lobe count with its
distribution-free interval, :func:`median_interval`).
"""

from __future__ import annotations

import numpy as np

from .rows import TOL, _claim, above, all_of, at_most, overlaps, within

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
    # with intervals, in analysis.claims.statistics (three seeds per pressure cannot decide them)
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
    from ...theory.linear import LARGE_P, asymptotic_mode, continuous_mode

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
    from ...theory.linear import LARGE_P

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


CLAIM_BUILDERS = (_claims_modes, _claims_sigma_dim, _claims_experiment)
