r"""Mode selection under a ramped pressure, predicted seed by seed from the linear theory.

The growth factors of each mode under the ramp :math:`P(t) = P_f\min(t/\tau,1)`
(exact Airy form or WKB) are :mod:`ringbuckle.theory.ramp`; this module applies
them to the noise amplitudes of the solver's own initial state
(:mod:`ringbuckle.analysis.predict`) and reads the lobe count and first-visible
time by the simulations' definitions (:func:`ringbuckle.analysis.measure.visible_time`).
It gives the selected mode against :math:`\tau\sigma_{\max}(P_f)`, its two
limits (sudden: the prediction of :mod:`~ringbuckle.analysis.predict`;
quasi-static: the first mode past threshold) and the crossover.
"""

from __future__ import annotations

import math

import numpy as np

from ..theory import linear
from ..theory.ramp import _check, quasi_static_mode, ramp_growth, wkb_growth  # noqa: F401
from . import measure
from . import predict as noise_predict

__all__ = ["ramp_times", "predict_ramp", "predicted_ramp_modes", "median_mode", "sudden_limit",
           "quasi_static_mode", "crossover", "sudden_load_time_seconds", "TAU_SIGMA_GRID"]

#: tau * sigma_max(P_f) grid of the report: 13 values, 1e-2 .. 1e2.
TAU_SIGMA_GRID = np.logspace(-2, 2, 13)
#: Number of bisection steps of :func:`crossover` on log(tau) (a factor 2^-12 of the bracket).
CROSSOVER_BISECTIONS = 12



def ramp_times(p_final, tau):
    r"""Frame times for a ramp: the sudden load's pipeline frames
    (:func:`ringbuckle.analysis.predict.snapshot_times`), extended with the same
    spacing by ``tau`` (the growth phase starts up to tau later). ``tau = 0``
    gives the pipeline frames exactly."""
    P, tau = _check(p_final, tau)
    t = noise_predict.snapshot_times(P)
    if tau == 0:
        return t
    dt = t[1] - t[0]
    extra = t[-1] + dt * np.arange(1, int(math.ceil(tau / dt)) + 1)
    return np.concatenate([t, extra])


def _growth_fn(p_final, tau, method, nmodes):
    k = np.arange(nmodes)
    if method == "exact":
        return lambda tt: ramp_growth(k, tt, p_final, tau)
    if method == "wkb":
        return lambda tt: wkb_growth(k, tt, p_final, tau)
    raise ValueError(f"method must be 'exact' or 'wkb', got {method!r}")


def predicted_ramp_modes(p_final, tau, nodes, eps, seeds, threshold=measure.VISIBLE_THRESHOLD,
                         method="exact", times=None, coeffs=None):
    r"""Selected mode and first-visible time of many seeds under the ramp.

    Same initial noise amplitudes as :func:`ringbuckle.analysis.predict.initial_modes`
    and the same visibility definition (:func:`ringbuckle.analysis.measure.visible_time`
    through :func:`ringbuckle.analysis.predict.first_visible`).
    ``coeffs`` (S, N//2+1) may be passed to reuse the initial modes.

    Returns
    -------
    dict as :func:`ringbuckle.analysis.predict.predicted_distribution`.
    """
    P, tau = _check(p_final, tau)
    seeds = list(seeds)
    if coeffs is None:
        coeffs = np.array([noise_predict.initial_modes(P, nodes, eps, int(s)) for s in seeds])
    t = ramp_times(P, tau) if times is None else np.asarray(times, float)
    n, tv = noise_predict.first_visible(coeffs, _growth_fn(P, tau, method, coeffs.shape[1]), t,
                                        threshold=threshold, nodes=nodes)
    return noise_predict.summarize(np.asarray(seeds), n, tv, P)


def predict_ramp(p_final, tau, nodes, eps, seed, threshold=measure.VISIBLE_THRESHOLD,
                 method="exact", times=None):
    r"""Selected mode and first-visible time of one seed under the ramp :math:`P_f\min(t/\tau,1)`.

    Parameters
    ----------
    p_final, tau : float
        Final pressure and ramp time (``tau = 0``: sudden load).
    nodes, eps, seed
        The noisy circle of ``ringbuckle simulate --init noise`` (`eq:Init_Conditions`).
    threshold : float
        Visibility threshold on max|d| (0.02, as the pipeline).
    method : ``"exact"`` (Airy) or ``"wkb"``
    times : array_like, optional
        Frame times (default :func:`ramp_times`).

    Returns
    -------
    n : int (0 if never visible), t_visible : float (NaN if never visible)
    """
    r = predicted_ramp_modes(p_final, tau, nodes, eps, [seed], threshold=threshold, method=method,
                             times=times)
    return int(r["n"][0]), float(r["t_visible"][0])


def sudden_limit(p_final, nodes, eps, seed, threshold=measure.VISIBLE_THRESHOLD):
    r"""The :math:`\tau\to0` limit: the sudden-load prediction of :mod:`ringbuckle.analysis.predict`."""
    return noise_predict.predict(p_final, nodes, eps, seed, threshold=threshold)


def median_mode(p_final, tau, nodes=256, eps=5e-3, seeds=range(16), method="exact", coeffs=None):
    """Median over seeds of the predicted mode under the ramp (NaN seeds, never visible, count as 0)."""
    r = predicted_ramp_modes(p_final, tau, nodes, eps, seeds, method=method, coeffs=coeffs)
    return float(np.median(r["n"]))


def crossover(p_final, nodes=256, eps=5e-3, seeds=range(16), grid=None, method="exact", which="first"):
    r"""The :math:`\tau\,\sigma_{\max}(P_f)` at which the median predicted mode has fallen by one.

    The median over ``seeds`` of the mode under the sudden load, :math:`m_0`, is
    compared along ``grid`` (values of :math:`\tau\sigma_{\max}`; default 41 points
    log-spaced over 1e-2 .. 1e2). The median is a step function of tau that is
    *not* monotonic (measured: it rises above :math:`m_0` near
    :math:`\tau\sigma_{\max}\approx2`, where the crossing phases favour a higher
    mode), hence two definitions:

    ``which="first"``
        the first grid value with median :math:`\le m_0-1`;
    ``which="last"``
        the first grid value from which the median stays :math:`\le m_0-1` to the
        end of the grid (the robust "slow enough" time).

    That grid value and the one before bracket the crossover, refined by
    bisection on :math:`\log\tau` (``CROSSOVER_BISECTIONS`` steps). Returns
    NaN if the median never falls on the grid.
    """
    P, _ = _check(p_final, 0.0)
    if which not in ("first", "last"):
        raise ValueError(f"which must be 'first' or 'last', got {which!r}")
    sig = float(linear.most_unstable_mode(P)[1])
    if sig <= 0:
        raise ValueError(f"the ring is stable at P = {P} (P <= 3)")
    seeds = list(seeds)
    coeffs = np.array([noise_predict.initial_modes(P, nodes, eps, int(s)) for s in seeds])
    grid = np.logspace(-2, 2, 41) if grid is None else np.asarray(grid, float)

    def fallen(x):
        return median_mode(P, x / sig, nodes, eps, seeds, method=method, coeffs=coeffs) <= m0 - 1

    m0 = median_mode(P, 0.0, nodes, eps, seeds, coeffs=coeffs)
    down = np.array([fallen(x) for x in grid])
    if which == "first":
        idx = np.nonzero(down)[0]
        if idx.size == 0:
            return float("nan")
        i = int(idx[0])
    else:
        if not down[-1]:
            return float("nan")
        up = np.nonzero(~down)[0]
        i = int(up[-1]) + 1 if up.size else 0
    if i == 0:
        return float(grid[0])
    lo, hi = math.log(grid[i - 1]), math.log(grid[i])
    for _ in range(CROSSOVER_BISECTIONS):
        mid = 0.5 * (lo + hi)
        if fallen(math.exp(mid)):
            hi = mid
        else:
            lo = mid
    return float(math.exp(hi))


def sudden_load_time_seconds(pressure, t_star, crossover_value=None, **kwargs):
    r"""Physical loading time below which the sudden-load mode is expected.

    :math:`t_{\rm load} = x_c\,t_*/\sigma_{\max}(P)` with :math:`x_c` the
    :func:`crossover` value of :math:`\tau\sigma_{\max}` (computed with
    ``kwargs`` unless given) and :math:`t_*` the time unit of
    :func:`ringbuckle.units.ring_parameters` (0.31 s for the paper's ring).
    """
    P = float(pressure)
    t_star = float(t_star)
    if not math.isfinite(t_star) or t_star <= 0:
        raise ValueError(f"t_star must be finite and > 0, got {t_star!r}")
    sig = float(linear.most_unstable_mode(P)[1])
    if sig <= 0:
        raise ValueError(f"the ring is stable at P = {P} (P <= 3)")
    x = crossover(P, **kwargs) if crossover_value is None else float(crossover_value)
    return x / sig * t_star
