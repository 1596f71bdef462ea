"""The compiled kernels against the numpy/LAPACK reference implementation."""

import numpy as np
from conftest import near_circle_state
import pytest
from scipy.linalg import lapack

from ringbuckle.integrate import _kernels as integrate_kernels
from ringbuckle.model import _kernels as model_kernels
from ringbuckle.model.initial import initial_state
from ringbuckle.model.physics import DiscreteRing
from ringbuckle.integrate.bdf2 import BDF2Stepper

pytestmark = pytest.mark.skipif(not model_kernels.AVAILABLE, reason="numba not installed")


_state = near_circle_state


@pytest.mark.parametrize("n_nodes", [8, 13, 64])
def test_residual_kernel_equals_numpy(n_nodes, rng):
    ring = DiscreteRing(n_nodes, 6.0)
    z = _state(ring, rng)
    a_coef = 9 / (4 * 1e-3**2)
    hx, hy = a_coef * rng.standard_normal((2, n_nodes))
    out = np.empty((6, n_nodes))
    model_kernels.residual(z, a_coef, hx, hy, ring.pressure, ring.ds, out)
    ref = ring.residual(z, a_coef, hx, hy)
    # same operations in a different association order: agreement to a few ulps of the
    # largest term (|hx|/a_coef ~ 1 and 1/ds ~ 10)
    assert np.max(np.abs(out - ref)) < 1e-12


@pytest.mark.parametrize("n_nodes", [8, 13, 64])
def test_band_lu_and_solve_equal_lapack(n_nodes, rng):
    ring = DiscreteRing(n_nodes, 6.0)
    z = _state(ring, rng)
    a_coef = 9 / (4 * 1e-2**2)
    ab = np.zeros((ring.band_rows, ring.size), order="F")
    model_kernels.jacobian_band(z, a_coef, ring.pressure, ring.ds, ring._flat_2d, ab.reshape(-1, order="F"))
    # same entries up to the rounding of 1/(a_coef ds) computed as (1/a_coef)(1/ds)
    np.testing.assert_allclose(ab, ring.jacobian_band(z, a_coef), rtol=4e-16, atol=0)
    lu_ref, piv_ref, info = lapack.dgbtrf(ab.copy(order="F"), ring.kl, ring.ku)
    ipiv = np.zeros(ring.size, dtype=np.int64)
    assert integrate_kernels.band_lu(ab, ring.kl, ring.ku, ipiv) == 0 and info == 0
    assert np.array_equal(ipiv, piv_ref)                           # same pivots as dgbtf2
    np.testing.assert_allclose(ab, lu_ref, rtol=1e-12, atol=1e-14)
    b = rng.standard_normal(ring.size)
    x = b.copy()
    integrate_kernels.band_solve(ab, ring.kl, ring.ku, ipiv, x)
    x_ref, _ = lapack.dgbtrs(lu_ref, ring.kl, ring.ku, b, piv_ref)
    np.testing.assert_allclose(x, x_ref, rtol=1e-10, atol=1e-12 * np.max(np.abs(x_ref)))


def test_compiled_and_lapack_paths_agree_over_a_run():
    ring = DiscreteRing(64, 20.0)
    z0 = initial_state(ring, "noise", eps=5e-3, seed=4)
    a = BDF2Stepper(ring, z0, 2e-3, compiled=True)
    b = BDF2Stepper(ring, z0, 2e-3, compiled=False)
    for _ in range(100):
        a.step()
        b.step()
    # both converge each step to the Newton tolerance; the difference stays at
    # rounding level times the growth of the instability over 100 steps
    assert np.max(np.abs(a.z[:4] - b.z[:4])) < 1e-10


def test_contact_sweep_equals_kdtree(rng):
    from ringbuckle.model import contact

    s = np.linspace(0, 2 * np.pi, 300, endpoint=False)
    r = 1 - 0.99 * np.cos(s) ** 2 + 0.002 * rng.standard_normal(300)
    x, y = r * np.cos(s), 0.8 * r * np.sin(s)
    fast = contact.min_separation(x, y, 0.02)
    try:
        contact._kernels.AVAILABLE = False
        slow = contact.min_separation(x, y, 0.02)
    finally:
        contact._kernels.AVAILABLE = True
    assert fast[0] == pytest.approx(slow[0], rel=1e-12)


@pytest.mark.parametrize("kl,ku", [(7, 10), (2, 3), (5, 1)])
def test_band_lu_and_solve_equal_lapack_for_any_widths(kl, ku, rng):
    # the ring's widths (compiled as constants) and others (the same code with
    # variable widths): same pivots, same factors and same solution as LAPACK, to the bit
    n = 40
    ab = np.zeros((2 * kl + ku + 1, n), order="F")
    ab[kl:] = rng.standard_normal((kl + ku + 1, n))
    ab[kl + ku + 1:, ::3] = 0.0                      # some structural zeros (skipped updates)
    lu_ref, piv_ref, info = lapack.dgbtrf(ab.copy(order="F"), kl, ku)
    ipiv = np.zeros(n, dtype=np.int64)
    assert integrate_kernels.band_lu(ab, kl, ku, ipiv) == 0 and info == 0
    assert np.array_equal(ipiv, piv_ref)
    np.testing.assert_allclose(ab, lu_ref, rtol=1e-13, atol=1e-14)
    b = rng.standard_normal(n)
    x = b.copy()
    integrate_kernels.band_solve(ab, kl, ku, ipiv, x)
    x_ref, _ = lapack.dgbtrs(lu_ref, kl, ku, b, piv_ref)
    np.testing.assert_allclose(x, x_ref, rtol=1e-10, atol=1e-12 * np.max(np.abs(x_ref)))


@pytest.mark.parametrize("kl,ku", [(7, 10), (2, 3)])
def test_band_solve_exact_with_zero_entries(kl, ku, rng):
    # a unit upper-triangular band with entries in {-1, 0, 1} and an integer right-hand
    # side: every operation is exact, so the solve equals LAPACK's bit for bit, and exact
    # zeros appear on the way (the branches that skip a zero column of the update)
    n = 30
    kv = kl + ku
    ab = np.zeros((2 * kl + ku + 1, n), order="F")
    ab[kl:kv] = rng.choice([-1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0], size=(ku, n))
    ab[kv] = 1.0
    ipiv = np.arange(n, dtype=np.int64)
    b = rng.choice([-1.0, 0.0, 0.0, 1.0], size=n)
    x = b.copy()
    integrate_kernels.band_solve(ab, kl, ku, ipiv, x)
    x_ref, _ = lapack.dgbtrs(ab, kl, ku, b, ipiv.astype(np.int32))
    assert np.max(np.abs(x_ref)) < 2.0**40
    assert np.array_equal(x, x_ref)
    assert np.count_nonzero(x == 0.0) > 5


@pytest.mark.parametrize("nodes", [16, 256])
def test_rest_force_tension_solves_the_tangential_equation(nodes):
    # initial.rest_force solves lambda'' - kappa^2 lambda = kappa^4 - 3 kappa'^2 - 4 kappa kappa'' + P kappa
    # (eq:GOE-Polar-End at rest) with the compiled cyclic Thomas + Sherman-Morrison solve; reference:
    # numpy's dense LU of the same periodic system. Conditioning ~ N^2: 1e-10 relative at N = 256
    from ringbuckle.model import initial
    from ringbuckle.model.physics import DiscreteRing
    P = 32.0
    ring = DiscreteRing(nodes, P)
    z = initial.initial_state(ring, "noise", eps=5e-3, seed=3)
    theta, kappa = z[2], z[3]
    fx, fy = initial.rest_force(theta, kappa, P)
    ds = 2 * np.pi / nodes
    kp = (np.roll(kappa, -1) - np.roll(kappa, 1)) / (2 * ds)
    kpp = (np.roll(kappa, -1) - 2 * kappa + np.roll(kappa, 1)) / ds**2
    A = np.diag(-2 / ds**2 - kappa**2) + (np.eye(nodes, k=1) + np.eye(nodes, k=-1)
                                          + np.eye(nodes, k=nodes - 1) + np.eye(nodes, k=1 - nodes)) / ds**2
    lam = np.linalg.solve(A, kappa**4 - 3 * kp**2 - 4 * kappa * kpp + P * kappa)
    t_x, t_y = np.cos(theta), np.sin(theta)
    assert np.allclose(fx, kp * t_y + (kappa**2 + lam) * t_x, rtol=0, atol=1e-10 * np.max(np.abs(fx)))
    assert np.allclose(fy, -kp * t_x + (kappa**2 + lam) * t_y, rtol=0, atol=1e-10 * np.max(np.abs(fy)))
    # the circle: lambda = -P - 1 and F = -P t (the docstring's closed form)
    circ = initial.initial_state(ring, "noise", eps=0.0, seed=0)
    fx0, fy0 = initial.rest_force(circ[2], circ[3], P)
    assert np.allclose(fx0, -P * np.cos(circ[2]), atol=1e-9 * P) and np.allclose(fy0, -P * np.sin(circ[2]), atol=1e-9 * P)


@pytest.mark.parametrize("nodes,pressure", [(64, 8.0), (256, 128.0)])
def test_compiled_lowpass_rms_is_the_error_norms_rms(nodes, pressure, rng):
    # control.StepError's compiled direct DFT over k <= k_c against ErrorNorm.rms (numpy's rfft,
    # Parseval): the same quantity summed in another order, so agreement to a few ulp
    from ringbuckle.integrate import control
    err = rng.standard_normal((2, nodes)) * 1e-6
    err += 1e-5 * np.cos(3 * 2 * np.pi * np.arange(nodes) / nodes)   # a resolved mode on top
    compiled, ref = control.StepError(nodes, pressure, compiled=True), control.StepError(nodes, pressure)
    compiled.observe(err)
    ref.observe(err)
    assert compiled.last == pytest.approx(ref.last, rel=1e-13)
