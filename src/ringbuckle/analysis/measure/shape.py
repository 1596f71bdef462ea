"""Measurements on the shape of a ring, one snapshot (N,) or a history (T, N): pure functions on arrays.

Conventions: ``x`` and ``y`` have shape ``(N,)`` (one shape) or ``(T, N)`` (a
history); node ``i`` sits at arc length ``s_i = 2*pi*i/N`` (periodic, no
duplicated end point).  Integrals over ``s`` use the periodic trapezoid rule
``(2*pi/N) * sum(...)``, exact for trigonometric polynomials of degree < N.
The undeformed ring is ``x = sin s``, ``y = -cos s`` (counter-clockwise).
The enclosed area is :func:`ringbuckle.model.energy.polygon_area` (one shoelace).
"""

from __future__ import annotations

import numpy as np

__all__ = ["displacements", "alpha_num", "length", "length_error", "radial_deviation", "mode_spectrum",
           "lobe_count", "visible_time", "mean_radius", "VISIBLE_THRESHOLD"]

#: Default visibility threshold: max |radial deviation| = 2 % of the radius.
VISIBLE_THRESHOLD = 0.02


def _xy(x, y):
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.shape != y.shape or x.ndim not in (1, 2):
        raise ValueError(f"x and y must have equal shape (N,) or (T, N), got {x.shape}, {y.shape}")
    if x.shape[-1] < 3:
        raise ValueError("need at least 3 nodes")
    return x, y


def _ds(x):
    return 2.0 * np.pi / x.shape[-1]


def displacements(x, y, s):
    r"""Normal and tangential displacements, inverting `eqn:WNA_ShapeX`--`eqn:WNA_ShapeY`.

    .. math:: u = 1 - (x\sin s - y\cos s),\qquad v = x\cos s + y\sin s,

    ``u`` is along the inward normal ``n0 = (-sin s, cos s)`` of the circle.
    """
    x, y = _xy(x, y)
    s = np.asarray(s, dtype=float)
    return 1.0 - (x * np.sin(s) - y * np.cos(s)), x * np.cos(s) + y * np.sin(s)


def alpha_num(x, y, s, n):
    r"""Amplitude of mode ``n`` of ``u(s)``, `eqn:AlphaNum`.

    .. math::
        \alpha_{\rm num} = \frac1\pi\Big[\Big(\int_0^{2\pi}u\sin ns\,ds\Big)^2
        + \Big(\int_0^{2\pi}u\cos ns\,ds\Big)^2\Big]^{1/2},

    integrals by the periodic trapezoid rule.  Returns a float for one shape,
    an array of length ``T`` for a history.
    """
    u, _ = displacements(x, y, s)
    s = np.asarray(s, dtype=float)
    ds = _ds(u)
    a = ds * np.sum(u * np.sin(n * s), axis=-1)
    b = ds * np.sum(u * np.cos(n * s), axis=-1)
    return np.hypot(a, b) / np.pi


def length(x, y):
    r"""Polygon length `eq:elltj`: the sum of the ``N`` chords, closing one included."""
    x, y = _xy(x, y)
    return np.sum(np.hypot(np.roll(x, -1, axis=-1) - x, np.roll(y, -1, axis=-1) - y), axis=-1)


def length_error(x, y):
    r"""Relative length error :math:`|\ell - 2\pi|/2\pi` (Fig. ``fig:Constraint_ElasticRing``)."""
    return np.abs(length(x, y) - 2.0 * np.pi) / (2.0 * np.pi)


def radial_deviation(x, y):
    r"""Radial deviation from the mean radius about the centroid.

    .. math:: d_i = |\bm r_i - \bar{\bm r}| - \frac1N\sum_j |\bm r_j - \bar{\bm r}|,
              \qquad \bar{\bm r} = \frac1N\sum_j \bm r_j .

    Insensitive to rigid translation and to uniform shrinking; for small
    deformations :math:`d \approx -u` minus its mean and its ``n = 1`` part.
    """
    x, y = _xy(x, y)
    xc = x - x.mean(axis=-1, keepdims=True)
    yc = y - y.mean(axis=-1, keepdims=True)
    r = np.hypot(xc, yc)
    return r - r.mean(axis=-1, keepdims=True)


def mode_spectrum(x, y):
    r"""Amplitudes :math:`|\hat d_n|` of the radial deviation, ``n = 0 .. N//2``.

    :math:`|\hat d_n| = \frac{2}{N}|\sum_i d_i e^{-\mathrm{i} n s_i}|` (the
    amplitude of :math:`\cos(ns-\varphi)` in :math:`d`); same normalisation
    as `eqn:AlphaNum` for ``d = -u``.
    """
    d = radial_deviation(x, y)
    return 2.0 / d.shape[-1] * np.abs(np.fft.rfft(d, axis=-1))


def lobe_count(x, y, s=None, n_max=None):
    r"""Number of lobes: the dominant azimuthal mode ``n >= 2`` of the shape.

    Definition (used in the README): with :math:`d(s)` the radial deviation
    about the centroid (:func:`radial_deviation`), the lobe count is

    .. math:: n_{\rm lobes} = \arg\max_{2\le n\le n_{\max}} |\hat d_n|,

    with ``n_max = N // 4`` by default (content near the grid scale is
    ignored: a low-pass that makes the count robust to node-scale noise).
    Modes 0 and 1 (uniform shrinking, translation) are excluded.  Robust to
    white noise because noise spreads over all modes while a lobe pattern
    concentrates in one.

    Parameters
    ----------
    x, y : array_like, shape (N,) or (T, N)
    s : ignored (accepted for a uniform signature; nodes are uniform in s)
    n_max : int, optional

    Returns
    -------
    int or int ndarray of shape (T,)
    """
    spec = mode_spectrum(x, y)
    N = np.asarray(x).shape[-1]
    n_max = N // 4 if n_max is None else int(n_max)
    n_max = min(n_max, spec.shape[-1] - 1)
    if n_max < 2:
        raise ValueError("n_max must be >= 2 (and N >= 8 for the default)")
    k = np.argmax(spec[..., 2 : n_max + 1], axis=-1) + 2
    return int(k) if np.ndim(k) == 0 else k.astype(int)


def visible_time(t, x, y, s=None, threshold=VISIBLE_THRESHOLD, n_max=None):
    r"""Time at which the instability is first visible, and the lobe count there.

    Definition (used in the README): the instability is *visible* once
    :math:`D(t) = \max_s |d(s,t)|` (max radial deviation about the centroid,
    :func:`radial_deviation`, in units of the radius ``a``) first reaches
    ``threshold`` (default 0.02, i.e. 2 % of the radius).  The returned time
    is linearly interpolated between the two samples that bracket the first
    crossing; the lobe count (:func:`lobe_count`) is read on the first sample
    at or after it.  If ``D`` already exceeds the threshold at ``t[0]`` the
    time is ``t[0]``; if it never does, returns ``(nan, 0)``.

    Returns
    -------
    t_visible : float
    n_lobes : int
    """
    t = np.asarray(t, dtype=float)
    x, y = _xy(x, y)
    if x.ndim != 2 or x.shape[0] != t.size:
        raise ValueError("x, y must have shape (T, N) with T = len(t)")
    D = np.max(np.abs(radial_deviation(x, y)), axis=-1)
    above = np.nonzero(D >= threshold)[0]
    if above.size == 0:
        return float("nan"), 0
    j = int(above[0])
    if j == 0:
        tv = float(t[0])
    else:
        tv = float(t[j - 1] + (threshold - D[j - 1]) * (t[j] - t[j - 1]) / (D[j] - D[j - 1]))
    return tv, lobe_count(x[j], y[j], n_max=n_max)


def mean_radius(x, y):
    r"""Mean distance of the nodes from their centroid, :math:`\frac1N\sum_i|\bm r_i - \bar{\bm r}|`.

    To second order this is :math:`1 - \langle u\rangle + \langle v^2\rangle/2`: the
    oscillatory ``u_1`` drops out, so it measures the uniform ``u_2`` of `eq:U2`.
    """
    x, y = _xy(x, y)
    xc = x - x.mean(axis=-1, keepdims=True)
    yc = y - y.mean(axis=-1, keepdims=True)
    return np.hypot(xc, yc).mean(axis=-1)
