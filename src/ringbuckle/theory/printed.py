"""The paper's printed formulas, evaluated as printed, and second-order geometry.

* :func:`printed_time` and :func:`printed_period` evaluate `eqn:EllipticIntegrals`
  and the period formula below it *as printed*: with complex ``sin^{-1}``,
  complex ``(mu_tilde - 1)^{-1/2}`` and the incomplete elliptic integral of the
  first kind at complex amplitude, i.e. as the analytic continuation the
  printed form is (``docs/paper_formulas.md``, item 13).  The integral is our
  own Carlson ``R_F`` (duplication algorithm) for complex arguments, so the
  branch on the cut is chosen explicitly, not by a library default.
* :func:`naive_area_change`: the "naive" second-order area of section III.B,
  ``A = 1/2 int (1 + u)^2 ds`` with the linear ``u = alpha sin ns``.
* :func:`mean_radius_change`: the mean radius of the second-order shape
  `eq:yst` (``u_2`` uniform, so the radial shrinkage is second order).
"""

from __future__ import annotations

import numpy as np
from scipy.special import ellipk

#: relative accuracy of the Carlson duplication (error falls as 4^-6 per step)
_RF_TOL = 1e-15


def carlson_rf(x, y, z):
    r"""Carlson's symmetric integral :math:`R_F(x, y, z)` for complex arguments.

    .. math:: R_F(x,y,z) = \tfrac12\int_0^\infty \frac{dt}{\sqrt{(t+x)(t+y)(t+z)}}

    Duplication algorithm (Carlson 1995, DLMF 19.36.1) with principal square
    roots; a negative real argument is taken on the side given by the sign of
    its (possibly signed-zero) imaginary part.
    """
    x, y, z = (np.asarray(v, dtype=complex) for v in (x, y, z))
    x, y, z = np.broadcast_arrays(x, y, z)
    x, y, z = x.copy(), y.copy(), z.copy()
    for _ in range(200):
        sx, sy, sz = np.sqrt(x), np.sqrt(y), np.sqrt(z)
        lam = sx * sy + sx * sz + sy * sz
        x, y, z = (x + lam) / 4, (y + lam) / 4, (z + lam) / 4
        a = (x + y + z) / 3
        if np.all(np.max(np.abs(np.stack([a - x, a - y, a - z])), axis=0) <= _RF_TOL * np.abs(a)):
            break
    a = (x + y + z) / 3
    dx, dy, dz = 1 - x / a, 1 - y / a, 1 - z / a
    e2 = dx * dy - dz * dz
    e3 = dx * dy * dz
    return (1 - e2 / 10 + e3 / 14 + e2 * e2 / 24 - 3 * e2 * e3 / 44) / np.sqrt(a)


def elliptic_f(phi, m):
    r"""Incomplete elliptic integral of the first kind at complex amplitude.

    .. math:: F(\phi, m) = \int_0^\phi (1 - m\sin^2\theta)^{-1/2}\,d\theta
              = \sin\phi\, R_F(\cos^2\phi,\; 1 - m\sin^2\phi,\; 1)

    for :math:`|\mathrm{Re}\,\phi| \le \pi/2` (DLMF 19.25.5).  On the line
    :math:`\mathrm{Re}\,\phi = \pi/2` (where ``sin^{-1}`` of a real number > 1
    lands) :math:`\cos^2\phi` is real and negative; it is taken as the limit
    from inside the strip, :math:`\cos^2\phi - \mathrm{i}0\,\mathrm{sign}(\mathrm{Im}\,\phi)`,
    so that ``F`` is continuous along the path :math:`\pi/2 \to \phi`.
    """
    phi = np.asarray(phi, dtype=complex)
    s = np.sin(phi)
    c2 = np.cos(phi) ** 2
    on_edge = np.isclose(np.abs(phi.real), np.pi / 2, rtol=0, atol=1e-15) & (c2.real < 0)
    # from Re(phi) = pi/2 - 0, Im cos^2(phi) = -2 delta cosh(y) sinh(y) has the sign of -Im(phi)
    side = -np.sign(phi.imag) * np.sign(phi.real)
    # set the imaginary part directly: 1j * -0.0 would add +0.0 and lose the sign of zero
    c2 = np.array(c2, dtype=complex)
    c2.imag = np.where(on_edge, np.copysign(0.0, side), c2.imag)
    d = 1 - m * s * s
    # at the turning point (sin^2 phi = 1/m) d is zero up to rounding; a rounding-negative d
    # would add an O(sqrt(eps)) imaginary part
    d = np.where(np.abs(d) <= 8 * np.finfo(float).eps * np.abs(m * s * s), 0.0, d)
    return s * carlson_rf(c2, d, 1.0)


def printed_time(alpha_tilde, mu_tilde):
    r"""`eqn:EllipticIntegrals` as printed: the time at which :math:`\tilde\alpha` is reached.

    .. math:: \tilde t = (\tilde\mu - 1)^{-1/2}\left[F\left(\sin^{-1}\tilde\alpha,
              \frac{\tilde\mu}{1-\tilde\mu}\right) - F\left(\frac\pi2,
              \frac{\tilde\mu}{1-\tilde\mu}\right)\right]

    with the principal branches (``sin^{-1} a = pi/2 + i cosh^{-1} a`` for
    ``a > 1``, ``(mu - 1)^{-1/2} = -i (1 - mu)^{-1/2}`` for ``mu < 1``).
    Returned complex: its imaginary part measures how far the printed
    formula is from a real time (zero for the continuation).

    Parameters
    ----------
    alpha_tilde : array_like
        :math:`1 \le \tilde\alpha \le \sqrt{(1-\tilde\mu)/\tilde\mu}` (growing branch).
    mu_tilde : float
        `eqn:tmuDefn`, ``0 < mu_tilde < 1/2``.
    """
    mu = float(mu_tilde)
    if not 0 < mu < 0.5:
        raise ValueError(f"printed_time needs 0 < mu_tilde < 1/2, got {mu}")
    m = mu / (1 - mu)
    a = np.asarray(alpha_tilde, dtype=complex)
    phi = np.arcsin(a + 0j)
    pref = 1 / np.sqrt(complex(mu - 1))
    return pref * (elliptic_f(phi, m) - ellipk(m))


def printed_period(mu_tilde):
    r"""The printed period below `eqn:EllipticIntegrals`, complex as printed.

    .. math:: \tilde T = 2(\tilde\mu-1)^{-1/2}\left\{F\left[\sin^{-1}\sqrt{\frac{1-\tilde\mu}{\tilde\mu}},
              \frac{\tilde\mu}{1-\tilde\mu}\right] - F\left(\frac\pi2, \frac{\tilde\mu}{1-\tilde\mu}\right)\right\}
    """
    mu = float(mu_tilde)
    return 2 * printed_time(np.sqrt((1 - mu) / mu), mu)


def naive_area_change(alpha, n=None):
    r"""Section III.B's "naive" second-order area from the linear solution, relative to :math:`\pi`.

    .. math:: \frac{A - \pi}{\pi} = \frac{1}{2\pi}\int_0^{2\pi}(1+u_1)^2\,ds - 1
              = \frac{\alpha^2}{2},\qquad u_1 = \alpha\sin ns

    positive for every ``n``: the naive calculation predicts that the area
    *increases* (the paper: "in clear contradiction to the numerical results").
    """
    return 0.5 * np.asarray(alpha, dtype=float) ** 2


def mean_radius_change(alpha, n):
    r"""Mean radius of the second-order shape `eq:yst` minus 1.

    With :math:`r = |\bm r| = \sqrt{(1-u)^2 + v^2} = 1 - u + v^2/2 + O(\alpha^3)`,
    ``u = alpha sin ns + alpha^2 (n^2-1)^2/(4n^2)`` (``u_2`` uniform, `eq:U2`) and
    ``v = -(alpha/n) cos ns + O(alpha^2)``:

    .. math:: \langle r\rangle - 1 = -\alpha^2\,\frac{(n^2-1)^2 - 1}{4n^2} + O(\alpha^4)

    (no :math:`O(\alpha)` or :math:`O(\alpha^3)` term: ``u_1`` averages to zero
    and the mean radius is even in ``alpha``).
    """
    n = int(n)
    return -np.asarray(alpha, dtype=float) ** 2 * ((n * n - 1) ** 2 - 1) / (4.0 * n * n)
