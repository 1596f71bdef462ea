"""Claims of the long-time study (both time schemes): energy drift, the orbit of eq:ampEq, BDF2's dissipation.

Rows from ``long_time.csv`` (one row per orbit peak, :func:`ringbuckle.analysis.long_time.tabulate_long_time`)
and ``growth_rates.csv`` (the grid's share of the orbit's error, :func:`grid_shift`); the
seeded runs' contact times against eq:Sigma (:func:`_claims_seed_shift`).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ...theory import linear
from ..long_time import orbit_theory
from .rows import above, all_of, at_most, below, claim_row

#: tolerances of the long-time claims, with where they come from
TOL = {
    # §III.C: the amplitude equation "captures quantitatively the evolution of the n = 2 mode": the
    # project's one reading of "quantitatively", claims.WELL (10 %), for the amplitude equation's own
    # error; the grid's share at the run's N is added, measured (grid_shift), not a convention
    "orbit": 0.10,
    # App. A: BDF2 "will be dissipative"; the trapezoidal rule conserves the box scheme's energy up to
    # bounded O(dt^2) terms: at the same orbit phase its drift must be below 1 % of BDF2's
    "energy_ratio": 0.01,
    # RATTLE is symplectic: its energy error is bounded and oscillates at O(dt^2) without drift
    # (measured: |dE| <= 5e-10 on the n = 2 orbit at N = 128 over 100 periods, 4x smaller at dt/2,
    # tests/test_geometric.py); at the same orbit phase what is left is that bounded part, far below
    # BDF2's secular loss: 0.1 % of BDF2's drift, ten times stricter than the trapezoidal row
    "energy_ratio_symplectic": 1e-3,
}

#: where the tolerances come from (a row's note adds its own reason where it has one)
WHY = ("orbit rows: 10 % (the reading of 'quantitatively', claims.WELL) for the amplitude equation's own error "
       "plus the grid's share at the run's N, measured: the growth rate's error at that N (growth_rates.csv) "
       "is a shift of the threshold p_n, whose effect on alpha_max and T eq:ampEq gives; BDF2's dissipation: "
       "the sign of a fitted trend with its 95 % interval; energy drifts by their sign or against each other")


def _claim(claim, source, expected, measured, tolerance, verdict, note=""):
    return claim_row(claim, source, expected, measured, tolerance, verdict, WHY, note)


def grid_shift(growth_rates, n, nodes):
    r"""Shift :math:`\delta p` of the threshold :math:`p_n = n^2-1` on a grid of ``nodes`` nodes, measured.

    Near threshold `eq:Sigma` reads :math:`\sigma^2 = c_n(P - p_n)`, :math:`c_n = n^2(n^2-1)/(n^2+1)`;
    the growth run of mode n at the same N (growth_rates.csv, smallest dt) measures
    :math:`\sigma_N`, and :math:`\delta p = (\sigma^2 - \sigma_N^2)/c_n` is the threshold's shift
    that explains it. On the orbit at :math:`P = p_n + \Delta P` the grid then sees
    :math:`\Delta P - \delta p`. (Checked by the N = 128 -> 256 repeat of the n = 2 case: the
    shift predicts the measured change of the orbit's peak.) ``nan`` if no growth run of mode n at N.
    """
    if growth_rates is None:
        return float("nan")
    g = growth_rates[(growth_rates["n"] == n) & (growth_rates["N"] == nodes)].dropna(subset=["sigma_measured"])
    if not len(g):
        return float("nan")
    r = g.sort_values("dt").iloc[0]
    c_n = n * n * (n * n - 1.0) / (n * n + 1.0)
    return float((r["sigma_theory"] ** 2 - r["sigma_measured"] ** 2) / c_n)


def grid_orbit_error(growth_rates, n, pressure, alpha0, nodes):
    """(peak, period) relative errors the grid alone gives the orbit of eq:ampEq (:func:`grid_shift`)."""
    dp = grid_shift(growth_rates, n, nodes)
    if not np.isfinite(dp) or pressure - dp <= n * n - 1:
        return float("nan"), float("nan"), dp
    a, T = orbit_theory(n, pressure, alpha0)
    ah, Th = orbit_theory(n, pressure - dp, alpha0)
    return ah / a - 1, Th / T - 1, dp


def _trend(x, y):
    """Least-squares slope of y on x and its 95 % Student-t interval (nan with fewer than 3 points)."""
    from scipy import stats

    x, y = np.asarray(x, float), np.asarray(y, float)
    if x.size < 3:
        return (float("nan"),) * 3
    r = stats.linregress(x, y)
    half = float(stats.t.ppf(0.975, x.size - 2) * r.stderr)
    return float(r.slope), float(r.slope - half), float(r.slope + half)


_SRC_DISSIPATIVE = "App. A: BDF2 'will be dissipative ... cannot be expected to be accurate at very late time'"


def claims_long_time(tables, config):
    """Claims of the long-time study: energy drift of each scheme, orbit vs eq:ampEq, BDF2's dissipation."""
    c = config["long_time"]
    df = _main_runs(tables["long_time"], c)
    df = df[df["nodes"] == c["nodes"]]
    rows = _rows_energy(df)
    gr = tables.get("growth_rates")
    rows += _rows_orbit(tables["long_time"], c, gr)
    rows += _rows_dissipation(df, c, gr)
    rows += _claims_n_independence(_main_runs(tables["long_time"], c), c, gr)
    rows += _claims_seed_shift(tables["long_time"], c, gr)
    return rows


def _rows_energy(df):
    """BDF2 loses energy on the orbit; the nondissipative scheme has no secular drift (same runs)."""
    src_a = _SRC_DISSIPATIVE
    rows = []
    # secular drift: E at the last peak minus E at the first (same orbit phase; E(t_1) - E(0), the
    # bounded excursion of E within an orbit - largest at the peak, back to ~0 at the minimum - is in the note)
    g = df.dropna(subset=["energy_change"]).sort_values("orbit").groupby("run")
    per = pd.DataFrame({"first": g["energy_change"].first(), "last": g["energy_change"].last(),
                        "peaks": g["orbit"].max(), "scheme": g["scheme"].first(), "n": g["n"].first(),
                        "delta_pressure": g["delta_pressure"].first()})
    per = per[per["peaks"] >= 2]
    per["drift"] = per["last"] - per["first"]
    key = ["n", "delta_pressure"]
    pair = per[per["scheme"] == "bdf2"].merge(per[per["scheme"] == "nondissipative"], on=key,
                                              suffixes=("_b", "_nd"))
    cases = "; ".join(f"n={int(r.n)} dP={r.delta_pressure:g}: {r.drift_b:.2e} over {int(r.peaks_b) - 1} orbits"
                      for r in pair.itertuples())
    rows.append(_claim("BDF2 loses energy on the WNA orbit: E(t_K) - E(t_1) < 0 between its first and last peaks",
                       src_a, "< 0", cases, 0.0,
                       all_of(above(len(pair), 0), below(pair["drift_b"].max() if len(pair) else np.nan, 0.0)),
                       "E = K + B + P A (model.energy) at the alpha peaks (same orbit phase)"))
    ratio = (pair["drift_nd"].abs() / pair["drift_b"].abs()).max() if len(pair) else np.nan
    cases = "; ".join(f"n={int(r.n)} dP={r.delta_pressure:g}: {r.drift_nd:.2e} (in-orbit excursion at the "
                      f"peak {r.first_nd:.1e}, BDF2's {r.first_b:.1e})" for r in pair.itertuples())
    rows.append(_claim("the nondissipative scheme has no secular energy drift: |dE| < 1 % of BDF2's, same runs",
                       src_a + " 'might be overcome by a symplectic integrator'", "< 0.01 x |dE_bdf2|",
                       f"max ratio {ratio:.2e} ({cases})", TOL["energy_ratio"], below(ratio, TOL["energy_ratio"]),
                       "why 1 %: the trapezoidal rule conserves the box scheme's energy exactly for linear "
                       "oscillations; what remains is bounded O(dt^2) nonlinear exchange and Newton's tolerance"))
    rows += _rows_symplectic(per, key)
    return rows


def _rows_symplectic(per, key):
    """RATTLE (integrate/rattle.py): no secular drift of its own energy, against BDF2's loss (same cases)."""
    pair = per[per["scheme"] == "bdf2"].merge(per[per["scheme"] == "rattle"], on=key, suffixes=("_b", "_r"))
    if not len(pair):
        return []
    ratio = (pair["drift_r"].abs() / pair["drift_b"].abs()).max()
    cases = "; ".join(f"n={int(r.n)} dP={r.delta_pressure:g}: {r.drift_r:.2e} over {int(r.peaks_r) - 1} orbits "
                      f"(BDF2 {r.drift_b:.2e})" for r in pair.itertuples())
    tol = TOL["energy_ratio_symplectic"]
    return [_claim("RATTLE (symplectic) has no secular energy drift on the WNA orbit: |dE| < 0.1 % of BDF2's",
                   _SRC_DISSIPATIVE + " 'might be overcome by a symplectic integrator'", "< 0.001 x |dE_bdf2|",
                   f"max ratio {ratio:.2e} ({cases})", tol, below(ratio, tol),
                   "E = K + B_h + P A_h of RATTLE's chain of chords (its own discrete energy, which it conserves "
                   "up to a bounded O(dt^2) part), at the alpha peaks (same orbit phase)")]


def _rows_orbit(long_time, c, gr):
    """Per case, the orbit's peak and period against eq:ampEq, within 10 % plus the grid's share."""
    rows = []
    for (n, dp), g, seed_note in _orbit_runs(long_time, c):
        P = float(g["pressure"].iloc[0])
        e_peak, e_period, shift = grid_orbit_error(gr, int(n), P, c["alpha0"], int(c["nodes"]))
        if np.isfinite(e_peak):
            grid = (f"grid share at N = {c['nodes']}: threshold shifted by {shift:.3g} (growth_rates.csv), "
                    f"so eq:ampEq at dP - {shift:.3g} gives peak {e_peak:+.3f}, period {e_period:+.3f}")
        elif np.isfinite(shift):
            grid = (f"no grid share: the threshold shift at N = {c['nodes']}, {shift:.3g} (growth_rates.csv), "
                    f"is at least dP = {dp:g}: mode {n} is not unstable on this grid, the orbit is not eq:ampEq's")
        else:
            grid = f"no grid share: no growth run of mode {n} at N = {c['nodes']} in growth_rates.csv"
        pe = g["peak_rel_err"].abs().max()
        tol_p = TOL["orbit"] + abs(e_peak)
        rows.append(_claim(f"n={n}, dP={dp:g}: orbit peak alpha = alpha_max of the amplitude equation, every orbit",
                           "eq:ampEq, §III.C ('captures quantitatively' n = 2, 'qualitatively' n = 3)",
                           f"{g['alpha_max_theory'].iloc[0]:.4g} within 10 % + the grid's share",
                           f"{g['alpha_peak'].min():.4g}-{g['alpha_peak'].max():.4g} ({len(g)} peaks, worst "
                           f"{g['peak_rel_err'].iloc[int(np.argmax(g['peak_rel_err'].abs().to_numpy()))]:+.3f})",
                           f"{tol_p:.3g}", at_most(pe, tol_p),
                           f"{g['scheme'].iloc[0]} scheme, N={c['nodes']}, dt={c['dt']}; status {g['status'].iloc[0]}; "
                           f"{seed_note}{grid}; "
                           f"what is left for the amplitude equation: "
                           f"{(1 + g['peak_rel_err'].mean()) / (1 + e_peak) - 1:+.3f}"))
        te = g["period_rel_err"].abs().max()
        tol_t = TOL["orbit"] + abs(e_period)
        rows.append(_claim(f"n={n}, dP={dp:g}: orbit period = T~/sigma of the amplitude equation",
                           "eq:ampEq, eqn:tmuDefn", f"{g['period_theory'].iloc[0]:.4g} within 10 % + the grid's share",
                           f"{g['period'].min():.4g}-{g['period'].max():.4g} (worst {te:.3f})", f"{tol_t:.3g}",
                           at_most(te, tol_t),
                           "first period = 2 x time of the first peak (the orbit starts at rest at its minimum); "
                           f"{grid}; what is left for the amplitude equation: "
                           f"{(1 + g['period_rel_err'].mean()) / (1 + e_period) - 1:+.3f}"))
    return rows


def _rows_dissipation(df, c, gr):
    """Per case, BDF2's orbit peak falls behind the nondissipative scheme's, orbit after orbit."""
    src_a = _SRC_DISSIPATIVE
    rows = []
    for (n, dp), g in df.groupby(["n", "delta_pressure"]):
        gb = g[g["scheme"] == "bdf2"].set_index("orbit")["alpha_peak"]
        gn = g[g["scheme"] == "nondissipative"].set_index("orbit")["alpha_peak"]
        common = gb.index.intersection(gn.index)
        common = common[common > 0]
        if len(common) < 3:
            continue     # a trend needs 3 orbits (the n = 3 orbit reaches contact within 1-2)
        dev = (gn[common] - gb[common]) / gn[common]
        slope, lo, hi = _trend(np.asarray(common, float), dev.to_numpy(float))
        status = ", ".join(sorted(set(g["status"])))
        e_peak = grid_orbit_error(gr, int(n), float(g["pressure"].iloc[0]), c["alpha0"], int(c["nodes"]))[0]
        reach = (f"; at this rate BDF2's deficit reaches the grid's share of the peak ({abs(e_peak):.2g}) after "
                 f"~{abs(e_peak) / slope:.2g} orbits" if np.isfinite(e_peak) and slope > 0 else "")
        rows.append(_claim(f"n={n}, dP={dp:g}: BDF2's orbit peak falls behind the nondissipative scheme's, orbit "
                           "after orbit (its dissipation is secular)", src_a,
                           "slope of (alpha_nd - alpha_bdf2)/alpha_nd against the orbit number > 0 (95 % interval)",
                           f"{slope:.2e} [{lo:.2e}, {hi:.2e}] per orbit; deficit {dev.iloc[0]:.2e} -> {dev.iloc[-1]:.2e}",
                           "lower end > 0", above(lo, 0.0),
                           f"N={c['nodes']}, dt={c['dt']}, {len(common)} orbits, run status {status}; least squares "
                           f"with a Student-t interval of the slope; the first orbit's deficit is the start-up "
                           f"(BDF2's first step), the trend is the dissipation{reach}"))
    return rows


def _orbit_runs(df, c):
    r"""Per case, the run whose orbit eq:ampEq describes best: (case, peak rows, note).

    At N = ``nodes``, the smallest explicit seed of the other unstable mode (none if the case has
    none): mode m grows as :math:`a\cosh\sigma_m t` and is no part of the amplitude equation, so
    the run where it is smallest at the peak (its linear estimate is in the note) tests the orbit;
    the nondissipative scheme where it was run at that seed, else the first scheme.
    """
    df = df[df["nodes"] == c["nodes"]].dropna(subset=["alpha_peak"])
    amp = df["perturb_amplitude"] if "perturb_amplitude" in df else pd.Series(0.0, index=df.index)
    for (n, dp), g in df.assign(_a=amp).groupby(["n", "delta_pressure"]):
        g = g[g["_a"] == g["_a"].min()]
        g = g[g["scheme"] == ("nondissipative" if (g["scheme"] == "nondissipative").any() else g["scheme"].iloc[0])]
        g = g[g["run"] == g["run"].iloc[0]]
        note = ""
        a = float(g["_a"].iloc[0])
        if a > 0:
            m = int(g["perturb_mode"].iloc[0])
            sig = float(linear.growth_rate(m, float(g["pressure"].iloc[0])))
            t1 = float(g["t_peak"].iloc[0])
            note = (f"run with the smallest mode-{m} seed {a:g} (mode {m} at the first peak t = {t1:.3g}: "
                    f"~{a * math.cosh(sig * t1):.1e} by eq:Sigma, against alpha {float(g['alpha_peak'].iloc[0]):.3g}); ")
        yield (n, dp), g.drop(columns="_a"), note


def _main_runs(df, c):
    """The rows of the study's own runs: no explicit seed, or the first of ``perturb_amplitudes``."""
    if "perturb_amplitude" not in df:
        return df
    amps = c.get("perturb_amplitudes") or []
    keep = df["perturb_amplitude"] == 0
    if amps:
        keep |= np.isclose(df["perturb_amplitude"], float(amps[0]), rtol=1e-9, atol=0)
    return df[keep]


def contact_shift(amplitudes, contact_times):
    """Shift of t_contact per decade of the seed amplitude: minus the least-squares slope in log10(a)."""
    x = np.log10(np.asarray(amplitudes, float))
    return float(-np.polyfit(x, np.asarray(contact_times, float), 1)[0])


def _claims_seed_shift(df, c, growth_rates):
    r"""t_contact shifts by ln(10)/sigma_m per decade of the seed of the other unstable mode m.

    The seeded mode grows as :math:`a\cosh\sigma_m t` (`eq:Sigma` at the run's P) until it is
    large enough to end the orbit in self-contact; a seed ten times smaller needs
    :math:`\ln 10/\sigma_m` longer. The tolerance is what that linear statement neglects:
    contact is found at a step, so each t_contact is late by less than dt (the shift per
    decade, a difference over the fitted decades, by less than dt / decades); the grid's
    error of :math:`\sigma_m` at N (:func:`grid_shift` of mode m, measured); the modification
    of the growth rate by the orbit it grows on, second order in its amplitude,
    :math:`O(\alpha_{\max}^2)` (taken with unit coefficient); :math:`e^{-2\sigma_m t}` of the
    cosh, below 1e-15 at contact.
    """
    if "perturb_amplitude" not in df:
        return []
    g = df[(df["perturb_amplitude"] > 0) & (df["nodes"] == c["nodes"]) & (df["scheme"] == c["schemes"][0])]
    rows = []
    for (n, dp, m), h in g.groupby(["n", "delta_pressure", "perturb_mode"]):
        runs_ = h.drop_duplicates("run").sort_values("perturb_amplitude")
        hit = runs_[runs_["status"] == "contact"]
        P = float(runs_["pressure"].iloc[0])
        sigma = float(linear.growth_rate(int(m), P))
        expected = math.log(10.0) / sigma
        claim = (f"n={n}, dP={dp:g}: t_contact shifts by ln(10)/sigma_{m} per decade of the mode-{m} seed "
                 f"(sigma_{m} of eq:Sigma at P = {P:g})")
        ends = ", ".join(f"{r.perturb_amplitude:g}: {r.status} at t = {r.t_last:.4g}" for r in runs_.itertuples())
        if len(hit) < 2 or len(hit) < len(runs_):
            rows.append(_claim(claim, "eq:Sigma (linear growth from the seed)", f"{expected:.4g}",
                               f"not measured: {len(hit)} of {len(runs_)} seeded runs reached contact", "n/a",
                               at_most(np.nan, 0.0), ends))
            continue
        shift = contact_shift(hit["perturb_amplitude"], hit["contact_time"])
        decades = float(np.log10(hit["perturb_amplitude"].max() / hit["perturb_amplitude"].min()))
        quant = float(c["dt"]) / decades
        dp_m = grid_shift(growth_rates, int(m), int(c["nodes"]))
        if np.isfinite(dp_m) and P - dp_m > m * m - 1:
            grid = abs(sigma / float(np.sqrt(linear.sigma2(int(m), P - dp_m))) - 1) * expected
        else:
            grid = float("nan")
        amax = orbit_theory(int(n), P, c["alpha0"])[0]
        orbit_term = amax ** 2 * expected
        tol = quant + grid + orbit_term
        rows.append(_claim(claim, "eq:Sigma (linear growth from the seed), §III.A",
                           f"ln(10)/sigma_{m} = {expected:.4g}",
                           f"{shift:.4g} per decade (rel. {shift / expected - 1:+.2e}) over {len(hit)} seeds",
                           f"{tol:.2g}", at_most(abs(shift - expected), tol),
                           f"{c['schemes'][0]}, N={c['nodes']}, dt={c['dt']}; contact times: {ends}; least squares of "
                           f"t_contact on log10(a); tolerance = contact found at a step, dt/{decades:g} decades "
                           f"{quant:.2g} + grid error of sigma_{m} at N = {c['nodes']} {grid:.1e} (growth_rates.csv, "
                           f"threshold shift) + the orbit's O(alpha_max^2) change of the rate, "
                           f"alpha_max^2 ln(10)/sigma_{m} = {orbit_term:.2g}"))
    return rows


def _claims_n_independence(df, c, tables_growth=None):
    """The check case at ``check_nodes``: the same conclusions as at ``nodes``."""
    case = c["cases"][c["check_case"]]
    g = df[(df["n"] == case["n"]) & np.isclose(df["delta_pressure"], case["delta_pressure"])]
    g = g[g["scheme"] == "nondissipative"].dropna(subset=["alpha_peak"])
    lo, hi = g[g["nodes"] == c["nodes"]], g[g["nodes"] == c["check_nodes"]]
    if lo.empty or hi.empty:
        return []
    dpk = abs(hi["alpha_peak"].mean() / lo["alpha_peak"].mean() - 1)
    dT = abs(hi["period"].mean() / lo["period"].mean() - 1)
    # the grid's share predicted from the growth rates at both N (grid_shift): what the repeat should show
    gr = tables_growth
    P = float(g["pressure"].iloc[0])
    pred = [grid_orbit_error(gr, int(case["n"]), P, c["alpha0"], int(N)) for N in (c["nodes"], c["check_nodes"])]
    pk_pred = (1 + pred[1][0]) / (1 + pred[0][0]) - 1
    T_pred = (1 + pred[1][1]) / (1 + pred[0][1]) - 1
    tol = 0.02   # why: far below the 7 % / 2 % differences from eq:ampEq, so the comparison is N-independent
    return [_claim(f"n={case['n']}, dP={case['delta_pressure']:g}: orbit peak and period at N={c['check_nodes']} "
                   f"as at N={c['nodes']}", "Appendix A (discretisation error O(ds^2))", f"< {tol:g}",
                   f"peak {dpk:.2e}, period {dT:.2e}", tol, below(max(dpk, dT), tol),
                   f"peak {lo['alpha_peak'].mean():.4g} -> {hi['alpha_peak'].mean():.4g}, period "
                   f"{lo['period'].mean():.4g} -> {hi['period'].mean():.4g} (signed {hi['alpha_peak'].mean() / lo['alpha_peak'].mean() - 1:+.2e}, "
                   f"{hi['period'].mean() / lo['period'].mean() - 1:+.2e}; the threshold shift measured by the growth "
                   f"runs predicts {pk_pred:+.2e}, {T_pred:+.2e}); why 2 %: well below the "
                   "orbit's differences from eq:ampEq, so those do not depend on N")]


CLAIM_BUILDERS = (claims_long_time,)
