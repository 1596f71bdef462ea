"""Free vibration over 100 periods with both time schemes; frequency convergence; the tension's oscillation.

1. Free vibration at P = 0 of modes 2 and 3 (N = 128, alpha0 = 0.01, ``--init mode``), 100 Hoppe
   periods at dt = 5e-3, schemes ``bdf2`` and ``nondissipative``: frequency from the zero crossings
   of the signed mode amplitude vs Hoppe n(n^2-1)/sqrt(n^2+1), relative amplitude change per period
   (log-linear fit of the peaks) vs BDF2's characteristic roots
   (:func:`ringbuckle.analysis.long_time.bdf2_damping`), and the energy: secular drift of
   E - E_circle (mean over the last period minus mean over the first), max |E(t) - E(0)|, the run's
   status and the time at which |E - E(0)| first exceeds 1e-6.
2. Frequency error vs dt (mode 2, N = 128, 10 periods, dt = 0.04 ... 0.005, reference dt = 0.00125):
   log-log slope for both schemes, and the trapezoidal error against -(omega dt)^2/12.
3. lambda at node 0 over a few steps (mode 3, P = 8.7, t ~ 2): the (-1)^n multiplier oscillation of the
   trapezoidal rule (RMS of the fourth time difference / 16 over the nodes), raw and averaged over
   adjacent levels; figure ``results/benchmarks/long_time_lambda.png``.

Writes ``results/benchmarks/long_time.csv``. Usage: ``python benchmarks/long_time.py`` (about 2 minutes).
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

from ringbuckle.analysis import long_time as lt
from ringbuckle.analysis import measure
from ringbuckle.integrate.run import RunParams, simulate
from ringbuckle.integrate.trapezoidal import lam_midpoint
from ringbuckle.model.energy import circle_energy
from ringbuckle.theory import linear

OUT = Path(__file__).resolve().parent.parent / "results" / "benchmarks"
SCHEMES = ("bdf2", "nondissipative")
NODES, ALPHA0, DT, PERIODS = 128, 0.01, 5e-3, 100


def run(n, scheme, dt, periods, nodes=NODES, pressure=0.0):
    period = 2 * math.pi / float(linear.frequency(n, 0.0))
    p = RunParams(pressure=pressure, nodes=nodes, dt=dt, t_end=periods * period, init="mode", mode=n,
                  alpha0=ALPHA0, scheme=scheme)
    t0 = time.perf_counter()
    r = simulate(p, progress=False)
    return r, time.perf_counter() - t0


def alternating(lam):
    """RMS over the nodes of the (-1)^n part of a level sequence: fourth difference / 16."""
    d4 = lam[4:] - 4 * lam[3:-1] + 6 * lam[2:-2] - 4 * lam[1:-3] + lam[:-4]
    return np.sqrt(np.mean((d4 / 16) ** 2, axis=1))


def free_vibration(rows):
    print(f"1. free vibration, P = 0, N = {NODES}, alpha0 = {ALPHA0}, dt = {DT}, {PERIODS} periods")
    for n in (2, 3):
        w_h = float(linear.frequency(n, 0.0))
        for scheme in SCHEMES:
            r, wall = run(n, scheme, DT, PERIODS)
            a = measure.signed_amplitude(r.x, r.y, r.s, n)
            om = measure.frequency(r.t, a)
            damp = measure.amplitude_change(r.t, a, om)
            e_osc = r.energy - circle_energy(NODES, 0.0)
            drift = measure.energy_drift(r.t, e_osc, 2 * math.pi / om)
            dev = float(np.max(np.abs(e_osc - e_osc[0])))
            leave = np.nonzero(np.abs(e_osc - e_osc[0]) > 1e-6)[0]
            t_leave = float(r.t[leave[0]]) if leave.size else float("nan")
            row = dict(part="free_vibration", n=n, scheme=scheme, nodes=NODES, dt=DT, periods=PERIODS,
                       status=r.status, t_reached=float(r.t[-1]), t_energy_leaves_1e6=t_leave,
                       omega=om, omega_hoppe=w_h, freq_rel_err=om / w_h - 1,
                       amp_change_per_period=damp, bdf2_theory_per_period=lt.bdf2_damping(om, DT),
                       e_osc0=e_osc[0], e_drift=drift, e_drift_rel=drift / e_osc[0], e_maxdev=dev,
                       wall_s=wall, steps=r.meta["newton"]["steps"])
            rows.append(row)
            print(f"  n={n} {scheme:15s} omega={om:.6f} (Hoppe {w_h:.6f}, {om / w_h - 1:+.2e})  "
                  f"amp/period={damp:+.3e} (BDF2 theory {row['bdf2_theory_per_period']:+.3e})  "
                  f"E-Ecirc: E0={e_osc[0]:.4e} drift={drift:+.2e} ({drift / e_osc[0]:+.2e}) "
                  f"max|E-E0|={dev:.2e}  {r.status} at t={r.t[-1]:.4g}, |E-E0|>1e-6 from t={t_leave:.4g}  "
                  f"{wall:.1f} s")


def convergence(rows):
    n, periods = 2, 10
    dts = (0.04, 0.02, 0.01, 0.005)
    print(f"2. frequency vs dt, mode {n}, N = {NODES}, {periods} periods, reference dt = 0.00125")
    for scheme in SCHEMES:
        ref, _ = run(n, scheme, 0.00125, periods)
        w_ref = measure.frequency(ref.t, measure.signed_amplitude(ref.x, ref.y, ref.s, n))
        errs = []
        for dt in dts:
            r, wall = run(n, scheme, dt, periods)
            om = measure.frequency(r.t, measure.signed_amplitude(r.x, r.y, r.s, n))
            errs.append(om - w_ref)
            theory = (lt.trapezoidal_frequency_ratio(w_ref, dt) if scheme != "bdf2"
                      else lt.bdf2_frequency_ratio(w_ref, dt)) - 1
            rows.append(dict(part="convergence", n=n, scheme=scheme, nodes=NODES, dt=dt, periods=periods,
                             omega=om, omega_ref=w_ref, freq_err=om - w_ref, freq_rel_err=om / w_ref - 1,
                             freq_rel_err_theory=theory, wall_s=wall))
            print(f"  {scheme:15s} dt={dt:<7g} omega-omega_ref={om - w_ref:+.3e} rel {om / w_ref - 1:+.3e} "
                  f"(theory {theory:+.3e})")
        slope = np.polyfit(np.log(dts), np.log(np.abs(errs)), 1)[0]
        rows.append(dict(part="convergence_slope", n=n, scheme=scheme, nodes=NODES, slope=slope))
        print(f"  {scheme:15s} slope of |omega error| vs dt: {slope:.3f}")


def tension(rows):
    print("3. tension at one node, mode 3, P = 8.7, N = 128, dt = 5e-3")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(8, 3))
    for scheme in SCHEMES:
        p = RunParams(pressure=8.7, nodes=NODES, dt=DT, t_end=2.2, init="mode", mode=3, alpha0=ALPHA0,
                      scheme=scheme)
        r = simulate(p, progress=False)
        alt, alt_mid = alternating(r.lam), alternating(lam_midpoint(r.lam))
        late = slice(alt.size // 2, None)
        rows.append(dict(part="tension", n=3, scheme=scheme, nodes=NODES, dt=DT,
                         lam_alt_rms=float(np.median(alt[late])),
                         lam_mid_alt_rms=float(np.median(alt_mid[late]))))
        print(f"  {scheme:15s} (-1)^n part of lambda (RMS over nodes, median over t > 1.1): raw "
              f"{np.median(alt[late]):.2e}, averaged over adjacent levels {np.median(alt_mid[late]):.2e}")
        # lambda at node 0 minus a cubic through the window: what is left is the step-to-step part
        j = np.arange(r.t.size - 13, r.t.size)
        lam0 = r.lam[j, 0]
        smooth = np.polyval(np.polyfit(r.t[j], lam0, 3), r.t[j])
        axes[0].plot(r.t[j], lam0 - smooth, "o-", ms=3, label=scheme)
        tt = r.t[2:-2]
        axes[1].semilogy(tt, alt, lw=0.8, label=f"{scheme}: $\\lambda^n$")
        if scheme != "bdf2":
            axes[1].semilogy(0.5 * (tt[1:] + tt[:-1]), alt_mid, lw=0.8,
                             label=f"{scheme}: $(\\lambda^n+\\lambda^{{n+1}})/2$")
    axes[0].set(title=r"(a) $\lambda^n$ at $s=0$ minus a cubic (last 13 steps)", xlabel="t")
    axes[1].set(title=r"(b) $(-1)^n$ part, RMS over nodes", xlabel="t")
    axes[0].legend(fontsize=7)
    axes[1].legend(fontsize=6)
    axes[0].ticklabel_format(axis="y", style="sci", scilimits=(0, 0))
    fig.tight_layout()
    fig.savefig(OUT / "long_time_lambda.png", dpi=150)
    print(f"  figure {OUT / 'long_time_lambda.png'}")


def main(argv):
    OUT.mkdir(parents=True, exist_ok=True)
    rows = []
    t0 = time.perf_counter()
    parts = argv or ["free", "convergence", "tension"]
    if "free" in parts:
        free_vibration(rows)
    if "convergence" in parts:
        convergence(rows)
    if "tension" in parts:
        tension(rows)
    if set(parts) == {"free", "convergence", "tension"}:
        pd.DataFrame(rows).to_csv(OUT / "long_time.csv", index=False, float_format="%.10g")
        print(f"wrote {OUT / 'long_time.csv'} ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main(sys.argv[1:])
