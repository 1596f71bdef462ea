r"""Coarsening: crests of the buckled ring counted, tracked and merged in time.

The paper (§III.D, the conclusion) sees, in the P = 256 panel of Fig. 3,
"several events in which two crests merge into a single crest", hypothesises
a snap-through of the element between them, and leaves "the time scale of
this coarsening" open. This module turns that into measurements on the
saved frames of noise runs run to the first self-contact:

* :func:`crest_history`: the crests of each shape, the *inward* crests of
  :func:`ringbuckle.analysis.measure.crest_positions` (maxima of the inward
  displacement :math:`-d(s)`, d the radial deviation about the centroid) whose
  topographic prominence is at least ``prominence`` x max|d| (periodic in s;
  positions refined by a parabola through the three nodes). Relative prominence makes
  the count independent of the amplitude and blind to node-scale ripples;
  crests are counted only once the instability is visible (max|d| >= the
  visibility threshold), before which the count is that of the noise.
* :func:`track`: crests followed from frame to frame by a minimum-cost
  assignment on the circle (:func:`scipy.optimize.linear_sum_assignment`),
  a match being allowed up to ``max_jump`` x the mean crest spacing
  :math:`2\pi/n`. A crest that finds no successor *vanishes*; if its nearest
  neighbour survives, the event is a merger, with a time (the first frame
  without it) and a place (its last position). Tracks shorter than
  ``min_frames`` frames (a crest flickering at the prominence threshold) are
  dropped with their events.
* :func:`coarsening_tables`: the pipeline's tables.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..theory import linear
from . import measure

__all__ = ["PROMINENCE", "MAX_JUMP", "MIN_FRAMES", "crest_history", "track",
           "circular_distance", "analyse_run", "tabulate_coarsening", "TABLE_BUILDERS"]

#: default crest prominence, relative to max|d| of the frame
PROMINENCE = 0.1
#: default largest move of a crest between two frames, in units of the mean spacing 2 pi / n
MAX_JUMP = 0.5
#: default shortest track kept (frames)
MIN_FRAMES = 3

TWO_PI = 2.0 * math.pi


def _assignment(cost):
    """:func:`scipy.optimize.linear_sum_assignment`, imported on first use (0.3 s per process)."""
    from scipy.optimize import linear_sum_assignment

    return linear_sum_assignment(cost)


def circular_distance(a, b):
    """Signed-free distance on the circle of circumference 2 pi between arrays ``a`` and ``b``."""
    d = np.abs(np.asarray(a, float) - np.asarray(b, float)) % TWO_PI
    return np.minimum(d, TWO_PI - d)


def crest_history(x, y, threshold=measure.VISIBLE_THRESHOLD, prominence=PROMINENCE):
    """Inward crest positions of every frame of a history (shape (T, N)); an empty array before visibility."""
    d = measure.radial_deviation(x, y)
    D = np.max(np.abs(d), axis=-1)
    return [measure.crest_positions(dj, prominence, measure.INWARD) if Dj >= threshold else np.empty(0)
            for dj, Dj in zip(d, D)]


def track(positions, max_jump=MAX_JUMP, min_frames=MIN_FRAMES):
    r"""Follow crests in time; list the vanishings (mergers) and appearances.

    Parameters
    ----------
    positions : list of 1-D arrays
        Crest positions per frame (:func:`crest_history`).
    max_jump : float
        Largest move between frames, in units of the mean spacing :math:`2\pi/n`
        of the earlier frame.
    min_frames : int
        Tracks shorter than this are noise and dropped; a track that starts
        or ends with the history is kept whatever its length.

    Returns
    -------
    tracks : list of dict
        ``{"frames": [...], "s": [...]}`` per crest.
    events : list of dict
        ``kind`` ("merge": a crest vanished; "split": a crest appeared after
        the first frame with crests), ``frame`` (first frame without / with
        it), ``s`` (its last / first position), ``partner_s`` (the nearest
        crest of the other frame), ``separation`` (circular distance to its
        nearest neighbour in its own frame, in units of the mean spacing),
        ``track``.
    """
    T = len(positions)
    tracks = []
    live = {}                                      # index in current frame -> track id
    first = next((j for j, p in enumerate(positions) if len(p)), None)
    if first is None:
        return [], []
    for i, s in enumerate(positions[first]):
        tracks.append({"frames": [first], "s": [float(s)]})
        live[i] = len(tracks) - 1
    for j in range(first + 1, T):
        prev, cur = np.asarray(positions[j - 1]), np.asarray(positions[j])
        new_live = {}
        if len(prev) and len(cur):
            cost = circular_distance(prev[:, None], cur[None, :])
            rows, cols = _assignment(cost)
            ok = cost[rows, cols] <= max_jump * TWO_PI / len(prev)
            for a, b in zip(rows[ok], cols[ok]):
                tid = live[a]
                tracks[tid]["frames"].append(j)
                tracks[tid]["s"].append(float(cur[b]))
                new_live[b] = tid
        for b in range(len(cur)):
            if b not in new_live:
                tracks.append({"frames": [j], "s": [float(cur[b])]})
                new_live[b] = len(tracks) - 1
        live = new_live
    keep = [tr for tr in tracks
            if len(tr["frames"]) >= min_frames or tr["frames"][0] == first or tr["frames"][-1] == T - 1]
    # positions per frame of the kept tracks only (spurious crests removed)
    kept_at = [[] for _ in range(T)]
    for tid, tr in enumerate(keep):
        for f, s in zip(tr["frames"], tr["s"]):
            kept_at[f].append((s, tid))
    events = []
    for tid, tr in enumerate(keep):
        end, start = tr["frames"][-1], tr["frames"][0]
        if end < T - 1:
            events.append(_event("merge", end + 1, tr["s"][-1], tid, kept_at[end], kept_at[end + 1]))
        if start > first:
            events.append(_event("split", start, tr["s"][0], tid, kept_at[start], kept_at[start - 1]))
    events.sort(key=lambda e: (e["frame"], e["s"]))
    return keep, events


def _event(kind, frame, s, tid, own, other):
    mine = np.array([p for p, t in own if t != tid])
    others = np.array([p for p, _ in other])
    n = max(len(own), 1)
    sep = float(circular_distance(s, mine).min()) * n / TWO_PI if mine.size else float("nan")
    partner = float(others[np.argmin(circular_distance(s, others))]) if others.size else float("nan")
    return {"kind": kind, "frame": int(frame), "s": float(s), "partner_s": partner,
            "separation": sep, "track": int(tid), "n_before": len(own) if kind == "merge" else len(other),
            "n_after": len(other) if kind == "merge" else len(own)}


def analyse_run(t, x, y, pressure, threshold=measure.VISIBLE_THRESHOLD, prominence=PROMINENCE,
                max_jump=MAX_JUMP, min_frames=MIN_FRAMES):
    """Crest counts, tracks and events of one run, and its summary (times in 1/sigma_max)."""
    t = np.asarray(t, float)
    sig = float(linear.sigma_max(pressure))
    pos = crest_history(x, y, threshold, prominence)
    tracks, events = track(pos, max_jump, min_frames)
    counts = np.zeros(t.size, dtype=int)
    for tr in tracks:
        counts[tr["frames"]] += 1
    tv, nv = measure.visible_time(t, x, y, threshold=threshold)
    merges = [e for e in events if e["kind"] == "merge"]
    vis = np.nonzero(counts)[0]
    t_merge = float(t[merges[0]["frame"]]) if merges else float("nan")
    summary = {"P": float(pressure), "sigma_max": sig, "n_star": int(linear.most_unstable_mode(pressure)[0]),
               "t_visible": tv, "n_visible": int(nv),
               "crests_visible": int(counts[vis[0]]) if vis.size else 0,
               "crests_end": int(counts[-1]), "n_fourier_end": int(measure.lobe_count(x[-1], y[-1])),
               "mergers": len(merges), "splits": sum(e["kind"] == "split" for e in events),
               "t_first_merger": t_merge, "t_end": float(t[-1]),
               "sigma_dt_first_merger": sig * (t_merge - tv),
               "sigma_dt_end": sig * (float(t[-1]) - tv)}
    for e in events:
        e["t"] = float(t[e["frame"]])
        e["sigma_t"] = sig * e["t"]
    return {"counts": counts, "tracks": tracks, "events": events, "summary": summary, "positions": pos}


def tabulate_coarsening(runs, config):
    """coarsening.csv (per run), coarsening_events.csv, coarsening_counts.csv (per frame),
    coarsening_crests.csv and coarsening_shapes.csv (the example run of Fig. 13)."""
    c = config["coarsening"]
    thr = config["mode_selection"]["visible_threshold"]
    ex = c["example"]
    rows, ev_rows, count_rows, crest_rows, shape_rows = [], [], [], [], []
    for run in runs:
        r = run.result
        P, seed = run.spec["pressure"], run.spec["seed"]
        a = analyse_run(r.t, r.x, r.y, P, thr, c["prominence"], c["max_jump"], c["min_frames"])
        base = run.base()
        contact = base["contact_time"]
        s = a["summary"]
        s.update(seed=seed, N=run.spec["nodes"], dt=run.spec["dt"],
                 sigma_dt_contact=s["sigma_max"] * (contact - s["t_visible"]), **base)
        rows.append(s)
        for e in a["events"]:
            ev_rows.append({"P": P, "seed": seed, **{k: v for k, v in e.items() if k != "track"},
                            "run": run.rid})
        sig = s["sigma_max"]
        for tj, nj in zip(r.t, a["counts"]):
            count_rows.append({"P": P, "seed": seed, "t": float(tj), "sigma_t": sig * float(tj),
                               "crests": int(nj), "run": run.rid, "status": run.status})
        if math.isclose(P, ex["pressure"]) and seed == ex["seed"]:
            for k, tr in enumerate(a["tracks"]):
                for f, sj in zip(tr["frames"], tr["s"]):
                    crest_rows.append({"P": P, "seed": seed, "track": k, "t": float(r.t[f]),
                                       "sigma_t": sig * float(r.t[f]), "s": sj, "run": run.rid})
            shape_rows += _merger_shapes(run, a, sig)
    summary = pd.DataFrame(rows).sort_values(["P", "seed"], kind="stable")
    cols = ["P", "seed", "kind", "frame", "t", "sigma_t", "s", "partner_s", "separation", "n_before",
            "n_after", "run"]
    events = pd.DataFrame(ev_rows, columns=cols).sort_values(["P", "seed", "frame"], kind="stable")
    return {"coarsening": summary, "coarsening_events": events,
            "coarsening_counts": pd.DataFrame(count_rows),
            "coarsening_crests": pd.DataFrame(crest_rows, columns=["P", "seed", "track", "t", "sigma_t", "s", "run"]),
            "coarsening_shapes": pd.DataFrame(shape_rows, columns=["P", "seed", "role", "t", "sigma_t", "s",
                                                                    "d", "x", "y", "event_s", "run"])}


def _merger_shapes(run, a, sig, lag=3):
    """d(s) and the nodes at ``lag`` frames before, at, and after the first merger of a run."""
    merges = [e for e in a["events"] if e["kind"] == "merge"]
    if not merges:
        return []
    r = run.result
    e = merges[0]
    out = []
    d = measure.radial_deviation(r.x, r.y)
    for role, j in (("before", e["frame"] - lag), ("last", e["frame"] - 1), ("merged", e["frame"]),
                    ("after", e["frame"] + lag)):
        j = int(min(max(j, 0), r.t.size - 1))
        for i, s in enumerate(r.s):
            out.append({"P": run.spec["pressure"], "seed": run.spec["seed"], "role": role, "t": float(r.t[j]),
                        "sigma_t": sig * float(r.t[j]), "s": float(s), "d": float(d[j, i]),
                        "x": float(r.x[j, i]), "y": float(r.y[j, i]), "event_s": e["s"], "run": run.rid})
    return out


TABLE_BUILDERS = {"tabulate_coarsening": tabulate_coarsening}
