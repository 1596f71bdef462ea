r"""Linear prediction of mode selection from the noisy circle, seed by seed.

The pipeline's mode-selection runs (Fig. ``fig:Results``) start the nonlinear
solver from the noisy circle `eq:Init_Conditions` with the consistent start
(:func:`ringbuckle.model.initial.initial_state`: low-pass to :math:`|k|\le\min(N/4,32)`,
then projection onto the discrete constraints), at rest, and read the lobe
count and the first-visible time with :func:`ringbuckle.analysis.measure.visible_time`.
This module makes the same measurement on the *linear* evolution of the same
initial shape, without the nonlinear solver:

1. :func:`initial_modes`: the complex Fourier coefficients
   :math:`\hat d_k(0) = \frac2N\sum_i d_i e^{-\mathrm i k s_i}` of the radial
   deviation of the solver's own initial state (the normalisation of
   :func:`ringbuckle.analysis.measure.mode_spectrum`);
2. :func:`evolve`: every mode :math:`k\ge2` released from rest evolves as
   :math:`\hat d_k(t)=\hat d_k(0)\cosh\sigma_k t` if :math:`\sigma_k^2>0` and
   :math:`\hat d_k(0)\cos\omega_k t` otherwise (`eq:Sigma`,
   :func:`ringbuckle.theory.linear.sigma2`); modes 0 and 1 (uniform shrinking,
   translation) are dropped;
3. :func:`predict`: the shapes :math:`\bm r_i = (1+d_i)(\sin s_i, -\cos s_i)`
   rebuilt from :math:`d(s,t)` are handed to
   :func:`ringbuckle.analysis.measure.visible_time` itself. Because :math:`d` has no
   mode 0 or 1, the centroid of these nodes is the origin and their mean radius
   is 1, so the radial deviation measured on them is :math:`d` to rounding:
   the prediction is read with exactly the simulations' definitions.

The linear prediction ignores the nonlinear saturation that sets in as
:math:`D=\max|d|` approaches the threshold (0.02, four times the noise
amplitude 5e-3) and the slight difference between the linearised radial
deviation and :math:`-u`. The growth factors are a parameter of
:func:`first_visible`: `eq:Sigma`'s (:func:`ringbuckle.theory.linear.growth_from_rest`)
or the grid's own, :math:`\sigma_h(k, P; N)` of the box scheme
(:func:`ringbuckle.model.dispersion.growth_from_rest_grid`), which differs from
`eq:Sigma` by :math:`O((k\Delta s)^2)` (2.3 % for k = 14 at P = 256, N = 256).
"""

from __future__ import annotations

import math

import numpy as np

from ..model.initial import lowpass_shape, noise_shape, project_shape
from ..theory import linear
from . import measure

__all__ = [
    "SIGMA_T_END",
    "SNAPSHOTS",
    "DT",
    "snapshot_times",
    "initial_modes",
    "evolve_coeffs",
    "evolve",
    "shapes_from_deviation",
    "predict",
    "predict_from_modes",
    "first_visible",
    "predicted_distribution",
    "summarize",
]

#: The pipeline's mode-selection run length, in linear growth times 1/sigma_max
#: (``mode_selection.sigma_t_end`` of workflow/config/paper.yaml).
SIGMA_T_END = 12.0
#: Frames saved per run (``mode_selection.snapshots``).
SNAPSHOTS = 200
#: Time step of the runs (``resolution.dt``); the frames sit on multiples of it.
DT = 1e-3
#: Frames evaluated at once by :func:`first_visible` (memory S x CHUNK x N doubles).
CHUNK = 128
#: Frames synthesised per seed and pass inside a chunk, from where the bound sum_k |d_k(t)| first
#: reaches the threshold (the crossing follows within a few windows in the pipeline's runs)
WINDOW = 16


def _check_int(name, value, minimum):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _check_pressure(pressure):
    P = float(pressure)
    if not math.isfinite(P) or P < 0:
        raise ValueError(f"pressure must be finite and >= 0, got {pressure!r}")
    return P


def snapshot_times(pressure, *, sigma_t_end=SIGMA_T_END, snapshots=SNAPSHOTS, dt=DT):
    r"""The times of the frames a pipeline noise run saves (self-contact ignored).

    :func:`ringbuckle.pipeline.plan.noise_spec` sets
    :math:`t_{\rm end}` = ``linear.growth_time(sigma_t_end, sigma_max(P))`` and
    ``save_every = max(1, steps // snapshots)`` with ``steps = round(t_end/dt)``;
    the frames are :func:`ringbuckle.analysis.measure.frame_times`. (A run stopped by self-contact has a prefix of these
    frames; the instability is visible well before contact.)
    """
    P = _check_pressure(pressure)
    sig = linear.sigma_max(P)
    if sig <= 0:
        raise ValueError(f"the ring is stable at P = {P} (P <= 3): nothing to predict")
    t_end = linear.growth_time(sigma_t_end, sig)
    steps = max(1, int(round(t_end / dt)))
    return measure.frame_times(t_end, dt, max(1, steps // int(snapshots)))


def initial_modes(pressure, nodes, eps, seed, noise_nodes=None):
    r"""Complex Fourier coefficients of the radial deviation of the solver's initial state.

    The shape is the one :func:`ringbuckle.model.initial.initial_state` builds for
    ``init="noise", start="consistent"`` (`eq:Init_Conditions`, low-pass,
    projection; the positions do not depend on the pressure, which only sets
    the t = 0 force, so that step is skipped), with the noise drawn on
    ``noise_nodes`` nodes and resampled to ``nodes`` if given (the run parameter
    of the same name). Normalisation as
    :func:`ringbuckle.analysis.measure.mode_spectrum`:

    .. math:: \hat d_k = \frac2N\sum_{i} d_i\,e^{-\mathrm i k s_i},\quad k = 0..N/2,

    so that :math:`|\hat d_k|` is the amplitude of :math:`\cos(ks-\varphi)` in d.

    Returns
    -------
    complex ndarray, shape (N//2 + 1,)
    """
    _check_pressure(pressure)
    nodes = _check_int("nodes", nodes, 8)
    seed = _check_int("seed", seed, 0)
    eps = float(eps)
    if not math.isfinite(eps) or eps < 0:
        raise ValueError(f"eps must be finite and >= 0, got {eps!r}")
    if noise_nodes is not None:
        noise_nodes = _check_int("noise_nodes", noise_nodes, 8)
    s = 2.0 * np.pi * np.arange(nodes) / nodes
    x, y, _, _ = project_shape(*lowpass_shape(*noise_shape(s, eps, seed, noise_nodes)))
    d = measure.radial_deviation(x, y)
    return 2.0 / nodes * np.fft.rfft(d)


def evolve_coeffs(coeffs, t, pressure):
    r"""Linear evolution of the coefficients :math:`\hat d_k`, modes 0 and 1 set to zero.

    Returns
    -------
    complex ndarray, shape (T, N//2 + 1)
    """
    coeffs = np.asarray(coeffs, dtype=complex)
    k = np.arange(coeffs.size)
    out = coeffs[None, :] * linear.growth_from_rest(k, t, pressure)
    out[:, :2] = 0.0
    return out


def _synthesis(coeffs_t, nodes):
    # rfft(d) = (N/2) * dhat for every k (the 2/N is a plain scale), so irfft inverts exactly
    return np.fft.irfft(0.5 * nodes * coeffs_t, n=nodes, axis=-1)


def evolve(coeffs, t, pressure, nodes=None):
    r"""Radial deviation d(s, t) on the N nodes under the linear evolution (vectorised over t).

    Parameters
    ----------
    coeffs : complex array_like, shape (N//2 + 1,)
        :func:`initial_modes`.
    t : array_like, shape (T,)
    pressure : float
    nodes : int, optional
        N (default ``2 * (len(coeffs) - 1)``, i.e. N even).

    Returns
    -------
    ndarray, shape (T, N)
    """
    coeffs = np.asarray(coeffs, dtype=complex)
    nodes = 2 * (coeffs.size - 1) if nodes is None else int(nodes)
    if nodes // 2 + 1 != coeffs.size:
        raise ValueError(f"{coeffs.size} coefficients do not fit N = {nodes} nodes")
    return _synthesis(evolve_coeffs(coeffs, t, pressure), nodes)


def shapes_from_deviation(d):
    r"""Nodes :math:`(1+d_i)(\sin s_i, -\cos s_i)` of a radial deviation d of shape (..., N)."""
    d = np.asarray(d, dtype=float)
    n = d.shape[-1]
    s = 2.0 * np.pi * np.arange(n) / n
    r = 1.0 + d
    return r * np.sin(s), -r * np.cos(s)


def predict_from_modes(coeffs_t, t, threshold=measure.VISIBLE_THRESHOLD, nodes=None):
    r"""(n, t_visible) of an evolved coefficient history, read by :func:`measure.visible_time`.

    ``coeffs_t`` has shape (T, N//2 + 1), as returned by :func:`evolve_coeffs`
    (or by the ramp evolutions of :mod:`ringbuckle.analysis.ramp`).
    """
    coeffs_t = np.asarray(coeffs_t)
    nodes = 2 * (coeffs_t.shape[-1] - 1) if nodes is None else int(nodes)
    x, y = shapes_from_deviation(_synthesis(coeffs_t, nodes))
    t_vis, n = measure.visible_time(np.asarray(t, float), x, y, threshold=threshold)
    return int(n), float(t_vis)


def _first_crossing(D, threshold):
    """Index of the first column of D (S, T) at or above threshold, -1 where none."""
    above = D >= threshold
    j = np.argmax(above, axis=-1)
    return np.where(above[np.arange(D.shape[0]), j], j, -1)


def _visible_batch(sub, d, j_lin, threshold, nodes):
    r""":func:`measure.visible_time` of many seeds at once, on the frames it needs.

    ``sub`` (S, W) the frame times of each seed, ``d`` (S, W, N) its linear deviations on
    them, ``j_lin`` the first frame of each seed with max|d| at the threshold (to 1e-12).
    ``visible_time`` reads the radial deviation of the rebuilt shapes, equal to d up to
    rounding (~1e-17 against the 2e-14 margin), so its first crossing is at ``j_lin`` or
    later: the shapes are rebuilt on frames j_lin - 1, j_lin only, with the same elementwise
    and last-axis operations as ``visible_time`` (bit for bit), and a seed whose shape frame
    j_lin is still below the threshold goes back to the per-seed call. Returns
    (n, t_visible, done) arrays.
    """
    S = d.shape[0]
    rows = np.arange(S)
    jm = np.maximum(j_lin - 1, 0)
    x, y = shapes_from_deviation(d[rows[:, None], np.stack([jm, j_lin], axis=1)])      # (S, 2, N)
    D = np.max(np.abs(measure.radial_deviation(x.reshape(-1, nodes), y.reshape(-1, nodes))),
               axis=-1).reshape(S, 2)
    n_out = np.zeros(S, dtype=int)
    t_out = np.full(S, np.nan)
    ok = D[:, 1] >= threshold
    first = ok & (j_lin == 0)
    inner = ok & (j_lin > 0) & (D[:, 0] < threshold)
    t_out[first] = sub[first, 0]
    j, r = j_lin[inner], rows[inner]
    t_out[inner] = sub[r, j - 1] + (threshold - D[inner, 0]) * (sub[r, j] - sub[r, j - 1]) / (D[inner, 1] - D[inner, 0])
    take = first | inner
    if take.any():
        n_out[take] = measure.lobe_count(x[take, 1], y[take, 1])
    for i in np.nonzero(~take)[0]:          # rare: rounding put the crossing elsewhere
        xs, ys = shapes_from_deviation(d[i])
        tv, n = measure.visible_time(sub[i], xs, ys, threshold=threshold)
        if np.isfinite(tv):
            n_out[i], t_out[i], take[i] = n, tv, True
    return n_out, t_out, take


def first_visible(coeffs, growth, times, threshold=measure.VISIBLE_THRESHOLD, nodes=None,
                  chunk=CHUNK):
    r"""(n, t_visible) of many seeds whose modes evolve as ``coeffs * growth(t)``.

    The frames are processed in chunks of ``chunk`` and a seed is dropped once
    its deviation is visible, so a long time grid (slow ramps) costs only up
    to the visible time and growth factors past it are never formed. The
    numbers are those of :func:`ringbuckle.analysis.measure.visible_time` on the
    whole grid (the interpolation needs only the frames before and at the first crossing).

    Vectorised over seeds: within a chunk, a seed whose bound
    :math:`\max|d| \le \sum_k|\hat d_k(t)|` stays below the threshold is not synthesised,
    and the seeds that become visible are read at once (:func:`_visible_batch`).
    Every number is the one the per-seed evaluation gives, bit for bit (each synthesised
    frame and each shape's radial deviation is the same row operation).

    Parameters
    ----------
    coeffs : complex array_like, shape (S, N//2 + 1)
        Initial coefficients of S seeds (:func:`initial_modes`).
    growth : callable
        ``growth(t)`` -> real (T, N//2 + 1) factors, shared by every seed
        (:func:`mode_growth` or :func:`ringbuckle.analysis.ramp.ramp_growth`).
    times : array_like, shape (T,)

    Returns
    -------
    n : int ndarray (S,), 0 where never visible on ``times``
    t_visible : float ndarray (S,), NaN where never visible
    """
    c = np.atleast_2d(np.asarray(coeffs, dtype=complex)).copy()
    c[:, :2] = 0.0
    t = np.asarray(times, dtype=float)
    nodes = 2 * (c.shape[1] - 1) if nodes is None else int(nodes)
    S = c.shape[0]
    n_out = np.zeros(S, dtype=int)
    t_out = np.full(S, np.nan)
    active = np.arange(S)
    start = 0
    cabs = np.abs(c)
    # the synthesis halves the k = 0 and Nyquist terms' weight (irfft of N/2 c_k): the bound
    # sum_k |c_k| |g_k| over-counts them, which only loosens it
    margin = threshold * (1 - 1e-12)
    while start < t.size and active.size:
        lo = max(start - 1, 0)
        sub = t[lo:start + chunk]
        T_c = sub.size
        with np.errstate(over="ignore", invalid="ignore"):
            g = np.asarray(growth(sub), dtype=float)
            bound = cabs[active] @ np.abs(g).T                                      # (S_active, T_c)
            reach = ~(bound < margin)                                             # nan/inf count as reaching
            seeds = np.nonzero(reach.any(axis=-1))[0]                             # positions in active
            # a seed's frames before its bound first reaches the threshold cannot be visible: its
            # window of WINDOW frames starts one frame earlier (the interpolation's lower frame)
            w0 = np.maximum(np.argmax(reach[seeds], axis=-1) - 1, 0)
            done = np.zeros(active.size, bool)
            while seeds.size:
                idx = w0[:, None] + np.arange(WINDOW)[None, :]                    # (S_w, W)
                inside = idx < T_c
                idx = np.minimum(idx, T_c - 1)
                d = _synthesis(c[active[seeds], None, :] * g[idx], nodes)         # (S_w, W, N)
                Dl = np.where(inside, np.max(np.abs(d), axis=-1), -np.inf)
                hit = np.nonzero(Dl.max(axis=-1) >= margin)[0]
                ok = np.zeros(seeds.size, bool)
                if hit.size:
                    j_lin = _first_crossing(Dl[hit], margin)
                    nb, tb, got = _visible_batch(sub[idx[hit]], d[hit], j_lin, threshold, nodes)
                    pos = active[seeds[hit]]
                    n_out[pos[got]], t_out[pos[got]] = nb[got], tb[got]
                    done[seeds[hit[got]]] = True
                    ok[hit[got]] = True
                # the others move on, the next window starting at this one's last frame
                w0 = w0 + WINDOW - 1
                keep = ~ok & (w0 < T_c - 1)
                seeds, w0 = seeds[keep], w0[keep]
        active = active[~done]
        start += chunk
    return n_out, t_out


def predict(pressure, nodes, eps, seed, times=None, threshold=measure.VISIBLE_THRESHOLD):
    r"""Predicted lobe count and first-visible time of one seed (linear theory).

    Parameters
    ----------
    pressure, nodes, eps, seed
        As for ``ringbuckle simulate --init noise`` (consistent start).
    times : array_like, optional
        Frame times; default :func:`snapshot_times` (the pipeline's frames), so that
        the lobe count is read on the same frame the simulation would use.
    threshold : float
        Visibility threshold on max|d| (default 0.02, as the pipeline).

    Returns
    -------
    n_predicted : int
        0 if the threshold is never reached on ``times``.
    t_predicted : float
        NaN if never reached.
    """
    r = predicted_distribution(pressure, nodes, eps, [seed], times=times, threshold=threshold)
    return int(r["n"][0]), float(r["t_visible"][0])


def predicted_distribution(pressure, nodes, eps, seeds, times=None,
                           threshold=measure.VISIBLE_THRESHOLD):
    r"""P(n | P): the predicted lobe counts over many noise seeds.

    Returns
    -------
    dict
        ``seeds``, ``n`` (int array), ``t_visible`` (float array), ``modes``
        (sorted distinct n), ``probability`` (their frequencies), ``n_star``
        (:func:`ringbuckle.theory.linear.most_unstable_mode`) and ``fraction_n_star``.
    """
    P = _check_pressure(pressure)
    seeds = [_check_int("seed", s, 0) for s in seeds]
    if not seeds:
        raise ValueError("seeds must not be empty")
    t = snapshot_times(P) if times is None else np.asarray(times, dtype=float)
    # per seed: the projection of initial.project_shape (a few Gauss-Newton steps)
    c = np.array([initial_modes(P, nodes, eps, s) for s in seeds])
    k = np.arange(c.shape[1])
    n, tv = first_visible(c, lambda tt: linear.growth_from_rest(k, tt, P), t, threshold=threshold, nodes=nodes)
    return summarize(np.asarray(seeds), n, tv, P)


def summarize(seeds, n, t_visible, pressure):
    """The dict of :func:`predicted_distribution` from per-seed results."""
    modes, counts = np.unique(n, return_counts=True)
    n_star = int(linear.most_unstable_mode(float(pressure))[0])
    return {"seeds": np.asarray(seeds), "n": n, "t_visible": t_visible, "modes": modes,
            "probability": counts / n.size, "n_star": n_star,
            "fraction_n_star": float(np.mean(n == n_star))}
