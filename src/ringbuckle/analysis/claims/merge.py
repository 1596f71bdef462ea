"""Claims on the crests of the P = 256 run of Fig. 3: they merge (the lobe count falls after its maximum)."""

from __future__ import annotations

import numpy as np

from .. import measure
from .rows import _claim, at_least, below

def _claims_merge(tables, config):
    """Crests merge in the P = 256 run of Fig. 3: the lobe count falls after its maximum."""
    df = tables["shapes_zoology"]
    g = df[np.isclose(df["P"], 256.0)]
    if not len(g):
        return [_claim("in the P = 256 run crests merge: lobes progressively disappear", "§III.D, Fig. 3 "
                       "(P = 256 panel)", "lobe count falls after its maximum",
                       "not reached: no P = 256 run in this build", 0, at_least(0, 1), "sign")]
    counts = {}
    # from first visibility on: before it the profiles are noise, whose wiggles are no crests
    tv = float(g["t_visible"].iloc[0])
    for t, h in g[g["t"] >= tv].groupby("t") if np.isfinite(tv) else ():
        h = h.sort_values("s")
        # crests as drawn in Fig. 3 (the dominant Fourier mode misreads folded shapes)
        counts[float(t)] = measure.crest_count(h["x"].to_numpy(), h["y"].to_numpy())
    ts = sorted(counts)
    if not ts:
        return [_claim("in the P = 256 run crests merge: lobes progressively disappear", "§III.D, Fig. 3 "
                       "(P = 256 panel)", "lobe count falls after its maximum",
                       "not reached: the P = 256 run never became visible", 0, at_least(0, 1), "sign")]
    peak = max(counts.values())
    t_peak = next(t for t in ts if counts[t] == peak)
    later = [counts[t] for t in ts if t > t_peak]
    merged = bool(later) and min(later) < peak
    status = g["status"].iloc[0]
    end = (f"run ends at t = {g['t_last'].iloc[0]:g} ({status}"
           + (f" at t = {g['contact_time'].iloc[0]:g})" if status == "contact" else ")"))
    measured = (f"lobes {peak} -> {min(later)}" if merged
                else f"not reached: lobes never fall below their maximum {peak}; {end}")
    return [_claim("in the P = 256 run crests merge: lobes progressively disappear", "§III.D, Fig. 3 "
                   "(P = 256 panel), §IV", "lobe count falls after its maximum", measured, 0,
                   below(min(later) if later else np.nan, peak), "sign",
                   f"{end}; lobe count per profile: " + ", ".join(f"t={t:.3g}: {counts[t]}" for t in ts))]


CLAIM_BUILDERS = (_claims_merge,)
