r"""Oscillations: the signed mode amplitude, the one frequency estimator, peaks, damping, energy drift.

* :func:`signed_amplitude`: the signed projection of u on sin ns (the sine half of
  `eqn:AlphaNum`), which oscillates as :math:`\alpha_0\cos\omega t` in free vibration;
* :func:`crossings`, :func:`frequency`: angular frequency from the zero crossings
  (a least-squares line through the crossing times), to compare with Hoppe's
  :math:`\omega_n = n(n^2-1)/\sqrt{n^2+1}` (:func:`ringbuckle.theory.linear.frequency` at P = 0);
* :func:`amplitude_change`: relative change of the peak amplitude per period (a
  log-linear fit of the parabola-refined peaks of :math:`|a(t)|`);
* :func:`energy_drift`: the secular change of E (per-period means, first vs last);
* :func:`orbit`: peaks of :math:`\alpha_{\rm num}(t)` on the periodic orbit of `eq:ampEq`.
"""

from __future__ import annotations

import math

import numpy as np

from .peaks import parabolic_vertex
from .shape import displacements

__all__ = ["signed_amplitude", "crossings", "frequency", "refined_peaks", "half_cycle_peaks",
           "amplitude_change", "energy_drift", "orbit"]


def signed_amplitude(x, y, s, n):
    r""":math:`a(t) = \frac1\pi\int_0^{2\pi}u\sin ns\,ds` (periodic trapezoid), shape (T,)."""
    u, _ = displacements(x, y, s)
    ds = 2.0 * np.pi / u.shape[-1]
    return ds * np.sum(u * np.sin(n * np.asarray(s)), axis=-1) / np.pi


def _sign_changes(a):
    """Indices k with a[k], a[k + 1] of opposite sign (sign bit: -0.0 counts as negative)."""
    return np.nonzero(np.signbit(a[1:]) != np.signbit(a[:-1]))[0]


def crossings(t, a):
    """Times where ``a`` changes sign, by linear interpolation between samples."""
    t = np.asarray(t, dtype=float)
    a = np.asarray(a, dtype=float)
    k = _sign_changes(a)
    return t[k] - a[k] * (t[k + 1] - t[k]) / (a[k + 1] - a[k])


def frequency(t, a):
    r"""Angular frequency from the zero crossings: :math:`t_k = t_0 + k\pi/\omega` fitted.

    The one frequency estimator of the package (the verification table, the long-time
    study, the tests). Linear interpolation of a crossing has an O(δt²) error that
    alternates little from crossing to crossing; the least-squares line over all
    crossings averages it (the mean spacing would use only the first and the last).
    """
    tc = crossings(t, a)
    if tc.size < 3:
        raise ValueError("need at least 3 zero crossings to measure a frequency")
    half = np.polyfit(np.arange(tc.size), tc, 1)[0]
    return math.pi / half


def refined_peaks(t, a, idx):
    """(time, value) of the extremum of ``a`` near each sample index, by :func:`parabolic_vertex`.

    Indices at either end (no neighbour) are dropped; ``t`` may be non-uniform (the
    vertex is placed with the spacing after the peak sample).
    """
    idx = idx[(idx > 0) & (idx < len(a) - 1)]
    d, value = parabolic_vertex(a[idx - 1], a[idx], a[idx + 1])
    h = t[idx + 1] - t[idx]
    return t[idx] + d * h, value


def half_cycle_peaks(t, a):
    """Refined extrema of |a| between consecutive zero crossings: (times, |a| values)."""
    t = np.asarray(t, dtype=float)
    a = np.asarray(a, dtype=float)
    bounds = np.concatenate([[0], _sign_changes(a) + 1, [a.size]])
    idx = np.array([lo + int(np.argmax(np.abs(a[lo:hi]))) for lo, hi in zip(bounds[:-1], bounds[1:])
                    if hi - lo >= 3])
    return refined_peaks(t, np.abs(a), idx)


def amplitude_change(t, a, omega):
    r"""Relative change of the oscillation amplitude per period :math:`2\pi/\omega`.

    Fits :math:`\log|a|_{\rm peak} = c + \gamma t` over the half-cycle peaks
    (the first, at t = 0, is left out: it is the initial value, not a refined
    extremum) and returns :math:`e^{2\pi\gamma/\omega} - 1`.
    """
    tp, ap = half_cycle_peaks(t, a)
    keep = tp > 0.25 * (2 * math.pi / omega)
    gamma = np.polyfit(tp[keep], np.log(ap[keep]), 1)[0]
    return math.expm1(2 * math.pi * gamma / omega)


def energy_drift(t, e, period):
    """Secular change of ``e``: mean over the last period minus mean over the first."""
    t = np.asarray(t, dtype=float)
    e = np.asarray(e, dtype=float)
    first = e[t <= t[0] + period]
    last = e[t >= t[-1] - period]
    return float(np.mean(last) - np.mean(first))


def orbit(t, alpha, period_guess):
    r"""Peaks of :math:`\alpha_{\rm num}(t)` on the WNA orbit: (peak times, peak values).

    A peak is the largest sample in a window of half the expected period around it
    (so the small-scale wiggles of the higher modes do not count), refined by a
    parabola through its neighbours (:func:`refined_peaks`).
    """
    from scipy.signal import find_peaks

    t = np.asarray(t, dtype=float)
    alpha = np.asarray(alpha, dtype=float)
    dt = float(np.median(np.diff(t)))
    dist = max(1, int(0.5 * period_guess / dt))
    idx, _ = find_peaks(alpha, distance=dist)
    return refined_peaks(t, alpha, idx)
