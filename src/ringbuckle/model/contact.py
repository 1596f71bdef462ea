r"""Self-contact detection.

The model (`eq:elasticaSystemNonDim`–`eq:elasticaSystemNonDim_END`) has no
contact forces: Newton converges happily through a self-crossing ring. We
therefore watch for it. **Definition**: the ring is in contact when two of its
segments [r_i, r_{i+1}] and [r_j, r_{j+1}] whose arc-length separation is at
least ``2 d`` (and at least two segments, so that neighbours sharing a node
never count) are closer than the contact distance ``d``, or cross. Parts of a
smooth curve that are ``≥ 2d`` apart in arc length are at least ``(4/π) d > d``
apart in space while the curve turns by less than π between them, so only a
ring that folds back on itself within ``d`` (contact, or a lobe tip of radius
below ``d/2``) is flagged.

Candidate pairs are node pairs within ``d + Δs`` (two segments within ``d``
have end points within ``d + Δs``), found by a compiled sweep over the nodes
sorted by x (:func:`ringbuckle.model._kernels.min_separation`, about 20 µs at
N = 256) or, without numba, a k-d tree (:class:`scipy.spatial.cKDTree`).
"""

from __future__ import annotations

import numpy as np

from . import _kernels

DEFAULT_CONTACT_DISTANCE = 0.01
CROSSING_TOL = 1e-12   # crossing segments have distance 0 up to rounding


def _segment_distance(p1, p2, q1, q2):
    """Minimum distance between segments [p1,p2] and [q1,q2] (arrays of shape (M, 2))."""
    d1 = p2 - p1
    d2 = q2 - q1
    r = p1 - q1
    a = np.einsum("ij,ij->i", d1, d1)
    e = np.einsum("ij,ij->i", d2, d2)
    f = np.einsum("ij,ij->i", d2, r)
    c = np.einsum("ij,ij->i", d1, r)
    b = np.einsum("ij,ij->i", d1, d2)
    denom = a * e - b * b
    with np.errstate(divide="ignore", invalid="ignore"):
        sc = np.where(denom > 1e-300, np.clip((b * f - c * e) / denom, 0.0, 1.0), 0.0)
        tc = (b * sc + f) / e
    # clamp t and recompute s where needed (Ericson, Real-Time Collision Detection, 5.1.9)
    lo, hi = tc < 0.0, tc > 1.0
    tc = np.clip(tc, 0.0, 1.0)
    sc = np.where(lo, np.clip(-c / a, 0.0, 1.0), sc)
    sc = np.where(hi, np.clip((b - c) / a, 0.0, 1.0), sc)
    diff = (p1 + sc[:, None] * d1) - (q1 + tc[:, None] * d2)
    return np.sqrt(np.einsum("ij,ij->i", diff, diff))


def min_separation(x, y, distance=DEFAULT_CONTACT_DISTANCE, radius=None):
    """Smallest distance between non-neighbouring segments closer than ``distance + Δs``.

    Returns ``(dmin, i, j)``; ``dmin = inf`` (and i = j = −1) if no candidate pair exists.
    ``radius`` (default ``distance + Δs``) widens the search for candidate node pairs
    without changing which segment pairs count (:class:`ContactWatch`).
    """
    n = x.size
    ds = 2.0 * np.pi / n
    radius = distance + ds if radius is None else float(radius)
    # segments a and b, sep indices apart, have nearest end points (sep - 1) ds apart
    # along the ring: require that arc gap to be at least 2d (and never count neighbours)
    min_sep = max(2, 1 + int(np.ceil(2.0 * distance / ds)))
    if _kernels.AVAILABLE:
        return _kernels.min_separation(np.ascontiguousarray(x, dtype=float),
                                       np.ascontiguousarray(y, dtype=float), radius, min_sep)
    pts = np.column_stack([x, y])
    from scipy.spatial import cKDTree  # the fallback only: scipy.spatial costs 0.3 s to import

    pairs = cKDTree(pts).query_pairs(radius, output_type="ndarray")
    if pairs.size == 0:
        return np.inf, -1, -1
    # every segment starting at a node of a close pair, and the one ending there
    a = pairs[:, 0][:, None] + np.array([[-1, -1, 0, 0]])
    b = pairs[:, 1][:, None] + np.array([[-1, 0, -1, 0]])
    a, b = a.ravel() % n, b.ravel() % n
    sep = np.abs(a - b)
    sep = np.minimum(sep, n - sep)
    keep = sep >= min_sep
    if not keep.any():
        return np.inf, -1, -1
    a, b = a[keep], b[keep]
    d = _segment_distance(pts[a], pts[(a + 1) % n], pts[b], pts[(b + 1) % n])
    k = int(np.argmin(d))
    return float(d[k]), int(a[k]), int(b[k])


def in_contact(x, y, distance=DEFAULT_CONTACT_DISTANCE) -> bool:
    """True if two non-neighbouring parts of the ring are closer than ``distance`` or cross."""
    dmin, _, _ = min_separation(x, y, distance)
    return dmin < max(distance, CROSSING_TOL)


class ContactWatch:
    r""":func:`in_contact` after every step, with the sweep skipped while provably useless.

    A sweep with the candidate radius :math:`R = d + 2\Delta s` bounds the distance of
    every counted segment pair from below by :math:`D = \min(d_{\min}, R - \Delta s)`:
    a pair none of whose four end-point pairs is within R (Chebyshev, hence
    Euclidean) is at least :math:`R - \Delta s` apart, since every point of a
    segment of length Δs is within Δs/2 of an end point; every other pair is
    measured. Between two states the distance of two segments falls by at most
    twice the largest node motion :math:`\max_i |r_i - r_i'|` (points of a segment
    move by the interpolated motion of its end points). So until the accumulated
    :math:`2\sum \max_i |\Delta r_i|` reaches :math:`D - d` no pair can be closer
    than d, and the sweep is skipped; the answer (contact or not, step by step)
    is exactly that of calling :func:`in_contact` every step.
    """

    def __init__(self, distance=DEFAULT_CONTACT_DISTANCE):
        self.distance = float(distance)
        self.budget = -1.0
        self._prev = None
        self.sweeps = 0

    def __call__(self, x, y) -> bool:
        if self._prev is not None and self.budget > 0.0:
            xp, yp = self._prev
            if _kernels.AVAILABLE:
                move = _kernels.max_displacement(x, y, xp, yp)
            else:
                move = float(np.sqrt(np.max((x - xp) ** 2 + (y - yp) ** 2)))
            self.budget -= 2.0 * move
        self._prev = (np.array(x, dtype=float), np.array(y, dtype=float))
        if self.budget > 0.0:
            return False
        ds = 2.0 * np.pi / x.size
        radius = self.distance + 2.0 * ds
        dmin, _, _ = min_separation(x, y, self.distance, radius=radius)
        self.sweeps += 1
        hit = dmin < max(self.distance, CROSSING_TOL)
        self.budget = min(dmin, radius - ds) - self.distance
        return hit
