"""Claims: every quantitative statement of the paper, measured from the tables.

Each builder takes the tables (DataFrames keyed by table name) and the config
and returns rows of ``claims.csv``; :func:`tabulate_claims` runs them all. A
builder that raises fails the build: a claim that cannot be evaluated is a
defect to fix, not a claim that does not hold.
"""

from __future__ import annotations


import numpy as np
import pandas as pd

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
    "fit_bias": "measured: the cosh fit's own bias on the amplitude equation's alpha(t) over the same "
                "window (nonlinearity) plus the growth-rate discretisation error at this N",
    "interval": "the sampling of Fig. 9 (instants dt = 1/4 apart): one interval",
    "verification": "measured numerical error: the discretisation error of mode 2's growth rate at the "
                    "same N (verification.csv), the grid error the frequency shares",
}

def _claim(claim, source, expected, measured, tolerance, holds, why, note=""):
    """One row of claims.csv; ``why`` says where the tolerance comes from (:data:`WHY`)."""
    return claim_row(claim, source, expected, measured, tolerance, holds, WHY.get(why, why), note)


def claim_row(claim, source, expected, measured, tolerance, holds, why_tolerance, note=""):
    """One row of claims.csv (the one layout every claim builder, of every study, writes)."""
    return {"claim": claim, "source": source, "expected": expected, "measured": measured,
            "tolerance": tolerance, "holds": bool(holds), "why_tolerance": why_tolerance, "note": note}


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
                   worst < TOL["length"] and not len(bad), "length", note)]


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
                              "n/a", False, "discretisation", f"{best['status']}; add a coarser grid to growth"))
            continue
        c = coarse.iloc[0]
        q = (best["N"] / c["N"]) ** 2
        rich = (q * best["sigma_measured"] - c["sigma_measured"]) / (q - 1)
        tol = abs(best["sigma_measured"] - rich) / best["sigma_theory"]
        err = abs(rich - best["sigma_theory"]) / best["sigma_theory"]
        out.append(_claim(f"linear growth rate of mode {int(n)} at P = {P:g}",
                          "eq:Sigma", f"sigma = {best['sigma_theory']:.5g}",
                          f"{rich:.6g} extrapolated from N = {int(c['N'])}, {int(best['N'])} "
                          f"(rel. error {err:.1e})", f"{tol:.2e}", err <= tol, "discretisation",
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
                      0, drops == 0 and len(med) > 1, "sign", "median over seeds"))
    rises = int((np.diff(med["tv"].to_numpy(float)) >= 0).sum())
    out.append(_claim("the instability develops faster for larger P", "Fig. 3 caption (ii)",
                      "median t_visible decreasing in P", f"{rises} non-decreases over {len(med)} pressures",
                      0, rises == 0 and len(med) > 1, "sign",
                      f"visible = max radial deviation >= {config['mode_selection']['visible_threshold']}"))
    # n_c "gives a very good account of the numerical results": against the OBSERVED modes
    d = med["n"] - med["n_c"]
    worst = d.abs().idxmax()
    out.append(_claim("n_c of eq:ModeSelection 'gives a very good account of the numerical results'",
                      "§III.A (after eq:ModeSelection), Fig. 4",
                      "|median n_obs - n_c| <= 1 at every P (an error in n of 1)",
                      f"max {abs(d[worst]):.2f} at P = {worst:g}; rms {np.sqrt(np.mean(d**2)):.2f}",
                      TOL["mode_error"], bool((d.abs() <= TOL["mode_error"]).all()), "mode_error",
                      f"{len(med)} pressures, median over seeds; off by more than 1 at P = "
                      + (", ".join(f"{p:g} ({v:+.2f})" for p, v in d[d.abs() > 1].items()) or "none")))
    large = med[med.index >= 50]
    if len(large):
        asym = large["n"] - np.sqrt(large.index.to_numpy(float) / 2)
        w = asym.abs().idxmax()
        out.append(_claim("for P >> 1 the observed mode follows n_c ~ (P/2)^(1/2)",
                          "§III.A, Fig. 4 (dashed line)", "|median n_obs - (P/2)^(1/2)| <= 1 for P >= 50",
                          f"max {abs(asym[w]):.2f} at P = {w:g}", TOL["mode_error"],
                          bool((asym.abs() <= TOL["mode_error"]).all()), "mode_error",
                          f"P >= 50 read as 'P >> 1' (n_c >= 5); {len(large)} pressures: "
                          + ", ".join(f"{p:g}: {v:+.2f}" for p, v in asym.items())))
    return out


def _claims_sigma_dim(tables, config):
    """sigma_max ≈ P/2 for large P (eqn:sigmaDim) against the growth measured in the noise runs."""
    df = tables["mode_selection"]
    g = df[(df["P"] >= 50)].dropna(subset=["sigma_measured"])
    if not len(g):
        return [_claim("for P >> 1 the fastest growth rate is sigma_max ≈ P/2", "eqn:sigmaDim", "P/2",
                       "not measured: no noise run with P >= 50 reached the growth window", TOL["well"],
                       False, "well")]
    rel = g["sigma_measured"] / (g["P"] / 2) - 1
    rel_th = g["sigma_max"] / (g["P"] / 2) - 1
    per = g.assign(rel=rel).groupby("P")["rel"].median()
    w = per.abs().idxmax()
    return [_claim("for P >> 1 the fastest growth rate is sigma_max ≈ P/2 (measured growth of the "
                   "observed mode in the noise runs)", "eqn:sigmaDim, §III.A",
                   "|sigma_measured/(P/2) - 1| <= 0.1 for P >= 50",
                   f"worst median {per[w]:+.3f} at P = {w:g}", TOL["well"],
                   bool((per.abs() <= TOL["well"]).all()), "well",
                   f"{len(g)} runs; per P (median over seeds): "
                   + ", ".join(f"{p:g}: {v:+.3f}" for p, v in per.items())
                   + f"; eq:Sigma's own sigma_max/(P/2) - 1 ranges {rel_th.min():+.3f} to {rel_th.max():+.3f}"
                   "; sigma_measured = cosh fit of |d_n| of the observed mode up to 1/4 of the visible "
                   "amplitude (the observed mode is not always n*, so its rate can sit below sigma_max)")]


def _claims_experiment(tables, config):
    e = tables["experiment"].iloc[0]
    out = [_claim("the experiment of Fig. 2 has P ≈ 105", "Fig. 2 caption, eqn:Pdefn", "105",
                  f"{e['P']:.2f}", TOL["experiment_P"], abs(e["P"] - 105) <= TOL["experiment_P"],
                  "experiment_P", "square section, line load gamma; a circular section would give P ≈ 110"),
           _claim("the experiment of Fig. 2 has t* ≈ 0.31 s", "Fig. 2 caption", "0.31 s",
                  f"{e['t_star']:.4f} s", TOL["experiment_t_star"],
                  abs(e["t_star"] - 0.31) <= TOL["experiment_t_star"], "experiment_t_star", "rho = 1000 kg/m^3")]
    n_star = int(e["n_star"])
    n_vis = int(e["n_visible"])
    note = (f"{e['status']}; lobes counted at first visibility t = {e['t_visible']:.3g}"
            if n_vis > 0 else f"{e['status']}; not visible by t/t* = {e['t_end']:g}: lobes at the last frame")
    n_obs = n_vis if n_vis > 0 else int(e["n_final"])
    ms = tables.get("mode_selection")
    if ms is not None and len(ms):
        near = ms[np.isclose(ms["P"], round(float(e["P"])), atol=0.5)]
        if len(near):
            note += (f"; the same noise seed is Fig. 4's P = {near['P'].iloc[0]:g} seed 0; "
                     "Fig. 4's seeds there give " + ", ".join(
                         f"{int(r.seed)}: {int(r.n_observed) if r.n_observed == r.n_observed else '-'}"
                         for r in near.itertuples()))
    out.append(_claim("the simulated P ≈ 105 ring buckles into n*(105) = 7 lobes (±1)",
                      "Fig. 2, Fig. 4", f"n = {n_star}", f"n = {n_obs}", TOL["mode_error"],
                      abs(n_obs - n_star) <= TOL["mode_error"] and e["status"] != "failed", "mode_error", note))
    return out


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
                          f"{worst:.3f}", TOL["well"], worst <= TOL["well"], "well",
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
                                  "not comparable: no dP run for both modes", 0, False, "sign"))
                continue
            worse = [errs[3][dp][0][key] > errs[2][dp][0][key] for dp in common]
            e3 = max(errs[3][dp][0][key] for dp in common)
            e2 = max(errs[2][dp][0][key] for dp in common)
            out.append(_claim(f"the amplitude equation is only qualitative for mode 3: worse than for "
                              f"mode 2 by {key.replace('_', ' ')} error",
                              "Fig. 7b, §III.C", f"{words}: n = 3 > n = 2 at every common dP",
                              f"worse at {sum(worse)} of {len(common)} dP (worst {e3:.3f} vs {e2:.3f})", 0,
                              bool(common) and all(worse), "sign",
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
        c2, slope, raw, m = area_error_fit(g, lo, amax)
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
                          f"{sl1:.3f}", TOL["half_integer"], abs(sl1 - 2) <= TOL["half_integer"],
                          "half_integer", f"{status}; {len(e)} samples"))
        # the naive O(eps^2) area of the linear solution grows; the numerics shrink
        naive = float(printed.naive_area_change(early, n))
        shrink = bool((g.loc[g["alpha"] >= lo, "dA_over_A_num"] > 0).all())
        out.append(_claim(f"the naive O(eps^2) area of the linear solution predicts growth, "
                          f"contradicted by the simulation (n = {n}, P = {P:g}; {a0_def})",
                          "§III.B, §IV", "naive (A - pi)/pi = +alpha^2/2 > 0; simulated A(t) < A(0)",
                          f"naive {naive:+.2e} at alpha = {early}; simulated dA/A(0) = "
                          f"{float(np.interp(early, g['alpha'], g['dA_over_A_num'])):+.2e} (decrease) "
                          f"{'at every' if shrink else 'NOT at every'} sample with alpha >= {lo:g}",
                          0, naive > 0 and shrink, "sign",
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
                          rel <= tol, "area_law",
                          f"{status}; tolerance = O(alpha^4) remainder of eq:yst's area {trunc:.2g} "
                          f"+ discretisation c2/k2 predicted from N = "
                          + ", ".join(str(c[0]) for c in checks) + f" as N^-2: {disc:.2g}"))
        disc_ok = bool(checks) and all(c[-1] for c in checks)
        note = (f"{status}; fit over {lo:g} <= alpha <= {amax:g}, {m} samples; signed error fitted as "
                f"c2 alpha^2 + c4 alpha^4 + c6 alpha^6 with c2 = {c2:.3g} at N = {n_main} "
                f"({c2 / k2:.2e} of the law's coefficient); slope of |error - c2 alpha^2|; "
                f"raw slope of |error| {raw:.2f} (biased by the sign change of c2 alpha^2 + c4 alpha^4)")
        note += "".join(f"; c2 at N = {N}: {c:.3g}, ratio {r:.2f} (N^-2 predicts {x:.2f}: {'ok' if k else 'NOT'})"
                        for N, c, r, x, k in checks) if checks else "; no coarser run to show c2 -> 0 as N^-2"
        out.append(_claim(f"the error of the area law is O(alpha^4) (n = {n}, P = {P:g}; {a0_def})",
                          "Fig. 8c ('most likely alpha^4')",
                          "slope 4 of the alpha-dependent error; its alpha^2 part falls as N^-2",
                          f"{slope:.2f}", TOL["half_integer"],
                          abs(slope - 4) <= TOL["half_integer"] and disc_ok, "half_integer", note))
        sig = float(g["sigma_theory"].iloc[0])
        w = g[(g["alpha"] <= early) & (g["dA_over_A_num"] > 0)]
        fit = diagnostics.growth_rate_fit(w["t"].to_numpy(), np.sqrt(w["dA_over_A_num"].to_numpy()))
        rel_s = abs(fit - sig) / sig
        # the same fit on the amplitude equation's alpha(t) over the same window: its bias
        amp = tables["amplitude"]
        aw = amp[(amp["n"] == n) & np.isclose(amp["P"], P)].sort_values("t")
        aw = aw[aw["t"] <= w["t"].max()]
        bias = abs(diagnostics.growth_rate_fit(aw["t"].to_numpy(), aw["alpha_wna"].to_numpy()) - sig) / sig
        # and on the simulation's own alpha: says whether a miss is the area law or alpha(t) itself
        own = abs(diagnostics.growth_rate_fit(aw["t"].to_numpy(), aw["alpha_num"].to_numpy()) - sig) / sig
        gr = tables["growth_rates"]
        gr = gr[(gr["n"] == n) & np.isclose(gr["P"], P) & (gr["N"] == n_main)]
        disc_s = float(gr["rel_error"].min()) if len(gr) else float("nan")
        tol_s = bias + disc_s
        out.append(_claim(f"area change grows as exp(2 sigma t) at early times (n = {n}, P = {P:g})",
                          "Fig. 8b, §IV", f"2 sigma = {2 * sig:.4g}", f"{2 * fit:.4g} (rel. {rel_s:.2e})",
                          f"{tol_s:.2g}", rel_s <= tol_s, "fit_bias",
                          f"{status}; cosh fit of (dA/A)^(1/2) for alpha <= {early}; tolerance = fit bias "
                          f"on alpha_wna {bias:.2e} + growth-rate discretisation at N = {n_main} {disc_s:.2e}; "
                          f"the same fit on alpha_num gives rel. {own:.2e} (dA/A ~ alpha^2 holds in time; a miss "
                          "is alpha(t) growing slower than eq:Sigma plus the amplitude equation's bias, cf. Fig. 7)"))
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
                          abs(k_r / k_wna - 1) <= TOL["well"] and abs(sl - 2) <= TOL["half_integer"], "well",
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
                  f"({times[0]:g} <= t <= {times[-1]:g})", f"{worst:.3f}", TOL["well"], worst <= TOL["well"],
                  "well", f"{status}; {listing}"),
           _claim(f"the agreement of lambda is best at early times (P = {P:g})",
                  "§III.D ('very good, particularly at early times')",
                  f"error at the first plotted instant t = {times[0]:g} <= 0.1 and the smallest",
                  f"{every[times[0]]:.3f} (smallest: {min(every.values()):.3f})", TOL["well"],
                  every[times[0]] <= TOL["well"] and every[times[0]] == min(every.values()), "well",
                  "'early' read as the first instant of Fig. 9 (t = 1/2), fixed by the paper's sampling")]
    asym = {float(t): _asymmetry(g["lam_num"], lam0) for t, g in df.groupby("t")}
    asym_w = {float(t): _asymmetry(g["lam_wna"], lam0) for t, g in df.groupby("t")}
    t_last = times[-1]
    out.append(_claim(f"lambda is not up-down symmetric at t = O(1) (P = {P:g}, n = {n})",
                      "Fig. 9 caption, §III.D", "|max + min| / (max - min) of lambda - lambda_0 >= 0.1 "
                      f"at the last plotted instant t = {t_last:g}", f"{asym[t_last]:+.3f}", TOL["well"],
                      abs(asym[t_last]) >= TOL["well"], "well",
                      "numerics " + ", ".join(f"t={t:g}: {v:+.3f}" for t, v in asym.items())))
    same = all(np.sign(asym[t]) == np.sign(asym_w[t]) for t in times)
    dmax = max(abs(asym[t] - asym_w[t]) for t in times)
    out.append(_claim(f"the weakly nonlinear lambda predicts the up-down asymmetry (P = {P:g}, n = {n})",
                      "Fig. 9 caption ('predicted well by the weakly nonlinear analysis'), eq:U2",
                      "same sign at every instant; |asym_num - asym_wna| <= 0.1",
                      f"same sign: {'yes' if same else 'no'}; max difference {dmax:.3f}", TOL["well"],
                      same and dmax <= TOL["well"], "well",
                      "WNA " + ", ".join(f"t={t:g}: {v:+.3f}" for t, v in asym_w.items())))
    counts = {float(t): _n_peaks(g.sort_values("s")["lam_num"]) for t, g in df.groupby("t")}
    counts_w = {float(t): _n_peaks(g.sort_values("s")["lam_wna"]) for t, g in df.groupby("t")}
    most = max(counts.values())
    listing = ("numerics " + ", ".join(f"t={t:g}: {c}" for t, c in counts.items())
               + "; WNA " + ", ".join(f"t={t:g}: {c}" for t, c in counts_w.items()))
    out.append(_claim(f"the crests of lambda split at t = O(1) (P = {P:g}, n = {n})", "Fig. 9, §III.D",
                      f"more than n = {n} maxima (up to 2n = {2 * n})", f"{most} maxima",
                      0, most > n, "sign", listing))
    split = [t for t in times if counts[t] > n]
    split_w = [t for t in times if counts_w[t] > n]
    step = float(np.min(np.diff(times))) if len(times) > 1 else float("nan")
    ok = bool(split) and bool(split_w) and abs(split[0] - split_w[0]) <= step + 1e-9
    out.append(_claim(f"the weakly nonlinear lambda predicts the crest splitting (P = {P:g}, n = {n})",
                      "Fig. 9 caption, §III.D (lambda_2 ~ n^4 alpha^2 competes with lambda_1 ~ n^2 alpha)",
                      "WNA crests split within one plotted interval of the simulation's",
                      f"first split: numerics t = {split[0] if split else 'never'}, "
                      f"WNA t = {split_w[0] if split_w else 'never'}", f"{step:g}", ok, "interval", listing))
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
                          f"{per[worst]:.3f} at t = {worst:g}", TOL["well"], per[worst] <= TOL["well"], "well",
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
                      f"period rel. {worst_T:.1e}", TOL["closed_form"], worst <= TOL["closed_form"],
                      "closed_form", "; ".join(notes) + "; F by our Carlson R_F on the cut's inner side "
                      "(ringbuckle.theory.printed); alpha from ringbuckle.theory.wna.amplitude_rescaled"))
    rel = float(((df["alpha_closed"] - df["alpha_numeric"]).abs() / df["alpha_numeric"].abs()).max())
    out.append(_claim("the real (dn) closed form solves eq:ampEq2", "eq:ampEq2, Fig. 5",
                      "max relative difference from a DOP853 solve (rtol 1e-12) over a period",
                      f"{rel:.2e}", TOL["closed_form"], rel <= TOL["closed_form"], "closed_form",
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
    falls = all(b < a for a, b in zip(times, times[1:]))
    listing = ", ".join(f"mu={m:g}: t={dep[m]:.3f} (-1/2 log mu = {-0.5 * np.log(m):.3f})" for m in mus)
    out = [_claim("larger mu_tilde departs from the linear cosh earlier", "Fig. 5 caption",
                  "the time of a 1 % departure from cosh decreases with mu_tilde",
                  " > ".join(f"{t:.3f}" for t in times), 0, falls and len(mus) > 1, "sign", listing)]
    x = -0.5 * np.log(np.array(mus))
    slope = float(np.polyfit(x, times, 1)[0]) if len(mus) > 1 else float("nan")
    below = all(dep[m] < np.arccosh(m ** -0.5) for m in mus)
    out.append(_claim("the nonlinearity is negligible while t_tilde << -1/2 log mu_tilde", "§III.C (after "
                      "eqn:EllipticIntegrals)", "1 % departure before t = cosh^-1(mu^-1/2) and shifting "
                      "as -1/2 log mu (slope 1)", f"slope {slope:.3f}; before the bound: {'yes' if below else 'no'}",
                      TOL["slope_scaling"], below and abs(slope - 1) <= TOL["slope_scaling"], "slope_scaling",
                      listing))
    return out


def _claims_merge(tables, config):
    """Crests merge in the P = 256 run of Fig. 3: the lobe count falls after its maximum."""
    df = tables["shapes_zoology"]
    g = df[np.isclose(df["P"], 256.0)]
    if not len(g):
        return [_claim("in the P = 256 run crests merge: lobes progressively disappear", "§III.D, Fig. 3 "
                       "(P = 256 panel)", "lobe count falls after its maximum",
                       "not reached: no P = 256 run in this build", 0, False, "sign")]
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
                       "not reached: the P = 256 run never became visible", 0, False, "sign")]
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
                   "(P = 256 panel), §IV", "lobe count falls after its maximum", measured, 0, merged, "sign",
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
                  f"{tol:.2g}", rel <= tol, "verification", f"{r['check']}; {r['detail']}")]
    r = _verification_row(df, "time order of BDF2")
    order = float(r["measured"])
    out.append(_claim("the time stepping is second order (BDF2)", "App. A (second-order BDF)", "2",
                      f"{order:.2f}", TOL["half_integer"], abs(order - 2) <= TOL["half_integer"],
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
        cells = [r.claim, r.source, r.expected, r.measured, r.tolerance, r.why_tolerance,
                 "n/a (measurement)" if pd.isna(r.holds) else "yes" if r.holds else "**no**", r.note]
        lines.append("| " + " | ".join(str(c).replace("|", "/") for c in cells) + " |")
    judged = df[df["holds"].notna()]
    held = int((judged["holds"] == True).sum())  # noqa: E712  (object column: True, False, NA)
    lines.append("")
    lines.append(f"{held} of {len(judged)} claims hold" + (f" ({len(df) - len(judged)} measurements without a "
                 "verdict not counted)." if len(judged) < len(df) else "."))
    return "\n".join(lines) + "\n"
