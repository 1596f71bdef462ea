"""The paper's printed formulas evaluated as printed, against independent references."""

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import elliprf, ellipkinc

from ringbuckle.analysis import measure
from ringbuckle.theory import printed, wna


@pytest.mark.parametrize("xyz", [(1.0, 2.0, 3.0), (0.0, 0.5, 1.0), (1 + 2j, 3 - 1j, 0.5), (-0.7 + 0.1j, 1.0, 2.0)])
def test_carlson_rf_matches_scipy(xyz):
    # scipy's elliprf (Carlson's algorithm, independent code) off the cut; agreement to rounding
    assert printed.carlson_rf(*xyz) == pytest.approx(complex(elliprf(*xyz)), rel=1e-13)


def test_elliptic_f_real_amplitude_matches_scipy():
    phi = np.linspace(0.05, 1.5, 9)
    # scipy.special.ellipkinc is an independent real implementation
    assert np.allclose(printed.elliptic_f(phi, 0.3).real, ellipkinc(phi, 0.3), rtol=1e-13, atol=0)


def test_elliptic_f_on_the_cut_is_the_path_integral():
    # F(pi/2 + i y) = K(m) + i int_0^y (1 - m cosh^2)^(-1/2): the continuation along Re(phi) = pi/2
    m, y = 0.1 / 0.9, 0.8
    path = quad(lambda t: 1 / np.sqrt(1 - m * np.cosh(t) ** 2), 0, y, epsabs=1e-14, epsrel=1e-14)[0]
    f = complex(printed.elliptic_f(np.pi / 2 + 1j * y, m))
    assert f.real == pytest.approx(ellipkinc(np.pi / 2, m), rel=1e-13)
    assert f.imag == pytest.approx(path, rel=1e-12)


@pytest.mark.parametrize("mu", [1e-3, 1e-2, 1e-1, 0.3, 0.45])
def test_printed_elliptic_formula_is_the_real_dn_solution(mu):
    # eqn:EllipticIntegrals as printed (complex terms) must give the real time at which the real
    # Jacobi-dn solution (wna.amplitude_rescaled, checked against DOP853 in test_wna) reaches alpha;
    # 1e-10: rounding amplified by F near the turning point, far below any formula error
    T = wna.period_rescaled(mu)
    t = np.linspace(0.02, 0.49 * T, 40)
    tp = printed.printed_time(wna.amplitude_rescaled(t, mu), mu)
    assert np.max(np.abs(tp.imag)) < 1e-10
    assert np.max(np.abs(tp.real - t)) < 1e-10
    # and the printed period is 2 K(m') / (1 - mu)^(1/2) (docs/paper_formulas.md, item 13)
    assert complex(printed.printed_period(mu)) == pytest.approx(T, rel=1e-12)


def test_printed_time_rejects_mu_outside_the_growing_case():
    with pytest.raises(ValueError):
        printed.printed_time(1.5, 0.7)


@pytest.mark.parametrize("n", [2, 3, 5])
def test_naive_area_is_the_quadrature_of_the_linear_shape(n):
    # the paper's A = 1/2 int (1 + u)^2 ds with u = alpha sin ns, by periodic trapezoid quadrature
    # (exact for this trigonometric polynomial on 64 points); the naive area grows: positive
    s = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    for a in (0.01, 0.05):
        area = 0.5 * np.sum((1 + a * np.sin(n * s)) ** 2) * (2 * np.pi / s.size)
        assert (area - np.pi) / np.pi == pytest.approx(float(printed.naive_area_change(a, n)), rel=1e-12)
        assert area > np.pi


@pytest.mark.parametrize("n", [2, 3, 4])
def test_mean_radius_of_the_second_order_shape(n):
    # mean |r| of eq:yst by quadrature on 4096 points; the alpha^2 coefficient by Richardson on two
    # amplitudes (the remainder is O(alpha^4), removed by the 4:1 combination to O(alpha^6))
    s = np.linspace(0, 2 * np.pi, 4096, endpoint=False)

    def dr(a):
        x, y = wna.shape(s, a, n)
        return measure.mean_radius(x, y) - 1.0

    a = 1e-2
    k2 = (4 * dr(a) / a**2 - dr(2 * a) / (2 * a) ** 2) / 3
    assert k2 == pytest.approx(float(printed.mean_radius_change(1.0, n)), rel=1e-6)
