"""The weakly nonlinear fields of section III.C and Appendix B: shape, angle, forces, area.

The second-order solution ``u = alpha u1 + alpha**2 u2``, ``v = alpha v1 + alpha**2 v2``
(`eq:U1`, `eq:U2`) and what follows from it: the centreline (`eq:yst`), the
initial shape the simulations are seeded with (`eqn:WNA_IC`), the tension
``lambda`` (`eq:U2`), the angle, the forces and the enclosed area. Conventions
as in :mod:`ringbuckle.theory.wna` (the amplitude equation), which re-exports
every public name here. Printed-formula discrepancies: ``docs/paper_formulas.md``.
"""

from __future__ import annotations

import numpy as np

def _mode(n):
    n = np.asarray(n, dtype=float)
    if np.any(n < 2) or np.any(n != np.round(n)):
        raise ValueError(f"mode number n must be an integer >= 2, got {n}")
    return n



def _pn_squared(n):
    """p_n^2 = (n^2-1)^2, the second-order coefficient shared by eq:U2 and eq:yst."""
    return (n**2 - 1.0) ** 2


def shape(s, alpha, n):
    r"""Ring centreline to second order in ``alpha`` (`eq:yst`, App. B).

    Substitutes ``u = alpha u1 + alpha**2 u2`` and ``v = alpha v1 +
    alpha**2 v2`` (`eq:U1`, `eq:U2`) into `eqn:WNA_ShapeX`--`eqn:WNA_ShapeY`:

    .. math::
        x = [1-u]\sin s + v\cos s,\qquad y = [u-1]\cos s + v\sin s.

    Parameters
    ----------
    s : array_like
        Arc length in ``[0, 2*pi)``.
    alpha : array_like
        Amplitude ``alpha = epsilon * alpha_1``; broadcasts against ``s``
        (pass ``alpha[:, None]`` and ``s[None, :]`` for a (T, N) history).
    n : int
        Mode number (>= 2).

    Returns
    -------
    x, y : ndarray
    """
    n = _mode(n)
    s = np.asarray(s, dtype=float)
    alpha = np.asarray(alpha, dtype=float)
    c = _pn_squared(n)
    u = alpha * np.sin(n * s) + alpha**2 * c / (4.0 * n**2)
    v = -alpha / n * np.cos(n * s) - alpha**2 * c / (8.0 * n**3) * np.sin(2 * n * s)
    x = (1.0 - u) * np.sin(s) + v * np.cos(s)
    y = (u - 1.0) * np.cos(s) + v * np.sin(s)
    return x, y


def initial_shape(s, n, alpha0):
    r"""Initial shape seeded by the weakly nonlinear solution, `eqn:WNA_IC`.

    .. math::
        x(s,0) &= \sin s - \alpha_0\Big(\sin s\sin ns + \frac{\cos s\cos ns}{n}\Big)
                 - \alpha_0^2\Big[\frac{(n^2-1)^2}{4n^2}\sin s
                 + \frac{(n^2-1)^2}{8n^3}\cos s\sin 2ns\Big],\\
        y(s,0) &= -\cos s + \alpha_0\Big(\cos s\sin ns - \frac{\sin s\cos ns}{n}\Big)
                 + \alpha_0^2\Big[\frac{(n^2-1)^2}{4n^2}\cos s
                 - \frac{(n^2-1)^2}{8n^3}\sin s\sin 2ns\Big].

    The ring starts from rest (``dx/dt = dy/dt = 0``); the paper uses
    ``alpha0 = 0.01``.  This is `eqn:WNA_ShapeX`--`eqn:WNA_ShapeY` with the
    displacements of `eq:U1`--`eq:U2` at ``t = 0``; the shape is
    inextensible to ``O(alpha0**3)`` (``|r'|**2 = 1 + O(alpha0**3)``).

    Parameters
    ----------
    s : array_like
        Arc-length nodes, e.g. ``2*pi*arange(N)/N``.
    n : int
        Mode number (>= 2).
    alpha0 : float
        Initial amplitude ``alpha(0)``.

    Returns
    -------
    x, y : ndarray, same shape as ``s``
    """
    n = _mode(n)
    s = np.asarray(s, dtype=float)
    a = float(alpha0)
    c = _pn_squared(n)
    x = (
        np.sin(s)
        - a * (np.sin(s) * np.sin(n * s) + np.cos(s) * np.cos(n * s) / n)
        - a**2 * (c / (4 * n**2) * np.sin(s) + c / (8 * n**3) * np.cos(s) * np.sin(2 * n * s))
    )
    y = (
        -np.cos(s)
        + a * (np.cos(s) * np.sin(n * s) - np.sin(s) * np.cos(n * s) / n)
        + a**2 * (c / (4 * n**2) * np.cos(s) - c / (8 * n**3) * np.sin(s) * np.sin(2 * n * s))
    )
    return x, y


# ---------------------------------------------------------------------------
# amplitude equation
# ---------------------------------------------------------------------------

def lambda1_coefficient(n, pressure):
    r"""Coefficient of :math:`\alpha\sin ns` in :math:`\lambda` (`eq:U1`).

    .. math:: \frac{(n^2-1)(4n^2-P+2)}{n^2+1}.

    We evaluate it at the actual ``P`` (not ``p_n``): this makes ``alpha * U1``
    the exact linear eigenmode at ``P``; the difference is
    :math:`O(\epsilon^2\alpha)=O(\epsilon^3)`, beyond the order of the theory.
    """
    n = np.asarray(n, dtype=float)
    return (n**2 - 1.0) * (4.0 * n**2 - np.asarray(pressure, dtype=float) + 2.0) / (n**2 + 1.0)


def lambda2_coefficient(n):
    r"""Coefficient of :math:`\alpha^2\cos 2ns` in :math:`\lambda` (`eq:l2`).

    .. math:: \frac{3(n^4-1)^2}{4n^2(n^2+1)}.

    Verified against `eq:GOE-Polar-Start`--`eq:GOE-Polar-End`; the value
    printed in Appendix B, :math:`(n^4-1)^2/(4n^2(n+1)^2)`, is wrong (see
    ``docs/paper_formulas.md``).
    """
    n = np.asarray(n, dtype=float)
    return 3.0 * (n**4 - 1.0) ** 2 / (4.0 * n**2 * (n**2 + 1.0))


def fields(s, alpha, n, pressure):
    r"""Weakly nonlinear fields ``U0 + alpha U1 + alpha**2 U2`` (`eq:U1`, `eq:U2`).

    With :math:`c=(n^2-1)^2`:

    .. math::
        u &= \alpha\sin ns + \alpha^2 \frac{c}{4n^2}, \qquad
        v = -\frac{\alpha}{n}\cos ns - \alpha^2\frac{c}{8n^3}\sin 2ns,\\
        \phi &= \alpha\frac{n^2-1}{n}\cos ns - \alpha^2\frac{c}{8n^3}\sin 2ns,\qquad
        \kappa = 1-\alpha(n^2-1)\sin ns - \alpha^2\frac{c}{4n^2}\cos 2ns,\\
        \lambda &= -P-1 + \alpha\frac{(n^2-1)(4n^2-P+2)}{n^2+1}\sin ns
                 + \alpha^2\frac{3(n^4-1)^2}{4n^2(n^2+1)}\cos 2ns .

    These satisfy `eq:GOE-Polar-Start`--`eq:GOE-Polar-End` with residual
    :math:`O(\epsilon^3)` when ``P = p_n + epsilon**2`` and
    ``alpha = O(epsilon)`` (tested).  Note that :math:`\lambda` here is the
    multiplier of `eq:Force`; the tangential internal force is
    :math:`\bm F\cdot\bm t = \lambda + \kappa^2`.

    Parameters
    ----------
    s : array_like
        Arc length.
    alpha : array_like
        Amplitude (broadcasts against ``s``).
    n : int
        Mode number (>= 2).
    pressure : float
        Dimensionless pressure ``P`` (`eqn:Pdefn`).

    Returns
    -------
    dict
        Arrays ``u, v, phi, kappa, lam``.
    """
    n = _mode(n)
    s = np.asarray(s, dtype=float)
    a = np.asarray(alpha, dtype=float)
    P = float(pressure)
    c = _pn_squared(n)
    sn, cn = np.sin(n * s), np.cos(n * s)
    s2n, c2n = np.sin(2 * n * s), np.cos(2 * n * s)
    return {
        "u": a * sn + a**2 * c / (4 * n**2) + 0.0 * s,
        "v": -a / n * cn - a**2 * c / (8 * n**3) * s2n,
        "phi": a * (n**2 - 1) / n * cn - a**2 * c / (8 * n**3) * s2n,
        "kappa": 1.0 - a * (n**2 - 1) * sn - a**2 * c / (4 * n**2) * c2n,
        "lam": -P - 1.0 + a * lambda1_coefficient(n, P) * sn + a**2 * lambda2_coefficient(n) * c2n,
    }


def theta(s, alpha, n):
    r"""Tangent angle :math:`\theta = s + \phi` to second order (App. B).

    .. math:: \theta = s + \frac{n^2-1}{n}\alpha\cos ns - \frac{(n^2-1)^2}{8n^3}\alpha^2\sin 2ns.

    Appendix B prints :math:`\cos ns - 1` in place of :math:`\cos ns`; the
    extra constant :math:`-\alpha(n^2-1)/n` is a rigid rotation of the tangent
    that does not belong to the shape `eq:yst` (``theta`` must equal
    ``atan2(y', x')``; tested), so it is dropped here.
    """
    n = _mode(n)
    s = np.asarray(s, dtype=float)
    a = np.asarray(alpha, dtype=float)
    return s + a * (n**2 - 1) / n * np.cos(n * s) - a**2 * _pn_squared(n) / (8 * n**3) * np.sin(2 * n * s)


def forces(s, alpha, n, pressure):
    r"""Internal force :math:`\bm F = -\bm r''' + \lambda\bm r'` (`eq:Force`, App. B).

    .. math::
        F_x &= \theta''\sin\theta + (\theta')^2\cos\theta + \lambda\cos\theta,\\
        F_y &= -\theta''\cos\theta + (\theta')^2\sin\theta + \lambda\sin\theta,

    with :math:`\theta` from :func:`theta`, :math:`\theta' = \kappa` and
    :math:`\lambda` from :func:`fields`, derivatives taken analytically.

    Returns
    -------
    Fx, Fy, lam : ndarray
    """
    n = _mode(n)
    s = np.asarray(s, dtype=float)
    a = np.asarray(alpha, dtype=float)
    c = _pn_squared(n)
    th = theta(s, a, n)
    th1 = 1.0 - a * (n**2 - 1) * np.sin(n * s) - a**2 * c / (4 * n**2) * np.cos(2 * n * s)
    th2 = -a * n * (n**2 - 1) * np.cos(n * s) + a**2 * c / (2 * n) * np.sin(2 * n * s)
    lam = fields(s, a, n, pressure)["lam"]
    fx = th2 * np.sin(th) + th1**2 * np.cos(th) + lam * np.cos(th)
    fy = -th2 * np.cos(th) + th1**2 * np.sin(th) + lam * np.sin(th)
    return fx, fy, lam


def area(alpha, n):
    r"""Enclosed area to second order, `eqn:DeltaAPredMSA`.

    .. math:: A_n = \pi - \frac{(n^2-1)\pi}{2}\alpha^2 .

    The area of the reconstructed shape is even in ``alpha`` (``alpha -> -alpha``
    is the shift ``s -> s + pi/n``), so the error is :math:`O(\alpha^4)`.
    """
    n = _mode(n)
    a = np.asarray(alpha, dtype=float)
    return np.pi - (n**2 - 1) * np.pi / 2.0 * a**2
