"""Tests of ringbuckle.theory.wna against independent references."""

import numpy as np
import pytest

from ringbuckle.theory import linear, wna


def _grid(N):
    return 2 * np.pi * np.arange(N) / N


@pytest.mark.parametrize("n", [2, 3, 5])
def test_initial_shape_matches_displacement_reconstruction(n):
    # eqn:WNA_IC is printed separately from eq:U1/eq:U2 + eqn:WNA_ShapeX/Y; the two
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
    # eqn:ampEqVars: mu(2) = 3/8 * 3^4 / 5 = 6.075 exactly.
    assert wna.mu(2) == pytest.approx(6.075, rel=1e-15)
    assert wna.mu(3) == pytest.approx(3 / 8 * 8**4 / 10, rel=1e-15)
    # eqn:tmuDefn by hand: mu(2) a0^2 / (2 sigma^2(2, 3.5)) with sigma^2 = 1.2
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
    # eqn:EllipticIntegrals continued to ã > 1 (arcsin ã = pi/2 - i arccosh ã)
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
    # rescaling eqn:tmuDefn (a wrong factor 2 in mu_tilde would fail by O(1)).
    t = np.linspace(0, 8, 161)
    for n, P in [(2, 3.5), (3, 8.7)]:
        a_c = wna.amplitude(t, n, P, 0.01, method="closed")
        a_n = wna.amplitude(t, n, P, 0.01, method="numeric")
        assert np.max(np.abs(a_c - a_n)) < 1e-10
    with pytest.raises(ValueError):
        wna.amplitude(t, 2, 2.5, 0.01)
    with pytest.raises(ValueError):
        wna.amplitude(t, 2, 3.5, 0.01, method="bogus")


# ---------------------------------------------------------------------------
# the O(eps) + O(eps^2) reconstruction against the governing equations
# ---------------------------------------------------------------------------

_NG = 96  # > 3 * 2n + 1 for n <= 4: spectral derivatives of all terms are exact
_S = _grid(_NG)
_K = np.fft.fftfreq(_NG, 1.0 / _NG)


def _d(f, m=1):
    return np.real(np.fft.ifft((1j * _K) ** m * np.fft.fft(f)))


def _polar_residual(u, v, phi, kap, lam, phi_t, phi_tt, P):
    """Residuals of eq:GOE-Polar-Start--eq:GOE-Polar-End, written out independently."""
    k1, k2, k3 = _d(kap), _d(kap, 2), _d(kap, 3)
    return [
        np.cos(phi) - (1 - u + _d(v)),
        np.sin(phi) - (_d(u) + v),
        kap - 1 - _d(phi),
        phi_tt - (-(k3 - 6 * kap**2 * k1) + 2 * _d(lam) * kap + lam * k1),
        phi_t**2 - ((kap**4 - 3 * k1**2 - 4 * kap * k2) - _d(lam, 2) + lam * kap**2 + P * kap),
    ]


def _wna_state(n, eps, a1, a1_tau, a1_tautau, lam2=None):
    """Fields at P = p_n + eps^2, alpha = eps a1(tau), tau = eps t (App. B)."""
    P = n * n - 1 + eps**2
    a, a_t, a_tt = eps * a1, eps**2 * a1_tau, eps**3 * a1_tautau
    f = wna.fields(_S, a, n, P)
    if lam2 is not None:  # swap in another printed lambda_2 coefficient
        f["lam"] = f["lam"] + a**2 * (lam2 - wna.lambda2_coefficient(n)) * np.cos(2 * n * _S)
    c = (n * n - 1) ** 2
    phi1 = (n * n - 1) / n * np.cos(n * _S)  # d phi / d alpha
    phi2 = -c / (8 * n**3) * np.sin(2 * n * _S)  # (1/2) d^2 phi / d alpha^2
    phi_t = a_t * phi1 + 2 * a * a_t * phi2
    phi_tt = a_tt * phi1 + 2 * (a_t**2 + a * a_tt) * phi2
    return f, phi_t, phi_tt, P


def _amp_state(n, tau):
    """alpha_1(tau), alpha_1', alpha_1'' on a trajectory of eq:ampEq (eps-free form)."""
    s2 = linear.sigma2(n, n * n - 1 + 1.0)  # sigma^2 / eps^2
    m = wna.mu(n)
    a1 = float(wna.amplitude(tau, n, n * n - 1 + 1.0, 0.5, method="numeric"))
    # a1' from the energy integral of eq:ampEq from rest at a1(0) = 0.5
    e0 = s2 * 0.25 / 2 - m * 0.5**4 / 4
    a1p = np.sqrt(max(2 * (s2 * a1**2 / 2 - m * a1**4 / 4 - e0), 0.0))
    return a1, a1p, s2 * a1 - m * a1**3


def _residual_slope(n, lam2=None):
    a1, a1p, a1pp = _amp_state(n, 0.6)
    eps = np.array([0.04, 0.02, 0.01, 0.005])
    res = []
    for e in eps:
        f, pt, ptt, P = _wna_state(n, e, a1, a1p, a1pp, lam2)
        R = _polar_residual(f["u"], f["v"], f["phi"], f["kappa"], f["lam"], pt, ptt, P)
        res.append(max(np.max(np.abs(r)) for r in R))
    return np.polyfit(np.log(eps), np.log(res), 1)[0]


@pytest.mark.parametrize("n", [2, 3, 4])
def test_second_order_fields_satisfy_governing_equations_to_eps3(n):
    # The reconstruction U0 + eps U1 + eps^2 U2 (eq:U1, eq:U2 with lambda_2 of
    # eq:l2) leaves an O(eps^3) residual in all five equations.  Fitted slope over
    # eps = 0.04..0.005: exactly 3 up to O(eps) corrections; margin +-0.15.
    assert _residual_slope(n) == pytest.approx(3.0, abs=0.15)


@pytest.mark.parametrize("n", [2, 3])
def test_appendix_b_lambda2_fails_governing_equations(n):
    # Appendix B's lambda_2 = (n^4-1)^2/(4 n^2 (n+1)^2) leaves an O(eps^2) residual:
    # the test above can fail, and does for the printed App. B vector.
    lam2_app_b = 2 * n * (n**4 - 1) ** 2 / (n + 1) ** 2 / (8 * n**3)
    assert _residual_slope(n, lam2=lam2_app_b) == pytest.approx(2.0, abs=0.15)


def _mode_projection(R, n):
    return np.array([np.mean(2 * r * f(n * _S)) for r in R for f in (np.sin, np.cos)])


def _linear_operator(n):
    """10x10 Jacobian of the mode-n projections of the residual at the circle, P = p_n."""
    P = n * n - 1
    base = [0 * _S, 0 * _S, 0 * _S, 1 + 0 * _S, -P - 1 + 0 * _S]
    cols, d = [], 1e-6
    for i in range(5):
        for f in (np.sin, np.cos):
            up = [b.copy() for b in base]
            dn = [b.copy() for b in base]
            up[i] += d * f(n * _S)
            dn[i] -= d * f(n * _S)
            rp = _mode_projection(_polar_residual(*up, 0 * _S, 0 * _S, P), n)
            rm = _mode_projection(_polar_residual(*dn, 0 * _S, 0 * _S, P), n)
            cols.append((rp - rm) / (2 * d))
    return np.array(cols).T


@pytest.mark.parametrize("n", [2, 3, 4])
def test_fredholm_condition_reproduces_amplitude_equation(n):
    # Independent check of eq:ampEq / eqn:ampEqVars: the O(eps^3) residual of the
    # second-order fields must be orthogonal to the left null space of the
    # linearised operator (the Fredholm alternative of App. B).  Solving that
    # condition for alpha_1'' at three amplitudes and fitting
    # alpha_1'' = s a1 - m a1^3 must return sigma^2/eps^2 and mu.  With eps = 1e-3
    # the O(eps^4) terms bias the fit by O(eps) ~ 1e-3 relative at most (observed
    # ~1e-6); tolerance 1e-4.
    M = _linear_operator(n)
    U, S, _ = np.linalg.svd(M)
    xi = U[:, S < 1e-6 * S[0]]
    assert xi.shape[1] == 2  # mode n and its rotation
    eps, rows = 1e-3, []
    for a1 in (0.5, 0.8, 1.1):
        v = []
        for a1pp in (0.0, 1.0):
            f, pt, ptt, P = _wna_state(n, eps, a1, 0.0, a1pp)
            R = _polar_residual(f["u"], f["v"], f["phi"], f["kappa"], f["lam"], pt, ptt, P)
            v.append(xi.T @ _mode_projection(R, n) / eps**3)
        slope = v[1] - v[0]
        rows.append((a1, -np.dot(slope, v[0]) / np.dot(slope, slope)))
    A = np.array([[a, -a**3] for a, _ in rows])
    coef = np.linalg.lstsq(A, np.array([b for _, b in rows]), rcond=None)[0]
    assert coef[0] == pytest.approx(linear.sigma2(n, n * n - 1 + 1.0), rel=1e-4)
    assert coef[1] == pytest.approx(wna.mu(n), rel=1e-4)


@pytest.mark.parametrize("n", [2, 3])
def test_theta_is_tangent_angle_of_shape(n):
    # theta must equal atan2(y', x') of the shape eq:yst up to O(alpha^3) (ratio ~8
    # on halving); App. B's extra constant -alpha (n^2-1)/n would make it O(alpha).
    def err(a):
        x, y = wna.shape(_S, a, n)
        ang = np.unwrap(np.arctan2(_d(y), _d(x)))
        ang += 2 * np.pi * np.round((wna.theta(_S, a, n)[0] - ang[0]) / (2 * np.pi))
        return np.max(np.abs(ang - wna.theta(_S, a, n)))

    assert 6.5 < err(0.01) / err(0.005) < 9.5


@pytest.mark.parametrize("n", [2, 3])
def test_forces_satisfy_cartesian_balance(n):
    # eq:elasticaSystemNonDim: theta'' = Fx sin(theta) - Fy cos(theta) holds exactly
    # (identity of App. B's F formulas, round-off only); the force balances
    # Fx' - P sin(theta) = x_tt and Fy' + P cos(theta) = y_tt hold to O(eps^3)
    # since x_tt = O(eps^3): error ratio ~8 on halving eps.
    def err(eps):
        P = n * n - 1 + eps**2
        a = 0.7 * eps
        fx, fy, _ = wna.forces(_S, a, n, P)
        th = wna.theta(_S, a, n)
        ident = np.max(np.abs(_d(th - _S, 2) - (fx * np.sin(th) - fy * np.cos(th))))
        assert ident < 1e-10
        return max(np.max(np.abs(_d(fx) - P * np.sin(th))), np.max(np.abs(_d(fy) + P * np.cos(th))))

    assert 6.5 < err(0.02) / err(0.01) < 9.5


def _shoelace(x, y):
    return 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)


@pytest.mark.parametrize("n", [2, 3, 5])
def test_area_law_error_is_fourth_order(n):
    # eqn:DeltaAPredMSA vs the shoelace area of the reconstructed shape on a fine grid
    # (N = 4096: polygon error ~ (2 pi/N)^2 pi/6 ~ 1e-6 would swamp alpha^4, so we use
    # the exact trigonometric integral 1/2 int (x y' - y x') ds by spectral
    # derivatives instead, exact for these trigonometric polynomials).
    # Halving alpha must divide the error by ~16 (O(alpha^4)).
    def err(a):
        x, y = wna.shape(_S, a, n)
        A = 0.5 * np.mean(x * _d(y) - y * _d(x)) * 2 * np.pi
        return abs(A - wna.area(a, n))

    a = 0.02 / n
    r = err(a) / err(a / 2)
    assert 14.0 < r < 18.0
    # and the polygon (shoelace) area on a fine grid agrees to its O(N^-2) error
    s = _grid(4096)
    x, y = wna.shape(s, a, n)
    assert _shoelace(x, y) == pytest.approx(float(wna.area(a, n)), abs=1e-5)
