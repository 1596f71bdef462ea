r"""The positions moved onto the length constraint, after Newton stops at the run's tolerance.

Why: the tolerance rule (:mod:`~ringbuckle.integrate.stopping`) leaves the
positions within κ·tol of the solution, hence a length defect of that size
(first order), while the paper bounds the length error by 1e-12. So after a stop
by that rule the positions are projected: every segment gets the length Δs, and
the ring is closed by a least-norm rotation of the segment directions. The
length :math:`\ell` (`eq:elltj`) is then 2π to rounding (measured ≤ 6e-16, as
with the floor rule), and the nodes move by the length defects, a fraction of
the position tolerance. The residual of `eq:a`, `eq:b` is then of the order of
the iteration error over Δs, as for any iterate within the tolerance.
The compiled twin is :func:`ringbuckle.integrate._kernels.project_length`.
"""

from __future__ import annotations

import math

import numpy as np

from ..model.physics import X, Y
from .stopping import EPS

PROJECT_MAXITER = 4         # closure iterations of project_length (quadratic: 2 suffice)
PROJECT_CLOSURE = 4 * EPS   # |sum of the unit segment vectors| / N accepted as closed


def project_length(z, ds, max_iter: int = PROJECT_MAXITER):
    r"""The positions moved onto the length constraint: every segment of length Δs, the ring closed.

    Each segment keeps its direction :math:`\varphi_i` and gets the length Δs; the
    directions are then turned by the least-norm rotation
    :math:`\delta\varphi_i = q\cos\varphi_i - p\sin\varphi_i` that closes the ring,
    :math:`\sum_i e^{i\varphi_i} = 0` (a 2×2 Newton iteration in (p, q), each turn by
    atan(δφ), quadratic; the defect it removes is first order in the length defects).
    The nodes keep their mean. The length :math:`\ell = N\Delta s` holds to rounding;
    the nodes move by the length defects (a fraction of the position tolerance).
    θ, κ, F are unchanged. Returns a new array.
    """
    z = np.array(z)
    dx, dy = np.roll(z[X], -1) - z[X], np.roll(z[Y], -1) - z[Y]
    norm = np.sqrt(dx * dx + dy * dy)
    c, s = dx / norm, dy / norm                         # the segment directions, unit vectors
    n = c.size
    for _ in range(max_iter):
        sx, sy = c.sum(), s.sum()
        if math.hypot(sx, sy) <= PROJECT_CLOSURE * n:
            break
        a11, a12, a22 = np.dot(s, s), -np.dot(s, c), np.dot(c, c)
        det = a11 * a22 - a12 * a12
        p = (-sx * a22 + sy * a12) / det
        q = (-sy * a11 + sx * a12) / det
        d = q * c - p * s                               # turn by atan(d): unit vectors again
        inv = 1.0 / np.sqrt(1.0 + d * d)
        c, s = (c - d * s) * inv, (s + d * c) * inv
    for e, seg in ((X, ds * c), (Y, ds * s)):
        pos = np.empty(n)
        pos[0] = 0.0
        np.cumsum(seg[:-1], out=pos[1:])
        z[e] = pos + (z[e].mean() - pos.mean())
    return z
