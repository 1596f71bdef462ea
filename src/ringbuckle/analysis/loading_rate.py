r"""The loading-rate study: the mode selected under a ramp, simulated and predicted.

After `eqn:sigmaDim` the paper resolves the paradox "inertia is needed to see
high modes, yet the selected mode does not depend on inertia" by the loading
rate: loaded slower than the growth time :math:`t_*/\sigma_{\max}`, the ring
selects a lower mode. The sweep runs the noisy circle `eq:Init_Conditions`
under :math:`P(t) = P_f\min(t/\tau,1)` (``ringbuckle simulate --ramp-time``)
for :math:`\tau\sigma_{\max}(P_f)` from 1e-2 to 1e2 and reads the lobe count
at first visibility (:func:`ringbuckle.analysis.diagnostics.visible_time`),
beside the linear prediction of the same seed on the same frames
(:func:`ringbuckle.analysis.ramp.predict_ramp`).

Tables (:data:`TABLE_BUILDERS`)
    ``loading_rate.csv`` (one row per run) and ``loading_rate_prediction.csv``
    (the predicted median and quartiles over many seeds on a finer grid).
Claims (:data:`CLAIM_BUILDERS`)
    the sudden limit, the fall of the mode with slower loading, the crossover.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..theory import linear
from ..theory.ramp import quasi_static_mode
from . import ramp as ramp_theory

__all__ = ["tau_sigma_grid", "run_length", "frame_times", "grid_crossover", "tabulate_loading_rate",
           "tabulate_loading_prediction", "TABLE_BUILDERS", "CLAIM_BUILDERS"]

#: A crossover read on the sweep grid is known to one grid step; the comparison allows that
#: step in log10 (1/3 for 13 points per 4 decades) plus this slack: tau is stored to 6
#: significant digits (:func:`run_length`), so tau sigma_max is off the grid by up to 5e-6.
GRID_SLACK = 1e-4
#: The paper's own accuracy on the selected mode (§III.A: "an error in n of 1" at large n).
MODE_TOL = 1


def _sig(x, digits=6):
    """x rounded to ``digits`` significant digits (what a run id shows: equal ids, equal specs)."""
    return float(f"{x:.{digits}g}")


def tau_sigma_grid(cfg_lr) -> np.ndarray:
    r"""The :math:`\tau\sigma_{\max}` values of the sweep: ``count`` log-spaced in [min, max]."""
    return np.logspace(math.log10(cfg_lr["tau_sigma_min"]), math.log10(cfg_lr["tau_sigma_max"]),
                       int(cfg_lr["tau_sigma_count"]))


def run_length(p_final, tau_sigma, cfg_lr):
    r"""(tau, t_end, save_every) of one sweep run.

    :math:`\tau` = ``tau_sigma`` / :math:`\sigma_{\max}(P_f)`; the run lasts
    :math:`t_{\rm end} = \tau` + ``margin_sigma`` growth times (the linear
    prediction is visible by :math:`\tau + 4.6/\sigma_{\max}` at the latest on
    the report's grid, measured, so 8 leaves room; self-contact, soon after
    visibility, usually stops the run first); frames every ``frame_sigma``
    growth times (at least one step).
    """
    sig = linear.sigma_max(p_final)
    if sig <= 0:
        raise ValueError(f"the ring is stable at P = {p_final} (P <= 3): no loading-rate run")
    dt = float(cfg_lr["dt"])
    tau = _sig(tau_sigma / sig)
    t_end = _sig(tau + cfg_lr["margin_sigma"] / sig)
    save_every = max(1, int(round(cfg_lr["frame_sigma"] / (sig * dt))))
    return tau, t_end, save_every


def frame_times(t_end, dt, save_every) -> np.ndarray:
    """The frames a run records (t = 0, every ``save_every``-th step, the last step), contact ignored."""
    steps = max(1, int(round(t_end / dt)))
    j = np.arange(0, steps + 1, save_every)
    if j[-1] != steps:
        j = np.append(j, steps)
    return j * float(dt)


def grid_crossover(tau_sigma, medians, which="first"):
    r"""Crossover read on a grid: the :math:`\tau\sigma` where the median has fallen by one.

    ``medians`` are ordered as ``tau_sigma`` (increasing); the reference is the
    median at the smallest value (the sudden limit, :math:`m_0`). ``which``:
    ``"first"`` the first value with median :math:`\le m_0-1`; ``"last"`` the
    first value from which it stays :math:`\le m_0-1` to the end (the
    definitions of :func:`ringbuckle.analysis.ramp.crossover`, without the
    bisection: a simulated median is known only on the grid). NaN if never.
    """
    x = np.asarray(tau_sigma, float)
    m = np.asarray(medians, float)
    down = m <= m[0] - 1
    if which == "first":
        idx = np.nonzero(down)[0]
        return float(x[idx[0]]) if idx.size else float("nan")
    if which != "last":
        raise ValueError(f"which must be 'first' or 'last', got {which!r}")
    if not down[-1]:
        return float("nan")
    up = np.nonzero(~down)[0]
    return float(x[up[-1] + 1]) if up.size else float(x[0])


# ------------------------------------------------------------------------------- tables
def tabulate_loading_rate(runs, config):
    """loading_rate.csv: per run (P_f, tau, seed) the observed and predicted lobe count at first visibility."""
    from . import diagnostics
    from .runs import num

    thr = config["mode_selection"]["visible_threshold"]
    rows = []
    for run in runs:
        sp, r = run.spec, run.result
        P, tau = sp["pressure"], sp["ramp_time"]
        n_star, sig = linear.most_unstable_mode(P)
        tv, nv = diagnostics.visible_time(r.t, r.x, r.y, r.s, threshold=thr)
        # the prediction reads the same seed on the frames the run would record without contact
        times = frame_times(sp["t_end"], sp["dt"], sp["save_every"])
        n_p, t_p = ramp_theory.predict_ramp(P, tau, sp["nodes"], sp["eps"], sp["seed"], threshold=thr,
                                            times=times)
        status = r.status if nv > 0 or r.status == "failed" else "not_visible"
        rows.append({"P_f": P, "tau": tau, "tau_sigma": tau * float(sig), "seed": sp["seed"],
                     "n_observed": nv if nv > 0 else np.nan, "t_visible": tv,
                     "n_predicted": n_p if n_p > 0 else np.nan, "t_predicted": t_p, "status": status,
                     "n_star": int(n_star), "sigma_max": float(sig), "N": sp["nodes"], "dt": sp["dt"],
                     "t_end": sp["t_end"], "contact_time": num(r.meta.get("contact_time")),
                     "t_last": float(r.t[-1]), "run": run.rid})
    df = pd.DataFrame(rows).sort_values(["P_f", "tau", "seed"], kind="stable")
    for c in ("n_observed", "n_predicted"):
        df[c] = df[c].astype("Int64")
    return {"loading_rate": df}


def tabulate_loading_prediction(runs, config):
    r"""loading_rate_prediction.csv: predicted median and quartiles of the mode over many seeds.

    On ``prediction_points`` values of :math:`\tau\sigma_{\max}` spanning the
    sweep, for seeds ``0 .. prediction_seeds - 1`` at the sweep's N and eps,
    with the sweep's frames (:func:`run_length`, :func:`frame_times`); plus
    :math:`n_*` and the quasi-static limit.
    """
    lr = config["loading_rate"]
    eps = config["noise"]["eps"]
    thr = config["mode_selection"]["visible_threshold"]
    seeds = range(int(lr["prediction_seeds"]))
    grid = np.logspace(math.log10(lr["tau_sigma_min"]), math.log10(lr["tau_sigma_max"]),
                       int(lr["prediction_points"]))
    rows = []
    for P in lr["pressures"]:
        coeffs = np.array([ramp_theory.noise_predict.initial_modes(P, lr["nodes"], eps, s) for s in seeds])
        n_star = int(linear.most_unstable_mode(P)[0])
        for x in grid:
            tau, t_end, every = run_length(P, x, lr)
            r = ramp_theory.predicted_ramp_modes(P, tau, lr["nodes"], eps, seeds, threshold=thr,
                                                 times=frame_times(t_end, lr["dt"], every), coeffs=coeffs)
            n = r["n"][r["n"] > 0].astype(float)
            q1, med, q3 = np.percentile(n, [25, 50, 75]) if n.size else (np.nan,) * 3
            rows.append({"P_f": float(P), "tau_sigma": float(x), "tau": tau, "seeds": len(seeds),
                         "visible": int(n.size), "median": med, "q1": q1, "q3": q3,
                         "n_star": n_star, "n_quasi_static": quasi_static_mode(P), "N": lr["nodes"]})
    return {"loading_rate_prediction": pd.DataFrame(rows)}


TABLE_BUILDERS = {"tabulate_loading_rate": tabulate_loading_rate,
                  "tabulate_loading_prediction": tabulate_loading_prediction}


# ------------------------------------------------------------------------------- claims
_SOURCE = "conclusion after eqn:sigmaDim (loading rate below eqn:sigmaDim selects lower modes)"


#: where the tolerances come from
WHY = ("lobe counts: +-1, the paper's own 'error in n of 1' (§III.A); crossovers: one step of the "
       "sweep's tau sigma_max grid, its resolution; the rise near tau sigma_max ~ 2: its sign, as the "
       "linear prediction gives it")


def _claim(claim, expected, measured, tolerance, verdict, note=""):
    from .claims import claim_row

    return claim_row(claim, _SOURCE, expected, measured, tolerance, verdict, WHY, note)


def _medians(g, col):
    """Median over seeds per tau_sigma (seeds never visible are left out), ordered by tau_sigma."""
    m = g.dropna(subset=[col]).groupby("tau_sigma")[col].median()
    return m.reindex(sorted(g["tau_sigma"].unique()))


def _claims_loading_rate(tables, config):
    df = tables["loading_rate"]
    pred = tables.get("loading_rate_prediction")
    ms = tables.get("mode_selection")
    from .claims import above, all_of, at_most, below, within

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
