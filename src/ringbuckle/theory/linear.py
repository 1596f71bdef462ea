"""Linear stability of the pressurised ring (section III.B).

The circle ``u = v = phi = 0``, ``kappa = 1``, ``lam = -P - 1`` is perturbed by
a mode ``exp(sigma t + i n s)``; the dispersion relation is `eq:Sigma`.  All
functions take the dimensionless pressure ``P = p a**3 / B`` (`eqn:Pdefn`) and
return dimensionless rates (time unit ``t_*``, see :mod:`ringbuckle.theory.units`).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "sigma2",
    "growth_rate",
    "frequency",
    "critical_pressure",
    "most_unstable_mode",
    "sigma_max",
    "growth_from_rest",
    "growth_time",
    "unstable_modes",
    "continuous_mode",
    "asymptotic_mode",
    "asymptotic_sigma_max",
    "switch_pressure",
    "switch_pressures",
]


def sigma2(n, pressure):
    r"""Squared growth rate of mode ``n``, the dispersion relation `eq:Sigma`.

    .. math:: \sigma^2 = \frac{n^2(n^2-1)}{n^2+1}\,\bigl[P-(n^2-1)\bigr].

    ``n`` may be real (used for the continuous maximisation); broadcasts.
    """
    n = np.asarray(n, dtype=float)
    pressure = np.asarray(pressure, dtype=float)
    return n**2 * (n**2 - 1.0) / (n**2 + 1.0) * (pressure - (n**2 - 1.0))


def growth_rate(n, pressure):
    r"""Growth rate :math:`\sigma = \sqrt{\max(\sigma^2, 0)}` (`eq:Sigma`)."""
    return np.sqrt(np.maximum(sigma2(n, pressure), 0.0))


def frequency(n, pressure):
    r"""Angular frequency :math:`\omega = \sqrt{\max(-\sigma^2, 0)}` of a stable mode.

    At ``P = 0`` this is Hoppe's (1871) result
    :math:`\omega = n(n^2-1)/\sqrt{n^2+1}`.
    """
    return np.sqrt(np.maximum(-sigma2(n, pressure), 0.0))


def critical_pressure(n):
    r"""Static buckling pressure of mode ``n``, :math:`p_n = n^2-1` (`eq:Sigma`)."""
    n = np.asarray(n, dtype=float)
    return n**2 - 1.0


#: The one definition of "large P" (the paper's "P >> 1", "large n" of §III.A), used by
#: every claim and study: P > LARGE_P, i.e. n* >= 5 by eq:ModeSelection.
LARGE_P = 32.0

#: Largest pressure accepted by the scalar functions: the terms ``n**4 ~ P**2`` of
#: `eq:Sigma` at the fastest mode stay far below the float overflow (1.8e308).
MAX_PRESSURE = 1e100


def _scalar_pressure(pressure):
    P = float(pressure)
    if not np.isfinite(P):
        raise ValueError(f"pressure must be finite, got {pressure!r}")
    if P > MAX_PRESSURE:
        raise ValueError(f"pressure must be at most {MAX_PRESSURE:g} (eq:Sigma overflows beyond), got {P:g}")
    return P


def _top_unstable(P):
    """Largest integer n with n**2 - 1 < P, as `eq:Sigma` evaluates it in floats (O(1) in P)."""
    top = int(math.floor(math.sqrt(P + 1.0)))
    # the float square root can be off by one either way; beyond ~1e30 a step of one in n
    # no longer changes n**2 - 1 in floats, so a bounded correction is all there is to do
    for _ in range(2):
        if top > 2 and not float(top) ** 2 - 1.0 < P:
            top -= 1
        elif float(top + 1) ** 2 - 1.0 < P:
            top += 1
    return top


def unstable_modes(pressure):
    r"""Integer modes :math:`n\ge2` with :math:`\sigma^2>0`, i.e. :math:`n^2-1<P`.

    Returns ``range(2, n_top + 1)``, empty for ``P <= 3``; a ``range`` rather
    than a list so that the cost is O(1) in ``P`` (at ``P = 1e20`` there are
    1e10 unstable modes). ``list(unstable_modes(P))`` gives the list.
    """
    P = _scalar_pressure(pressure)
    if P <= 3.0:
        return range(2, 2)
    return range(2, _top_unstable(P) + 1)


#: Above this P the neighbours of n* differ in sigma^2 by less than ~1e-4 of an ulp-level
#: rounding margin (relative gap ~ 1/n*^2 ~ 2/P), so the float argmax of eq:Sigma can pick a
#: wrong neighbour (at P = 1e18 it returned 780 for n* = 781): n* comes from exact arithmetic.
EXACT_SELECTION_ABOVE = 1e12


def _most_unstable_exact(P):
    r"""n* for the float P taken as the exact number it is, in rational arithmetic (any P).

    With :math:`x_0 = n^2`, :math:`x_1=(n+1)^2`, :math:`q=(x_0+1)(x_1+1)`, the switch pressure
    of :func:`switch_pressure` is :math:`P_n = (x_0+x_1-3+4/q)/(1-2/q)`, increasing in n, and
    :math:`n^* = \min\{n\ge2 : P\le P_n\}` (ties to the lower mode, as the float path), i.e.
    :math:`P(q-2) \le (x_0+x_1-3)\,q + 4`: integers and one rational, exact; a few steps
    from :math:`n \approx (P/2)^{1/2}`.
    """
    from fractions import Fraction

    p = Fraction(P)

    def at_or_below(n):           # P <= P_n
        x0, x1 = n * n, (n + 1) * (n + 1)
        q = (x0 + 1) * (x1 + 1)
        return p * (q - 2) <= (x0 + x1 - 3) * q + 4

    n = max(2, math.isqrt(int(p) // 2))
    while n > 2 and at_or_below(n - 1):
        n -= 1
    while not at_or_below(n):
        n += 1
    return n


def _most_unstable_scalar(P):
    r"""O(1) in ``P``: only :math:`\lfloor n_c\rfloor` and :math:`\lfloor n_c\rfloor+1` can win.

    Proof of the window. With :math:`x=n^2`, `eq:Sigma` is
    :math:`f(x)=x(x-1)(P+1-x)/(x+1)`, and differentiating,
    :math:`f'(x)=-g(x)/(x+1)^2` with
    :math:`g(x)=2x^3+(1-P)x^2-(4+2P)x+(1+P)`, the cubic of
    `eq:ModeSelection`. :math:`g(1)=-2P<0` and :math:`g\to+\infty`, and
    :math:`g` has one root in ``(0, 1)`` and one negative root
    (:func:`continuous_mode`), so it has exactly one root :math:`x_c>1`:
    :math:`f` increases on :math:`(1,x_c)` and decreases on :math:`(x_c,\infty)`.
    Since :math:`x=n^2` is increasing in :math:`n>0`, :math:`\sigma^2(n)` is
    unimodal in real :math:`n>1` with its maximum at :math:`n_c=\sqrt{x_c}`;
    over the integers the maximum is at :math:`\lfloor n_c\rfloor` or
    :math:`\lfloor n_c\rfloor+1`. We evaluate the window
    :math:`\lfloor n_c\rfloor-1,\dots,\lfloor n_c\rfloor+2` (clipped to the
    unstable band :math:`2\le n\le n_{top}`): the extra integer on each side
    absorbs the rounding of the root finder, which is O(1) in ``P`` too.
    """
    if P <= 3.0:
        return 0, 0.0
    if P > EXACT_SELECTION_ABOVE:
        n = _most_unstable_exact(P)
        return n, float(np.sqrt(sigma2(float(n), P)))
    top = _top_unstable(P)
    k = int(math.floor(_continuous_estimate(P)))
    modes = np.arange(max(2, k - 1), min(top, k + 2) + 1)
    s2 = sigma2(modes, P)
    i = int(np.argmax(s2))  # first maximum: ties (switch pressures) go to the lower n
    return int(modes[i]), float(np.sqrt(s2[i]))


def most_unstable_mode(pressure):
    r"""Fastest-growing integer mode :math:`n_*\ge2` and its growth rate.

    :math:`n_* = \arg\max_{n\in\{2,3,\dots\}}\sigma^2(n,P)` (`eq:Sigma`, red
    dots of Fig. ``fig:Results``).  At a switch pressure (a tie) the lower
    mode is returned.  For a stable ring, ``P <= 3``, returns ``(0, 0.0)``.

    Parameters
    ----------
    pressure : float or array_like

    Returns
    -------
    n_star : int (or int ndarray)
    sigma_max : float (or ndarray)
    """
    P = np.asarray(pressure, dtype=float)
    if P.ndim == 0:
        return _most_unstable_scalar(_scalar_pressure(P))
    out = [_most_unstable_scalar(_scalar_pressure(p)) for p in P.ravel()]
    n_star = np.array([o[0] for o in out], dtype=int).reshape(P.shape)
    sig = np.array([o[1] for o in out], dtype=float).reshape(P.shape)
    return n_star, sig


def sigma_max(pressure) -> float:
    """Largest growth rate over the integer modes n >= 2 (0 for a stable ring), `eq:Sigma`."""
    return float(_most_unstable_scalar(_scalar_pressure(pressure))[1])


def mode_selection_rhs(n):
    r"""Right-hand side of `eq:ModeSelection` as a function of real ``n``.

    .. math:: P(n) = \frac{(n^2-1)(2n^4+3n^2-1)}{n^4+2n^2-1}.
    """
    x = np.asarray(n, dtype=float) ** 2
    return (x - 1.0) * (2.0 * x**2 + 3.0 * x - 1.0) / (x**2 + 2.0 * x - 1.0)


def _continuous_estimate(P):
    r""":math:`n_c` to about 1e-9 by bisection of the cubic of `eq:ModeSelection` on
    :math:`1 < x < P + 1` (:func:`continuous_mode`), in plain floats: enough for the window of
    :func:`_most_unstable_scalar`, which absorbs an error below 1 in :math:`n_c`, and free of
    scipy.optimize, whose import (0.6 s) every simulate job would pay for one run warning."""
    lo, hi = 1.0, P + 1.0                 # g(1) = -2P < 0 < g(P + 1) (continuous_mode)
    while hi - lo > 1e-9 * hi:
        mid = 0.5 * (lo + hi)
        g = ((2.0 * mid + (1.0 - P)) * mid - (4.0 + 2.0 * P)) * mid + (1.0 + P)
        if g < 0.0:
            lo = mid
        else:
            hi = mid
    return math.sqrt(0.5 * (lo + hi))


def _continuous_scalar(P):
    if not np.isfinite(P) or P <= 0:
        raise ValueError(f"continuous_mode needs a finite P > 0, got {P!r}")
    if P > MAX_PRESSURE:
        raise ValueError(f"pressure must be at most {MAX_PRESSURE:g} (eq:Sigma overflows beyond), got {P:g}")
    if 1.0 + P == 1.0:  # bracket (1, 1 + P) collapses: n_c -> 1 as P -> 0 (g(1 + e) = 0 gives n_c^2 = 1 + P/2 + O(P^2))
        return float(np.sqrt(1.0 + P / 2.0))
    # x = n^2 in (1, P+1): rhs(1) = 0 < P and rhs(P+1) > P (see docstring)
    from scipy.optimize import brentq  # here: importing scipy.optimize costs 0.3 s per process

    x = brentq(lambda x: mode_selection_rhs(np.sqrt(x)) - P, 1.0, P + 1.0, xtol=1e-14, rtol=1e-15)
    return float(np.sqrt(x))


def continuous_mode(pressure):
    r"""Continuous most unstable mode :math:`n_c`, the root of `eq:ModeSelection`.

    `eq:ModeSelection` is :math:`\partial\sigma^2/\partial n = 0`; with
    :math:`x=n^2` it is the cubic
    :math:`2x^3+(1-P)x^2-(4+2P)x+(1+P)=0`, which for ``P > 0`` has one
    negative root, one root in ``(0, 1)`` (where :math:`\sigma^2<0`: not a
    maximum) and one root ``x > 1``.  We return the branch :math:`n_c =
    \sqrt{x} > 1`, bracketed in ``1 < x < P + 1`` (the unstable band), which is
    the maximiser of :math:`\sigma^2` over real ``n``.  Defined for every
    ``P > 0`` but physically meaningful for ``P > 3`` (for ``P <= 3`` there is
    no unstable integer mode and :math:`n_c<2` for ``P < 5.6``).

    Large ``P``: :math:`n_c^2 = (P+3)/2 + O(1/P)`, so
    :math:`n_c\sim(P/2)^{1/2}` (`eqn:nDim`).
    """
    P = np.asarray(pressure, dtype=float)
    if P.ndim == 0:
        return _continuous_scalar(float(P))
    return np.array([_continuous_scalar(p) for p in P.ravel()]).reshape(P.shape)


def asymptotic_mode(pressure):
    r"""Large-``P`` mode number :math:`n_c\sim(P/2)^{1/2}` (`eqn:nDim`).

    The next correction is :math:`n_c^2 = (P+3)/2 + O(P^{-1})`.
    """
    return np.sqrt(np.asarray(pressure, dtype=float) / 2.0)


def asymptotic_sigma_max(pressure):
    r"""Large-``P`` maximal growth rate :math:`\sigma_{\max}\sim P/2`.

    `eqn:sigmaDim` in units of ``1/t_*``: :math:`P/(2t_*) = pa/(2\sqrt{\rho A B})`.
    Derivation: at :math:`x=n^2=(P+3)/2`, `eq:Sigma` gives
    :math:`\sigma^2=(P+3)(P+1)(P-1)/[4(P+5)]`, i.e.
    :math:`\sigma_{\max}=P/2-1/2+O(P^{-1})`: the leading term is right, with a
    constant offset ``-1/2`` (relative error ``1/P``).
    """
    return np.asarray(pressure, dtype=float) / 2.0


def switch_pressure(n):
    r"""Pressure at which :math:`n_*` switches from ``n`` to ``n + 1``.

    Solves :math:`\sigma^2(n,P)=\sigma^2(n+1,P)` (linear in ``P``): with
    :math:`a_n = n^2(n^2-1)/(n^2+1)`,

    .. math:: P = \frac{a_{n+1}p_{n+1} - a_n p_n}{a_{n+1}-a_n}.

    Evaluated without cancellation: with :math:`x_0 = n^2`, :math:`x_1 = (n+1)^2`,
    :math:`a(x) = x - 2 + 2/(x+1)` and :math:`a(x)(x-1) = x^2 - 3x + 4 - 4/(x+1)`, so both
    differences carry the factor :math:`x_1 - x_0` and

    .. math:: P = \frac{x_0 + x_1 - 3 + 4/q}{1 - 2/q},\qquad q = (x_0+1)(x_1+1),

    correct to an ulp for every n (the quotient of differences lost 1e-13 at n ~ 1e3 and
    every digit beyond n ~ 1e15, i.e. for P beyond ~1e30).
    """
    n = np.asarray(n, dtype=float)
    x0 = n * n
    x1 = (n + 1.0) * (n + 1.0)
    q = (x0 + 1.0) * (x1 + 1.0)
    return (x0 + x1 - 3.0 + 4.0 / q) / (1.0 - 2.0 / q)


def switch_pressures(n_max):
    r"""Switch pressures for the transitions ``n -> n+1``, ``n = 2 .. n_max-1``.

    Returns an array of length ``n_max - 2``: element ``k`` is where the
    fastest mode changes from ``k + 2`` to ``k + 3`` (10.5, 22.29, 38.18, ...).
    Below the first one, ``3 < P < 10.5``, the fastest mode is 2.
    """
    n_max = int(n_max)
    if n_max < 3:
        raise ValueError("n_max must be >= 3")
    return switch_pressure(np.arange(2, n_max))


def growth_from_rest(k, t, pressure):
    r"""Linear growth factor of mode k released from rest under a constant pressure.

    The solution of :math:`\ddot a = \sigma_k^2 a`, :math:`a(0)=1`,
    :math:`\dot a(0)=0` with `eq:Sigma`:

    .. math:: G_k(t) = \begin{cases}\cosh\sigma_k t & \sigma_k^2>0\\
              1 & \sigma_k^2 = 0\\ \cos\omega_k t & \sigma_k^2<0.\end{cases}

    Parameters
    ----------
    k : array_like of mode numbers, shape (K,)
    t : array_like of times, shape (T,)

    Returns
    -------
    ndarray, shape (T, K)
    """
    k = np.atleast_1d(np.asarray(k, dtype=float))
    t = np.atleast_1d(np.asarray(t, dtype=float))[:, None]
    s2 = sigma2(k, float(pressure))[None, :]
    grow = np.cosh(np.sqrt(np.maximum(s2, 0.0)) * t)
    osc = np.cos(np.sqrt(np.maximum(-s2, 0.0)) * t)
    return np.where(s2 > 0, grow, osc)


def growth_time(n_growth_times, sigma) -> float:
    """``n_growth_times / sigma``, rounded to 3 significant digits (a run's end time).

    The pipeline's stopping rule for runs that should reach the same stage of
    the instability at every pressure (and the linear predictions that
    reproduce its frames); rounding keeps run ids short.
    """
    t = float(n_growth_times) / float(sigma)
    if t <= 0:
        return t
    digits = 2 - int(math.floor(math.log10(t)))
    return round(t, max(digits, 0))
