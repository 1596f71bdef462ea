"""The discrete system of Appendix A: Jacobian, band layout, equilibrium."""

import numpy as np
from conftest import near_circle_state
import pytest

from ringbuckle.model.physics import DiscreteRing


_state = near_circle_state


@pytest.mark.parametrize("n_nodes", [8, 9, 16])
def test_jacobian_matches_finite_differences(n_nodes, rng):
    ring = DiscreteRing(n_nodes, 5.0)
    z = _state(ring, rng)
    a_coef = 9.0 / (4.0 * 1e-2**2)
    hx, hy = a_coef * rng.standard_normal((2, n_nodes))
    J = ring.jacobian_dense(z, a_coef)
    h = 1e-6
    Jfd = np.empty_like(J)
    flat = z.ravel()
    for k in range(flat.size):
        zp, zm = flat.copy(), flat.copy()
        zp[k] += h
        zm[k] -= h
        Jfd[:, k] = (ring.residual(zp.reshape(z.shape), a_coef, hx, hy)
                     - ring.residual(zm.reshape(z.shape), a_coef, hx, hy)).ravel() / (2 * h)
    # central differences: truncation O(h^2 |R'''|) ~ 1e-12, rounding ~ eps |R| / h ~ 1e-9
    # relative to the largest entry (1/ds); 1e-7 leaves two orders of margin.
    assert np.max(np.abs(J - Jfd)) <= 1e-7 * np.max(np.abs(J))


@pytest.mark.parametrize("n_nodes", [8, 11, 64])
def test_band_solve_equals_dense_solve(n_nodes, rng):
    from scipy.linalg import lapack

    ring = DiscreteRing(n_nodes, 8.0)
    z = _state(ring, rng)
    a_coef = 9.0 / (4.0 * 0.01**2)
    J = ring.jacobian_dense(z, a_coef)
    b = rng.standard_normal((6, n_nodes))
    lu, piv, info = lapack.dgbtrf(ring.jacobian_band(z, a_coef), ring.kl, ring.ku)
    assert info == 0
    sol, _ = lapack.dgbtrs(lu, ring.kl, ring.ku, ring.residual_to_vector(b), piv)
    x_band = ring.unknowns_from_vector(sol).ravel()
    x_dense = np.linalg.solve(J, b.ravel())
    # both are backward stable: agreement to cond(J) * eps (cond ~ 1e5 here)
    assert np.max(np.abs(x_band - x_dense)) <= 1e-9 * np.max(np.abs(x_dense))
    # O(N) factorisation: the bandwidth does not grow with N
    assert (ring.kl, ring.ku) == (DiscreteRing(4 * n_nodes, 8.0).kl, DiscreteRing(4 * n_nodes, 8.0).ku)
    assert ring.kl + ring.ku < 6 * 4     # within two 6-blocks of the diagonal


def test_regular_polygon_is_discrete_equilibrium():
    """The pressurised polygon with chords ds and F = -P R t (R = ds / 2 sin(ds/2)) solves
    eq:a-eq:z at rest exactly: the derivation is in ringbuckle.model.initial.equilibrium_force."""
    n, P = 32, 7.0
    ring = DiscreteRing(n, P)
    ds = ring.ds
    R = ds / (2 * np.sin(ds / 2))
    th = ring.s + 0.3
    mid = th + ds / 2
    x = np.concatenate([[0.0], np.cumsum(ds * np.cos(mid))[:-1]])
    y = np.concatenate([[0.0], np.cumsum(ds * np.sin(mid))[:-1]])
    z = np.array([x, y, th, np.ones(n), -P * R * np.cos(th), -P * R * np.sin(th)])
    a_coef = 9.0 / (4.0 * 1e-3**2)
    hx, hy = -a_coef * x, -a_coef * y          # acceleration zero at rest
    res = ring.residual(z, a_coef, hx, hy)
    assert np.max(np.abs(res)) < 1e-12
