"""Weakly nonlinear analysis of section III.C and Appendix B.

Near the critical pressure ``p_n = n**2 - 1`` of mode ``n`` the paper sets
``P = p_n + epsilon**2`` and expands every field as ``U0 + epsilon U1 +
epsilon**2 U2 + ...`` (`eq:Uexpansion`).  Throughout this module the amplitude
is the physical one, ``alpha = epsilon * alpha_1`` (`eq:ampEqVars`), so that
``epsilon U1 -> alpha * (...)`` and ``epsilon**2 U2 -> alpha**2 * (...)``.

Sign conventions (those of the paper): ``s`` runs counter-clockwise, the
undeformed ring is ``r0 = (sin s, -cos s)``, ``t0 = (cos s, sin s)``,
``n0 = (-sin s, cos s)`` is the *inward* normal and ``u`` is the displacement
along ``n0`` (positive ``u`` moves the ring inwards).

Discrepancies between the printed formulas and the governing equations are
recorded in ``notes/paper_formulas.md``.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "sigma2",
    "mu",
    "mu_tilde",
    "initial_shape",
    "shape",
]


def _mode(n):
    n = np.asarray(n, dtype=float)
    if np.any(n < 2) or np.any(n != np.round(n)):
        raise ValueError(f"mode number n must be an integer >= 2, got {n}")
    return n


def sigma2(n, pressure):
    r"""Squared linear growth rate of `eq:ampEqVars` (identical to `eq:Sigma`).

    .. math:: \sigma^2 = \frac{n^2(n^2-1)}{n^2+1}\,(P - p_n),\qquad p_n = n^2-1.
    """
    n = np.asarray(n, dtype=float)
    pressure = np.asarray(pressure, dtype=float)
    return n**2 * (n**2 - 1.0) / (n**2 + 1.0) * (pressure - (n**2 - 1.0))


def mu(n):
    r"""Cubic coefficient of the amplitude equation `eq:ampEq` (`eq:ampEqVars`).

    .. math:: \mu = \frac{3}{8}\,\frac{(n^2-1)^4}{n^2+1}.
    """
    n = np.asarray(n, dtype=float)
    return 3.0 / 8.0 * (n**2 - 1.0) ** 4 / (n**2 + 1.0)


def mu_tilde(n, pressure, alpha0):
    r"""Rescaled nonlinearity of `eq:ampEq2`, `eq:tmuDefn`.

    .. math:: \tilde\mu = \frac{\mu\,\alpha(0)^2}{2\sigma^2}.

    Raises ValueError unless ``P > p_n`` (``sigma**2 > 0``).
    """
    s2 = sigma2(n, pressure)
    if np.any(s2 <= 0):
        raise ValueError("mu_tilde needs P > p_n = n**2 - 1 (sigma**2 > 0)")
    return mu(n) * np.asarray(alpha0, dtype=float) ** 2 / (2.0 * s2)


def _c2(n):
    """Second-order coefficient (n^2-1)^2 shared by eq:U2 and eq:yst."""
    return (n**2 - 1.0) ** 2


def shape(s, alpha, n):
    r"""Ring centreline to second order in ``alpha`` (`eq:yst`, App. B).

    Substitutes ``u = alpha u1 + alpha**2 u2`` and ``v = alpha v1 +
    alpha**2 v2`` (`eq:U1`, `eq:U2`) into `eq:WNA_ShapeX`--`eq:WNA_ShapeY`:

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
    c = _c2(n)
    u = alpha * np.sin(n * s) + alpha**2 * c / (4.0 * n**2)
    v = -alpha / n * np.cos(n * s) - alpha**2 * c / (8.0 * n**3) * np.sin(2 * n * s)
    x = (1.0 - u) * np.sin(s) + v * np.cos(s)
    y = (u - 1.0) * np.cos(s) + v * np.sin(s)
    return x, y


def initial_shape(s, n, alpha0):
    r"""Initial shape seeded by the weakly nonlinear solution, `eq:WNA_IC`.

    .. math::
        x(s,0) &= \sin s - \alpha_0\Big(\sin s\sin ns + \frac{\cos s\cos ns}{n}\Big)
                 - \alpha_0^2\Big[\frac{(n^2-1)^2}{4n^2}\sin s
                 + \frac{(n^2-1)^2}{8n^3}\cos s\sin 2ns\Big],\\
        y(s,0) &= -\cos s + \alpha_0\Big(\cos s\sin ns - \frac{\sin s\cos ns}{n}\Big)
                 + \alpha_0^2\Big[\frac{(n^2-1)^2}{4n^2}\cos s
                 - \frac{(n^2-1)^2}{8n^3}\sin s\sin 2ns\Big].

    The ring starts from rest (``dx/dt = dy/dt = 0``); the paper uses
    ``alpha0 = 0.01``.  This is `eq:WNA_ShapeX`--`eq:WNA_ShapeY` with the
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
    c = _c2(n)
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
