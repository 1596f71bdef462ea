r"""Claims of the loading-rate study: the sudden limit, the fall of the mode with slower loading, the crossover.

Rows from ``loading_rate.csv`` (the simulated and predicted lobe counts per run,
:func:`ringbuckle.analysis.loading_rate.tabulate_loading_rate`), ``loading_rate_prediction.csv``
and, for the sudden-load comparison, ``mode_selection.csv``.
"""

from __future__ import annotations

import math

import numpy as np

from ...theory.ramp import quasi_static_mode
from ..loading_rate import grid_crossover
from .rows import above, all_of, at_most, below, claim_row, within

#: A crossover read on the sweep grid is known to one grid step; the comparison allows that
#: step in log10 (1/3 for 13 points per 4 decades) plus this slack: tau is stored to 6 significant
#: digits (:func:`~ringbuckle.analysis.loading_rate.run_length`), so tau sigma_max is off the grid
#: by up to 5e-6.
GRID_SLACK = 1e-4
#: The paper's own accuracy on the selected mode (§III.A: "an error in n of 1" at large n).
MODE_TOL = 1


_SOURCE = "conclusion after eqn:sigmaDim (loading rate below eqn:sigmaDim selects lower modes)"


#: where the tolerances come from
WHY = ("lobe counts: +-1, the paper's own 'error in n of 1' (§III.A); crossovers: one step of the "
       "sweep's tau sigma_max grid, its resolution; the rise near tau sigma_max ~ 2: its sign, as the "
       "linear prediction gives it")


def _claim(claim, expected, measured, tolerance, verdict, note=""):
    return claim_row(claim, _SOURCE, expected, measured, tolerance, verdict, WHY, note)


def _medians(g, col):
    """Median over seeds per tau_sigma (seeds never visible are left out), ordered by tau_sigma."""
    m = g.dropna(subset=[col]).groupby("tau_sigma")[col].median()
    return m.reindex(sorted(g["tau_sigma"].unique()))


def _claims_loading_rate(tables, config):
    df = tables["loading_rate"]
    pred = tables.get("loading_rate_prediction")
    ms = tables.get("mode_selection")
    out = []
    step = math.log10(config["loading_rate"]["tau_sigma_max"] / config["loading_rate"]["tau_sigma_min"]) / max(
        1, int(config["loading_rate"]["tau_sigma_count"]) - 1)
    for P, g in df.groupby("P_f"):
        n_star = int(g["n_star"].iloc[0])
        sim = _medians(g, "n_observed")
        lin = _medians(g, "n_predicted")
        x = np.asarray(sim.index, float)
        fast, slow = g[g["tau_sigma"] == x[0]], g[g["tau_sigma"] == x[-1]]
        nf = fast["n_observed"].dropna().astype(float)
        seeds = len(fast)
        # 1. the sudden limit
        m0, p0 = float(sim.iloc[0]), float(lin.iloc[0])
        ms_note = ""
        if ms is not None and len(ms[ms["P"] == P]):
            ms_P = ms[ms["P"] == P]["n_observed"].dropna().astype(float)
            ms_note = f"; sudden-load runs (mode_selection.csv, N = 256): median {ms_P.median():g} of {len(ms_P)}"
        out.append(_claim(f"P_f = {P:g}: the fastest ramp (tau sigma_max = {x[0]:.3g}) selects the sudden-load mode",
                          f"n* = {n_star}; linear prediction (same seeds) median {p0:g}",
                          f"median {m0:g} over {len(nf)} of {seeds} seeds (IQR {nf.quantile(.25):g}-{nf.quantile(.75):g})",
                          MODE_TOL, all_of(within(m0, n_star, MODE_TOL), within(m0, p0, MODE_TOL)),
                          "tolerance: the paper's error in n of 1 (§III.A)" + ms_note))
        # 2. slower loading lowers the mode
        ns = slow["n_observed"].dropna().astype(float)
        both = fast.merge(slow, on="seed", suffixes=("_f", "_s")).dropna(subset=["n_observed_f", "n_observed_s"])
        lower = int((both["n_observed_s"] < both["n_observed_f"]).sum())
        m_slow = float(sim.iloc[-1])
        out.append(_claim(f"P_f = {P:g}: slower loading lowers the mode (tau sigma_max {x[0]:.3g} -> {x[-1]:.3g})",
                          f"median falls; linear prediction {p0:g} -> {float(lin.iloc[-1]):g}, "
                          f"quasi-static limit {quasi_static_mode(P)}",
                          f"median {m0:g} -> {m_slow:g}; lower in {lower} of {len(both)} seeds",
                          "strict fall of the median", below(m_slow, m0),
                          f"{len(ns)} of {len(slow)} slow-ramp seeds visible"))
        # 3. the crossover, both definitions
        for which in ("first", "last"):
            xs = grid_crossover(x, sim.values, which)
            xp = grid_crossover(x, lin.values, which)
            note = f"simulated and predicted read on the sweep grid ({len(x)} values, same seeds)"
            if pred is not None and len(pred[pred["P_f"] == P]):
                gp = pred[pred["P_f"] == P].sort_values("tau_sigma")
                xm = grid_crossover(gp["tau_sigma"].values, gp["median"].values, which)
                note += f"; over {int(gp['seeds'].iloc[0])} seeds on {len(gp)} values: {xm:.3g}"
            # nan (never crossed) in either: log10 is nan and the verdict fails
            gap = abs(math.log10(xs / xp)) if xs > 0 and xp > 0 else float("nan")
            out.append(_claim(f"P_f = {P:g}: crossover tau sigma_max where the median mode has fallen by one ({which})",
                              f"{xp:.3g} (linear prediction)", f"{xs:.3g}",
                              f"one grid step (factor {10 ** step:.3g})", at_most(gap, step + GRID_SLACK), note))
        # the predicted rise near tau sigma_max ~ 2 (the theory's, not the paper's, statement)
        i = int(np.argmin(np.abs(np.log(x / 2.0))))
        rise_p, rise_s = float(lin.iloc[i]) - p0, float(sim.iloc[i]) - m0
        out.append(_claim(f"P_f = {P:g}: the median rises above the sudden-load mode near tau sigma_max = {x[i]:.3g}",
                          f"linear prediction: {rise_p:+g}", f"{rise_s:+g}", "same sign (rise > 0)",
                          # same sign: both > 0 or both <= 0
                          above(rise_s, 0.0) if rise_p > 0 else at_most(rise_s, 0.0),
                          "a prediction of the linear theory (crossing phases, ringbuckle.theory.ramp), "
                          "not a statement of the paper"))
    return out


CLAIM_BUILDERS = (_claims_loading_rate,)
