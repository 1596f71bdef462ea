"""Tests of ringbuckle.analysis.measure (shape, growth) and model.energy on synthetic shapes with known answers."""

import numpy as np
import pytest

from ringbuckle.analysis import measure as ms
from ringbuckle.model import energy
from ringbuckle.theory import linear
from ringbuckle.theory import wna


def _grid(N):
    return 2 * np.pi * np.arange(N) / N


def test_displacements_invert_shape_map(rng):
    # eqn:WNA_ShapeX/Y applied to random (u, v) then inverted: round-off only.
    s = _grid(64)
    u, v = 0.1 * rng.standard_normal(64), 0.1 * rng.standard_normal(64)
    x = (1 - u) * np.sin(s) + v * np.cos(s)
    y = (u - 1) * np.cos(s) + v * np.sin(s)
    u2, v2 = ms.displacements(x, y, s)
    assert np.max(np.abs(u2 - u)) < 1e-14 and np.max(np.abs(v2 - v)) < 1e-14


@pytest.mark.parametrize("n", [2, 3, 6])
def test_alpha_num_recovers_wna_amplitude(n):
    # u of the WNA shape is alpha sin ns + const*alpha^2 + ...: the trapezoid rule is
    # exact for it, so alpha_num = |alpha| to round-off (1e-13).  Also for a history.
    s = _grid(128)
    alphas = np.array([1e-3, 0.01, -0.05])
    x, y = wna.shape(s[None, :], alphas[:, None], n)
    assert ms.alpha_num(x, y, s, n) == pytest.approx(np.abs(alphas), abs=1e-13)
    # a rotated pattern (phase shift) has the same amplitude
    u = 0.02 * np.sin(n * (s + 0.7))
    xr, yr = (1 - u) * np.sin(s), (u - 1) * np.cos(s)
    assert ms.alpha_num(xr, yr, s, n) == pytest.approx(0.02, rel=1e-12)


def test_area_of_circle_polygon_and_orientation():
    # Inscribed regular N-gon: A = N/2 sin(2 pi/N) exactly (positive: counter-clockwise),
    # so A - pi = O(N^-2): the error ratio on doubling N tends to 4.
    errs = []
    for N in [16, 32, 64, 128]:
        s = _grid(N)
        A = energy.polygon_area(np.sin(s), -np.cos(s))
        assert A == pytest.approx(N / 2 * np.sin(2 * np.pi / N), rel=1e-14)
        errs.append(np.pi - A)
        assert energy.polygon_area(np.sin(s)[::-1], -np.cos(s)[::-1]) == pytest.approx(-A, rel=1e-14)
    assert errs[-2] / errs[-1] == pytest.approx(4.0, rel=0.01)


def test_length_error_of_regular_polygon():
    # chord 2 sin(pi/N): l = 2N sin(pi/N), closing chord included.
    for N in [8, 100, 1000]:
        s = _grid(N)
        x, y = np.sin(s), -np.cos(s)
        assert ms.length(x, y) == pytest.approx(2 * N * np.sin(np.pi / N), rel=1e-13)
        exact = abs(2 * N * np.sin(np.pi / N) - 2 * np.pi) / (2 * np.pi)
        assert ms.length_error(x, y) == pytest.approx(exact, rel=1e-9)
    # a history of shape (T, N)
    s = _grid(50)
    X = np.stack([np.sin(s), 2 * np.sin(s)])
    Y = np.stack([-np.cos(s), -2 * np.cos(s)])
    assert ms.length(X, Y) == pytest.approx([100 * np.sin(np.pi / 50), 200 * np.sin(np.pi / 50)])


@pytest.mark.parametrize("n", [2, 3, 7, 12])
def test_lobe_count_of_noisy_shape(n, rng):
    # n-lobed shape, amplitude 0.02, node noise of the same rms amplitude as the
    # paper's initial condition (uniform in [-5e-3, 5e-3]), plus a translation.
    N = 256
    s = _grid(N)
    r = 1 + 0.02 * np.cos(n * s + 0.4) + rng.uniform(-5e-3, 5e-3, N)
    x, y = r * np.sin(s) + 0.3, -r * np.cos(s) - 0.1
    assert ms.lobe_count(x, y, s) == n


def test_visible_time_and_lobes_on_wna_history():
    # WNA n = 3 history with alpha = a0 cosh(sigma t); max radial deviation ~ |alpha|
    # (to O(alpha^2)), so the 2 % threshold is crossed at t ~ arccosh(0.02/a0)/sigma.
    n, P, a0 = 3, 8.7, 1e-3
    sig = linear.growth_rate(n, P)
    t = np.linspace(0, 3, 601)
    s = _grid(128)
    alpha = a0 * np.cosh(sig * t)
    x, y = wna.shape(s[None, :], alpha[:, None], n)
    tv, nl = ms.visible_time(t, x, y, s, threshold=0.02)
    assert nl == 3
    # O(alpha^2) shape corrections shift the crossing by ~|d ln D| ~ alpha*(n^2-1)^2/n^2/sigma
    assert tv == pytest.approx(np.arccosh(0.02 / a0) / sig, abs=0.05)
    assert np.isnan(ms.visible_time(t, x, y, s, threshold=10.0)[0])


@pytest.mark.parametrize("offset", [False, True])
def test_growth_rate_fit_recovers_cosh(offset, rng):
    # alpha = A cosh(sigma t) (+C) with 0.1 % multiplicative noise; sigma to 0.5 %.
    t = np.linspace(0, 4, 200)
    sig, A, C = 2.245, 1e-3, (2e-4 if offset else 0.0)
    a = (A * np.cosh(sig * t) + C) * (1 + 1e-3 * rng.standard_normal(t.size))
    got = ms.growth_rate_fit(t, a, window=(0, 3), offset=offset, full=True)
    assert got["sigma"] == pytest.approx(sig, rel=5e-3)
    # a bare exponential fitted to the same early window would be biased low: check that
    # the cosh fit is materially better than exp(sigma_exp t) here
    slope = np.polyfit(t[t <= 1], np.log(a[t <= 1]), 1)[0]
    assert abs(slope - sig) > 0.1


def test_energy_conserved_by_linear_mode_and_sign_of_pressure_term():
    # For the linear mode alpha = a0 cosh(sigma t) the energy K + B + P A (model.energy's box-scheme
    # quadratures, velocities by finite differences in time) is conserved to O(alpha^4) and
    # O((n ds)^2) (midpoint averages of a continuum shape: 6e-2 of the swing at N = 64, 3.2e-3 at
    # N = 256, measured), while its parts vary at O(alpha^2).  With the opposite sign of P A it
    # would not be.
    n, P, a0 = 2, 3.5, 1e-3
    sig = linear.growth_rate(n, P)
    t = np.linspace(0, 3, 1501)  # dt = 2e-3: FD error ~ dt^2 sigma^2 ~ 1e-6 relative
    s = _grid(256)
    alpha = a0 * np.cosh(sig * t)
    x, y = wna.shape(s[None, :], alpha[:, None], n)
    kap = wna.fields(s[None, :], alpha[:, None], n, P)["kappa"]
    K = energy.kinetic(np.gradient(x, t, axis=0, edge_order=2), np.gradient(y, t, axis=0, edge_order=2))
    B = energy.bending(kap)
    work = P * energy.polygon_area(x, y)
    swing = np.ptp(K)
    assert swing > 1e-5
    assert np.ptp(K + B + work) < 1e-2 * swing
    assert np.ptp(K + B - work) > 0.5 * swing
    # rigid translation at speed V: K = pi V^2, bending = pi
    V = 0.3
    X = np.sin(s)[None, :] + V * t[:5, None]
    vx = np.gradient(X, t[:5], axis=0, edge_order=2)
    assert energy.kinetic(vx, np.zeros_like(vx)) == pytest.approx(np.pi * V**2, rel=1e-12)
    assert energy.bending(np.ones_like(X)) == pytest.approx(np.pi, rel=1e-14)


def test_bad_shapes_raise():
    with pytest.raises(ValueError):
        energy.polygon_area(np.zeros(5), np.zeros(6))
    with pytest.raises(ValueError):
        ms.length(np.zeros(5), np.zeros(6))
    with pytest.raises(ValueError):
        ms.growth_rate_fit(np.arange(3.0), -np.ones(3))


def test_parabolic_vertex_is_exact_for_a_parabola():
    # f(x) = 2 - 3 (x - x0)^2 sampled at -1, 0, 1: the vertex (x0, 2) exactly, to rounding
    for x0 in (-0.4, 0.0, 0.1, 0.49):
        f = [2 - 3 * (k - x0) ** 2 for k in (-1, 0, 1)]
        shift, value = ms.parabolic_vertex(*map(np.float64, f))
        assert shift == pytest.approx(x0, abs=1e-15) and value == pytest.approx(2.0, rel=1e-15)
    # collinear samples: no vertex, the middle sample
    assert ms.parabolic_vertex(1.0, 2.0, 3.0) == (0.0, 2.0)


def test_frequency_of_a_sampled_cosine():
    # cos(omega t + 0.3) sampled at dt = 1e-2 over 20 periods: linear interpolation of a crossing
    # errs by O((omega dt)^2) ~ 2e-4 of a sample spacing, alternating, which the fit averages: 1e-8
    omega = 2.6832815729997477            # Hoppe's n = 2
    t = np.arange(0, 20 * 2 * np.pi / omega, 1e-2)
    assert ms.frequency(t, np.cos(omega * t + 0.3)) == pytest.approx(omega, rel=1e-8)
    # the peaks between crossings, refined by the parabola: |cos| = 1 to O(dt^2 omega^2)/8 ~ 1e-4
    tp, ap = ms.half_cycle_peaks(t, np.cos(omega * t + 0.3))
    assert np.all(np.abs(ap[1:] - 1) < 1e-4)
    with pytest.raises(ValueError):
        ms.frequency(t[:10], np.cos(omega * t[:10]))


def test_frame_times_are_the_recorded_frames():
    # 10 steps, every 3rd saved: t = 0, 3, 6, 9 steps and the last step (10)
    assert ms.frame_times(0.1, 0.01, 3) == pytest.approx([0, 0.03, 0.06, 0.09, 0.10], abs=1e-15)
    # save_every dividing the steps: no repeated last frame
    assert ms.frame_times(0.1, 0.01, 5) == pytest.approx([0, 0.05, 0.10], abs=1e-15)
