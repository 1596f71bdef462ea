r"""Long-time behaviour of the two time schemes: oscillation, damping, energy, the WNA orbit.

Measurements (pure functions on a run's arrays) shared by
``benchmarks/long_time.py``, the tests and the ``long_time`` pipeline study
(table ``results/long_time.csv``, Fig. 11; its claims are
:mod:`ringbuckle.analysis.claims.long_time`):

* :func:`signed_amplitude`: the signed projection of u on sin ns (the sine half of
  `eqn:AlphaNum`), which oscillates as :math:`\alpha_0\cos\omega t` in free vibration;
* :func:`crossings`, :func:`frequency`: angular frequency from the zero crossings
  (a least-squares line through the crossing times), to compare with Hoppe's
  :math:`\omega_n = n(n^2-1)/\sqrt{n^2+1}` (`eq:Sigma` at P = 0, :func:`hoppe`);
* :func:`amplitude_change`: relative change of the peak amplitude per period (a
  log-linear fit of the parabola-refined peaks of :math:`|a(t)|`);
* :func:`bdf2_damping`: the same quantity predicted for BDF2 applied twice
  (`eq:vxdef` then `eq:z`) to :math:`\ddot x = -\omega^2x`, from the scheme's
  characteristic roots;
* :func:`energy_drift`: the secular change of E (per-period means, first vs last);
* :func:`orbit`: peaks of :math:`\alpha_{\rm num}(t)` and the times between them, for
  the periodic orbit of the amplitude equation `eq:ampEq` (peak
  :math:`\alpha_{\max} = \alpha_0\sqrt{(1-\tilde\mu)/\tilde\mu}`, period
  :math:`T = \tilde T/\sigma`, :func:`ringbuckle.theory.wna.period_rescaled`).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..theory import linear, wna
from . import diagnostics


def hoppe(n) -> float:
    r"""Hoppe's frequency of mode n of a free ring, :math:`n(n^2-1)/\sqrt{n^2+1}` (`eq:Sigma`, P = 0)."""
    return n * (n * n - 1.0) / math.sqrt(n * n + 1.0)


def signed_amplitude(x, y, s, n):
    r""":math:`a(t) = \frac1\pi\int_0^{2\pi}u\sin ns\,ds` (periodic trapezoid), shape (T,)."""
    u, _ = diagnostics.displacements(x, y, s)
    ds = 2.0 * np.pi / u.shape[-1]
    return ds * np.sum(u * np.sin(n * np.asarray(s)), axis=-1) / np.pi


def crossings(t, a):
    """Times where ``a`` changes sign, by linear interpolation between samples."""
    t = np.asarray(t, dtype=float)
    a = np.asarray(a, dtype=float)
    k = np.nonzero(np.signbit(a[1:]) != np.signbit(a[:-1]))[0]
    return t[k] - a[k] * (t[k + 1] - t[k]) / (a[k + 1] - a[k])


def frequency(t, a):
    r"""Angular frequency from the zero crossings: :math:`t_k = t_0 + k\pi/\omega` fitted.

    Linear interpolation of a crossing has an O(δt²) error that alternates little
    from crossing to crossing; the fit over many crossings averages it.
    """
    tc = crossings(t, a)
    if tc.size < 3:
        raise ValueError("need at least 3 zero crossings to measure a frequency")
    half = np.polyfit(np.arange(tc.size), tc, 1)[0]
    return math.pi / half


def _refined_peaks(t, a, idx):
    """Parabola through the three samples around each index: (time, value) of the extremum."""
    idx = idx[(idx > 0) & (idx < len(a) - 1)]
    y0, y1, y2 = a[idx - 1], a[idx], a[idx + 1]
    den = y0 - 2 * y1 + y2
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.where(den != 0, 0.5 * (y0 - y2) / den, 0.0)
    h = t[idx + 1] - t[idx]
    return t[idx] + d * h, y1 - 0.25 * (y0 - y2) * d


def half_cycle_peaks(t, a):
    """Refined extrema of |a| between consecutive zero crossings: (times, |a| values)."""
    t = np.asarray(t, dtype=float)
    a = np.asarray(a, dtype=float)
    k = np.nonzero(np.signbit(a[1:]) != np.signbit(a[:-1]))[0]
    bounds = np.concatenate([[0], k + 1, [a.size]])
    idx = np.array([lo + int(np.argmax(np.abs(a[lo:hi]))) for lo, hi in zip(bounds[:-1], bounds[1:])
                    if hi - lo >= 3])
    tp, ap = _refined_peaks(t, np.abs(a), idx)
    return tp, ap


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


def bdf2_roots(omega_dt):
    r"""Roots ζ of BDF2 applied twice to :math:`\ddot x = -\omega^2 x`.

    With :math:`\rho(\zeta) = (3\zeta^2 - 4\zeta + 1)/2`, :math:`v = \rho(E)x/(\Delta t E^2)`
    and :math:`a = \rho(E)v/(\Delta t E^2)` (`eq:vxdef`, `eq:z`), so
    :math:`[\rho(\zeta)/\zeta^2]^2 = -(\omega\Delta t)^2`, i.e.
    :math:`(3 \mp 2i\omega\Delta t)\zeta^2 - 4\zeta + 1 = 0`: the BDF2 roots of
    :math:`y' = \pm i\omega y`. Returns the principal root of the + branch (the one near
    :math:`e^{i\omega\Delta t}`).
    """
    z = 1j * float(omega_dt)
    roots = np.roots([3.0 - 2.0 * z, -4.0, 1.0])
    return roots[np.argmin(np.abs(roots - np.exp(z)))]


def bdf2_damping(omega, dt):
    r"""Predicted relative amplitude change per period of BDF2: :math:`|\zeta|^{2\pi/(\omega\Delta t)} - 1`."""
    zeta = bdf2_roots(omega * dt)
    return math.expm1(2 * math.pi / (omega * dt) * math.log(abs(zeta)))


def bdf2_frequency_ratio(omega, dt):
    r"""Numerical over exact frequency of BDF2 for :math:`\ddot x=-\omega^2x`: :math:`\arg\zeta/(\omega\Delta t)`."""
    return float(np.angle(bdf2_roots(omega * dt)) / (omega * dt))


def trapezoidal_frequency_ratio(omega, dt):
    r"""Same for the trapezoidal rule: :math:`|\zeta| = 1`, :math:`\arg\zeta = 2\arctan(\omega\Delta t/2)`."""
    return 2 * math.atan(0.5 * omega * dt) / (omega * dt)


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
    parabola through its neighbours.
    """
    from scipy.signal import find_peaks

    t = np.asarray(t, dtype=float)
    alpha = np.asarray(alpha, dtype=float)
    dt = float(np.median(np.diff(t)))
    dist = max(1, int(0.5 * period_guess / dt))
    idx, _ = find_peaks(alpha, distance=dist)
    return _refined_peaks(t, alpha, idx)


def orbit_theory(n, pressure, alpha0):
    """(alpha_max, T) of the amplitude equation `eq:ampEq` from rest at alpha0."""
    sigma = math.sqrt(float(linear.sigma2(n, pressure)))
    mt = float(wna.mu_tilde(n, pressure, alpha0))
    return alpha0 * math.sqrt((1.0 - mt) / mt), float(wna.period_rescaled(mt)) / sigma


# ---------------------------------------------------------------------------
# the pipeline study: long_time.csv, long_time_series.csv, claims
# ---------------------------------------------------------------------------

#: at most this many frames per run in long_time_series.csv (what Fig. 11 draws)
SERIES_FRAMES = 600


def _case(run):
    spec = run.spec
    n, P = int(spec["mode"]), float(spec["pressure"])
    return n, P, round(P - (n * n - 1), 10), spec.get("scheme", "bdf2")


def _perturbation(spec):
    """(lowest mode, largest amplitude) of a run's explicit seeds (``perturb``), (0, 0.0) without one."""
    pairs = spec.get("perturb") or ()
    if not pairs:
        return 0, 0.0
    return min(int(m) for m, _ in pairs), max(float(a) for _, a in pairs)


def tabulate_long_time(runs, config):
    r"""long_time.csv (one row per orbit peak) and long_time_series.csv (α(t), E(t) − E(0), theory).

    Per run: the peaks of :math:`\alpha_{\rm num}` (`eqn:AlphaNum`, :func:`orbit`), the time
    between peaks (the first is :math:`2t_1`: the orbit starts at its minimum, at rest), the
    amplitude equation's :math:`\alpha_{\max}` and :math:`T = \tilde T/\sigma` (`eq:ampEq`), and
    the energy drift :math:`E(t_k) - E(0)` at each peak (a fixed phase of the orbit, so the
    bounded exchange within an orbit does not enter), with E from :mod:`ringbuckle.model.energy`;
    ``perturb_mode``, ``perturb_amplitude``: the run's explicit seed of another unstable mode
    (``long_time.perturb_amplitudes``; 0 without one). The series adds ``mode2_amplitude``,
    :math:`|\hat d_2(t)|` of the radial deviation, the mode that grows from its seed on the
    n = 3 orbit and ends it in self-contact.
    """
    c = config["long_time"]
    rows, series = [], []
    seen = set()
    for run in runs:
        # the groups long_time and long_time_seed share a run (the first seed amplitude): once
        if run.rid in seen:
            continue
        seen.add(run.rid)
        r = run.result
        n, P, dp, scheme = _case(run)
        m_seed, a_seed = _perturbation(run.spec)
        amax, T = orbit_theory(n, P, c["alpha0"])
        alpha = diagnostics.alpha_num(r.x, r.y, r.s, n)
        tp, ap = orbit(r.t, alpha, T)
        energy = r.energy if r.energy is not None else np.full(r.t.shape, np.nan)
        e_peak = np.interp(tp, r.t, energy) - energy[0] if tp.size else np.array([])
        base = {**run.base(), "scheme": scheme, "n": n, "delta_pressure": dp, "pressure": P,
                "nodes": int(run.spec["nodes"]), "dt": float(run.spec["dt"]),
                "perturb_mode": m_seed, "perturb_amplitude": a_seed,
                "alpha_max_theory": amax, "period_theory": T, "orbits_theory": float(r.t[-1] / T),
                "energy0": float(energy[0])}
        if tp.size == 0:
            rows.append({**base, "orbit": 0, "t_peak": np.nan, "alpha_peak": np.nan, "period": np.nan,
                         "energy_change": np.nan})
        periods = np.diff(np.concatenate([[-tp[0]], tp])) if tp.size else []
        for k in range(tp.size):
            rows.append({**base, "orbit": k + 1, "t_peak": tp[k], "alpha_peak": ap[k], "period": periods[k],
                         "energy_change": e_peak[k]})
        step = max(1, -(-r.t.size // SERIES_FRAMES))
        tt = r.t[::step]
        series.append(pd.DataFrame({"run": run.rid, "status": r.status, "scheme": scheme, "n": n,
                                    "delta_pressure": dp, "nodes": base["nodes"], "perturb_amplitude": a_seed,
                                    "t": tt, "alpha": alpha[::step],
                                    # mode 2's amplitude |d_2| of the radial deviation (the mode that grows
                                    # from its seed on the n = 3 orbit, where it is unstable too)
                                    "mode2_amplitude": diagnostics.mode_spectrum(r.x[::step], r.y[::step])[:, 2],
                                    "alpha_theory": wna.amplitude(tt, n, P, c["alpha0"]),
                                    "energy_change": energy[::step] - energy[0]}))
    df = pd.DataFrame(rows)
    df["peak_rel_err"] = df["alpha_peak"] / df["alpha_max_theory"] - 1
    df["period_rel_err"] = df["period"] / df["period_theory"] - 1
    return {"long_time": df, "long_time_series": pd.concat(series, ignore_index=True)}


TABLE_BUILDERS = {"tabulate_long_time": tabulate_long_time}
