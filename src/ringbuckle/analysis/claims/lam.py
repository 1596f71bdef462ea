"""Claims on lambda(s, t) of Fig. 9: agreement with the weakly nonlinear prediction, asymmetry, crest splitting."""

from __future__ import annotations

import numpy as np

from .. import measure
from .rows import TOL, _claim, above, all_of, at_least, at_most

def _n_peaks(values):
    """Number of local maxima of a periodic signal with prominence >= 2 % of its range."""
    v = np.asarray(values, float)
    return int(measure.periodic_peaks(v, 0.02 * np.ptp(v)).size)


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
                  f"({times[0]:g} <= t <= {times[-1]:g})", f"{worst:.3f}", TOL["well"], at_most(worst, TOL["well"]),
                  "well", f"{status}; {listing}"),
           _claim(f"the agreement of lambda is best at early times (P = {P:g})",
                  "§III.D ('very good, particularly at early times')",
                  f"error at the first plotted instant t = {times[0]:g} <= 0.1 and the smallest",
                  f"{every[times[0]]:.3f} (smallest: {min(every.values()):.3f})", TOL["well"],
                  all_of(at_most(every[times[0]], TOL["well"]), at_most(every[times[0]], min(every.values()))), "well",
                  "'early' read as the first instant of Fig. 9 (t = 1/2), fixed by the paper's sampling")]
    asym = {float(t): _asymmetry(g["lam_num"], lam0) for t, g in df.groupby("t")}
    asym_w = {float(t): _asymmetry(g["lam_wna"], lam0) for t, g in df.groupby("t")}
    t_last = times[-1]
    out.append(_claim(f"lambda is not up-down symmetric at t = O(1) (P = {P:g}, n = {n})",
                      "Fig. 9 caption, §III.D", "|max + min| / (max - min) of lambda - lambda_0 >= 0.1 "
                      f"at the last plotted instant t = {t_last:g}", f"{asym[t_last]:+.3f}", TOL["well"],
                      at_least(abs(asym[t_last]), TOL["well"]), "well",
                      "numerics " + ", ".join(f"t={t:g}: {v:+.3f}" for t, v in asym.items())))
    n_same = sum(int(np.sign(asym[t]) == np.sign(asym_w[t])) for t in times)
    same = n_same == len(times)
    dmax = max(abs(asym[t] - asym_w[t]) for t in times)
    out.append(_claim(f"the weakly nonlinear lambda predicts the up-down asymmetry (P = {P:g}, n = {n})",
                      "Fig. 9 caption ('predicted well by the weakly nonlinear analysis'), eq:U2",
                      "same sign at every instant; |asym_num - asym_wna| <= 0.1",
                      f"same sign: {'yes' if same else 'no'}; max difference {dmax:.3f}", TOL["well"],
                      all_of(at_least(n_same, len(times)), at_most(dmax, TOL["well"])), "well",
                      "WNA " + ", ".join(f"t={t:g}: {v:+.3f}" for t, v in asym_w.items())))
    counts = {float(t): _n_peaks(g.sort_values("s")["lam_num"]) for t, g in df.groupby("t")}
    counts_w = {float(t): _n_peaks(g.sort_values("s")["lam_wna"]) for t, g in df.groupby("t")}
    most = max(counts.values())
    listing = ("numerics " + ", ".join(f"t={t:g}: {c}" for t, c in counts.items())
               + "; WNA " + ", ".join(f"t={t:g}: {c}" for t, c in counts_w.items()))
    out.append(_claim(f"the crests of lambda split at t = O(1) (P = {P:g}, n = {n})", "Fig. 9, §III.D",
                      f"more than n = {n} maxima (up to 2n = {2 * n})", f"{most} maxima",
                      0, above(most, n), "sign", listing))
    split = [t for t in times if counts[t] > n]
    split_w = [t for t in times if counts_w[t] > n]
    step = float(np.min(np.diff(times))) if len(times) > 1 else float("nan")
    gap = abs(split[0] - split_w[0]) if split and split_w else float("nan")  # nan: never split, fails
    out.append(_claim(f"the weakly nonlinear lambda predicts the crest splitting (P = {P:g}, n = {n})",
                      "Fig. 9 caption, §III.D (lambda_2 ~ n^4 alpha^2 competes with lambda_1 ~ n^2 alpha)",
                      "WNA crests split within one plotted interval of the simulation's",
                      f"first split: numerics t = {split[0] if split else 'never'}, "
                      f"WNA t = {split_w[0] if split_w else 'never'}", f"{step:g}", at_most(gap, step + 1e-9),
                      "interval", listing))
    return out


CLAIM_BUILDERS = (_claims_lambda,)
