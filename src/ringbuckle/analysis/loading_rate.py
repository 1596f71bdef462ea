r"""The loading-rate study: the mode selected under a ramp, simulated and predicted.

After `eqn:sigmaDim` the paper resolves the paradox "inertia is needed to see
high modes, yet the selected mode does not depend on inertia" by the loading
rate: loaded slower than the growth time :math:`t_*/\sigma_{\max}`, the ring
selects a lower mode. The sweep runs the noisy circle `eq:Init_Conditions`
under :math:`P(t) = P_f\min(t/\tau,1)` (``ringbuckle simulate --ramp-time``)
for :math:`\tau\sigma_{\max}(P_f)` from 1e-2 to 1e2 and reads the lobe count
at first visibility (:func:`ringbuckle.analysis.measure.visible_time`),
beside the linear prediction of the same seed on the same frames
(:func:`ringbuckle.analysis.ramp.predict_ramp`).

Tables (:data:`TABLE_BUILDERS`)
    ``loading_rate.csv`` (one row per run) and ``loading_rate_prediction.csv``
    (the predicted median and quartiles over many seeds on a finer grid).
Claims (:mod:`ringbuckle.analysis.claims.loading_rate`)
    the sudden limit, the fall of the mode with slower loading, the crossover.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..io import RunStatus
from ..theory import linear
from ..theory.ramp import quasi_static_mode
from . import measure
from . import ramp as ramp_theory

__all__ = ["tau_sigma_grid", "run_length", "grid_crossover", "tabulate_loading_rate",
           "tabulate_loading_prediction", "TABLE_BUILDERS"]


#: the status of a row whose run never became visible (a table status beside the run statuses)
NOT_VISIBLE = "not_visible"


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
def _predictions(runs, threshold) -> list:
    """``(n, t_visible)`` of each run's seed by :func:`ringbuckle.analysis.ramp.predict_ramp`, on the
    frames the run would record without contact.

    Batched: the runs that share P_f, tau, N, eps and frames (they differ by seed) are one call of
    :func:`~ringbuckle.analysis.ramp.predicted_ramp_modes`, so the ramp's growth factors (Airy
    functions, :func:`ringbuckle.theory.ramp.ramp_growth`) are formed once per batch, not once per
    run; each seed's numbers are those of its own call (:func:`ringbuckle.analysis.predict.first_visible`
    treats every seed apart).
    """
    batches = {}
    for i, run in enumerate(runs):
        sp = run.spec
        key = (sp["pressure"], sp["ramp_time"], sp["nodes"], sp["eps"], sp["t_end"], sp["dt"], sp["save_every"])
        batches.setdefault(key, []).append(i)
    out = [None] * len(runs)
    for (P, tau, nodes, eps, t_end, dt, every), idx in batches.items():
        r = ramp_theory.predicted_ramp_modes(P, tau, nodes, eps, [runs[i].spec["seed"] for i in idx],
                                             threshold=threshold, times=measure.frame_times(t_end, dt, every))
        for i, n, t in zip(idx, r["n"], r["t_visible"]):
            out[i] = (int(n), float(t))
    return out


def tabulate_loading_rate(runs, config):
    """loading_rate.csv: per run (P_f, tau, seed) the observed and predicted lobe count at first visibility."""
    from .runs import num

    thr = config["mode_selection"]["visible_threshold"]
    rows = []
    for run, (n_p, t_p) in zip(runs, _predictions(runs, thr)):
        sp, r = run.spec, run.result
        P, tau = sp["pressure"], sp["ramp_time"]
        n_star, sig = linear.most_unstable_mode(P)
        tv, nv = measure.visible_time(r.t, r.x, r.y, r.s, threshold=thr)
        status = r.status if nv > 0 or r.status == RunStatus.FAILED else NOT_VISIBLE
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
    with the sweep's frames (:func:`run_length`, :func:`~ringbuckle.analysis.measure.frame_times`); plus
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
                                                 times=measure.frame_times(t_end, lr["dt"], every), coeffs=coeffs)
            n = r["n"][r["n"] > 0].astype(float)
            q1, med, q3 = np.percentile(n, [25, 50, 75]) if n.size else (np.nan,) * 3
            rows.append({"P_f": float(P), "tau_sigma": float(x), "tau": tau, "seeds": len(seeds),
                         "visible": int(n.size), "median": med, "q1": q1, "q3": q3,
                         "n_star": n_star, "n_quasi_static": quasi_static_mode(P), "N": lr["nodes"]})
    return {"loading_rate_prediction": pd.DataFrame(rows)}


TABLE_BUILDERS = {"tabulate_loading_rate": tabulate_loading_rate,
                  "tabulate_loading_prediction": tabulate_loading_prediction}
