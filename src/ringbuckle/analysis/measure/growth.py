"""Growth rates: the cosh fit of an amplitude released from rest, and the growth of one mode in a noise run."""

from __future__ import annotations

import numpy as np

from ...model.energy import polygon_area, regular_polygon_area
from .shape import mode_spectrum, radial_deviation

__all__ = ["FitError", "growth_rate_fit", "mode_growth_rate", "fastest_mode_growth", "area_growth_rate", "AREA_ALPHA_MAX"]


class FitError(ValueError):
    """A least-squares fit that did not converge (``least_squares``' ``success`` is False)."""


def mode_growth_rate(t, x, y, n, hi):
    r"""Growth rate of mode ``n`` of the radial deviation (:func:`mode_spectrum`) in a noise run.

    In the linear regime every Fourier coefficient of a ring released from rest
    grows as :math:`\hat d_n(0)\cosh\sigma_n t` (same phase), so
    :math:`|\hat d_n(t)|` is fitted by :func:`growth_rate_fit` from the release up
    to the first sample whose amplitude exceeds ``hi`` (the end of the linear
    regime).  ``nan`` if fewer than 3 samples or the fit fails.
    """
    t = np.asarray(t, dtype=float)
    amp = mode_spectrum(x, y)[:, int(n)]
    above = np.nonzero(amp > hi)[0]
    end = int(above[0]) if above.size else amp.size
    try:
        return growth_rate_fit(t[:end], amp[:end])
    except ValueError:
        return float("nan")


def growth_rate_fit(t, alpha, window=None, offset=False, full=False):
    r"""Fit :math:`\alpha(t) = A\cosh(\sigma t)\,(+C)` over a window; return :math:`\sigma`.

    A ring released from rest grows as :math:`\alpha_0\cosh\sigma t`, not as a
    bare exponential (`eq:ampEq2` with :math:`\tilde\mu\to0`); fitting
    :math:`e^{\sigma t}` to early times underestimates :math:`\sigma`.  The
    fit minimises the *relative* residual :math:`\text{model}/\alpha - 1`
    (every decade of growth weighs the same), starting from a log-linear guess.

    Parameters
    ----------
    t, alpha : array_like, shape (T,)
        Times (the release from rest is ``t = 0``) and amplitudes (> 0).
    window : (t_min, t_max), optional
        Fit only samples with ``t_min <= t <= t_max`` (default: all).
    offset : bool
        Also fit a constant ``C`` (e.g. a noise floor).
    full : bool
        Return a dict ``{"sigma", "A", "C", "rms_rel"}`` instead of ``sigma``.

    Raises
    ------
    ValueError
        Too few positive samples; :class:`FitError` (a ``ValueError``) if
        ``least_squares`` reports no convergence (callers that tabulate turn
        either into ``nan``).
    """
    t = np.asarray(t, dtype=float)
    a = np.asarray(alpha, dtype=float)
    if t.shape != a.shape or t.ndim != 1:
        raise ValueError("t and alpha must be 1-D arrays of equal length")
    sel = np.ones(t.shape, bool) if window is None else (t >= window[0]) & (t <= window[1])
    t, a = t[sel], a[sel]
    if t.size < (4 if offset else 3) or np.any(a <= 0):
        raise ValueError("need >= 3 (4 with offset) positive samples in the window")
    slope = np.polyfit(t, np.log(a), 1)[0]
    s0 = max(abs(slope), 1e-3 / max(np.ptp(t), 1e-12))
    A0 = a[0] / np.cosh(s0 * t[0])

    def model(p):
        return p[1] * np.cosh(p[0] * t) + (p[2] if offset else 0.0)

    p0 = [s0, A0] + ([0.0] if offset else [])
    from scipy.optimize import least_squares  # here: 0.3 s to import, for the few callers that fit

    res = least_squares(lambda p: model(p) / a - 1.0, p0, x_scale="jac", xtol=1e-14, ftol=1e-14)
    if not res.success:
        # a fit stopped by its evaluation budget (or a bad model) is no measurement
        raise FitError(f"cosh fit did not converge: {res.message}")
    sigma = abs(float(res.x[0]))
    if not full:
        return sigma
    return {"sigma": sigma, "A": float(res.x[1]), "C": float(res.x[2]) if offset else 0.0,
            "rms_rel": float(np.sqrt(np.mean(res.fun**2)))}


def fastest_mode_growth(t, x, y, n, hi):
    r"""Growth rate of mode ``n`` (the fastest, n* of `eq:Sigma`) in a noise run, whichever mode wins.

    The cosh fit (:func:`growth_rate_fit`) of
    :math:`|\hat d_n(t)|` from the release up to the first frame at which the whole radial
    deviation :math:`\max_s|d|` exceeds ``hi`` (the end of the linear regime for every mode,
    not only for mode n: the winner's growth ends it for all; a mode's own amplitude would
    let a losing mode be fitted into the winner's nonlinear phase, 2-4 % low at n* >= 10),
    or twice its initial value if the noise alone starts above ``hi`` (coarse grids). This
    measures `eqn:sigmaDim`'s :math:`\sigma_{\max}` in every run, also where the
    observed mode is not n*. ``nan`` if n < 2, fewer than 3 frames or the fit fails.
    """
    if n < 2:
        return float("nan")
    t = np.asarray(t, dtype=float)
    spec = mode_spectrum(x, y)
    D = np.abs(radial_deviation(x, y)).max(axis=-1)
    over = np.nonzero(D > max(hi, 2.0 * D[0]))[0]
    end = int(over[0]) if over.size else t.size
    try:
        return growth_rate_fit(t[:end], spec[:end, n])
    except ValueError:
        return float("nan")


#: growth_rates.csv's area fit: samples with alpha <= this (Fig. 8b's "early times" on the small-seed
#: runs): the O(alpha^2) corrections to dA/A ~ alpha^2 and to alpha ~ cosh(sigma t) are then
#: <= 2.5e-5 relative, 40 times below the growth rate's N = 256 grid error (1e-3)
AREA_ALPHA_MAX = 0.005


def area_growth_rate(t, x, y, alpha, nodes, alpha_max=AREA_ALPHA_MAX):
    r"""Rate of :math:`\Delta A/A(0)` (Fig. 8b): twice the cosh rate of :math:`(\Delta A/A(0))^{1/2}`.

    :math:`\Delta A/A(0) = (n^2-1)\alpha^2/2` (`eqn:DeltaAPredMSA`) with
    :math:`\alpha=\alpha_0\cosh\sigma t` grows as :math:`\exp(2\sigma t)`; its square root
    is fitted by :func:`growth_rate_fit` on the samples
    with ``alpha <= alpha_max``. Returns ``(rate, samples)``, rate ``nan`` if the fit fails.
    """
    dA = 1.0 - polygon_area(x, y) / regular_polygon_area(nodes)
    keep = (np.asarray(alpha) <= alpha_max) & (dA > 0)
    k = int(keep.sum())
    try:
        return 2.0 * growth_rate_fit(np.asarray(t)[keep], np.sqrt(dA[keep])), k
    except ValueError:
        return float("nan"), k
