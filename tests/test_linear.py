"""Tests of ringbuckle.theory.linear (eq:Sigma, eq:ModeSelection) against independent oracles."""

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from ringbuckle.theory import linear


def test_hand_values():
    # sqrt(2.4*0.5), sqrt(7.2*0.7), 2*3/sqrt(5): 4-digit values from the brief; abs 5e-5
    assert linear.growth_rate(2, 3.5) == pytest.approx(1.0954, abs=5e-5)
    assert linear.growth_rate(3, 8.7) == pytest.approx(2.2450, abs=5e-5)
    assert linear.frequency(2, 0.0) == pytest.approx(2.6833, abs=5e-5)
    assert linear.most_unstable_mode(105)[0] == 7
    assert linear.most_unstable_mode(128)[0] == 8


@pytest.mark.parametrize("n", [2, 3, 4, 7, 20])
def test_hoppe_frequencies_and_critical_pressure(n):
    # Hoppe (1871): omega = n(n^2-1)/sqrt(n^2+1) at P = 0; sigma = 0 at p_n = n^2 - 1.
    assert linear.frequency(n, 0.0) == pytest.approx(n * (n**2 - 1) / np.sqrt(n**2 + 1), rel=1e-14)
    assert linear.growth_rate(n, 0.0) == 0.0
    assert linear.sigma2(n, linear.critical_pressure(n)) == 0.0
    assert linear.sigma2(n, n**2 - 1 + 1e-6) > 0 > linear.sigma2(n, n**2 - 1 - 1e-6)


def test_stable_ring_has_no_mode():
    assert linear.most_unstable_mode(3.0) == (0, 0.0)
    assert linear.most_unstable_mode(-5.0) == (0, 0.0)
    assert list(linear.unstable_modes(3.0)) == []
    assert list(linear.unstable_modes(3.0001)) == [2]
    assert list(linear.unstable_modes(24.5)) == [2, 3, 4, 5]  # 5^2-1 = 24 < 24.5 < 35


@pytest.mark.parametrize("P", [6.0, 10.0, 30.0, 105.0, 256.0, 1e4])
def test_continuous_mode_maximises_sigma2(P):
    # Independent oracle: bounded scalar maximisation of eq:Sigma over real n.
    # xatol 1e-10 on n -> n_c agrees to ~1e-7 (the maximum is quadratic).
    res = minimize_scalar(lambda n: -linear.sigma2(n, P), bounds=(1.0, np.sqrt(P + 1)),
                          method="bounded", options={"xatol": 1e-10})
    assert linear.continuous_mode(P) == pytest.approx(res.x, rel=1e-7)
    # and it is the root of eq:ModeSelection
    assert linear.mode_selection_rhs(linear.continuous_mode(P)) == pytest.approx(P, rel=1e-12)


@pytest.mark.parametrize("P", [3.5, 8.7, 10.4, 10.6, 50.0, 105.0, 128.0, 256.0, 900.0])
def test_integer_maximiser_brute_force(P):
    # Oracle: brute force over n = 2..200.
    ns = np.arange(2, 201)
    s2 = linear.sigma2(ns, P)
    n_star, sig = linear.most_unstable_mode(P)
    assert n_star == ns[np.argmax(s2)]
    assert sig == pytest.approx(np.sqrt(s2.max()), rel=1e-14)
    # n* is one of the two integers around n_c (sigma2 is unimodal in n)
    assert abs(n_star - linear.continuous_mode(P)) < 1.0


def test_vectorised_most_unstable_mode():
    n_star, sig = linear.most_unstable_mode(np.array([2.0, 3.5, 105.0]))
    assert n_star.tolist() == [0, 2, 7]
    assert sig[0] == 0.0 and sig[1] == pytest.approx(np.sqrt(1.2), rel=1e-14)


def test_switch_pressures():
    sw = linear.switch_pressures(12)
    # the brief's values (2-decimal rounding -> abs 5e-3); 10.5 = 50.4/4.8 exactly
    assert sw[:3] == pytest.approx([10.5, 22.29, 38.18], abs=5e-3)
    assert sw[0] == pytest.approx(10.5, rel=1e-14)
    for k, P in enumerate(sw):
        n = k + 2
        # sigma^2 of n and n+1 equal there (relative 1e-12: linear formula, round-off only)
        assert linear.sigma2(n, P) == pytest.approx(linear.sigma2(n + 1, P), rel=1e-12)
        # and n* really switches n -> n+1 across it (brute-force maximiser)
        assert linear.most_unstable_mode(P * (1 - 1e-9))[0] == n
        assert linear.most_unstable_mode(P * (1 + 1e-9))[0] == n + 1
    with pytest.raises(ValueError):
        linear.switch_pressures(2)


def test_asymptotics():
    # eqn:nDim and eqn:sigmaDim: n_c/(P/2)^(1/2) -> 1 and sigma_max/(P/2) -> 1,
    # with the derived corrections n_c^2 = (P+3)/2 + O(1/P), sigma_max = (P-1)/2 + O(1/P).
    for P in [1e3, 1e4, 1e5]:
        nc = linear.continuous_mode(P)
        smax = np.sqrt(linear.sigma2(nc, P))
        assert nc**2 - (P + 3) / 2 == pytest.approx(0.0, abs=10 / P)
        assert smax - (P - 1) / 2 == pytest.approx(0.0, abs=10 / P)
        assert nc / linear.asymptotic_mode(P) == pytest.approx(1.0, abs=2 / P)
        assert smax / linear.asymptotic_sigma_max(P) == pytest.approx(1.0, abs=2 / P)


def test_continuous_mode_rejects_nonpositive():
    with pytest.raises(ValueError):
        linear.continuous_mode(0.0)
    with pytest.raises(ValueError):
        linear.continuous_mode(float("nan"))


def test_most_unstable_mode_without_scipy_optimize_on_switch_pressures():
    # n* switches from n to n+1 where sigma2(n) = sigma2(n+1); just either side of every switch up
    # to n = 60 the brute-force argmax (oracle) must agree with the window of the scipy-free n_c
    # estimate (_continuous_estimate, which must stay within 1 of the brentq root: the window's margin)
    ns = np.arange(2, 400)
    for n in range(2, 60):
        # the switch pressure solves sigma2(n, P) = sigma2(n + 1, P); eq:Sigma is linear in P there
        a, b = n * n, (n + 1) ** 2
        wa, wb = a * (a - 1) / (a + 1), b * (b - 1) / (b + 1)
        p_switch = (wb * (b - 1) - wa * (a - 1)) / (wb - wa)
        for P in (p_switch * (1 - 1e-9), p_switch * (1 + 1e-9)):
            assert abs(linear._continuous_estimate(P) - linear.continuous_mode(P)) < 1e-6
            assert linear.most_unstable_mode(P)[0] == ns[np.argmax(linear.sigma2(ns, P))]


def test_sigma_max_does_not_import_scipy_optimize():
    # a simulate job calls sigma_max once (a run warning); scipy.optimize costs it 0.6 s to import
    import subprocess
    import sys
    code = ("import sys; from ringbuckle.theory import linear; linear.sigma_max(105.0); "
            "print('scipy.optimize' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
