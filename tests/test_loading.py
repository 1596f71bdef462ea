"""Tests of ringbuckle.analysis.ramp: the pressure ramp, its exact (Airy) and WKB linear evolutions, the limits."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ringbuckle.analysis import predict as npd
from ringbuckle.analysis import ramp as loading
from ringbuckle.theory import linear
from ringbuckle.theory import ramp


def sigma2_paper(k, P):
    # eq:Sigma typed from the paper, independent of ringbuckle.theory.linear
    return k**2 * (k**2 - 1.0) / (k**2 + 1.0) * (P - (k**2 - 1.0))


def test_ramp_pressure():
    t = np.array([0.0, 0.25, 0.5, 1.0, 3.0])
    assert ramp.ramp_pressure(t, 32.0, 0.5) == pytest.approx([0.0, 16.0, 32.0, 32.0, 32.0], abs=0)
    assert np.all(ramp.ramp_pressure(t, 32.0, 0.0) == 32.0)      # tau = 0: the sudden load
    with pytest.raises(ValueError, match="tau"):
        ramp.ramp_pressure(t, 32.0, -1.0)


@pytest.mark.parametrize("k", [2, 4, 5, 6, 9])
def test_exact_ramp_against_an_ode_integration(k):
    # Independent reference: DOP853 at rtol 1e-12 on G'' = sigma_k^2(P(t)) G from rest, through the
    # crossing (k = 2, 4, 5 cross at t_k = tau p_k / P_f < tau), a mode that never crosses (6, 9),
    # and past t = tau. Measured agreement ~5e-12 relative; tolerance 1e-9 (integrator + Airy rounding).
    P, tau = 32.0, 0.5
    t = np.linspace(0.0, 1.0, 41)

    def rhs(tt, y):
        return [y[1], sigma2_paper(k, P * min(tt / tau, 1.0)) * y[0]]

    sol = solve_ivp(rhs, (0, 1.0), [1.0, 0.0], t_eval=t, rtol=1e-12, atol=1e-14, method="DOP853")
    g = ramp.ramp_growth([k], t, P, tau)[:, 0]
    assert np.max(np.abs(g - sol.y[0]) / np.maximum(1.0, np.abs(sol.y[0]))) < 1e-9
    during = t <= tau
    dg = ramp.ramp_growth_rate([k], t[during], P, tau)[:, 0]
    scale = np.maximum(1.0, np.abs(sol.y[1][during]))
    assert np.max(np.abs(dg - sol.y[1][during]) / scale) < 1e-8


@pytest.mark.parametrize("k", [2, 4, 6])
def test_exact_ramp_is_cosh_or_cos_at_constant_pressure(k):
    # After the ramp the pressure is constant: with an infinitesimal ramp (tau = 1e-12) the Airy
    # start is G = 1, G' = O(tau^(1/3)) -> the sudden load's cosh/cos, to ~1e-9 relative.
    P = 20.0
    t = np.linspace(0.0, 0.8, 17)
    s2 = sigma2_paper(k, P)
    ref = np.cosh(np.sqrt(s2) * t) if s2 > 0 else np.cos(np.sqrt(-s2) * t)
    g = ramp.ramp_growth([k], t[1:], P, 1e-12)[:, 0]
    assert g == pytest.approx(ref[1:], rel=1e-9, abs=1e-9)
    assert np.all(ramp.ramp_growth([k], t, P, 0.0)[:, 0] == linear.growth_from_rest([k], t, P)[:, 0])


@pytest.mark.parametrize("tau", [100.0, 1000.0, 1e4])
@pytest.mark.parametrize("k", [2, 3, 4])
def test_wkb_matches_exact_away_from_the_turning_point(tau, k):
    # Slow ramps at P_f = 32: the WKB error, relative to the WKB envelope (omega0/|sigma|)^(1/2) e^zeta,
    # is the first Airy asymptotic correction, 5/(72 zeta) (and 7/(72 zeta0) from the start), with
    # zeta = (2/3)|z|^(3/2) the distance to the turning point in WKB phase. Measured max over |z| >= 3:
    # 0.011-0.025 (zeta = 3.46 there), falling to <= 0.0075 for z >= 6. Bound: 0.1 (1/zeta + 1/zeta0).
    P = 32.0
    A = k**2 * (k**2 - 1) / (k**2 + 1)
    beta = np.cbrt(A * P / tau)
    tk = tau * (k**2 - 1) / P
    x0 = beta * tk
    zeta0 = 2 / 3 * x0**1.5
    assert zeta0 > 10                                          # a slow ramp for this mode
    for zlo, zhi in [(-x0, -3.0), (3.0, 6.0), (6.0, 12.0)]:
        z = np.linspace(zlo, zhi, 2001)
        t = tk + z / beta
        t, z = t[t <= tau], z[t <= tau]
        ge = ramp.ramp_growth([k], t, P, tau)[:, 0]
        gw = ramp.wkb_growth([k], t, P, tau)[:, 0]
        zeta = 2 / 3 * np.abs(z) ** 1.5
        envelope = (x0 / np.abs(z)) ** 0.25 * np.exp(np.where(z > 0, zeta, 0.0))
        assert np.max(np.abs(gw - ge) / envelope) <= 0.1 * (1 / zeta.min() + 1 / zeta0)


def test_tau_to_zero_reproduces_the_sudden_prediction():
    # An Airy ramp 1e-6 of a growth time long (a different code path from noise_predict's cosh)
    # must select the same mode as the sudden load and be visible at the same time to O(tau).
    P, N, eps = 105.0, 128, 5e-3
    sig = 51.78
    for seed in range(4):
        n0, t0 = npd.predict(P, N, eps, seed)
        n, tv = loading.predict_ramp(P, 1e-6 / sig, N, eps, seed, times=npd.snapshot_times(P))
        assert n == n0
        assert tv == pytest.approx(t0, abs=1e-5 / sig)
        assert loading.sudden_limit(P, N, eps, seed) == (n0, t0)
    assert loading.predict_ramp(P, 0.0, N, eps, 2) == npd.predict(P, N, eps, 2)


@pytest.mark.parametrize("P", [32.0, 128.0])
def test_quasi_static_limit_selects_mode_two(P):
    # tau * sigma_max = 1e4: mode 2 crosses at t_2 = 3 tau/P and is visible after a time ~
    # (tau/A_2 P)^(1/3) << t_3 - t_2 = 5 tau/P: every seed must give n = 2 (= quasi_static_mode).
    # Frames every tau/4000: the growth time of mode 2 near its crossing, (tau/A_2 P)^(1/3), is
    # >= 50 frame spacings here, so the coarse grid resolves the first visible frame.
    sig = {32.0: 15.49, 128.0: 63.50}[P]
    tau = 1e4 / sig
    r = loading.predicted_ramp_modes(P, tau, 128, 5e-3, range(6), times=np.linspace(0, tau, 4001))
    assert loading.quasi_static_mode(P) == 2
    assert np.all(r["n"] == 2)
    assert np.all(r["t_visible"] > 3 * (1e4 / sig) / P)           # after mode 2's threshold crossing


def test_median_mode_falls_with_tau_overall():
    # Measured fact (benchmarks/loading.py): the median is NOT monotonic in tau over 1e-2 .. 1e2
    # (at P_f = 128 it rises from 7 to 10 near tau sigma_max ~ 2: the phase cos(Phi_k + pi/4) at each
    # mode's crossing is the same for every seed and can favour a higher mode, and the adiabatic
    # amplification (omega_k(0)/sigma_k)^(1/2) favours modes with high Hoppe frequencies). What holds,
    # and is asserted: the sudden median is n* = 8 (16 seeds), and on the slow side of the grid,
    # tau sigma_max >= 4.64, the median never increases and ends at least 2 below n*.
    P, sig = 128.0, 63.50
    seeds = range(16)
    c = np.array([npd.initial_modes(P, 256, 5e-3, s) for s in seeds])
    m0 = loading.median_mode(P, 0.0, 256, 5e-3, seeds, coeffs=c)
    slow = [loading.median_mode(P, x / sig, 256, 5e-3, seeds, coeffs=c) for x in loading.TAU_SIGMA_GRID[8:]]
    assert m0 == 8
    assert np.all(np.diff(slow) <= 0)
    assert slow[-1] <= m0 - 2


@pytest.mark.slow
def test_crossover_and_experimenter_time():
    # At P_f = 32 (16 seeds, N = 128): the crossover brackets a fall of the median by one.
    P, sig = 32.0, 15.4919
    xc = loading.crossover(P, 128, 5e-3, range(16), grid=np.logspace(-2, 2, 13))
    m0 = loading.median_mode(P, 0.0, 128, 5e-3, range(16))
    assert np.isfinite(xc)
    assert loading.median_mode(P, xc / sig, 128, 5e-3, range(16)) <= m0 - 1
    assert loading.median_mode(P, 0.99 * xc / sig, 128, 5e-3, range(16)) > m0 - 1
    # t_load = crossover / sigma_max * t_star (dimensional restoration of time, t = t_hat t*)
    assert loading.sudden_load_time_seconds(P, 0.31, crossover_value=xc) == pytest.approx(xc / sig * 0.31,
                                                                                          rel=1e-4)
    # the "last" definition (median stays down from there on) is never earlier than the first fall
    xl = loading.crossover(P, 128, 5e-3, range(16), grid=np.logspace(-2, 2, 13), which="last")
    assert xl >= xc
    assert loading.median_mode(P, 100.0 / sig, 128, 5e-3, range(16)) <= m0 - 1
    with pytest.raises(ValueError, match="t_star"):
        loading.sudden_load_time_seconds(P, -1.0, crossover_value=1.0)
    with pytest.raises(ValueError, match="method"):
        loading.predict_ramp(P, 1.0, 64, 5e-3, 0, method="airy")


def test_high_modes_on_slow_ramps_stay_finite_and_match_wkb():
    # scipy's airy is NaN below z ~ -2e6; such modes (here k = 120 at tau = 645) take the WKB form.
    # Check: finite, and continuous with the Airy form across AIRY_MAX_ARG (a mode just below it
    # against WKB: relative to the envelope 0.1/zeta0 ~ 1e-10, measured 2e-8; tolerance 1e-6 for airy's rounding
    # of phases ~1e9 rad: relative 1e-16 in z gives 1.5 |z|^(1/2) 1e-16 |z| ~ 1e-7 rad).
    P, tau = 32.0, 645.0
    t = np.linspace(0.0, tau, 7)
    g = ramp.ramp_growth(np.arange(6, 129), t, P, tau)   # k >= 6 never cross (p_6 = 35 > 32);
    assert np.all(np.isfinite(g))                            # modes 2-5 overflow by design: e^(>700)
    assert np.all(np.abs(g) < 2.0)       # adiabatic amplitude (omega0/omega)^(1/2) < 2 for these
    k = 60                                   # |z0| = 5.6e5 < AIRY_MAX_ARG: Airy; compare with WKB
    A = k**2 * (k**2 - 1) / (k**2 + 1)
    x0 = np.cbrt(A * P / tau) * tau * (k**2 - 1) / P
    assert 1e5 < x0 < ramp.AIRY_MAX_ARG
    ge = ramp.ramp_growth([k], t, P, tau)[:, 0]
    gw = ramp.wkb_growth([k], t, P, tau)[:, 0]
    assert np.max(np.abs(ge - gw)) < 1e-6
