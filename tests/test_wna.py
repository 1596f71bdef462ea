"""Tests of ringbuckle.wna against independent references."""

import numpy as np
import pytest

from ringbuckle import wna


def _grid(N):
    return 2 * np.pi * np.arange(N) / N


@pytest.mark.parametrize("n", [2, 3, 5])
def test_initial_shape_matches_displacement_reconstruction(n):
    # eq:WNA_IC is printed separately from eq:U1/eq:U2 + eq:WNA_ShapeX/Y; the two
    # must agree identically (round-off only, hence 1e-14).
    s = _grid(64)
    x0, y0 = wna.initial_shape(s, n, 0.03)
    x1, y1 = wna.shape(s, 0.03, n)
    assert np.max(np.abs(x0 - x1)) < 1e-14
    assert np.max(np.abs(y0 - y1)) < 1e-14


@pytest.mark.parametrize("n", [2, 4])
def test_initial_shape_is_inextensible_to_third_order(n):
    # |r'|^2 = 1 + O(alpha^3): halving alpha must divide max| |r'| - 1 | by ~8.
    # r' computed spectrally (exact for this trigonometric polynomial).
    N = 256
    s = _grid(N)
    k = np.fft.fftfreq(N, 1.0 / N)

    def stretch(a):
        x, y = wna.initial_shape(s, n, a)
        xs = np.real(np.fft.ifft(1j * k * np.fft.fft(x)))
        ys = np.real(np.fft.ifft(1j * k * np.fft.fft(y)))
        return np.max(np.abs(np.hypot(xs, ys) - 1.0))

    e1, e2 = stretch(0.01), stretch(0.005)
    assert 7.0 < e1 / e2 < 9.0
    # the circle itself, alpha0 = 0 (independent closed form x=sin s, y=-cos s)
    x, y = wna.initial_shape(s, n, 0.0)
    assert np.allclose(x, np.sin(s), atol=1e-15) and np.allclose(y, -np.cos(s), atol=1e-15)


def test_initial_shape_rejects_bad_mode():
    with pytest.raises(ValueError):
        wna.initial_shape(_grid(8), 1, 0.01)
    with pytest.raises(ValueError):
        wna.initial_shape(_grid(8), 2.5, 0.01)


# ---------------------------------------------------------------------------
# amplitude equation
# ---------------------------------------------------------------------------

def test_hand_values():
    # eq:ampEqVars: mu(2) = 3/8 * 3^4 / 5 = 6.075 exactly.
    assert wna.mu(2) == pytest.approx(6.075, rel=1e-15)
    assert wna.mu(3) == pytest.approx(3 / 8 * 8**4 / 10, rel=1e-15)
    # sigma^2 identical to eq:Sigma of the linear module
    from ringbuckle import linear

    assert wna.sigma2(3, 8.7) == pytest.approx(linear.sigma2(3, 8.7), rel=1e-15)
    # eq:tmuDefn by hand: mu(2) a0^2 / (2 sigma^2(2, 3.5)) with sigma^2 = 1.2
    assert wna.mu_tilde(2, 3.5, 0.01) == pytest.approx(6.075e-4 / 2.4, rel=1e-14)
    with pytest.raises(ValueError):
        wna.mu_tilde(2, 2.0, 0.01)


@pytest.mark.parametrize("mt", [1e-3, 1e-2, 1e-1])
def test_closed_form_matches_numeric_over_a_period(mt):
    # Independent reference: DOP853 at rtol 1e-12 on eq:ampEq2.  The amplitude
    # reaches sqrt((1-mt)/mt) <= 31.6, so an absolute 1e-8 is a relative error
    # ~1e-9 - far above the integrator's ~1e-11 and far below any formula error.
    T = wna.period_rescaled(mt)
    t = np.linspace(0.0, T, 801)
    closed = wna.amplitude_rescaled(t, mt)
    numeric = wna.amplitude_rescaled_numeric(t, mt)
    assert np.max(np.abs(closed - numeric)) < 1e-8
    # turning point ã_max = sqrt((1 - mt)/mt) at T/2 (energy integral), and back to 1 at T
    assert wna.amplitude_rescaled(T / 2, mt) == pytest.approx(np.sqrt((1 - mt) / mt), rel=1e-10)
    assert numeric[-1] == pytest.approx(1.0, abs=1e-8)


@pytest.mark.parametrize("mt", [1e-3, 1e-2, 1e-1, 0.3, 0.8, 2.0])
def test_period_matches_numerical_turning_points(mt):
    # Period measured independently: times at which ã' = 0 (events of solve_ivp).
    from scipy.integrate import solve_ivp

    T = wna.period_rescaled(mt)
    ev = lambda t, y: y[1]  # noqa: E731
    sol = solve_ivp(lambda t, y: [y[1], y[0] - 2 * mt * y[0] ** 3], (0.0, 1.2 * T),
                    [1.0, 0.0], method="DOP853", rtol=1e-12, atol=1e-14, events=ev)
    turns = sol.t_events[0][sol.t_events[0] > 1e-6]  # drop the start at rest
    # every regime: ã' = 0 at the opposite turning point T/2, and again at T
    assert turns[0] == pytest.approx(T / 2, rel=1e-8)
    assert turns[1] == pytest.approx(T, rel=1e-8)


@pytest.mark.parametrize("mt", [0.6, 1.0, 1.7, 0.5])
def test_other_regimes_match_numeric(mt):
    # Decelerating (1/2 < mt < 1), homoclinic sech (mt = 1), cn oscillation
    # (mt > 1), equilibrium (mt = 1/2): all against DOP853, same tolerance.
    t = np.linspace(0.0, 12.0, 601)
    assert np.max(np.abs(wna.amplitude_rescaled(t, mt) - wna.amplitude_rescaled_numeric(t, mt))) < 1e-8


def test_printed_elliptic_integral_real_continuation():
    # eq:EllipticIntegrals continued to ã > 1 (arcsin ã = pi/2 - i arccosh ã)
    # equals t = (1 - mt)^(-1/2) int_0^{arccosh ã} (1 - m cosh^2 y)^(-1/2) dy,
    # m = mt/(1 - mt).  Quadrature of that integral is an independent check of
    # the inversion ã(t) used in amplitude_rescaled.
    from scipy.integrate import quad

    mt = 0.01
    m = mt / (1 - mt)
    for a in [1.5, 3.0, 9.0]:
        t = quad(lambda y: (1 - m * np.cosh(y) ** 2) ** -0.5, 0, np.arccosh(a), epsabs=1e-13)[0]
        t /= np.sqrt(1 - mt)
        assert wna.amplitude_rescaled(t, mt) == pytest.approx(a, rel=1e-9)


def test_amplitude_closed_equals_numeric_physical():
    # eq:ampEq integrated directly in (t, alpha) vs alpha0 * ã(sigma t): checks the
    # rescaling eq:tmuDefn (a wrong factor 2 in mu_tilde would fail by O(1)).
    t = np.linspace(0, 8, 161)
    for n, P in [(2, 3.5), (3, 8.7)]:
        a_c = wna.amplitude(t, n, P, 0.01, method="closed")
        a_n = wna.amplitude(t, n, P, 0.01, method="numeric")
        assert np.max(np.abs(a_c - a_n)) < 1e-10
    with pytest.raises(ValueError):
        wna.amplitude(t, 2, 2.5, 0.01)
    with pytest.raises(ValueError):
        wna.amplitude(t, 2, 3.5, 0.01, method="bogus")
