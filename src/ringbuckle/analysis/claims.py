"""Claims: every quantitative statement of the paper, measured from the tables.

Each builder takes the tables (DataFrames keyed by table name) and the config
and returns rows of ``claims.csv``; :func:`tabulate_claims` runs them all. A
builder that raises fails the build: a claim that cannot be evaluated is a
defect to fix, not a claim that does not hold.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..theory import linear
from . import diagnostics

#: Tolerances are fixed here, with where they come from, and never tuned to pass.
TOL = {
    "length": 1e-12,          # App. A: "remains less than 1e-12 throughout"
    "growth": {2: 0.005, 3: 0.02},  # issue 2: 0.5 % (n = 2) and 2 % (n = 3) at N = 256
    "mode_error": 1,          # §III.A: "for large n ... an error in n of 1"
    "asymptote": 0.05,        # n_c / (P/2)^(1/2) - 1 at the largest P: "very good account"
    "experiment_P": 0.5,      # Fig. 2 caption: "P ≈ 105" (to the integer)
    "experiment_t_star": 0.005,  # Fig. 2 caption: "t* ≈ 0.31 s" (to 2 decimals)
    "amplitude_n2": 0.10,     # §III.C "captures quantitatively" read as within 10 % of the peak
    "area_law": 0.10,         # Fig. 8a: "good agreement ... for early times" (alpha <= 0.05)
    "area_alpha_early": 0.05,  # what "early" means in the two area claims
    "area_slope": 0.5,        # Fig. 8c: "most likely alpha^4": slope 4 +- 0.5
    "area_growth": 0.05,      # Fig. 8b: growth rate 2 sigma within 5 %
    "lambda": 0.10,           # Fig. 9: "agree well ... particularly at early times"
    "lambda_t_early": 1.0,    # "early": t <= 1, i.e. sigma t <= 2.2 at P = 8.7 (all instants in the note)
    "area_c2_ratio": (0.625, 1.5),  # c2(N_coarse)/c2(N) within these factors of (N/N_coarse)^2 (2.5-6 for 2x)
    "closed_form": 1e-8,      # issue 3: closed form = numerical solution of eq:ampEq2 to 1e-8
}


def _claim(claim, source, expected, measured, tolerance, holds, note=""):
    return {"claim": claim, "source": source, "expected": expected,
            "measured": measured, "tolerance": tolerance, "holds": bool(holds), "note": note}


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
                   worst < TOL["length"] and not len(bad), note)]


def _claims_growth(tables, config):
    df = tables["growth_rates"]
    out = []
    for (n, P), g in df.groupby(["n", "P"]):
        best = g.sort_values(["N", "dt"], ascending=[False, True]).iloc[0]
        tol = TOL["growth"].get(int(n), max(TOL["growth"].values()))
        ok = best["status"] != "failed" and best["rel_error"] <= tol
        trend = ", ".join(f"N={int(r.N)}: {r.rel_error:.2e}" for r in g.itertuples())
        out.append(_claim(f"linear growth rate of mode {int(n)} at P = {P:g}",
                          "eq:Sigma", f"sigma = {best['sigma_theory']:.5g}",
                          f"{best['sigma_measured']:.5g} (rel. error {best['rel_error']:.2e})",
                          tol, ok, f"N = {int(best['N'])}, dt = {best['dt']:g}, {best['status']}; "
                          f"rel. error by N: {trend}"))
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
    unseen = len(df) - len(seen)
    err = (seen["n_observed"].astype(float) - seen["n_star"]).abs()
    off = seen[err > TOL["mode_error"]]
    offs = "; ".join(f"P={r.P:g} seed {int(r.seed)}: {int(r.n_observed)} vs {int(r.n_star)}"
                     for r in off.itertuples())
    out = [_claim("the observed mode is the most unstable integer mode n* of eq:Sigma, within 1, "
                  "in every noise run (every P, every seed)",
                  "Fig. 4, §III.A", "|n_obs - n*| <= 1 for every run",
                  f"max |n_obs - n*| = {err.max():.0f}; exact in {int((err == 0).sum())}/{len(seen)}",
                  TOL["mode_error"], len(seen) > 0 and err.max() <= TOL["mode_error"] and unseen == 0,
                  f"{len(df)} runs ({_statuses(df)}); {unseen} never became visible"
                  + (f"; off by more than 1: {offs}" if offs else ""))]
    med = seen.groupby("P").agg(n=("n_observed", "median"), tv=("t_visible", "median"))
    drops = int((np.diff(med["n"].to_numpy(float)) < 0).sum())
    out.append(_claim("the observed mode number increases with P", "Fig. 3 caption (i)",
                      "median n_obs non-decreasing in P", f"{drops} decreases over {len(med)} pressures",
                      0, drops == 0 and len(med) > 1, "median over seeds"))
    rises = int((np.diff(med["tv"].to_numpy(float)) >= 0).sum())
    out.append(_claim("the instability develops faster for larger P", "Fig. 3 caption (ii)",
                      "median t_visible decreasing in P", f"{rises} non-decreases over {len(med)} pressures",
                      0, rises == 0 and len(med) > 1,
                      f"visible = max radial deviation >= {config['mode_selection']['visible_threshold']}"))
    at32 = seen[np.isclose(seen["P"], 32.0)]
    if len(at32):
        vals = [int(v) for v in at32["n_observed"]]
        top, count = majority(vals)
        measured = (f"n = {top} in {count} of {len(vals)} seeds" if top is not None
                    else f"no majority: {'/'.join(str(v) for v in sorted(vals))}")
        out.append(_claim("from noise at P = 32 the ring forms mode 4 (= n*), in a strict majority of seeds",
                          "Fig. 3, Fig. 4; issue 2", "n = 4", measured, 0, top == 4,
                          f"seeds {list(at32['seed'].astype(int))} give {vals}; "
                          + _statuses(df[np.isclose(df['P'], 32.0)])))
    P = float(df["P"].max())
    ratio = float(linear.continuous_mode(P) / linear.asymptotic_mode(P)) - 1.0
    out.append(_claim("for P >> 1, n_c of eq:ModeSelection tends to (P/2)^(1/2)",
                      "eq:ModeSelection, Fig. 4", f"n_c/(P/2)^(1/2) -> 1 (P = {P:g})",
                      f"{ratio:+.4f}", TOL["asymptote"], abs(ratio) <= TOL["asymptote"],
                      f"n_c = {float(linear.continuous_mode(P)):.4f}, (P/2)^(1/2) = {math.sqrt(P / 2):.4f}"))
    return out


def _claims_experiment(tables, config):
    e = tables["experiment"].iloc[0]
    out = [_claim("the experiment of Fig. 2 has P ≈ 105", "Fig. 2 caption, eqn:Pdefn", "105",
                  f"{e['P']:.2f}", TOL["experiment_P"], abs(e["P"] - 105) <= TOL["experiment_P"],
                  "square section, line load gamma; a circular section would give P ≈ 110"),
           _claim("the experiment of Fig. 2 has t* ≈ 0.31 s", "Fig. 2 caption", "0.31 s",
                  f"{e['t_star']:.4f} s", TOL["experiment_t_star"],
                  abs(e["t_star"] - 0.31) <= TOL["experiment_t_star"], "rho = 1000 kg/m^3")]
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
                      abs(n_obs - n_star) <= TOL["mode_error"] and e["status"] != "failed", note))
    return out


def _amplitude_error(g):
    """Max |α_num − α_wna| up to the first maximum of α_wna, relative to that maximum."""
    g = g.sort_values("t")
    k = int(np.argmax(g["alpha_wna"].to_numpy()))
    w = g.iloc[: k + 1]
    peak = float(g["alpha_wna"].iloc[k])
    return float((w["alpha_num"] - w["alpha_wna"]).abs().max() / peak), float(g["t"].iloc[k]), \
        k == len(g) - 1


def _claims_amplitude(tables, config):
    df = tables["amplitude"]
    errs = {}
    notes = {}
    for case in config["seeded"]["modes"]:
        n = case["n"]
        for dp in case["delta_pressures"]:
            g = df[(df["n"] == n) & np.isclose(df["dP"], dp)]
            if len(g) == 0:
                continue
            e, tpk, truncated = _amplitude_error(g)
            errs.setdefault(n, []).append(e)
            notes.setdefault(n, []).append(f"dP={dp:g}: {e:.3f}{' (run ended before the peak)' if truncated else ''}"
                                           f" [{g['status'].iloc[0]}]")
    out = []
    if 2 in errs:
        worst = max(errs[2])
        out.append(_claim("the amplitude equation captures alpha(t) of mode 2 quantitatively",
                          "Fig. 7a, §III.C", "max |alpha_num - alpha_wna| / max alpha_wna up to the "
                          "first peak <= 0.1", f"{worst:.3f}", TOL["amplitude_n2"],
                          worst <= TOL["amplitude_n2"], "; ".join(notes[2])))
    if 2 in errs and 3 in errs:
        e2, e3 = max(errs[2]), max(errs[3])
        per = ", ".join(f"{a:.3f} vs {b:.3f}" for a, b in zip(errs[3], errs[2]))
        out.append(_claim("the amplitude equation is only qualitative for mode 3 (worse than mode 2)",
                          "Fig. 7b, §III.C", "error(n=3) > error(n=2), worst case over dP",
                          f"{e3:.3f} vs {e2:.3f}", 0, e3 > e2,
                          "; ".join(notes[3]) + f"; per dP (n=3 vs n=2): {per}"))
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


def _claims_area(tables, config):
    all_n = tables["area"]
    n_main = int(config["resolution"]["nodes"])
    df = all_n[all_n["N"] == n_main] if "N" in all_n else all_n
    out = []
    early = TOL["area_alpha_early"]
    amax = config["seeded"]["area_alpha_max"]
    for n, P in _area_cases(config):
        g = df[(df["n"] == n) & np.isclose(df["P"], P)].sort_values("t")
        if not len(g):
            continue
        status = g["status"].iloc[0]
        # only the growing phase: up to the first maximum of alpha
        g = g.iloc[: int(np.argmax(g["alpha"].to_numpy())) + 1]
        e = g[g["alpha"] <= early]
        rel = float(((e["dA_over_A_num"] - e["dA_over_A_wna"]).abs() / e["dA_over_A_wna"]).max())
        out.append(_claim(f"area change follows (n^2-1) alpha^2 / 2 at early times (n = {n}, P = {P:g})",
                          "eqn:DeltaAPredMSA, Fig. 8a", f"relative deviation <= {TOL['area_law']} for alpha <= {early}",
                          f"{rel:.3g}", TOL["area_law"], rel <= TOL["area_law"],
                          f"{status}; A(0) = area of the regular N-gon"))
        lo = 2 * config["seeded"]["alpha0"]
        c2, slope, raw, m = area_error_fit(g, lo, amax)
        checks = []
        coarse = all_n[(all_n["n"] == n) & np.isclose(all_n["P"], P)] if "N" in all_n else all_n.iloc[:0]
        coarse = coarse[coarse["N"] != n_main] if len(coarse) else coarse
        for N in sorted(set(coarse["N"])) if len(coarse) else []:
            h = coarse[coarse["N"] == N].sort_values("t")
            h = h.iloc[: int(np.argmax(h["alpha"].to_numpy())) + 1]
            c2_N = area_error_fit(h, lo, amax)[0]
            expected = (n_main / N) ** 2
            ratio = c2_N / c2 if c2 != 0 else float("inf")
            lo_r, hi_r = TOL["area_c2_ratio"]
            checks.append((N, c2_N, ratio, expected, lo_r * expected <= ratio <= hi_r * expected))
        disc_ok = bool(checks) and all(c[-1] for c in checks)
        ok = abs(slope - 4) <= TOL["area_slope"] and disc_ok
        note = (f"{status}; fit over {lo:g} <= alpha <= {amax:g}, {m} samples; signed error fitted as "
                f"c2 alpha^2 + c4 alpha^4 + c6 alpha^6 with c2 = {c2:.3g} at N = {n_main} "
                f"({c2 / ((n * n - 1) / 2):.2e} of the law's coefficient); slope of |error - c2 alpha^2|; "
                f"raw slope of |error| {raw:.2f} (biased by the sign change of c2 alpha^2 + c4 alpha^4)")
        note += "".join(f"; c2 at N = {N}: {c:.3g}, ratio {r:.2f} (N^-2 predicts {x:.2f}: {'ok' if k else 'NOT'})"
                        for N, c, r, x, k in checks) if checks else "; no coarser run to show c2 -> 0 as N^-2"
        out.append(_claim(f"the error of the area law is O(alpha^4) (n = {n}, P = {P:g})",
                          "Fig. 8c", "slope 4 of the alpha-dependent error; its alpha^2 part falls as N^-2",
                          f"{slope:.2f}", TOL["area_slope"], ok, note))
        sig = float(g["sigma_theory"].iloc[0])
        w = g[(g["alpha"] <= early) & (g["dA_over_A_num"] > 0)]
        try:
            fit = diagnostics.growth_rate_fit(w["t"].to_numpy(), np.sqrt(w["dA_over_A_num"].to_numpy()))
            rel_s = abs(fit - sig) / sig
        except ValueError:
            fit, rel_s = float("nan"), float("nan")
        out.append(_claim(f"area change grows as exp(2 sigma t) at early times (n = {n}, P = {P:g})",
                          "Fig. 8b", f"2 sigma = {2 * sig:.4g}", f"{2 * fit:.4g} (rel. {rel_s:.2e})",
                          TOL["area_growth"], rel_s <= TOL["area_growth"],
                          f"{status}; cosh fit of (dA/A)^(1/2) for alpha <= {early}"))
    return out


def _n_peaks(values):
    """Number of local maxima of a periodic signal with prominence >= 2 % of its range."""
    from scipy.signal import find_peaks
    v = np.asarray(values, float)
    m = len(v)
    tiled = np.concatenate([v, v, v])
    peaks, _ = find_peaks(tiled, prominence=0.02 * np.ptp(v))
    return int(((peaks >= m) & (peaks < 2 * m)).sum())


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
    errs = [v for t, v in every.items() if t <= TOL["lambda_t_early"] + 1e-9]
    worst = max(errs) if errs else float("nan")
    out = [_claim(f"lambda(s,t) agrees with the weakly nonlinear prediction at early times (P = {P:g})",
                  "Fig. 9", f"relative L2 error of lambda - lambda_0 <= 0.1 for t <= {TOL['lambda_t_early']:g}",
                  f"{worst:.3f}", TOL["lambda"], worst <= TOL["lambda"],
                  f"{status}; {len(errs)} instants; error at every instant: "
                  + ", ".join(f"t={t:g}: {v:.3f}" for t, v in every.items()))]
    counts = {float(t): _n_peaks(g.sort_values("s")["lam_num"]) for t, g in df.groupby("t")}
    counts_w = {float(t): _n_peaks(g.sort_values("s")["lam_wna"]) for t, g in df.groupby("t")}
    most = max(counts.values())
    out.append(_claim(f"the crests of lambda split at t = O(1) (P = {P:g}, n = {n})", "Fig. 9, §III.D",
                      f"more than n = {n} maxima (up to 2n = {2 * n})", f"{most} maxima",
                      0, most > n,
                      "numerics " + ", ".join(f"t={t:g}: {c}" for t, c in counts.items())
                      + "; WNA " + ", ".join(f"t={t:g}: {c}" for t, c in counts_w.items())))
    return out


def _claims_closed_form(tables, config):
    df = tables["amplitude_equation"]
    rel = float(((df["alpha_closed"] - df["alpha_numeric"]).abs() / df["alpha_numeric"].abs()).max())
    return [_claim("the closed form of the amplitude equation solves eq:ampEq2",
                   "eqn:EllipticIntegrals, Fig. 5", "max relative difference <= 1e-8 over a period",
                   f"{rel:.2e}", TOL["closed_form"], rel <= TOL["closed_form"],
                   "real (Jacobi dn) form of the printed formula, ringbuckle.theory.wna.amplitude_rescaled")]


CLAIM_BUILDERS = (_claims_length, _claims_growth, _claims_modes, _claims_experiment,
                  _claims_amplitude, _claims_area, _claims_lambda, _claims_closed_form)


def claim_builders() -> tuple:
    """Every claim builder: the paper's (:data:`CLAIM_BUILDERS`) and those of the study modules."""
    from . import claims_statistics  # issue 12

    return tuple(CLAIM_BUILDERS) + claims_statistics.CLAIM_BUILDERS


def tabulate_claims(tables, config):
    """claims.csv: every quantitative claim of the paper, measured, with its tolerance."""
    rows = []
    for build in claim_builders():
        rows += build(tables, config)
    df = pd.DataFrame(rows)
    return {"claims": df, "claims_md": claims_markdown(df)}


def claims_markdown(df) -> str:
    """The claims table as Markdown, for the README."""
    lines = ["| claim | source | expected | measured | tolerance | holds | note |",
             "|---|---|---|---|---|---|---|"]
    for r in df.itertuples():
        cells = [r.claim, r.source, r.expected, r.measured, r.tolerance,
                 "yes" if r.holds else "**no**", r.note]
        lines.append("| " + " | ".join(str(c).replace("|", "/") for c in cells) + " |")
    held = int(df["holds"].sum())
    lines.append("")
    lines.append(f"{held} of {len(df)} claims hold.")
    return "\n".join(lines) + "\n"
