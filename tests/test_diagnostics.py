"""Tests of ringbuckle.analysis.diagnostics on synthetic shapes with known answers."""

import numpy as np
import pytest

from ringbuckle.analysis import diagnostics as dg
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
    u2, v2 = dg.displacements(x, y, s)
    assert np.max(np.abs(u2 - u)) < 1e-14 and np.max(np.abs(v2 - v)) < 1e-14


@pytest.mark.parametrize("n", [2, 3, 6])
def test_alpha_num_recovers_wna_amplitude(n):
    # u of the WNA shape is alpha sin ns + const*alpha^2 + ...: the trapezoid rule is
    # exact for it, so alpha_num = |alpha| to round-off (1e-13).  Also for a history.
    s = _grid(128)
    alphas = np.array([1e-3, 0.01, -0.05])
    x, y = wna.shape(s[None, :], alphas[:, None], n)
    assert dg.alpha_num(x, y, s, n) == pytest.approx(np.abs(alphas), abs=1e-13)
    # a rotated pattern (phase shift) has the same amplitude
    u = 0.02 * np.sin(n * (s + 0.7))
    xr, yr = (1 - u) * np.sin(s), (u - 1) * np.cos(s)
    assert dg.alpha_num(xr, yr, s, n) == pytest.approx(0.02, rel=1e-12)


def test_area_of_circle_polygon_and_orientation():
    # Inscribed regular N-gon: A = N/2 sin(2 pi/N) exactly (positive: counter-clockwise),
    # so A - pi = O(N^-2): the error ratio on doubling N tends to 4.
    errs = []
    for N in [16, 32, 64, 128]:
        s = _grid(N)
        A = dg.area(np.sin(s), -np.cos(s))
        assert A == pytest.approx(N / 2 * np.sin(2 * np.pi / N), rel=1e-14)
        errs.append(np.pi - A)
        assert dg.area(np.sin(s)[::-1], -np.cos(s)[::-1]) == pytest.approx(-A, rel=1e-14)
    assert errs[-2] / errs[-1] == pytest.approx(4.0, rel=0.01)


def test_length_error_of_regular_polygon():
    # chord 2 sin(pi/N): l = 2N sin(pi/N), closing chord included.
    for N in [8, 100, 1000]:
        s = _grid(N)
        x, y = np.sin(s), -np.cos(s)
        assert dg.length(x, y) == pytest.approx(2 * N * np.sin(np.pi / N), rel=1e-13)
        exact = abs(2 * N * np.sin(np.pi / N) - 2 * np.pi) / (2 * np.pi)
        assert dg.length_error(x, y) == pytest.approx(exact, rel=1e-9)
    # a history of shape (T, N)
    s = _grid(50)
    X = np.stack([np.sin(s), 2 * np.sin(s)])
    Y = np.stack([-np.cos(s), -2 * np.cos(s)])
    assert dg.length(X, Y) == pytest.approx([100 * np.sin(np.pi / 50), 200 * np.sin(np.pi / 50)])


@pytest.mark.parametrize("n", [2, 3, 7, 12])
def test_lobe_count_of_noisy_shape(n, rng):
    # n-lobed shape, amplitude 0.02, node noise of the same rms amplitude as the
    # paper's initial condition (uniform in [-5e-3, 5e-3]), plus a translation.
    N = 256
    s = _grid(N)
    r = 1 + 0.02 * np.cos(n * s + 0.4) + rng.uniform(-5e-3, 5e-3, N)
    x, y = r * np.sin(s) + 0.3, -r * np.cos(s) - 0.1
    assert dg.lobe_count(x, y, s) == n


def test_visible_time_and_lobes_on_wna_history():
    # WNA n = 3 history with alpha = a0 cosh(sigma t); max radial deviation ~ |alpha|
    # (to O(alpha^2)), so the 2 % threshold is crossed at t ~ arccosh(0.02/a0)/sigma.
    n, P, a0 = 3, 8.7, 1e-3
    sig = linear.growth_rate(n, P)
    t = np.linspace(0, 3, 601)
    s = _grid(128)
    alpha = a0 * np.cosh(sig * t)
    x, y = wna.shape(s[None, :], alpha[:, None], n)
    tv, nl = dg.visible_time(t, x, y, s, threshold=0.02)
    assert nl == 3
    # O(alpha^2) shape corrections shift the crossing by ~|d ln D| ~ alpha*(n^2-1)^2/n^2/sigma
    assert tv == pytest.approx(np.arccosh(0.02 / a0) / sig, abs=0.05)
    assert np.isnan(dg.visible_time(t, x, y, s, threshold=10.0)[0])


@pytest.mark.parametrize("offset", [False, True])
def test_growth_rate_fit_recovers_cosh(offset, rng):
    # alpha = A cosh(sigma t) (+C) with 0.1 % multiplicative noise; sigma to 0.5 %.
    t = np.linspace(0, 4, 200)
    sig, A, C = 2.245, 1e-3, (2e-4 if offset else 0.0)
    a = (A * np.cosh(sig * t) + C) * (1 + 1e-3 * rng.standard_normal(t.size))
    got = dg.growth_rate_fit(t, a, window=(0, 3), offset=offset, full=True)
    assert got["sigma"] == pytest.approx(sig, rel=5e-3)
    # a bare exponential fitted to the same early window would be biased low: check that
    # the cosh fit is materially better than exp(sigma_exp t) here
    slope = np.polyfit(t[t <= 1], np.log(a[t <= 1]), 1)[0]
    assert abs(slope - sig) > 0.1


def test_energy_conserved_by_linear_mode_and_sign_of_pressure_term():
    # For the linear mode alpha = a0 cosh(sigma t) the energy K + bending + P A is
    # conserved to O(alpha^4) (derivation in energy's docstring), while its parts vary
    # at O(alpha^2).  With the opposite sign of P A it would not be.
    n, P, a0 = 2, 3.5, 1e-3
    sig = linear.growth_rate(n, P)
    t = np.linspace(0, 3, 1501)  # dt = 2e-3: FD error ~ dt^2 sigma^2 ~ 1e-6 relative
    s = _grid(64)
    alpha = a0 * np.cosh(sig * t)
    x, y = wna.shape(s[None, :], alpha[:, None], n)
    kap = wna.fields(s[None, :], alpha[:, None], n, P)["kappa"]
    e = dg.energy(t, x, y, kap, s, P)
    swing = np.ptp(e["kinetic"])
    assert swing > 1e-5
    assert np.ptp(e["total"]) < 1e-2 * swing
    assert np.ptp(e["kinetic"] + e["bending"] - e["pressure"]) > 0.5 * swing
    # rigid translation at speed V: K = pi V^2, bending = pi, pressure = P pi-ish
    V = 0.3
    s = _grid(256)
    X = np.sin(s)[None, :] + V * t[:5, None]
    Y = np.broadcast_to(-np.cos(s), X.shape)
    e = dg.energy(t[:5], X, Y, np.ones_like(X), s, 2.0)
    assert e["kinetic"] == pytest.approx(np.pi * V**2, rel=1e-12)
    assert e["bending"] == pytest.approx(np.pi, rel=1e-14)


def test_bad_shapes_raise():
    with pytest.raises(ValueError):
        dg.area(np.zeros(5), np.zeros(6))
    with pytest.raises(ValueError):
        dg.growth_rate_fit(np.arange(3.0), -np.ones(3))
