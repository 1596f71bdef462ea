r"""Mode selection as statistics: seed ensembles, the linear prediction per seed.

Fig. 4's agreement between the observed lobe count and the most unstable
integer mode n* of `eq:Sigma` is a probability: which mode wins depends on how
close :math:`\sigma(n^*\pm1)` is to :math:`\sigma(n^*)` and on the noise of
`eq:Init_Conditions`. This module measures it on an ensemble of noise runs
(plan group ``mode_statistics``) and compares every run with the linear
prediction of the same seed (:mod:`ringbuckle.analysis.predict`: the same
initial state, the same frames, the same definitions of first visibility and
lobe count; that prediction, a function of the run specs alone, is :mod:`.mode_prediction`).

Tables (:func:`tabulate_mode_statistics`):

* ``mode_statistics.csv``: one row per (variant, P, seed): ``n_observed``,
  ``t_visible``, ``n_predicted``, ``t_predicted`` (`eq:Sigma`), ``n_predicted_grid``,
  ``t_predicted_grid`` (the same with the box scheme's rates on the run's N,
  :mod:`ringbuckle.model.dispersion`), ``n_star``, ``eps``, ``status``.
  Variants: ``main`` (N and threshold of the paper, 0.02), ``threshold=X``
  (the same runs reread at another visibility threshold, with the
  prediction at that threshold) and ``N=M`` (the N-sensitivity subset: the
  same run spec with only N changed: the N-check subset and the converged
  ensembles, ``mode_statistics.converged``), ``eps=X`` (the same seeds at another
  noise amplitude, ``mode_statistics.eps_variants``). `eq:Init_Conditions` draws one uniform
  number per node, so the same seed on another grid would be *another* noise
  realisation (with mode amplitudes scaling as N^-1/2); the N-sensitivity
  runs therefore draw the main run's noise on the main grid and resample it
  to their N (run parameter ``noise_nodes``,
  :func:`ringbuckle.model.initial.noise_radius`): after the consistent
  start's low-pass both grids start from the same shape up to O(ε Δs²), and
  the N rows compare seed by seed with the main rows (``n_observed_main``,
  the main count of the same (P, seed); ``noise_nodes``, the grid the noise
  was drawn on);
* ``mode_statistics_summary.csv``: per (variant, P) the fraction of runs
  with n = n* and with \|n − n*\| <= 1, the per-seed agreement of prediction
  and simulation, the per-seed agreement with the main count of the same seed
  (``same_as_main``, over the seeds visible in both: for an ``N=M`` variant the
  discretisation check, for a ``threshold=X`` variant the threshold's), each
  with a 95 % Wilson interval (:func:`wilson`), the mean of n − n*, and the
  predicted fractions over ``prediction_seeds`` seeds;
* ``mode_statistics_distribution.csv``: per (P, n) the observed and the
  predicted frequency (P(n | P) from ``prediction_seeds`` seeds, no solver; with
  `eq:Sigma` and with the grid's rates);
* ``mode_statistics_sensitivity.csv`` (:func:`sensitivity_table`): which conclusions
  change with N, eps and the threshold, against the main runs of the same seeds.

Statistics: the Wilson score interval for a binomial proportion, and for a
mean a Student-t interval (:func:`t_interval`) with a percentile bootstrap
(:func:`bootstrap_interval`) as a check.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..theory import linear
from . import measure
from .mode_prediction import (BATCH, _is_main_grid, _thresholds, predict_distribution, predict_runs,  # noqa: F401
                              predict_seeds, prediction_json, read_prediction, spec_frames)

__all__ = ["wilson", "t_interval", "bootstrap_interval", "spec_frames", "observe", "predict_seeds",
           "summarize_variant", "tabulate_mode_statistics", "TABLE_BUILDERS", "Z95"]

#: two-sided 95 % normal quantile, scipy.stats.norm.ppf(0.975) to the last bit (a literal: importing
#: scipy.stats costs 0.3 s in every analysis job; tests/test_mode_statistics.py checks the value)
Z95 = 1.959963984540054


def wilson(k, n, z=Z95):
    r"""Wilson score interval of a binomial proportion k/n.

    .. math:: \frac{\hat p + z^2/2n \pm z\sqrt{\hat p(1-\hat p)/n + z^2/4n^2}}{1 + z^2/n}

    Returns ``(nan, nan)`` for n = 0.
    """
    k, n = int(k), int(n)
    if n <= 0:
        return float("nan"), float("nan")
    if not 0 <= k <= n:
        raise ValueError(f"need 0 <= k <= n, got k = {k}, n = {n}")
    p = k / n
    den = 1.0 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return max(0.0, mid - half), min(1.0, mid + half)


def t_interval(x, level=0.95):
    """(mean, lo, hi): Student-t interval of the mean of x (nan if fewer than 2 values)."""
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    if x.size < 2:
        return (float(x.mean()) if x.size else float("nan")), float("nan"), float("nan")
    # scipy.stats.t.ppf is special.stdtrit (times scale 1, plus loc 0): the same bits without
    # importing scipy.stats (1.1 s of an analysis job; tests/test_mode_statistics.py checks it)
    from scipy import special

    m = float(x.mean())
    half = float(special.stdtrit(x.size - 1, 0.5 + level / 2) * x.std(ddof=1) / math.sqrt(x.size))
    return m, m - half, m + half


def bootstrap_interval(x, level=0.95, resamples=10000, seed=0):
    """(mean, lo, hi): percentile bootstrap interval of the mean (fixed seed: reproducible)."""
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    if x.size < 2:
        return (float(x.mean()) if x.size else float("nan")), float("nan"), float("nan")
    rng = np.random.default_rng(seed)
    means = x[rng.integers(0, x.size, size=(resamples, x.size))].mean(axis=1)
    a = (1 - level) / 2
    return float(x.mean()), float(np.quantile(means, a)), float(np.quantile(means, 1 - a))


#: the (T, N) arrays of a run the tables read (:func:`observe`): the pipeline loads only these
#: (``ringbuckle.io.load_run(path, fields)``)
FIELDS_READ = ("x", "y")


def observe(run, thresholds):
    """{threshold: (t_visible, n)} of one run, by :func:`measure.visible_time`.

    The radial deviation :math:`D(t)` of every frame is computed once, not once per threshold:
    ``visible_time`` is called on the frames that bracket each threshold's first crossing only
    (the one before it and the first at or above it), where it computes the same rows of D
    (row by row, bit for bit) and returns what it returns on the whole run.
    """
    r = run.result
    D = np.max(np.abs(measure.radial_deviation(r.x, r.y)), axis=-1)
    out = {}
    for thr in thresholds:
        above = np.nonzero(D >= thr)[0]
        if above.size == 0:
            out[thr] = measure.visible_time(r.t[:0], r.x[:0], r.y[:0], threshold=thr)
            continue
        frames = slice(max(int(above[0]) - 1, 0), int(above[0]) + 1)
        out[thr] = measure.visible_time(r.t[frames], r.x[frames], r.y[frames], threshold=thr)
    return out


def _prop(mask):
    mask = np.asarray(mask, bool)
    k, n = int(mask.sum()), int(mask.size)
    lo, hi = wilson(k, n)
    return (k / n if n else float("nan")), lo, hi, k, n


def summarize_variant(df):
    """Per-P summary rows of one variant of mode_statistics.csv (see the module docstring)."""
    rows = []
    for P, g in df.groupby("P", sort=True):
        seen = g[g["n_observed"] > 0]
        n_obs = seen["n_observed"].to_numpy(int)
        n_star = int(g["n_star"].iloc[0])
        f0 = _prop(n_obs == n_star)
        f1 = _prop(np.abs(n_obs - n_star) <= 1)
        both = seen[seen["n_predicted"] > 0]
        fa = _prop(both["n_observed"].to_numpy(int) == both["n_predicted"].to_numpy(int))
        both_g = seen[seen["n_predicted_grid"] > 0]
        fg = _prop(both_g["n_observed"].to_numpy(int) == both_g["n_predicted_grid"].to_numpy(int))
        # the grid's share of the mismatches: runs the continuum prediction misses and sigma_h predicts
        miss = both[(both["n_observed"] != both["n_predicted"]) & (both["n_predicted_grid"] > 0)]
        grid_fixes = int((miss["n_observed"] == miss["n_predicted_grid"]).sum())
        grid_breaks = int(((both_g["n_observed"] != both_g["n_predicted_grid"])
                           & (both_g["n_observed"] == both_g["n_predicted"])).sum())
        modes, counts = np.unique(n_obs, return_counts=True)
        paired = seen[seen["n_observed_main"] > 0]          # visible in both runs of the seed
        fm = _prop(paired["n_observed"].to_numpy(int) == paired["n_observed_main"].to_numpy(int))
        rows.append({"variant": g["variant"].iloc[0], "P": float(P), "n_star": n_star,
                     "n_c": float(linear.continuous_mode(P)), "runs": len(g), "visible": len(seen),
                     "frac_n_star": f0[0], "frac_n_star_lo": f0[1], "frac_n_star_hi": f0[2],
                     "frac_within_1": f1[0], "frac_within_1_lo": f1[1], "frac_within_1_hi": f1[2],
                     "agreement": fa[0], "agreement_lo": fa[1], "agreement_hi": fa[2], "agree": fa[3],
                     "compared": fa[4],
                     "agreement_grid": fg[0], "agreement_grid_lo": fg[1], "agreement_grid_hi": fg[2],
                     "agree_grid": fg[3], "compared_grid": fg[4],
                     "mismatches": int(fa[4] - fa[3]), "mismatches_fixed_by_grid": grid_fixes,
                     "matches_broken_by_grid": grid_breaks,
                     "mean_n_minus_n_star": float(np.mean(n_obs - n_star)) if len(n_obs) else np.nan,
                     "mean_predicted_minus_n_star": float(np.mean(both["n_predicted"] - n_star)) if len(both) else np.nan,
                     "mean_predicted_grid_minus_n_star":
                         float(np.mean(both_g["n_predicted_grid"] - n_star)) if len(both_g) else np.nan,
                     "same_as_main": fm[0], "same_as_main_lo": fm[1], "same_as_main_hi": fm[2],
                     "same": fm[3], "compared_main": fm[4],
                     "observed": ";".join(f"{m}:{c}" for m, c in zip(modes, counts)),
                     "median_t_visible": float(seen["t_visible"].median()) if len(seen) else np.nan,
                     "statuses": ";".join(f"{k}:{v}" for k, v in sorted(g["status"].value_counts().items()))})
    return rows


def _run_rows(runs, config, pred):
    """The rows of mode_statistics.csv (before sorting) and the main count of each (P, seed)."""
    main_thr, thresholds = _thresholds(config)
    main_nodes, main_eps = int(config["resolution"]["nodes"]), float(config["noise"]["eps"])
    rows, by_key, n_stars = [], {}, {}
    for run in runs:
        P, seed, N = run.spec["pressure"], int(run.spec["seed"]), int(run.spec["nodes"])
        eps = float(run.spec["eps"])
        obs = observe(run, thresholds if _is_main_grid(run.spec, config) else [main_thr])
        if P not in n_stars:                 # a root search per pressure, not per run
            n_stars[P] = int(linear.most_unstable_mode(P)[0])
        n_star = n_stars[P]
        for thr, (tv, nv) in obs.items():
            npred, tpred, npred_g, tpred_g = pred[(run.rid, thr)]
            if N != main_nodes:
                variant = f"N={N}"
            elif eps != main_eps:
                variant = f"eps={eps:g}"
            else:
                variant = "main" if thr == main_thr else f"threshold={thr:g}"
            rows.append({"variant": variant, "P": P, "seed": seed, "n_observed": int(nv), "t_visible": tv,
                         "n_predicted": npred, "t_predicted": tpred,
                         "n_predicted_grid": npred_g, "t_predicted_grid": tpred_g, "n_star": n_star,
                         "threshold": thr, "N": N, "eps": eps, "noise_nodes": int(run.spec.get("noise_nodes") or N),
                         "dt": run.spec["dt"], "t_end": run.spec["t_end"],
                         "save_every": run.spec["save_every"], **run.base()})
            if variant == "main":
                by_key[(P, seed)] = nv
    return rows, by_key


def _distribution_rows(P, g, n_pred, n_grid, S):
    """mode_statistics_distribution.csv rows of one pressure (``g``: its main rows)."""
    n_star = int(g["n_star"].iloc[0])
    obs = g[g["n_observed"] > 0]["n_observed"].to_numpy(int)
    rows = []
    for n in sorted(set(n_pred[n_pred > 0]) | set(n_grid[n_grid > 0]) | set(obs)):
        k_obs = int((obs == n).sum())
        lo, hi = wilson(k_obs, obs.size)
        rows.append({"P": float(P), "n": int(n), "n_star": n_star, "observed_count": k_obs,
                     "observed_fraction": k_obs / obs.size if obs.size else np.nan,
                     "observed_lo": lo, "observed_hi": hi,
                     "predicted_count": int((n_pred == n).sum()), "predicted_fraction": float(np.mean(n_pred == n)),
                     "predicted_grid_count": int((n_grid == n).sum()),
                     "predicted_grid_fraction": float(np.mean(n_grid == n)),
                     "prediction_seeds": S})
    return rows


def _predicted_summary(P, n_star, n_pred, n_grid, S):
    """The prediction columns of one main row of mode_statistics_summary.csv."""
    return {"variant": "main", "P": float(P), "predicted_frac_n_star": float(np.mean(n_pred == n_star)),
            "predicted_frac_within_1": float(np.mean(np.abs(n_pred - n_star) <= 1)),
            "predicted_never_visible": int((n_pred == 0).sum()),
            "predicted_mean_n_minus_n_star": float(np.mean(n_pred[n_pred > 0] - n_star)),
            "predicted_grid_frac_n_star": float(np.mean(n_grid == n_star)),
            "predicted_grid_frac_within_1": float(np.mean(np.abs(n_grid - n_star) <= 1)),
            "predicted_grid_mean_n_minus_n_star": float(np.mean(n_grid[n_grid > 0] - n_star)),
            "prediction_seeds": S}


def tabulate_mode_statistics(runs, config, prediction=None):
    """mode_statistics.csv, mode_statistics_summary.csv, mode_statistics_distribution.csv and
    mode_statistics_sensitivity.csv.

    ``prediction``: ``(runs, distribution)`` of :func:`read_prediction` (the pipeline computes it
    beside the simulations, rule ``tabulate_mode_prediction``); computed here from the runs' specs
    if not given (:func:`predict_runs`, :func:`predict_distribution`).
    """
    if prediction is None:
        specs = [(run.rid, run.spec) for run in runs]
        prediction = ({row[:2]: row[2:] for row in predict_runs(specs, config)},
                      predict_distribution(specs, config))
    pred, dist_pred = prediction
    rows, by_key = _run_rows(runs, config, pred)
    df = pd.DataFrame(rows).sort_values(["variant", "P", "seed"], kind="stable").reset_index(drop=True)
    # every row carries the main count of the same (P, seed): the N-sensitivity runs start from the
    # main run's noise (drawn on the main grid, resampled: plan.ensemble_spec), so an N row and its
    # main row differ only by the grid and compare seed by seed
    df["n_observed_main"] = [by_key.get((p, s), 0) for p, s in zip(df["P"], df["seed"])]
    summary = pd.DataFrame([r for _, g in df.groupby("variant", sort=True) for r in summarize_variant(g)])
    # the no-solver prediction over many seeds, on the frames of the main ensemble's runs
    S = int(config["mode_statistics"]["prediction_seeds"])
    dist, pred_cols = [], []
    for P, g in df[df["variant"] == "main"].groupby("P", sort=True):
        n_pred, n_grid = dist_pred[P]
        dist += _distribution_rows(P, g, n_pred, n_grid, S)
        pred_cols.append(_predicted_summary(P, int(g["n_star"].iloc[0]), n_pred, n_grid, S))
    summary = summary.merge(pd.DataFrame(pred_cols), on=["variant", "P"], how="left")
    return {"mode_statistics": df, "mode_statistics_summary": summary,
            "mode_statistics_distribution": pd.DataFrame(dist),
            "mode_statistics_sensitivity": sensitivity_table(df)}


#: the conclusions the sensitivity table tests at every variant, each read as in claims.statistics:
#: within one lobe in >= 95 % (Wilson upper end reaches it), n* in a majority (upper end above 1/2),
#: a bias towards fewer lobes (Student-t upper end below 0)
CONCLUSIONS = ("within_1", "majority_n_star", "fewer_lobes")


def _conclusions(g):
    """(numbers, verdicts) of the three conclusions on one set of visible rows."""
    obs = g["n_observed"].to_numpy(int)
    err = obs - g["n_star"].to_numpy(int)
    f1, f0 = _prop(np.abs(err) <= 1), _prop(err == 0)
    m, lo, hi = t_interval(err)
    num = {"frac_within_1": f1[0], "frac_within_1_lo": f1[1], "frac_within_1_hi": f1[2],
           "frac_n_star": f0[0], "frac_n_star_lo": f0[1], "frac_n_star_hi": f0[2],
           "mean_n_minus_n_star": m, "mean_lo": lo, "mean_hi": hi}
    verdict = {"within_1": bool(f1[2] >= 0.95), "majority_n_star": bool(f0[2] > 0.5),
               "fewer_lobes": bool(np.isfinite(hi) and hi < 0)}
    return num, verdict


def sensitivity_table(df):
    r"""mode_statistics_sensitivity.csv: which conclusions depend on N, eps and the threshold.

    One row per variant (``N=M``, ``eps=X``, ``threshold=X``) and pressure group (each P, and
    ``pooled`` over the variant's pressures above LARGE_P): the three :data:`CONCLUSIONS` on the
    variant's visible runs and on the main runs of the same (P, seed), the per-seed linear
    predictions (eq:Sigma, and the grid's sigma_h) of the variant's bias, and ``depends``: the
    conclusions whose verdict differs from the main runs' on the same seeds.
    """
    rows = []
    main = df[(df["variant"] == "main") & (df["n_observed"] > 0)].set_index(["P", "seed"])
    for variant, g in df[df["variant"] != "main"].groupby("variant", sort=True):
        kind, value = variant.split("=")
        seen = g[g["n_observed"] > 0]
        groups = [(f"{P:g}", h) for P, h in seen.groupby("P", sort=True)]
        big = seen[seen["P"] > linear.LARGE_P]
        if big["P"].nunique() > 1:
            groups.append(("pooled", big))
        for label, h in groups:
            ref = main.reindex(pd.MultiIndex.from_arrays([h["P"], h["seed"]])).dropna(subset=["n_observed"])
            num, ver = _conclusions(h)
            rnum, rver = _conclusions(ref.reset_index()) if len(ref) else ({}, {})
            pred = h[h["n_predicted"] > 0]
            pred_g = h[h["n_predicted_grid"] > 0]
            rows.append({"parameter": kind, "value": float(value), "variant": variant, "P": label,
                         "pressures": ";".join(f"{p:g}" for p in sorted(set(h["P"]))), "runs": len(h),
                         **num,
                         "predicted_mean_n_minus_n_star": float((pred["n_predicted"] - pred["n_star"]).mean()),
                         "predicted_grid_mean_n_minus_n_star":
                             float((pred_g["n_predicted_grid"] - pred_g["n_star"]).mean()),
                         **{f"main_{k}": v for k, v in rnum.items()},
                         **{f"holds_{k}": v for k, v in ver.items()},
                         "depends": ";".join(k for k in CONCLUSIONS if rver and ver[k] != rver[k]) or "none"})
    return pd.DataFrame(rows)


TABLE_BUILDERS = {"tabulate_mode_statistics": tabulate_mode_statistics}
