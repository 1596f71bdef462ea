"""Compiled kernels (numba) of the model: residual, band Jacobian, contact sweep, cyclic solve.

At N = 256 each numpy call costs about a microsecond and the per-step cost is
dominated by call overhead, not arithmetic; these kernels do the same
arithmetic in one compiled loop each. They implement exactly the equations of
:mod:`ringbuckle.model.physics` (the numpy versions there remain the reference,
and the tests compare the two) and the segment-distance test of
:mod:`ringbuckle.model.contact`.

If numba is not importable (``AVAILABLE`` False) the callers use numpy.
"""

from __future__ import annotations

import numpy as np

from .._numba import AVAILABLE, njit  # noqa: F401  (AVAILABLE is re-exported)


@njit(cache=True, fastmath=False)
def residual(z, a_coef, hx, hy, pressure, ds, out):
    """Scaled residual of `eq:a`–`eq:z` into ``out`` (6, N); see ``DiscreteRing.residual``."""
    n = z.shape[1]
    inv_ds = 1.0 / ds
    inv = 1.0 / a_coef
    two_pi = 2.0 * np.pi
    for i in range(n):
        j = i + 1 if i + 1 < n else 0
        wrap = two_pi if j == 0 else 0.0
        x0, x1 = z[0, i], z[0, j]
        y0, y1 = z[1, i], z[1, j]
        t0, t1 = z[2, i], z[2, j] + wrap
        k0, k1 = z[3, i], z[3, j]
        fx0, fx1 = z[4, i], z[4, j]
        fy0, fy1 = z[5, i], z[5, j]
        m = 0.5 * (t0 + t1)
        cm = np.cos(m)
        sm = np.sin(m)
        out[0, i] = (x1 - x0) * inv_ds - cm
        out[1, i] = (y1 - y0) * inv_ds - sm
        out[2, i] = (t1 - t0) * inv_ds - 0.5 * (k0 + k1)
        out[3, i] = (k1 - k0) * inv_ds - 0.5 * ((fx0 + fx1) * sm - (fy0 + fy1) * cm)
        out[4, i] = ((fx1 - fx0) * inv_ds - pressure * sm) * inv - 0.5 * (x0 + x1) - 0.5 * inv * (hx[i] + hx[j])
        out[5, i] = ((fy1 - fy0) * inv_ds + pressure * cm) * inv - 0.5 * (y0 + y1) - 0.5 * inv * (hy[i] + hy[j])


@njit(cache=True)
def jacobian_band(z, a_coef, pressure, ds, flat, ab_flat):
    """Zero ``ab_flat`` and scatter the 32 analytic entries per interval (order of ``_PATTERN``)."""
    ab_flat[:] = 0.0
    n = z.shape[1]
    inv_ds = 1.0 / ds
    inv = 1.0 / a_coef
    two_pi = 2.0 * np.pi
    for i in range(n):
        j = i + 1 if i + 1 < n else 0
        wrap = two_pi if j == 0 else 0.0
        m = 0.5 * (z[2, i] + z[2, j] + wrap)
        cm = np.cos(m)
        sm = np.sin(m)
        fxm = 0.5 * (z[4, i] + z[4, j])
        fym = 0.5 * (z[5, i] + z[5, j])
        d3 = -0.5 * (fxm * cm + fym * sm)
        pc = -0.5 * pressure * inv * cm
        ps = -0.5 * pressure * inv * sm
        fds = inv * inv_ds
        vals = (-inv_ds, inv_ds, 0.5 * sm, 0.5 * sm,
                -inv_ds, inv_ds, -0.5 * cm, -0.5 * cm,
                -inv_ds, inv_ds, -0.5, -0.5,
                -inv_ds, inv_ds, -0.5 * sm, -0.5 * sm, 0.5 * cm, 0.5 * cm, d3, d3,
                -fds, fds, pc, pc, -0.5, -0.5,
                -fds, fds, ps, ps, -0.5, -0.5)
        for k in range(32):
            ab_flat[flat[k, i]] = vals[k]


@njit(cache=True)
def _segment_distance(p1x, p1y, p2x, p2y, q1x, q1y, q2x, q2y):
    """Minimum distance between segments [p1, p2] and [q1, q2] (Ericson, RTCD 5.1.9)."""
    d1x, d1y = p2x - p1x, p2y - p1y
    d2x, d2y = q2x - q1x, q2y - q1y
    rx, ry = p1x - q1x, p1y - q1y
    a = d1x * d1x + d1y * d1y
    e = d2x * d2x + d2y * d2y
    f = d2x * rx + d2y * ry
    c = d1x * rx + d1y * ry
    b = d1x * d2x + d1y * d2y
    denom = a * e - b * b
    s = 0.0
    if denom > 1e-300:
        s = min(max((b * f - c * e) / denom, 0.0), 1.0)
    t = (b * s + f) / e
    if t < 0.0:
        t = 0.0
        s = min(max(-c / a, 0.0), 1.0)
    elif t > 1.0:
        t = 1.0
        s = min(max((b - c) / a, 0.0), 1.0)
    dx = p1x + s * d1x - (q1x + t * d2x)
    dy = p1y + s * d1y - (q1y + t * d2y)
    return np.sqrt(dx * dx + dy * dy)


@njit(cache=True)
def min_separation(x, y, radius, min_sep):
    """Smallest distance between segments whose index separation is >= ``min_sep``.

    Candidates are node pairs closer than ``radius`` in both coordinates, found
    by a sweep over the nodes sorted by x; for each, the four segments that
    start or end at the two nodes are compared. Returns (dmin, i, j), with
    dmin = inf if there is no candidate.
    """
    n = x.size
    order = np.argsort(x)
    best = np.inf
    bi = -1
    bj = -1
    for a in range(n):
        i = order[a]
        for b in range(a + 1, n):
            j = order[b]
            if x[j] - x[i] > radius:
                break
            if abs(y[j] - y[i]) > radius:
                continue
            for si in (i - 1, i):
                sa = si % n
                for sj in (j - 1, j):
                    sb = sj % n
                    sep = abs(sa - sb)
                    sep = min(sep, n - sep)
                    if sep < min_sep:
                        continue
                    na, nb = (sa + 1) % n, (sb + 1) % n
                    d = _segment_distance(x[sa], y[sa], x[na], y[na], x[sb], y[sb], x[nb], y[nb])
                    if d < best:
                        best = d
                        bi = sa
                        bj = sb
    return best, bi, bj


@njit(cache=True)
def max_displacement(x, y, xp, yp):
    """max_i |r_i - rp_i| (Euclidean), the largest node motion between two states."""
    best = 0.0
    for i in range(x.size):
        dx = x[i] - xp[i]
        dy = y[i] - yp[i]
        best = max(best, dx * dx + dy * dy)
    return np.sqrt(best)


@njit(cache=True)
def solve_cyclic(a, b, c, d, x):
    """Cyclic tridiagonal A x = d (A[i,i-1] = a[i], A[i,i] = b[i], A[i,i+1] = c[i]): Thomas + Sherman--Morrison."""
    n = b.size
    gamma = -b[0]
    cp = np.empty(n)
    yp = np.empty(n)
    zp = np.empty(n)
    bb0 = b[0] - gamma
    cp[0] = c[0] / bb0
    yp[0] = d[0] / bb0
    zp[0] = gamma / bb0
    for i in range(1, n):
        bi = b[i]
        ui = 0.0
        if i == n - 1:
            bi = b[i] - c[n - 1] * a[0] / gamma
            ui = c[n - 1]
        m = bi - a[i] * cp[i - 1]
        cp[i] = c[i] / m if i < n - 1 else 0.0
        yp[i] = (d[i] - a[i] * yp[i - 1]) / m
        zp[i] = (ui - a[i] * zp[i - 1]) / m
    for i in range(n - 2, -1, -1):
        yp[i] -= cp[i] * yp[i + 1]
        zp[i] -= cp[i] * zp[i + 1]
    r = a[0] / gamma
    fact = (yp[0] + r * yp[n - 1]) / (1.0 + zp[0] + r * zp[n - 1])
    for i in range(n):
        x[i] = yp[i] - fact * zp[i]
