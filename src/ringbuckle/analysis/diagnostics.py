"""Measurements on a ring history (pure functions on arrays).

Conventions: ``x`` and ``y`` have shape ``(N,)`` (one shape) or ``(T, N)`` (a
history); node ``i`` sits at arc length ``s_i = 2*pi*i/N`` (periodic, no
duplicated end point).  Integrals over ``s`` use the periodic trapezoid rule
``(2*pi/N) * sum(...)``, exact for trigonometric polynomials of degree < N.
The undeformed ring is ``x = sin s``, ``y = -cos s`` (counter-clockwise).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "displacements",
    "alpha_num",
    "area",
    "length",
    "length_error",
    "radial_deviation",
    "mode_spectrum",
    "lobe_count",
    "visible_time",
    "growth_rate_fit",
    "energy",
    "mean_radius",
    "crest_count",
    "periodic_peaks",
    "mode_growth_rate",
    "FitError",
    "VISIBLE_THRESHOLD",
]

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


def area(x, y):
    r"""Enclosed area by the shoelace formula.

    .. math:: A = \tfrac12\sum_i (x_i y_{i+1} - x_{i+1} y_i),

    indices periodic; positive for the counter-clockwise ring ``x = sin s``,
    ``y = -cos s``.  For the circle's inscribed N-gon, ``N/2 sin(2 pi/N)``.
    """
    x, y = _xy(x, y)
    return 0.5 * np.sum(x * np.roll(y, -1, axis=-1) - np.roll(x, -1, axis=-1) * y, axis=-1)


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


class FitError(ValueError):
    """A least-squares fit that did not converge (``least_squares``' ``success`` is False)."""


def mean_radius(x, y):
    r"""Mean distance of the nodes from their centroid, :math:`\frac1N\sum_i|\bm r_i - \bar{\bm r}|`.

    To second order this is :math:`1 - \langle u\rangle + \langle v^2\rangle/2`: the
    oscillatory ``u_1`` drops out, so it measures the uniform ``u_2`` of `eq:U2`.
    """
    x, y = _xy(x, y)
    xc = x - x.mean(axis=-1, keepdims=True)
    yc = y - y.mean(axis=-1, keepdims=True)
    return np.hypot(xc, yc).mean(axis=-1)


def periodic_peaks(values, prominence):
    """Indices (0 .. N-1) of the local maxima of a periodic signal with at least this prominence.

    ``prominence`` is absolute; the signal is tiled three times so that maxima
    next to the seam are found with their true prominence
    (:func:`scipy.signal.find_peaks` on the middle copy).
    """
    from scipy.signal import find_peaks

    v = np.asarray(values, dtype=float)
    m = v.size
    peaks, _ = find_peaks(np.concatenate([v, v, v]), prominence=prominence)
    return peaks[(peaks >= m) & (peaks < 2 * m)] - m


def crest_count(x, y, prominence=0.1):
    r"""Number of crests (outward bumps) of one shape: the lobes a reader counts in a drawing.

    Local maxima of the distance from the centroid along the (periodic) ring
    whose prominence is at least ``prominence`` times the range of that
    distance.  Unlike :func:`lobe_count` (the dominant Fourier mode, right
    for small deformations) it counts folded, strongly nonlinear shapes as
    they look.
    """
    x, y = _xy(x, y)
    r = np.hypot(x - x.mean(), y - y.mean())
    if np.ptp(r) == 0:
        return 0
    return int(periodic_peaks(r, prominence * np.ptp(r)).size)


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


def energy(t, x, y, kappa, s, pressure):
    r"""Kinetic, bending and pressure energies of a ring history.

    .. math::
        E = \underbrace{\tfrac12\int|\dot{\bm r}|^2 ds}_{\rm kinetic}
          + \underbrace{\tfrac12\int\kappa^2 ds}_{\rm bending}
          + \underbrace{P\,A}_{\rm pressure}.

    The pressure term has a **plus** sign: the follower load :math:`P\bm n`
    (inward normal) has power :math:`\int P\bm n\cdot\dot{\bm r}\,ds =
    -P\,\dot A`, so :math:`E` is conserved by the continuous problem
    (`eq:GOE`; :math:`\lambda` does no work on an inextensible ring).  A check:
    for the linear mode :math:`\alpha\propto\cosh\sigma t` with `eq:Sigma`,
    :math:`E - E_0 \propto \dot\alpha^2 - \sigma^2\alpha^2 = \text{const}`.
    Velocities by second-order finite differences in time
    (``numpy.gradient``, ``edge_order=2``; non-uniform ``t`` allowed);
    integrals by the periodic trapezoid rule with ``ds = 2 pi / N``
    (inextensible ring), area by the shoelace formula.

    Parameters
    ----------
    t : array_like, shape (T,), T >= 3
    x, y, kappa : array_like, shape (T, N)
    s : ignored (nodes are uniform in s)
    pressure : float

    Returns
    -------
    dict of ndarray (T,)
        ``kinetic``, ``bending``, ``pressure``, ``total``.
    """
    t = np.asarray(t, dtype=float)
    x, y = _xy(x, y)
    kappa = np.asarray(kappa, dtype=float)
    if x.ndim != 2 or x.shape[0] != t.size or t.size < 3 or kappa.shape != x.shape:
        raise ValueError("need x, y, kappa of shape (T, N) with T = len(t) >= 3")
    ds = _ds(x)
    vx = np.gradient(x, t, axis=0, edge_order=2)
    vy = np.gradient(y, t, axis=0, edge_order=2)
    kinetic = 0.5 * ds * np.sum(vx**2 + vy**2, axis=-1)
    bending = 0.5 * ds * np.sum(kappa**2, axis=-1)
    work = float(pressure) * area(x, y)
    return {"kinetic": kinetic, "bending": bending, "pressure": work, "total": kinetic + bending + work}
