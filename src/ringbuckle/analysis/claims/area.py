"""Claims on the area (Fig. 8): constant at first order, eqn:DeltaAPredMSA, its O(alpha^4) error, exp(2 sigma t).

Rows from ``area.csv`` (the seeded runs at every grid) and ``growth_rates.csv``
(the area fit of the small-seed growth runs); the discretisation error of the
law is measured from the coarser grids (its alpha^2 part must fall as N^-2).
"""

from __future__ import annotations

import numpy as np

from .. import measure
from .rows import TOL, _claim, above, all_of, at_least, at_most, within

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
    from ...theory import wna
    s = np.linspace(0.0, 2 * np.pi, nodes, endpoint=False)
    x, y = wna.shape(s, alpha, n)
    k2 = (n * n - 1) / 2.0
    # compare with the polygon of the same nodes at alpha = 0, so the N-gon error cancels
    A0 = measure.polygon_area(np.sin(s), -np.cos(s))
    return float(((1 - measure.polygon_area(x, y) / A0) - k2 * alpha**2) / (k2 * alpha**2))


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
    from ...theory import wna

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
    bias = abs(measure.growth_rate_fit(tt, wna.amplitude(tt, n, P, a0)) / sig - 1)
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


def _c2_checks(all_n, n, P, n_main, c2, lo, amax):
    """``(N, c2_N, ratio, expected, ok)`` per coarser grid: the law's alpha^2 error must fall as N^-2."""
    coarse = all_n[(all_n["n"] == n) & np.isclose(all_n["P"], P) & (all_n["N"] != n_main)]
    checks = []
    for N in sorted(set(coarse["N"])):
        c2_N = area_error_fit(_growing(coarse[coarse["N"] == N]), lo, amax)[0]
        expected = (n_main / N) ** 2
        ratio = c2_N / c2 if c2 != 0 else float("inf")
        lo_r, hi_r = TOL["area_c2_ratio"]
        checks.append((N, c2_N, ratio, expected, lo_r * expected <= ratio <= hi_r * expected))
    return checks


def _rows_first_order(g, n, P, lo, early, status, a0_def):
    """No O(alpha) area change (dA/A rises as alpha^2), and the naive O(eps^2) area's wrong sign."""
    from ...theory import printed

    out = []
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
    return out


def _row_area_law(g, n, P, early, checks, n_main, status, a0_def):
    """The law itself at early times, against the theory's own truncation + discretisation."""
    k2 = (n * n - 1) / 2.0
    w = g[g["alpha"] <= early]
    rel = float(((w["dA_over_A_num"] - w["dA_over_A_wna"]).abs() / w["dA_over_A_wna"]).max())
    trunc = abs(wna_area_truncation(n, early))
    disc = max((abs(c) * (N / n_main) ** 2 / k2 for N, c, *_ in checks), default=float("nan"))
    tol = trunc + disc
    return _claim(f"area change follows (n^2-1) alpha^2 / 2 at early times (n = {n}, P = {P:g}; "
                  f"{a0_def})", "eqn:DeltaAPredMSA, Fig. 8a",
                  f"max relative deviation for alpha <= {early}", f"{rel:.3g}", f"{tol:.2g}",
                  at_most(rel, tol), "area_law",
                  f"{status}; tolerance = O(alpha^4) remainder of eq:yst's area {trunc:.2g} "
                  f"+ discretisation c2/k2 predicted from N = "
                  + ", ".join(str(c[0]) for c in checks) + f" as N^-2: {disc:.2g}")


def _row_mean_radius(g, n, P, lo, early, amax, status):
    """u2 uniform: the mean radius shrinks at second order, as eq:U2 predicts."""
    from ...theory import printed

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
    return _claim(f"the ring shrinks radially at second order: mean radius - 1 = "
                  f"-alpha^2 ((n^2-1)^2 - 1)/(4n^2) from the uniform u2 (n = {n}, P = {P:g})",
                  "§III.C after eq:U2 ('u2 is uniform'), eq:U2",
                  f"coefficient {k_wna:.4g} (eq:U2, eq:yst)",
                  f"{k_r:.4g} (rel. {abs(k_r / k_wna - 1):.2e}); log-log slope {sl:.2f} against "
                  f"(alpha^2 - alpha0^2)^(1/2) for {lo:g} <= alpha <= {early}", TOL["well"],
                  all_of(within(k_r / k_wna, 1, TOL["well"]), within(sl, 2, TOL["half_integer"])), "well",
                  f"{status}; fit of <r>(t) - <r>(0) = k2 (alpha^2 - alpha0^2) + k4 (alpha^4 - alpha0^4) "
                  f"over {lo:g} <= alpha <= {amax:g}; slope read to the half-integer")


def _claims_area(tables, config):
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
        c2 = area_error_fit(g, lo, amax)[0]
        checks = _c2_checks(all_n, n, P, n_main, c2, lo, amax)
        out += _rows_first_order(g, n, P, lo, early, status, a0_def)
        out.append(_row_area_law(g, n, P, early, checks, n_main, status, a0_def))
        out.append(area_order_row(g, lo, amax, checks, n=n, P=P, nodes=n_main, status=status))
        out.append(_claim_area_growth(tables, n, P, n_main, status))
        out.append(_row_mean_radius(g, n, P, lo, early, amax, status))
    return out


CLAIM_BUILDERS = (_claims_area,)
