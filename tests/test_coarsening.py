"""Tests of ringbuckle.analysis.coarsening: crest counting, tracking, mergers."""

from types import SimpleNamespace

import numpy as np
import pytest

from ringbuckle.analysis import coarsening as co, measure, predict
from ringbuckle.analysis.claims import statistics as claims_statistics
from ringbuckle.analysis.runs import Run

N = 256
S = 2 * np.pi * np.arange(N) / N
DS = 2 * np.pi / N


@pytest.mark.parametrize("n,phase", [(2, 0.0), (7, 0.3), (11, 1.1), (16, 2.0)])
def test_crests_of_a_pure_mode(n, phase):
    # d = -A cos(n (s - phase)): inward displacement maxima at s = phase + 2 pi k / n exactly.
    # The parabolic vertex through 3 nodes of a cosine is off by O((n ds)^2 ds) < 0.05 ds here
    d = -0.05 * np.cos(n * (S - phase))
    c = measure.crest_positions(d, co.PROMINENCE, measure.INWARD)
    expected = np.sort((phase + 2 * np.pi * np.arange(n) / n) % (2 * np.pi))
    assert c.size == n
    assert np.max(co.circular_distance(c, expected)) < 0.05 * DS


def test_crests_ignore_small_ripples():
    # 7 lobes plus node-scale ripples of 5 % of the amplitude (below the 10 % prominence) and
    # a smooth mode-14 harmonic of 5 %: still 7 crests; at prominence 0.01 the ripples count too
    d = -0.05 * np.cos(7 * S) + 0.0025 * np.cos(60 * S) + 0.0025 * np.cos(14 * S)
    assert measure.crest_positions(d, 0.1, measure.INWARD).size == 7
    assert measure.crest_positions(d, 0.01, measure.INWARD).size > 7


AMP, LOW = 0.05, 0.9    # bump height; the merging pair's second bump is 0.9 of it (no exact tie)


def _gaussians(centres, width, amps=None):
    """Inward displacement -d made of periodic Gaussian bumps (d = -sum); the last bump is LOW x AMP."""
    amps = [AMP] * (len(centres) - 1) + [LOW * AMP] if amps is None else amps
    v = np.zeros(N)
    for c, a in zip(centres, amps):
        dist = co.circular_distance(S, c)
        v += a * np.exp(-0.5 * (dist / width) ** 2)
    return -(v - v.mean())


def _dip(delta, width):
    """Brute force on a fine continuous grid: the prominence of the lower peak of AMP g(x + delta)
    + LOW AMP g(x - delta) (its height minus the minimum between the two), 0 once unimodal."""
    x = np.linspace(-4 * width, 4 * width, 400001)
    f = AMP * (np.exp(-0.5 * ((x + delta) / width) ** 2) + LOW * np.exp(-0.5 * ((x - delta) / width) ** 2))
    interior = np.nonzero((f[1:-1] > f[:-2]) & (f[1:-1] >= f[2:]))[0] + 1
    if interior.size < 2:
        return 0.0
    a, b = interior[0], interior[-1]
    return float(min(f[a], f[b]) - f[a:b + 1].min())


def _expected_merger(deltas, width, d):
    """First frame whose dip is shallower than PROMINENCE x max|d| (continuous reference)."""
    two = np.array([_dip(dl, width) >= co.PROMINENCE * np.max(np.abs(dj)) for dl, dj in zip(deltas, d)])
    return int(np.argmin(two))


def test_constructed_merger():
    # 6 fixed crests far away + two crests at pi -+ delta(t) approaching each other. Two equal
    # Gaussians of width w are bimodal iff delta > w; with a prominence threshold p the pair is
    # counted as two while the dip is deeper than p x max. Expected merger frame from the brute
    # force above, independent of find_peaks and of the tracker.
    w = 0.08
    fixed = [0.3, 0.9, 1.5, 4.2, 4.9, 5.6]
    deltas = np.linspace(0.25, 0.0, 60)
    d = [_gaussians(fixed + [np.pi - dl, np.pi + dl], w) for dl in deltas]
    pos = [measure.crest_positions(dj, co.PROMINENCE, measure.INWARD) for dj in d]
    expected = _expected_merger(deltas, w, d)
    # the nodes (spacing 0.025) sample the dip of the continuous pair: the count may switch one
    # frame (delta step 0.004) away from the continuous reference, never more
    assert 10 < expected < 55
    counts = np.array([p.size for p in pos])
    assert set(counts[:expected - 1]) == {8} and set(counts[expected + 1:]) == {7}
    tracks, events = co.track(pos)
    assert len(tracks) == 8
    (ev,) = events
    assert ev["kind"] == "merge" and abs(ev["frame"] - expected) <= 1
    assert co.circular_distance(ev["s"], np.pi) < 0.25 and co.circular_distance(ev["partner_s"], np.pi) < 0.25
    assert ev["n_before"] == 8 and ev["n_after"] == 7


def test_rotating_pattern_has_no_events_and_flicker_is_dropped():
    # 9 crests rotating by 0.02 rad per frame (well under half a spacing, 0.35): one track each,
    # no event. A small extra crest present in one frame only is a 1-frame track: dropped.
    pos = [measure.crest_positions(-0.05 * np.cos(9 * (S - 0.02 * j)), co.PROMINENCE, measure.INWARD) for j in range(40)]
    tracks, events = co.track(pos)
    assert len(tracks) == 9 and events == []
    assert all(len(tr["frames"]) == 40 for tr in tracks)
    pos[20] = np.sort(np.append(pos[20], (pos[20][0] + pos[20][1]) / 2))
    tracks, events = co.track(pos)
    assert len(tracks) == 9 and events == []


def test_track_before_visibility_is_empty():
    assert co.track([np.empty(0)] * 5) == ([], [])


def _fake_run(d, t, P, seed, status="contact"):
    x, y = predict.shapes_from_deviation(d)
    z = np.zeros_like(x)
    res = SimpleNamespace(t=t, s=S, x=x, y=y, theta=z, kappa=z, Fx=z, Fy=z, lam=z, status=status,
                          meta={"status": status, "contact_time": float(t[-1]) if status == "contact" else None})
    run = Run.__new__(Run)
    run.rid, run.spec, run.path, run.result = f"syn_P{P:g}_s{seed}", {"pressure": P, "seed": seed, "nodes": N,
                                                                        "dt": 1e-3}, None, res
    return run


def test_table_builder_on_a_constructed_merger():
    # a synthetic run: growing 8-crest pattern (visible after a few frames), two crests merge
    # at a known frame; the summary counts 8 at visibility, 7 at the end, one merger at that time
    w, P = 0.08, 256.0
    fixed = [0.3, 0.9, 1.5, 4.2, 4.9, 5.6]
    deltas = np.linspace(0.25, 0.0, 60)
    growth = np.minimum(1.0, np.linspace(0.2, 2.0, 60))
    d = np.array([g * _gaussians(fixed + [np.pi - dl, np.pi + dl], w) for g, dl in zip(growth, deltas)])
    t = 1e-3 * np.arange(60)
    cfg = {"coarsening": {"prominence": 0.1, "max_jump": 0.5, "min_frames": 3,
                          "example": {"pressure": P, "seed": 0}},
           "mode_selection": {"visible_threshold": 0.02}}
    out = co.tabulate_coarsening([_fake_run(d, t, P, 0)], cfg)
    row = out["coarsening"].iloc[0]
    # the merged pair's height ~ grows with the amplitude: the reference scales with it (as crests())
    frame = _expected_merger(deltas, w, [dj / g for dj, g in zip(d, growth)])
    assert row["crests_visible"] == 8 and row["crests_end"] == 7 and row["mergers"] == 1
    assert abs(row["t_first_merger"] - t[frame]) <= 1.01e-3          # one frame, as above
    assert len(out["coarsening_events"]) == 1 and len(out["coarsening_crests"]) > 0
    assert set(out["coarsening_shapes"]["role"]) == {"before", "last", "merged", "after"}
    rows = claims_statistics.claims_coarsening({"coarsening": out["coarsening"]}, cfg)
    # one merger in the example run: "several" (>= 2) does not hold
    assert rows[0]["measured"].startswith("1 mergers") and not rows[0]["holds"]
