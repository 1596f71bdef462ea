r"""Long-time behaviour of the two time schemes: oscillation, damping, energy, the WNA orbit.

Measurements (pure functions on a run's arrays) shared by
``benchmarks/long_time.py``, the tests and the ``long_time`` pipeline study
(table ``results/long_time.csv``, claims, Fig. 11):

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


def tabulate_long_time(runs, config):
    r"""long_time.csv (one row per orbit peak) and long_time_series.csv (α(t), E(t) − E(0), theory).

    Per run: the peaks of :math:`\alpha_{\rm num}` (`eqn:AlphaNum`, :func:`orbit`), the time
    between peaks (the first is :math:`2t_1`: the orbit starts at its minimum, at rest), the
    amplitude equation's :math:`\alpha_{\max}` and :math:`T = \tilde T/\sigma` (`eq:ampEq`), and
    the energy drift :math:`E(t_k) - E(0)` at each peak (a fixed phase of the orbit, so the
    bounded exchange within an orbit does not enter), with E from :mod:`ringbuckle.model.energy`.
    """
    c = config["long_time"]
    rows, series = [], []
    for run in runs:
        r = run.result
        n, P, dp, scheme = _case(run)
        amax, T = orbit_theory(n, P, c["alpha0"])
        alpha = diagnostics.alpha_num(r.x, r.y, r.s, n)
        tp, ap = orbit(r.t, alpha, T)
        energy = r.energy if r.energy is not None else np.full(r.t.shape, np.nan)
        e_peak = np.interp(tp, r.t, energy) - energy[0] if tp.size else np.array([])
        base = {**run.base(), "scheme": scheme, "n": n, "delta_pressure": dp, "pressure": P,
                "nodes": int(run.spec["nodes"]), "dt": float(run.spec["dt"]),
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
                                    "delta_pressure": dp, "nodes": base["nodes"], "t": tt,
                                    "alpha": alpha[::step],
                                    "alpha_theory": wna.amplitude(tt, n, P, c["alpha0"]),
                                    "energy_change": energy[::step] - energy[0]}))
    df = pd.DataFrame(rows)
    df["peak_rel_err"] = df["alpha_peak"] / df["alpha_max_theory"] - 1
    df["period_rel_err"] = df["period"] / df["period_theory"] - 1
    return {"long_time": df, "long_time_series": pd.concat(series, ignore_index=True)}


TABLE_BUILDERS = {"tabulate_long_time": tabulate_long_time}

#: tolerances of the long-time claims, with where they come from
TOL = {
    # §III.C: the amplitude equation "captures quantitatively the evolution of the n = 2 mode but only
    # qualitatively ... n = 3"; read as 10 % (as claims.TOL['amplitude_n2']) for n = 2, and for n = 3
    # as "the right peak within a factor 1.5"
    "peak": {2: 0.10, 3: 0.5},
    "period": {2: 0.10, 3: 0.5},
    # App. A: BDF2 "will be dissipative"; the trapezoidal rule conserves the box scheme's energy up to
    # bounded O(dt^2) terms: at the same orbit phase its drift must be below 1 % of BDF2's
    "energy_ratio": 0.01,
}


#: where the tolerances come from (a row's note adds its own reason where it has one)
WHY = ("conventions stated once: 10 % where the paper says 'quantitatively' (n = 2), 50 % where it says "
       "'qualitatively' (n = 3), 5 % for BDF2's fidelity (a visible difference in Fig. 11), energy "
       "drifts by their sign or against each other; see the note for the row's own reason")


def _claim(claim, source, expected, measured, tolerance, holds, note=""):
    from .claims import claim_row

    return claim_row(claim, source, expected, measured, tolerance, holds, WHY, note)


def claims_long_time(tables, config):
    """Claims of the long-time study: energy drift of each scheme, orbit vs eq:ampEq, BDF2's fidelity."""
    c = config["long_time"]
    df = tables["long_time"]
    df = df[df["nodes"] == c["nodes"]]
    src_a = "App. A: BDF2 'will be dissipative ... cannot be expected to be accurate at very late time'"
    rows = []
    # secular drift: E at the last peak minus E at the first (same orbit phase; E(t_1) - E(0), the
    # bounded excursion of E within an orbit - largest at the peak, back to ~0 at the minimum - is in the note)
    g = df.dropna(subset=["energy_change"]).sort_values("orbit").groupby("run")
    per = pd.DataFrame({"first": g["energy_change"].first(), "last": g["energy_change"].last(),
                        "peaks": g["orbit"].max(), "scheme": g["scheme"].first(), "n": g["n"].first(),
                        "delta_pressure": g["delta_pressure"].first()})
    per = per[per["peaks"] >= 2]
    per["drift"] = per["last"] - per["first"]
    key = ["n", "delta_pressure"]
    pair = per[per["scheme"] == "bdf2"].merge(per[per["scheme"] == "nondissipative"], on=key,
                                              suffixes=("_b", "_nd"))
    cases = "; ".join(f"n={int(r.n)} dP={r.delta_pressure:g}: {r.drift_b:.2e} over {int(r.peaks_b) - 1} orbits"
                      for r in pair.itertuples())
    rows.append(_claim("BDF2 loses energy on the WNA orbit: E(t_K) - E(t_1) < 0 between its first and last peaks",
                       src_a, "< 0", cases, 0.0, len(pair) > 0 and bool((pair["drift_b"] < 0).all()),
                       "E = K + B + P A (model.energy) at the alpha peaks (same orbit phase)"))
    ratio = (pair["drift_nd"].abs() / pair["drift_b"].abs()).max() if len(pair) else np.nan
    cases = "; ".join(f"n={int(r.n)} dP={r.delta_pressure:g}: {r.drift_nd:.2e} (in-orbit excursion at the "
                      f"peak {r.first_nd:.1e}, BDF2's {r.first_b:.1e})" for r in pair.itertuples())
    rows.append(_claim("the nondissipative scheme has no secular energy drift: |dE| < 1 % of BDF2's, same runs",
                       src_a + " 'might be overcome by a symplectic integrator'", "< 0.01 x |dE_bdf2|",
                       f"max ratio {ratio:.2e} ({cases})", TOL["energy_ratio"],
                       bool(np.isfinite(ratio) and ratio < TOL["energy_ratio"]),
                       "why 1 %: the trapezoidal rule conserves the box scheme's energy exactly for linear "
                       "oscillations; what remains is bounded O(dt^2) nonlinear exchange and Newton's tolerance"))
    for (n, dp), g in df[df["scheme"] == "nondissipative"].groupby(["n", "delta_pressure"]):
        g = g.dropna(subset=["alpha_peak"])
        if g.empty:
            continue
        tol_p, tol_t = TOL["peak"][min(int(n), 3)], TOL["period"][min(int(n), 3)]
        pe = g["peak_rel_err"].abs().max()
        rows.append(_claim(f"n={n}, dP={dp:g}: orbit peak alpha = alpha_max of the amplitude equation, every orbit",
                           "eq:ampEq, §III.C ('captures quantitatively' n = 2, 'qualitatively' n = 3)",
                           f"{g['alpha_max_theory'].iloc[0]:.4g}",
                           f"{g['alpha_peak'].min():.4g}-{g['alpha_peak'].max():.4g} ({len(g)} peaks)",
                           tol_p, pe <= tol_p,
                           f"nondissipative scheme, N={c['nodes']}, dt={c['dt']}; status {g['status'].iloc[0]}; "
                           "why: the WNA error grows with alpha_max (O(alpha^2) terms dropped)"))
        te = g["period_rel_err"].abs().max()
        rows.append(_claim(f"n={n}, dP={dp:g}: orbit period = T~/sigma of the amplitude equation",
                           "eq:ampEq, eqn:tmuDefn", f"{g['period_theory'].iloc[0]:.4g}",
                           f"{g['period'].min():.4g}-{g['period'].max():.4g}", tol_t, te <= tol_t,
                           "first period = 2 x time of the first peak (the orbit starts at rest at its minimum)"))
    for (n, dp), g in df.groupby(["n", "delta_pressure"]):
        gb = g[g["scheme"] == "bdf2"].set_index("orbit")["alpha_peak"]
        gn = g[g["scheme"] == "nondissipative"].set_index("orbit")["alpha_peak"]
        common = gb.index.intersection(gn.index)
        common = common[common > 0]
        if len(common) == 0:
            continue
        rel = (gb[common] / gn[common] - 1).abs()
        bad = rel > c["peak_tolerance"]
        stays = int(common[bad.values.argmax()] - 1) if bad.any() else int(common.max())
        status = ", ".join(sorted(set(g["status"])))
        # extrapolation: the deviation grows linearly with the orbit number (BDF2 loses a fixed
        # fraction per orbit); orbits until it reaches the tolerance at that rate
        rate = float(np.polyfit(np.asarray(common, float), rel.values, 1)[0]) if len(common) >= 2 else np.nan
        extra = (f"; at the fitted {rate:.1e} per orbit, 5 % after ~{c['peak_tolerance'] / rate:.2g} orbits"
                 if np.isfinite(rate) and rate > 0 else "")
        rows.append(_claim(f"n={n}, dP={dp:g}: orbits over which BDF2's peak stays within "
                           f"{100 * c['peak_tolerance']:g} % of the nondissipative scheme's",
                           src_a, f"all {int(common.max())} orbits run", f"{stays} (max dev {rel.max():.2e})",
                           c["peak_tolerance"], stays == int(common.max()),
                           f"N={c['nodes']}, dt={c['dt']}: BDF2's loss per step is ~(omega dt)^4/4 "
                           f"(bdf2_damping), tiny on this slow orbit{extra}; run status {status}"))
    for (n, dp), g in df.groupby(["n", "delta_pressure"]):
        runs_ = g.drop_duplicates("run")
        ok = bool((runs_["status"] == "completed").all())
        P = float(runs_["pressure"].iloc[0])
        lower = [k for k in range(2, int(n)) if linear.sigma2(k, P) > 0]
        why = ""
        if lower:
            sig = math.sqrt(float(linear.sigma2(lower[0], P)))
            why = (f"; mode {lower[0]} is unstable too at P={P:g} (sigma={sig:.3g}): seeded by round-off "
                   f"(~1e-16) it reaches O(0.1) after ~ln(1e15)/sigma = {math.log(1e15) / sig:.3g}")
        ends = ", ".join(f"{r.scheme}: {r.status} at t={r.t_last:.4g}" for r in runs_.itertuples())
        rows.append(_claim(f"n={n}, dP={dp:g}: the full dynamics stays on the WNA orbit for {c['orbits']:g} periods",
                           "eq:ampEq (a periodic orbit between alpha(0) and alpha_max, Fig. 5)",
                           f"completed, {c['orbits']:g} x T = {runs_['period_theory'].iloc[0] * c['orbits']:.4g}",
                           ends, 0.0, ok, "self-contact ends a run" + why))
    rows += _claims_n_independence(tables["long_time"], c)
    return rows


def _claims_n_independence(df, c):
    """The check case at ``check_nodes``: the same conclusions as at ``nodes``."""
    case = c["cases"][c["check_case"]]
    g = df[(df["n"] == case["n"]) & np.isclose(df["delta_pressure"], case["delta_pressure"])]
    g = g[g["scheme"] == "nondissipative"].dropna(subset=["alpha_peak"])
    lo, hi = g[g["nodes"] == c["nodes"]], g[g["nodes"] == c["check_nodes"]]
    if lo.empty or hi.empty:
        return []
    dpk = abs(hi["alpha_peak"].mean() / lo["alpha_peak"].mean() - 1)
    dT = abs(hi["period"].mean() / lo["period"].mean() - 1)
    tol = 0.02   # why: far below the 7 % / 2 % differences from eq:ampEq, so the comparison is N-independent
    return [_claim(f"n={case['n']}, dP={case['delta_pressure']:g}: orbit peak and period at N={c['check_nodes']} "
                   f"as at N={c['nodes']}", "Appendix A (discretisation error O(ds^2))", f"< {tol:g}",
                   f"peak {dpk:.2e}, period {dT:.2e}", tol, max(dpk, dT) < tol,
                   f"peak {lo['alpha_peak'].mean():.4g} -> {hi['alpha_peak'].mean():.4g}, period "
                   f"{lo['period'].mean():.4g} -> {hi['period'].mean():.4g}; why 2 %: well below the "
                   "orbit's differences from eq:ampEq, so those do not depend on N")]


CLAIM_BUILDERS = (claims_long_time,)
