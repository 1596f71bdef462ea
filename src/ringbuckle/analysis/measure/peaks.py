r"""Peaks: the one parabolic refinement, peaks of a periodic signal, and the one crest definition.

A **crest** of a ring is a local maximum, along the (periodic) ring, of a radial
profile taken with an explicit sign (:data:`OUTWARD` or :data:`INWARD`), whose
topographic prominence is at least a threshold. The two studies that count crests
use the two signs, and each call names its sign:

* :func:`crest_count` (the lobes a reader counts in a drawing, the crest merging of
  Fig. 3's P = 256 panel in the claims): ``OUTWARD``, the bumps away from the
  centroid, prominence relative to the range of the distance;
* :func:`crest_positions` (the coarsening study, :mod:`ringbuckle.analysis.coarsening`):
  ``INWARD``, the maxima of the inward displacement :math:`-d`, prominence relative
  to max|d|, positions refined by :func:`parabolic_vertex`.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["OUTWARD", "INWARD", "parabolic_vertex", "periodic_peaks", "crest_nodes", "crest_count",
           "crest_positions"]

#: the sign of a crest that bulges away from the centroid (a maximum of the radius)
OUTWARD = 1.0
#: the sign of a crest that points towards the centroid (a maximum of the inward displacement -d)
INWARD = -1.0

TWO_PI = 2.0 * math.pi


def parabolic_vertex(left, mid, right):
    r"""Vertex of the parabola through three equally spaced samples ``(-1, 0, 1)``.

    .. math:: \delta = \frac{(f_{-1} - f_{1})/2}{f_{-1} - 2f_0 + f_1},\qquad
              f(\delta) = f_0 - \tfrac14 (f_{-1} - f_1)\,\delta,

    ``delta = 0`` where the three are collinear. Returns ``(delta, f(delta))``
    (arrays broadcast); ``delta`` is in units of the spacing, from the middle sample.
    """
    left, mid, right = (np.asarray(v, dtype=float) for v in (left, mid, right))
    den = left - 2.0 * mid + right
    with np.errstate(divide="ignore", invalid="ignore"):
        shift = np.where(den != 0, 0.5 * (left - right) / den, 0.0)
    return shift, mid - 0.25 * (left - right) * shift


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


def crest_nodes(profile, sign, prominence):
    """Nodes of the crests of one radial profile (N,): the peaks of ``sign * profile`` of at least
    this (absolute) prominence (:func:`periodic_peaks`). ``sign``: :data:`OUTWARD` or :data:`INWARD`."""
    if sign not in (OUTWARD, INWARD):
        raise ValueError(f"sign must be OUTWARD (+1) or INWARD (-1), got {sign!r}")
    return periodic_peaks(sign * np.asarray(profile, dtype=float), prominence)


def crest_count(x, y, prominence=0.1, sign=OUTWARD):
    r"""Number of crests of one shape (default: outward bumps, the lobes a reader counts in a drawing).

    Crests (:func:`crest_nodes`) of the distance from the centroid whose
    prominence is at least ``prominence`` times the range of that distance.
    Unlike :func:`~ringbuckle.analysis.measure.lobe_count` (the dominant Fourier
    mode, right for small deformations) it counts folded, strongly nonlinear
    shapes as they look.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    r = np.hypot(x - x.mean(), y - y.mean())
    if np.ptp(r) == 0:
        return 0
    return int(crest_nodes(r, sign, prominence * np.ptp(r)).size)


def crest_positions(d, prominence, sign=INWARD):
    r"""Crest positions :math:`s\in[0, 2\pi)` of one radial deviation d (N,) (default: inward crests).

    Crests (:func:`crest_nodes`) of prominence >= ``prominence`` x max|d|, each
    position refined by the vertex of the parabola through the node and its two
    neighbours (:func:`parabolic_vertex`, clipped to half a node spacing).

    Returns
    -------
    ndarray, sorted, possibly empty
    """
    d = np.asarray(d, dtype=float)
    v = sign * d
    N = v.size
    amp = float(np.max(np.abs(v)))
    if amp == 0.0:
        return np.empty(0)
    i = crest_nodes(d, sign, prominence * amp)
    shift, _ = parabolic_vertex(v[(i - 1) % N], v[i], v[(i + 1) % N])
    return np.sort((TWO_PI / N * (i + np.clip(shift, -0.5, 0.5))) % TWO_PI)
