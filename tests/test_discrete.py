"""The box scheme's dispersion relation sigma_h(n, P; N) (model.dispersion) against independent references.

References: the model's own residual (the circle is an equilibrium), the symmetry that
block-diagonalises the linearised operator, a QZ eigensolver, eq:Sigma and Hoppe's
frequencies in the limit N -> oo at the scheme's order (N^-2), and seeded runs of the
nonlinear solver on the same grids.
"""

import numpy as np
import pytest

from ringbuckle.analysis import measure as dg
from ringbuckle.integrate.run import RunParams, simulate
from ringbuckle.model.physics import DiscreteRing
from ringbuckle.model import dispersion as discrete
from ringbuckle.theory import linear


def test_discrete_circle_is_an_equilibrium_of_the_scheme():
    N, P, a = 64, 20.0, 3.0
    z0 = discrete.discrete_circle(N, P)
    ring = DiscreteRing(N, P)
    # zero acceleration: a = a_coef x + h with h = -a_coef x; rounding of O(N) terms of size 1/ds
    r = ring.residual(z0, a, -a * z0[0], -a * z0[1])
    assert np.max(np.abs(r)) < 1e-12


@pytest.mark.parametrize("n", [0, 1, 2, 5, 17, 31])
def test_fourier_modes_block_diagonalise_the_linearised_operator(n):
    # K Q_n = L_n K_n exactly if mode n is invariant (shift + rotation symmetry); rounding only:
    # the projection sums N = 64 products, ~N eps = 1.4e-14 relative, plus the cancellation of
    # the 1/ds entries near Nyquist (2e-13 at n = 31): 1e-12; a wrong frame would give O(1)
    Kh, Mh, res = discrete.mode_pencil(n, 50.0, 64)
    assert res < 1e-12
    # the O(1)-per-mode pencil from one interval is the same matrix
    Kf, Mf = discrete._pencils([n], 50.0, 64)
    assert np.max(np.abs(Kf[0] - Kh)) < 1e-12 * np.max(np.abs(Kh))
    assert np.max(np.abs(Mf[0] - Mh)) < 1e-12 * max(np.max(np.abs(Mh)), 1.0)


@pytest.mark.parametrize("P,N", [(20.0, 64), (256.0, 128), (0.0, 32)])
def test_secant_eigenvalue_matches_qz(P, N):
    from scipy.linalg import eig

    modes = np.arange(2, N // 4)
    got = discrete.sigma2_grid(modes, P, N)
    for n, s2 in zip(modes, got):
        Kh, Mh, _ = discrete.mode_pencil(n, P, N)
        alpha, beta = eig(Kh, Mh, right=False, homogeneous_eigvals=True)
        i = np.argmax(np.abs(beta))           # the one finite eigenvalue
        # well away from Nyquist QZ is accurate to ~1e-12 relative
        assert s2 == pytest.approx((alpha[i] / beta[i]).real, rel=1e-9, abs=1e-9)
        assert np.sum(np.abs(beta) > 1e-12 * np.max(np.abs(alpha))) == 1


@pytest.mark.parametrize("P,modes", [(20.0, [2, 3, 4]), (256.0, [8, 11, 14]), (0.0, [2, 3, 6])])
def test_converges_to_eq_sigma_at_second_order(P, modes):
    # eq:Sigma (at P = 0 Hoppe's frequencies, sigma^2 = -omega^2) as N -> oo; the box scheme is
    # second order, so the error falls 4x per doubling of N up to O(N^-2) relative corrections:
    # measured, the ratio is 3.67 for n = 14 at P = 256 from N = 256 (the N^-4 term of a mode near
    # its onset p_14 = 195), 3.98 from N = 1024; 4 +- 0.1 from N = 1024 (a first-order error: 2)
    modes = np.array(modes)
    exact = linear.sigma2(modes, P)
    if P == 0.0:
        assert np.allclose(-exact, (modes * (modes**2 - 1)) ** 2 / (modes**2 + 1.0), rtol=1e-14)
    err = [np.abs(discrete.sigma2_grid(modes, P, N) / exact - 1) for N in (1024, 2048, 4096)]
    for coarse, fine in zip(err[:-1], err[1:]):
        assert np.all((coarse / fine > 3.9) & (coarse / fine < 4.1)), coarse / fine
    assert np.all(err[-1] < 2e-4)


def test_the_grid_lowers_the_high_modes_issue_values():
    # issue 24's seeded runs at P = 256: sigma_14 -2.29 % at N = 256, -0.55 % at N = 512, -11 % at
    # N = 128; sigma_11 +0.05 % at N = 256 (runs at dt = 1e-3 carry BDF2's +(sigma dt)^2/3 ~ +0.4 %
    # for mode 14: the seeded runs' digits, 0.01 % here)
    e = {N: discrete.relative_error(np.array([11, 14]), 256.0, N) for N in (128, 256, 512)}
    assert e[256][1] == pytest.approx(-0.0230, abs=1e-4)
    assert e[512][1] == pytest.approx(-0.0055, abs=1e-4)
    assert e[128][1] == pytest.approx(-0.111, abs=1e-3)
    assert e[256][0] == pytest.approx(0.0005, abs=1e-4)


def test_bdf2_rate_solves_the_scheme_recurrence():
    # x_j = g^j with rho(g) = (3 - 4/g + 1/g^2)/2 = sigma dt, and the Taylor series sigma (1 + (sigma dt)^2/3)
    sigma, dt = np.array([1.0, 50.0, 127.0]), 1e-3
    g = np.exp(discrete.bdf2_rate(sigma, dt) * dt)
    assert np.allclose((3 - 4 / g + 1 / g**2) / 2, sigma * dt, rtol=1e-12)
    x = sigma * dt
    # next term of the series is O(x^4) relative (x <= 0.127: below 3e-4 of the x^2/3 term)
    assert np.allclose(discrete.bdf2_rate(sigma, dt) / sigma - 1, x**2 / 3, rtol=0.2, atol=1e-12)


@pytest.mark.parametrize("N,n", [(64, 11), (128, 11), (128, 14), (256, 14)])
def test_seeded_runs_grow_at_the_grid_rate(N, n):
    """sigma measured in a seeded run on N nodes is sigma_h (with BDF2's step factor), not sigma."""
    P, dt = 256.0, 1e-4
    sh = float(discrete.growth_rate_grid(n, P, N))
    t_end = round(4.0 / sh, 4)                  # 4 e-folds from alpha0 = 1e-5: alpha^2 effects ~ 1e-7
    r = simulate(RunParams(pressure=P, nodes=N, dt=dt, t_end=t_end, init="mode", mode=n, alpha0=1e-5),
                 progress=False)
    measured = dg.growth_rate_fit(r.t, dg.alpha_num(r.x, r.y, r.s, n), window=(0.0, t_end))
    # fit of a run seeded with the continuum mode shape (not the grid's eigenvector): 5e-5 measured;
    # 2e-4 is below a tenth of the smallest grid effect tested here (1.3 % for n = 11 at N = 64)
    assert measured / discrete.bdf2_rate(sh, dt) - 1 == pytest.approx(0.0, abs=2e-4)
    sigma = float(linear.growth_rate(n, P))
    assert abs(measured / sigma - 1) > 10 * 2e-4 or (N, n) == (128, 11)


def test_growth_from_rest_grid_uses_sigma_h():
    k, t, P, N = np.arange(0, 33), np.array([0.0, 0.01, 0.05]), 256.0, 64
    g = discrete.growth_from_rest_grid(k, t, P, N)
    s2 = discrete.sigma2_grid(np.array([5, 11]), P, N)
    assert np.allclose(g[:, 5], np.cosh(np.sqrt(s2[0]) * t), rtol=1e-14)
    assert np.allclose(g[:, 11], np.cosh(np.sqrt(s2[1]) * t), rtol=1e-14)
    assert np.allclose(g[:, 14], np.cos(np.sqrt(-discrete.sigma2_grid(14, P, N)) * t), rtol=1e-14)
    # outside 2 <= k < N/2 (modes 0, 1 and the Nyquist mode) eq:Sigma is kept
    assert np.allclose(g[:, [0, 1, 32]], linear.growth_from_rest([0, 1, 32], t, P), rtol=1e-14)


def test_coarsest_nodes_is_the_coarsest_that_qualifies():
    P, modes, frac = 256.0, [10, 11, 12], 0.25
    N, err, spread = discrete.coarsest_nodes(P, modes, spread_fraction=frac)
    sig = linear.growth_rate(np.array(modes), P)
    assert spread == pytest.approx(sig.max() - sig.min(), rel=1e-14)
    assert err <= frac * spread
    coarser = N // 2
    worse = np.max(np.abs(discrete.growth_rate_grid(np.array(modes), P, coarser) - sig))
    assert worse > frac * spread


@pytest.mark.parametrize("bad", [dict(n=1), dict(n=32), dict(n=2.5), dict(nodes=4), dict(nodes=64.0),
                                 dict(pressure=float("nan"))])
def test_bad_input_is_a_value_error(bad):
    kw = dict(n=2, pressure=10.0, nodes=64) | bad
    with pytest.raises(ValueError):
        discrete.sigma2_grid(kw["n"], kw["pressure"], kw["nodes"])
