"""Claims on the solver: the length constraint, eq:Sigma's growth rates, Hoppe's frequency, BDF2's order.

Rows from ``length_error.csv``, ``growth_rates.csv`` and ``verification.csv``
(the solver's own checks against the paper's formulas and classic results).
"""

from __future__ import annotations

import numpy as np

from .rows import TOL, _claim, all_of, at_most, below, within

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


CLAIM_BUILDERS = (_claims_length, _claims_growth, _claims_verification)
