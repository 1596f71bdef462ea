r"""Long-time behaviour of the two time schemes: oscillation, damping, energy, the WNA orbit.

The ``long_time`` pipeline study (table ``results/long_time.csv``, Fig. 11; its
claims are :mod:`ringbuckle.analysis.claims.long_time`) and the predictions its
measurements are held against. The measurements themselves (signed amplitude,
zero-crossing frequency, half-cycle peaks, damping, energy drift, orbit peaks)
are :mod:`ringbuckle.analysis.measure.oscillation`'s; here:

* :func:`bdf2_damping`: the relative amplitude change per period predicted for BDF2
  applied twice (`eq:vxdef` then `eq:z`) to :math:`\ddot x = -\omega^2x`, from the
  scheme's characteristic roots (:func:`bdf2_roots`), and the two schemes' frequency ratios;
* :func:`orbit_theory`: the periodic orbit of the amplitude equation `eq:ampEq` (peak
  :math:`\alpha_{\max} = \alpha_0\sqrt{(1-\tilde\mu)/\tilde\mu}`, period
  :math:`T = \tilde T/\sigma`, :func:`ringbuckle.theory.wna.period_rescaled`);
* :func:`tabulate_long_time`: the tables.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..theory import linear, wna
from . import measure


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

    Per run: the peaks of :math:`\alpha_{\rm num}` (`eqn:AlphaNum`, :func:`~ringbuckle.analysis.measure.orbit`), the time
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
        alpha = measure.alpha_num(r.x, r.y, r.s, n)
        tp, ap = measure.orbit(r.t, alpha, T)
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
                                    "mode2_amplitude": measure.mode_spectrum(r.x[::step], r.y[::step])[:, 2],
                                    "alpha_theory": wna.amplitude(tt, n, P, c["alpha0"]),
                                    "energy_change": energy[::step] - energy[0]}))
    df = pd.DataFrame(rows)
    df["peak_rel_err"] = df["alpha_peak"] / df["alpha_max_theory"] - 1
    df["period_rel_err"] = df["period"] / df["period_theory"] - 1
    return {"long_time": df, "long_time_series": pd.concat(series, ignore_index=True)}


TABLE_BUILDERS = {"tabulate_long_time": tabulate_long_time}
