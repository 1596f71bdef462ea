r"""Mode selection under two time schemes: RATTLE's lobe counts beside BDF2's, seed by seed.

The ``geometric`` study (opt-in target ``snakemake geometric``; its runs are the plan group
of :func:`ringbuckle.pipeline.plan.opt_in_groups`): every Fig. 4 run (``mode_selection``
pressures and seeds, the noisy start `eq:Init_Conditions`) again with RATTLE
(:mod:`ringbuckle.integrate.rattle`, fixed macro steps at the run's ``dt``), and BDF2's
mode-statistics ensemble at the same pressures (the runs of ``mode_statistics``, shared).

Tables (builder :func:`tabulate_schemes`):

* ``mode_schemes.csv``: per (P, seed), the lobe count at first visibility (the count of
  Fig. 4, :func:`ringbuckle.analysis.measure.visible_time` at
  ``mode_selection.visible_threshold``) with each scheme, ``agreement`` equal/different,
  and the ensemble frequency of each count (how often BDF2's ensemble of that P shows it);
* ``mode_schemes_summary.csv``: per pressure and over all (``scope`` "all"): equal of
  compared, and the binomial test of RATTLE's seeds against the ensemble's probability of
  the fastest mode n* (`eq:Sigma`): RATTLE's k of m seeds at n* against the ensemble's p,
  within binomial error if p lies in the Wilson 95 % interval of k/m (per P), or if
  :math:`|k - \sum_P m_P p_P| \le z_{0.975}\sqrt{\sum_P m_P p_P(1-p_P)}` (over all).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..theory import linear
from . import measure
from .mode_statistics import Z95, wilson

__all__ = ["observed_count", "tabulate_schemes", "TABLE_BUILDERS"]

#: the scheme compared with the paper's BDF2
#: the scheme set beside BDF2 (:func:`ringbuckle.pipeline.plan.geometric_specs` plans its runs with it)
SCHEME = "rattle"


def observed_count(run, threshold):
    """(t_visible, lobe count) of a run at first visibility, as in Fig. 4 (``(nan, 0)`` if never)."""
    r = run.result
    return measure.visible_time(r.t, r.x, r.y, r.s, threshold=threshold)


def _seed_rows(runs, config):
    thr = config["mode_selection"]["visible_threshold"]
    seeds = set(int(s) for s in config["mode_selection"]["seeds"])
    obs, ensemble = {}, {}
    for run in runs:
        key = (float(run.spec["pressure"]), int(run.spec["seed"]))
        tv, nv = observed_count(run, thr)
        if run.spec.get("scheme", "bdf2") == "bdf2":
            ensemble[key] = nv
        if key[1] in seeds:
            obs[key + (run.spec.get("scheme", "bdf2"),)] = (tv, nv, run)
    rows = []
    for (P, seed) in sorted({k[:2] for k in obs}):
        (tb, nb, rb), (tr, nr, rr) = obs[(P, seed, "bdf2")], obs[(P, seed, SCHEME)]
        counts = np.array([n for (p, _), n in ensemble.items() if p == P and n > 0], dtype=int)
        share = (lambda n: float(np.mean(counts == n)) if counts.size else math.nan)
        n_star = int(linear.most_unstable_mode(P)[0])
        rows.append({"P": P, "seed": seed, "n_star": n_star,
                     "n_bdf2": int(nb), "n_rattle": int(nr), "agreement": "equal" if nb == nr else "different",
                     "t_visible_bdf2": tb, "t_visible_rattle": tr,
                     "p_ensemble_bdf2": share(nb), "p_ensemble_rattle": share(nr),
                     "p_ensemble_n_star": share(n_star), "ensemble_runs": int(counts.size),
                     "rattle_count_in_ensemble": bool(np.any(counts == nr)),
                     "run_bdf2": rb.rid, "status_bdf2": rb.status, "run_rattle": rr.rid, "status_rattle": rr.status})
    return pd.DataFrame(rows)


def _summary(df):
    """Per pressure and over all: equal of compared; RATTLE's n* fraction against the ensemble's."""
    rows, k_all, mean_all, var_all = [], 0, 0.0, 0.0
    for P, g in df.groupby("P", sort=True):
        m, k = len(g), int((g["n_rattle"] == g["n_star"]).sum())
        p = float(g["p_ensemble_n_star"].iloc[0])    # n*'s share of the ensemble's visible counts
        lo, hi = wilson(k, m)
        k_all, mean_all, var_all = k_all + k, mean_all + m * p, var_all + m * p * (1 - p)
        rows.append({"scope": f"P={P:g}", "P": P, "equal": int((g["agreement"] == "equal").sum()), "compared": m,
                     "rattle_n_star": k, "rattle_frac_n_star": k / m, "rattle_frac_lo": lo, "rattle_frac_hi": hi,
                     "ensemble_frac_n_star": p, "ensemble_runs": int(g["ensemble_runs"].iloc[0]),
                     "expected_n_star": m * p, "within_binomial": bool(lo <= p <= hi)})
    half = Z95 * math.sqrt(var_all)
    rows.append({"scope": "all", "P": math.nan, "equal": int((df["agreement"] == "equal").sum()),
                 "compared": len(df), "rattle_n_star": k_all, "rattle_frac_n_star": k_all / len(df),
                 "rattle_frac_lo": math.nan, "rattle_frac_hi": math.nan, "ensemble_frac_n_star": math.nan,
                 "ensemble_runs": int(df.drop_duplicates("P")["ensemble_runs"].sum()),
                 "expected_n_star": mean_all, "within_binomial": bool(abs(k_all - mean_all) <= half + 1e-12)})
    return pd.DataFrame(rows)


def tabulate_schemes(runs, config):
    """mode_schemes.csv (seed by seed) and mode_schemes_summary.csv (see the module docstring)."""
    df = _seed_rows(runs, config)
    return {"mode_schemes": df, "mode_schemes_summary": _summary(df)}


TABLE_BUILDERS = {"tabulate_schemes": tabulate_schemes}
