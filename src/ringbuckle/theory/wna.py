"""Weakly nonlinear analysis of section III.C and Appendix B.

Near the critical pressure ``p_n = n**2 - 1`` of mode ``n`` the paper sets
``P = p_n + epsilon**2`` and expands every field as ``U0 + epsilon U1 +
epsilon**2 U2 + ...`` (`eqn:Uexpansion`).  Throughout this module the amplitude
is the physical one, ``alpha = epsilon * alpha_1`` (`eqn:ampEqVars`), so that
``epsilon U1 -> alpha * (...)`` and ``epsilon**2 U2 -> alpha**2 * (...)``.

Sign conventions (those of the paper): ``s`` runs counter-clockwise, the
undeformed ring is ``r0 = (sin s, -cos s)``, ``t0 = (cos s, sin s)``,
``n0 = (-sin s, cos s)`` is the *inward* normal and ``u`` is the displacement
along ``n0`` (positive ``u`` moves the ring inwards).

Discrepancies between the printed formulas and the governing equations are
recorded in ``docs/paper_formulas.md``.
"""

from __future__ import annotations

import numpy as np
from scipy.special import ellipj, ellipk

from .linear import sigma2  # eqn:ampEqVars gives the same sigma^2 as eq:Sigma
from .wna_fields import (  # noqa: F401  (the fields live beside; re-exported here)
    _mode, _pn_squared, area, fields, forces, initial_shape, lambda1_coefficient, lambda2_coefficient,
    shape, theta,
)

__all__ = [
    "mu",
    "mu_tilde",
    "amplitude_rescaled",
    "amplitude_rescaled_numeric",
    "period_rescaled",
    "amplitude",
    "fields",
    "shape",
    "theta",
    "forces",
    "area",
    "initial_shape",
]



def _solve_ivp(*args, **kw):
    """:func:`scipy.integrate.solve_ivp`, imported on first use (0.45 s per process otherwise)."""
    from scipy.integrate import solve_ivp

    return solve_ivp(*args, **kw)

def mu(n):
    r"""Cubic coefficient of the amplitude equation `eq:ampEq` (`eqn:ampEqVars`).

    .. math:: \mu = \frac{3}{8}\,\frac{(n^2-1)^4}{n^2+1}.
    """
    n = np.asarray(n, dtype=float)
    return 3.0 / 8.0 * (n**2 - 1.0) ** 4 / (n**2 + 1.0)


def mu_tilde(n, pressure, alpha0):
    r"""Rescaled nonlinearity of `eq:ampEq2`, `eqn:tmuDefn`.

    .. math:: \tilde\mu = \frac{\mu\,\alpha(0)^2}{2\sigma^2}.

    Raises ValueError unless ``P > p_n`` (``sigma**2 > 0``).
    """
    s2 = sigma2(n, pressure)
    if np.any(s2 <= 0):
        raise ValueError("mu_tilde needs P > p_n = n**2 - 1 (sigma**2 > 0)")
    return mu(n) * np.asarray(alpha0, dtype=float) ** 2 / (2.0 * s2)


def _check_mu_tilde(mu_tilde):
    mt = float(mu_tilde)
    if not np.isfinite(mt) or mt < 0:
        raise ValueError(f"mu_tilde must be finite and >= 0, got {mu_tilde!r}")
    return mt


def amplitude_rescaled(t_tilde, mu_tilde):
    r"""Closed-form solution of `eq:ampEq2` from rest, real for all times.

    Solves :math:`\tilde\alpha'' = \tilde\alpha - 2\tilde\mu\tilde\alpha^3`,
    :math:`\tilde\alpha(0)=1`, :math:`\tilde\alpha'(0)=0`.  The energy integral

    .. math:: (\tilde\alpha')^2 = (\tilde\alpha^2-1)\,[1-\tilde\mu(\tilde\alpha^2+1)]

    gives, with Jacobi elliptic functions of parameter ``m``
    (``scipy.special.ellipj`` convention),

    * ``mu_tilde = 0``: :math:`\tilde\alpha = \cosh\tilde t` (linear theory);
    * ``0 < mu_tilde < 1/2``: growth then periodic oscillation between 1 and
      :math:`\tilde\alpha_{\max}=\sqrt{(1-\tilde\mu)/\tilde\mu}`,
      :math:`\tilde\alpha = 1/\operatorname{dn}(\sqrt{1-\tilde\mu}\,\tilde t\,|\,m)`,
      :math:`m=(1-2\tilde\mu)/(1-\tilde\mu)`;
    * ``mu_tilde = 1/2``: the equilibrium :math:`\tilde\alpha\equiv1`;
    * ``1/2 < mu_tilde < 1``: decay then oscillation between
      :math:`\sqrt{(1-\tilde\mu)/\tilde\mu}` and 1,
      :math:`\tilde\alpha = \operatorname{dn}(\sqrt{\tilde\mu}\,\tilde t\,|\,m)`,
      :math:`m=(2\tilde\mu-1)/\tilde\mu`;
    * ``mu_tilde = 1``: the homoclinic orbit :math:`\tilde\alpha=\operatorname{sech}\tilde t`;
    * ``mu_tilde > 1``: oscillation between -1 and 1,
      :math:`\tilde\alpha = \operatorname{cn}(\sqrt{2\tilde\mu-1}\,\tilde t\,|\,m)`,
      :math:`m=\tilde\mu/(2\tilde\mu-1)`.

    The printed `eqn:EllipticIntegrals` is the analytic continuation of the
    first case (its individual terms are complex for ``alpha_tilde > 1``);
    see ``docs/paper_formulas.md``.

    Parameters
    ----------
    t_tilde : array_like
        Rescaled time :math:`\tilde t = \sigma t`.
    mu_tilde : float
        `eqn:tmuDefn`, must be >= 0.

    Returns
    -------
    ndarray
        :math:`\tilde\alpha = \alpha/\alpha(0)`.
    """
    mt = _check_mu_tilde(mu_tilde)
    tt = np.asarray(t_tilde, dtype=float)
    if mt == 0.0:
        return np.cosh(tt)
    if mt == 1.0:
        return 1.0 / np.cosh(tt)
    if mt < 0.5:
        m = (1.0 - 2.0 * mt) / (1.0 - mt)
        _, _, dn, _ = ellipj(np.sqrt(1.0 - mt) * tt, m)
        return 1.0 / dn
    if mt == 0.5:
        return np.ones_like(tt)
    if mt < 1.0:
        m = (2.0 * mt - 1.0) / mt
        _, _, dn, _ = ellipj(np.sqrt(mt) * tt, m)
        return dn
    m = mt / (2.0 * mt - 1.0)
    _, cn, _, _ = ellipj(np.sqrt(2.0 * mt - 1.0) * tt, m)
    return cn


def period_rescaled(mu_tilde):
    r"""Period in :math:`\tilde t` of the solution of `eq:ampEq2` from rest.

    .. math::
        \tilde T = \frac{2K(m)}{\sqrt{1-\tilde\mu}}\ (0<\tilde\mu<\tfrac12),\quad
        \frac{2K(m)}{\sqrt{\tilde\mu}}\ (\tfrac12<\tilde\mu<1),\quad
        \frac{4K(m)}{\sqrt{2\tilde\mu-1}}\ (\tilde\mu>1),

    with ``m`` as in :func:`amplitude_rescaled` and ``K = scipy.special.ellipk``.
    Returns ``inf`` for ``mu_tilde`` in {0, 1} (no return) and, at the
    equilibrium ``mu_tilde = 1/2``, the period ``pi*sqrt(2)`` of small
    oscillations about it.  The first case is the real form of the printed
    period below `eqn:EllipticIntegrals`; the amplitude first peaks at
    :math:`\tilde t = \tilde T/2`.
    """
    mt = _check_mu_tilde(mu_tilde)
    if mt == 0.0 or mt == 1.0:
        return np.inf
    if mt < 0.5:
        return 2.0 * ellipk((1.0 - 2.0 * mt) / (1.0 - mt)) / np.sqrt(1.0 - mt)
    if mt < 1.0:
        return 2.0 * ellipk((2.0 * mt - 1.0) / mt) / np.sqrt(mt)
    return 4.0 * ellipk(mt / (2.0 * mt - 1.0)) / np.sqrt(2.0 * mt - 1.0)


def amplitude_rescaled_numeric(t_tilde, mu_tilde, rtol=1e-12, atol=1e-14):
    r"""Numerical solution of `eq:ampEq2` from rest (``solve_ivp``, DOP853).

    Reference for :func:`amplitude_rescaled`; ``t_tilde`` must be >= 0.
    """
    mt = _check_mu_tilde(mu_tilde)
    tt = np.asarray(t_tilde, dtype=float)
    if np.any(tt < 0):
        raise ValueError("t_tilde must be >= 0")
    flat = tt.ravel()
    t_end = float(flat.max()) if flat.size else 0.0
    if t_end == 0.0:
        return np.ones_like(tt)
    sol = _solve_ivp(
        lambda t, y: [y[1], y[0] - 2.0 * mt * y[0] ** 3],
        (0.0, t_end), [1.0, 0.0], method="DOP853",
        rtol=rtol, atol=atol, dense_output=True,
    )
    if not sol.success:  # pragma: no cover - DOP853 on a smooth ODE
        raise RuntimeError(sol.message)
    return sol.sol(flat)[0].reshape(tt.shape)


def amplitude(t, n, pressure, alpha0, method="closed"):
    r"""Amplitude :math:`\alpha(t)` of mode ``n`` from `eq:ampEq`, starting at rest.

    .. math:: \ddot\alpha = \sigma^2\alpha - \mu\alpha^3,\qquad
              \alpha(0)=\alpha_0,\ \dot\alpha(0)=0,

    with :math:`\sigma^2,\mu` from `eqn:ampEqVars`.  ``method="closed"`` uses
    :math:`\alpha = \alpha_0\tilde\alpha(\sigma t;\tilde\mu)` (needs
    ``P > p_n``); ``method="numeric"`` integrates `eq:ampEq` itself with
    DOP853 (rtol 1e-12) and works for any ``P`` (``P < p_n`` oscillates).
    """
    t = np.asarray(t, dtype=float)
    s2 = float(sigma2(n, pressure))
    m = float(mu(_mode(n)))
    a0 = float(alpha0)
    if method == "closed":
        if s2 <= 0:
            raise ValueError("closed-form amplitude needs P > p_n; use method='numeric'")
        return a0 * amplitude_rescaled(np.sqrt(s2) * t, mu_tilde(n, pressure, a0))
    if method == "numeric":
        if np.any(t < 0):
            raise ValueError("t must be >= 0")
        t_end = float(t.max()) if t.size else 0.0
        if t_end == 0.0:
            return np.full_like(t, a0)
        sol = _solve_ivp(
            lambda _, y: [y[1], s2 * y[0] - m * y[0] ** 3],
            (0.0, t_end), [a0, 0.0], method="DOP853",
            rtol=1e-12, atol=1e-14 * max(abs(a0), 1e-300), dense_output=True,
        )
        return sol.sol(t.ravel())[0].reshape(t.shape)
    raise ValueError(f"method must be 'closed' or 'numeric', got {method!r}")
