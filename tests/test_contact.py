"""Self-contact detector on crossings and near-touches that fall between nodes, odd N, both code paths.

A detector that only compared node positions would pass a figure of eight sampled with a node
exactly at its crossing; here the crossings and the closest approaches are mid-segment.
"""

import numpy as np
import pytest

from ringbuckle.model import contact


@pytest.fixture(params=["compiled", "kdtree"])
def path(request, monkeypatch):
    if request.param == "kdtree":
        monkeypatch.setattr(contact._kernels, "AVAILABLE", False)
    elif not contact._kernels.AVAILABLE:
        pytest.skip("numba not available")
    return request.param


def _crosses(p1, p2, q1, q2):
    """Proper crossing of two segments by orientation signs (an independent predicate)."""
    def orient(a, b, c):
        return np.sign((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
    return (orient(p1, p2, q1) * orient(p1, p2, q2) < 0) and (orient(q1, q2, p1) * orient(q1, q2, p2) < 0)


def _brute_force_crossing(x, y, min_sep):
    n = x.size
    P = np.column_stack([x, y])
    return any(_crosses(P[i], P[(i + 1) % n], P[j], P[(j + 1) % n])
               for i in range(n) for j in range(i + min_sep, n) if (i - j) % n >= min_sep)


def _point_segment(p, a, b):
    """Distance from points p to segments [a, b] (rows), by projection clamped to the segment."""
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.einsum("ij,ij->i", ab, ab), 0.0, 1.0)
    return np.hypot(*(a + t[:, None] * ab - p).T)


def _brute_force_distance(x, y, min_sep):
    """Min distance over every pair of segments at least ``min_sep`` apart in index: for segments
    that do not cross it is the smallest of the four end-point-to-segment distances."""
    n = x.size
    P = np.column_stack([x, y])
    i, j = np.triu_indices(n, k=min_sep)
    keep = (i - j) % n >= min_sep
    i, j = i[keep], j[keep]
    a1, a2, b1, b2 = P[i], P[(i + 1) % n], P[j], P[(j + 1) % n]
    return float(np.min(np.minimum.reduce([_point_segment(a1, b1, b2), _point_segment(a2, b1, b2),
                                           _point_segment(b1, a1, a2), _point_segment(b2, a1, a2)])))


def c_shape(N, gap, width=0.2, phase=0.5):
    """A 'C': annular sector of mean radius 1 - width/2 with round caps of radius width/2 whose
    tips face each other across ``gap`` at angle 0, sampled at N nodes equally spaced in arc length
    (offset by ``phase`` of a step, so the closest points fall between nodes)."""
    rc, rm = width / 2, 1 - width / 2
    th0 = np.arcsin((gap + width) / (2 * rm))            # cap centres at angles +-th0
    pieces = [(rm + rc, th0, 2 * np.pi - th0, 0.0),      # outer arc about the origin
              (rc, 0.0, np.pi, 2 * np.pi - th0),         # cap at -th0, centred on radius rm
              (rm - rc, 2 * np.pi - th0, th0, 0.0),      # inner arc back
              (rc, np.pi, 2 * np.pi, th0)]               # cap at +th0
    lengths = [R * abs(b - a) for R, a, b, _ in pieces]
    L = sum(lengths)
    u = (np.arange(N) + phase) * L / N
    x, y = np.empty(N), np.empty(N)
    start = 0.0
    for (R, a, b, c), ln in zip(pieces, lengths):
        k = (u >= start) & (u < start + ln)
        ang = a + (b - a) * (u[k] - start) / ln
        if c == 0.0:
            x[k], y[k] = R * np.cos(ang), R * np.sin(ang)
        else:                                            # a cap: circle about (rm cos c, rm sin c)
            phi = c + ang                                # from the outer side round to the inner
            x[k], y[k] = rm * np.cos(c) + R * np.cos(phi), rm * np.sin(c) + R * np.sin(phi)
        start += ln
    return x, y


@pytest.mark.parametrize("N", [101, 199, 257])
def test_mid_segment_crossing_of_a_figure_of_eight_is_found(path, N):
    # lemniscate of Gerono x = sin s, y = sin s cos s crosses at the origin (s = 0 and s = pi);
    # odd N and a phase of 0.37 ds put no node at either branch's crossing
    ds = 2 * np.pi / N
    s = np.arange(N) * ds + 0.37 * ds
    x, y = np.sin(s), np.sin(s) * np.cos(s)
    assert _brute_force_crossing(x, y, 2)                  # the sampled polygon does cross
    node_gap = np.min(np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :])
                      + np.eye(N) * 9 + (np.abs(np.subtract.outer(np.arange(N), np.arange(N))) < 3) * 9)
    d = 0.25 * node_gap                                    # below every node-to-node distance
    assert node_gap > d                                    # a node-only test would miss it
    dmin, i, j = contact.min_separation(x, y, d)
    assert dmin < contact.CROSSING_TOL                     # crossing segments: distance 0 to rounding
    assert contact.in_contact(x, y, distance=d)
    assert contact.in_contact(x, y, distance=0.0)


@pytest.mark.parametrize("N", [601, 1001])  # ds ~ 0.02: chord sagittas at the caps << gap
@pytest.mark.parametrize("gap,touching", [(0.004, True), (0.03, False)])
def test_mid_segment_near_touch_against_brute_force(path, N, gap, touching):
    # the two round tips of a 'C' face each other across `gap`; odd N and a half-step phase put
    # nodes on neither side of the closest approach
    x, y = c_shape(N, gap)
    d = 0.01
    ds = np.hypot(np.diff(x), np.diff(y)).max()
    # the two tips are about half the ring apart in arc length; nearer pairs (within one cap)
    # are Delta s-scale chords, which the detector's arc-gap rule excludes by design
    ref = _brute_force_distance(x, y, N // 4)
    # the polygon's gap is the continuous one plus chord sagittas, within ds^2 / (8 r_cap) per side
    assert ref == pytest.approx(gap, abs=2 * ds**2 / (8 * 0.1) + 1e-12)
    dmin, _, _ = contact.min_separation(x, y, d)
    if touching:
        assert dmin == pytest.approx(ref, rel=1e-10)     # same geometric quantity, two algorithms
        assert contact.in_contact(x, y, d)
    else:
        assert ref > d and not contact.in_contact(x, y, d)
