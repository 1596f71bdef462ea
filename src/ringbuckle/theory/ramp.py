r"""A pressure ramp :math:`P(t) = P_f\min(t/\tau, 1)` and the mode it selects (linear theory).

The paper (after `eqn:sigmaDim`) notes a paradox: inertia is needed to select
high modes, yet the selected mode does not depend on inertia; it is resolved
by the loading rate. Under a sudden load (:math:`\tau = 0`) every mode starts
growing at once and the fastest, :math:`n_*` (`eq:Sigma`), wins; under a slow
ramp the low modes pass their threshold :math:`p_k = k^2-1` first and get a
head start, and in the quasi-static limit the first mode past threshold,
:math:`n = 2`, wins.

Linear evolution of mode k from rest (the noise amplitudes of
:mod:`ringbuckle.analysis.predict`), :math:`a_k(t) = a_k(0)\,G_k(t)` with

.. math:: \ddot G_k = \sigma_k^2(P(t))\,G_k,\quad G_k(0)=1,\ \dot G_k(0)=0,\qquad
          \sigma_k^2(P) = A_k\,(P - p_k),\ A_k=\frac{k^2(k^2-1)}{k^2+1}
          \quad\text{(`eq:Sigma`)}.

Exact (``method="exact"``, :func:`ramp_growth`)
    During the ramp :math:`\sigma_k^2` is linear in t and vanishes at
    :math:`t_k = \tau p_k/P_f`; with :math:`\beta_k = (A_kP_f/\tau)^{1/3}` and
    :math:`z=\beta_k(t-t_k)` the equation is Airy's, :math:`G''(z) = zG`, and
    from rest at :math:`z_0=-\beta_kt_k` (Wronskian :math:`\mathrm{Ai\,Bi'-Ai'Bi}=1/\pi`)

    .. math:: G_k = \pi\,[\mathrm{Bi}'(z_0)\mathrm{Ai}(z)-\mathrm{Ai}'(z_0)\mathrm{Bi}(z)];

    after :math:`t=\tau` the pressure is constant and
    :math:`G = G(\tau)\cosh\sigma_f(t-\tau) + \dot G(\tau)\sinh\sigma_f(t-\tau)/\sigma_f`
    (cos/sin for a stable mode). Closed form rather than ``solve_ivp``: the
    stable modes up to N/2 oscillate at :math:`\omega_k\approx k^2\sim10^4`, so an
    integrator at tight tolerance would need ~10^5-10^6 steps per ramp, whereas
    ``scipy.special.airy`` is exact to rounding and vectorised over (t, k).
    (Tests check it against ``solve_ivp`` for low modes.) ``airy`` returns NaN
    for arguments below about -2e6; modes with :math:`|z_0|>` ``AIRY_MAX_ARG``
    (only high, strongly stable modes on slow ramps) take the WKB form, accurate
    to :math:`0.1/\zeta_0<10^{-9}` there.

WKB (``method="wkb"``, :func:`wkb_growth`)
    Before the crossing the mode oscillates adiabatically (amplitude nearly
    frozen: :math:`(\omega_k(0)/\omega_k(t))^{1/2}`); the Airy connection at the
    turning point :math:`t_k` then gives growth as :math:`\exp\int_{t_k}^t\sigma_k`:

    .. math:: G_k \simeq \Bigl(\frac{\omega_k(0)}{\sigma_k(t)}\Bigr)^{1/2}
              \Bigl[\cos(\Phi_k+\tfrac\pi4)\,e^{\zeta} + \tfrac12\sin(\Phi_k+\tfrac\pi4)\,e^{-\zeta}\Bigr],
              \quad \zeta=\int_{t_k}^{t}\sigma_k\,dt',\ \Phi_k=\int_0^{t_k}\omega_k\,dt'.

    Validity: the adiabatic condition :math:`|\dot\sigma|\ll\sigma^2` (or
    :math:`|\dot\omega|\ll\omega^2`) is :math:`|z|^{3/2}\gg1/2`: it fails within
    about one Airy length :math:`|t-t_k|\lesssim\beta_k^{-1}` of the threshold
    crossing (a turning point, Airy behaviour: the prefactor diverges there,
    so it is evaluated at :math:`\max(|z|,1)`), and it needs :math:`|z_0|\gg1`,
    i.e. a ramp slow compared with the mode's period at P = 0 (so WKB is wrong
    for the sudden load). The phase :math:`\Phi_k` of the oscillation at the
    crossing sets the growing amplitude (the factor :math:`\cos(\Phi_k+\pi/4)`
    can be anywhere in [-1, 1]): mode selection under a ramp depends on it,
    which the crude "frozen then :math:`e^{\int\sigma}`" picture misses.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import airy

from . import linear

__all__ = ["ramp_pressure", "crossing_time", "ramp_growth", "ramp_growth_rate", "wkb_growth",
           "quasi_static_mode"]

#: Largest |z0| = beta_k t_k handed to scipy.special.airy (it returns NaN beyond about 2e6);
#: modes past it (k >~ 100 on slow ramps, amplitudes ~1e-17 after the low-pass) use the WKB form,
#: whose error there is <= 0.1/zeta0 < 1e-9 (zeta0 = (2/3)|z0|^(3/2)).
AIRY_MAX_ARG = 1e6


def _check(p_final, tau):
    P = float(p_final)
    tau = float(tau)
    if not math.isfinite(P) or P <= 0:
        raise ValueError(f"p_final must be finite and > 0, got {p_final!r}")
    if not math.isfinite(tau) or tau < 0:
        raise ValueError(f"tau must be finite and >= 0, got {tau!r}")
    return P, tau


def ramp_pressure(t, p_final, tau):
    r"""The ramp :math:`P(t) = P_f\min(t/\tau, 1)` (``tau = 0``: the sudden load, P_f for t >= 0)."""
    P, tau = _check(p_final, tau)
    t = np.asarray(t, dtype=float)
    if tau == 0:
        return np.full_like(t, P)
    return P * np.clip(t / tau, 0.0, 1.0)


def crossing_time(k, p_final, tau):
    r"""Time :math:`t_k = \tau p_k/P_f` at which the ramp passes :math:`p_k=k^2-1` (inf if never)."""
    P, tau = _check(p_final, tau)
    pk = linear.critical_pressure(k)
    return np.where(pk < P, tau * pk / P, np.inf)


def _a_coeff(k):
    k = np.asarray(k, dtype=float)
    return k**2 * (k**2 - 1.0) / (k**2 + 1.0)


def _after_ramp(g_tau, dg_tau, s2, dt):
    """Continue G from (G, G') at t = tau under the constant sigma^2 = s2 for a time dt >= 0."""
    sig = np.sqrt(np.maximum(s2, 0.0))
    om = np.sqrt(np.maximum(-s2, 0.0))
    pos = s2 > 0
    neg = s2 < 0
    c = np.where(pos, np.cosh(sig * dt), np.where(neg, np.cos(om * dt), 1.0))
    # sinh(x)/sigma and sin(x)/omega written with safe denominators (the other branch is masked)
    sn = np.where(pos, np.sinh(sig * dt) / np.where(pos, sig, 1.0),
                  np.where(neg, np.sin(om * dt) / np.where(neg, om, 1.0), dt))
    return g_tau * c + dg_tau * sn


def _airy_parts(k, t, P, tau):
    """G and dG/dt during the ramp (t <= tau) from the Airy solution; shapes (T, K)."""
    A = _a_coeff(k)[None, :]
    pk = (np.asarray(k, float) ** 2 - 1.0)[None, :]
    beta = np.cbrt(A * P / tau)
    z0 = -beta * tau * pk / P
    z = beta * (np.asarray(t, float)[:, None] - tau * pk / P)
    _, aip0, _, bip0 = airy(z0)
    ai, aip, bi, bip = airy(z)
    g = np.pi * (bip0 * ai - aip0 * bi)
    dg = np.pi * beta * (bip0 * aip - aip0 * bip)
    return g, dg


def ramp_growth(k, t, p_final, tau):
    r"""Exact linear growth factor :math:`G_k(t)` under the ramp (Airy functions; see module doc).

    Parameters
    ----------
    k : array_like, shape (K,)
        Mode numbers >= 2 (k = 0, 1 give G = 1, which callers drop).
    t : array_like, shape (T,)
    p_final, tau : float
        ``tau = 0`` is the sudden load: :func:`ringbuckle.theory.linear.growth_from_rest`.

    Returns
    -------
    ndarray, shape (T, K)
    """
    P, tau = _check(p_final, tau)
    k = np.atleast_1d(np.asarray(k, dtype=float))
    t = np.atleast_1d(np.asarray(t, dtype=float))
    if tau == 0:
        return linear.growth_from_rest(k, t, P)
    rigid = k < 2
    kk = np.where(rigid, 2.0, k)                    # placeholder for k = 0, 1 (A_k = 0: no Airy form)
    during = t <= tau
    g = np.empty((t.size, k.size))
    if during.any():
        g[during] = _airy_parts(kk, t[during], P, tau)[0]
    if (~during).any():
        g_tau, dg_tau = _airy_parts(kk, np.array([tau]), P, tau)
        s2 = linear.sigma2(kk, P)[None, :]
        g[~during] = _after_ramp(g_tau, dg_tau, s2, (t[~during] - tau)[:, None])
    far = np.nonzero(~rigid & (np.cbrt(_a_coeff(kk) * P / tau) * tau * (kk**2 - 1.0) / P > AIRY_MAX_ARG))[0]
    if far.size:
        g[:, far] = wkb_growth(kk[far], t, P, tau)
    g[:, rigid] = 1.0
    return g


def ramp_growth_rate(k, t, p_final, tau):
    r"""dG_k/dt of :func:`ramp_growth` (for checks against an ODE integration)."""
    P, tau = _check(p_final, tau)
    k = np.atleast_1d(np.asarray(k, dtype=float))
    t = np.atleast_1d(np.asarray(t, dtype=float))
    if tau == 0 or np.any(t > tau):
        raise ValueError("ramp_growth_rate is provided for 0 <= t <= tau, tau > 0")
    return _airy_parts(k, t, P, tau)[1]


def wkb_growth(k, t, p_final, tau):
    r"""Leading-order WKB growth factor with the Airy connection at :math:`t_k` (see module doc).

    Needs ``tau > 0``. Integrals in closed form: during the ramp
    :math:`\int\omega\,dt = \tfrac23|z|^{3/2}` and :math:`\int\sigma\,dt=\tfrac23z^{3/2}`;
    after it, :math:`\sigma_f` (or :math:`\omega_f`) is constant. Modes that never
    cross (:math:`p_k\ge P_f`) keep oscillating:
    :math:`(\omega_k(0)/\omega_k(t))^{1/2}\cos\int_0^t\omega_k`.
    """
    P, tau = _check(p_final, tau)
    if tau == 0:
        raise ValueError("WKB needs a ramp (tau > 0); the sudden load is method='exact'")
    k = np.atleast_1d(np.asarray(k, dtype=float))
    t = np.atleast_1d(np.asarray(t, dtype=float))[:, None]
    rigid = k < 2
    kk = np.where(rigid, 2.0, k)[None, :]
    A = _a_coeff(kk)
    pk = kk**2 - 1.0
    beta = np.cbrt(A * P / tau)
    tk = tau * pk / P
    zeta0 = 2.0 / 3.0 * (beta * tk) ** 1.5          # Phi_k: the phase reached at min(t_k, ...)
    x0 = beta * tk                                   # |z0|; omega_k(0) = beta |z0|^(1/2)
    s2f = A * (P - pk)
    tr = np.minimum(t, tau)
    z = beta * (tr - tk)
    # before the crossing (or never crossing): oscillation, phase Phi(t) = zeta0 - (2/3)|z|^1.5
    phase = zeta0 - 2.0 / 3.0 * np.abs(np.minimum(z, 0.0)) ** 1.5
    omf = np.sqrt(np.maximum(-s2f, 0.0))
    after = t > tau
    phase = np.where(after & (s2f < 0), phase + omf * (t - tau), phase)
    w_ratio = np.where(after & (s2f < 0), beta * np.sqrt(x0) / np.where(s2f < 0, omf, 1.0),
                       np.sqrt(x0 / np.maximum(np.abs(z), 1.0)))        # omega(0)/omega(t)
    osc = np.sqrt(w_ratio) * np.cos(phase)
    # after the crossing: growth exp(zeta), zeta = (2/3) z^1.5 (+ sigma_f (t - tau) after the ramp)
    sigf = np.sqrt(np.maximum(s2f, 0.0))
    zeta = 2.0 / 3.0 * np.maximum(z, 0.0) ** 1.5 + np.where(after, sigf * (t - tau), 0.0)
    s_ratio = np.where(after, beta * np.sqrt(x0) / np.where(s2f > 0, sigf, 1.0),
                       np.sqrt(x0 / np.maximum(z, 1.0)))                # omega(0)/sigma(t)
    grow = np.sqrt(s_ratio) * (np.cos(zeta0 + np.pi / 4) * np.exp(zeta)
                               + 0.5 * np.sin(zeta0 + np.pi / 4) * np.exp(-zeta))
    crossed = (pk < P) & (t > tk)
    g = np.where(crossed, grow, osc)
    g[:, rigid] = 1.0
    return g


def quasi_static_mode(p_final):
    r"""The :math:`\tau\to\infty` limit: the first mode past threshold, the smallest k >= 2 with
    :math:`p_k = k^2-1 < P_f` (2 for every :math:`P_f>3`; 0 if the ring never buckles).

    Reason: mode k crosses at :math:`t_k=\tau p_k/P_f` and then needs a time
    :math:`\propto(\tau/A_kP_f)^{1/3}` to grow by a fixed factor, while the gap
    :math:`t_{k+1}-t_k=\tau(2k+1)/P_f` grows like :math:`\tau`: the first mode
    to cross is visible before the next one has started.
    """
    P = float(p_final)
    return 2 if P > 3.0 else 0
