r"""The discrete dispersion relation :math:`\sigma_h(n, P; N)` of the box scheme (Appendix A).

The solver does not integrate `eq:Sigma`'s continuum ring but the box scheme of
Appendix A (`eq:a`–`eq:z`, :class:`ringbuckle.model.physics.DiscreteRing`) on N
nodes. Its circle is an exact equilibrium: with :math:`\Delta s = 2\pi/N` and
:math:`R_h = (\Delta s/2)/\sin(\Delta s/2)`,

.. math::

    (x_i, y_i) = R_h(\sin s_i, -\cos s_i),\quad \theta_i = s_i,\quad \kappa_i = 1,\quad
    \mathbf F_i = -P R_h(\cos s_i, \sin s_i)

satisfies every equation with zero acceleration (chords :math:`2R_h\sin(\Delta s/2) =
\Delta s`). Linearising the scheme about it, in time continuously (the spatial
semi-discretisation: the accelerations of `eq:z` are
:math:`\ddot x_{i+1/2} = (\ddot x_i + \ddot x_{i+1})/2`), a perturbation
:math:`\delta z\,e^{\sigma t}` solves

.. math:: K\,\delta z = \sigma^2 M\,\delta z,

with :math:`K` the Jacobian of the static residual and :math:`M` that of the
midpoint acceleration. The model's Jacobian is exactly this pencil: the scaled
residual's momentum rows are :math:`(K z)/a - M z` for a BDF acceleration
:math:`a = a_{\rm coef}x + h`, so ``jacobian_values`` at two values of
``a_coef`` gives K and M (nothing here re-derives the scheme; what is tested is
the result).

The circle is invariant under the shift :math:`i \to i+1` combined with a
rotation by :math:`\Delta s`. In the local frame of each node
(:math:`\mathbf e_t = (\cos s_i, \sin s_i)`, :math:`\mathbf e_r = (\sin s_i, -\cos s_i)`)
and the midpoint frame of each interval, the pencil is therefore block-diagonal in
discrete Fourier modes :math:`e^{\mathrm i n s_i}`: for each n a 6 × 6 pencil
:math:`\hat K(n) - \sigma^2\hat M(n)` (unknowns :math:`\delta\theta, \delta\kappa,
\hat u_t, \hat u_r, \hat F_t, \hat F_r`), whose one finite eigenvalue for
:math:`2 \le n < N/2` is :math:`\sigma_h^2(n, P; N)` (M has rank 2 and the
inextensibility constraint leaves one degree of freedom per mode, as in the
continuum). Modes 0 and 1 are the rigid motions and the uniform breathing
(:math:`\sigma^2 = 0` or a constraint).

As :math:`N \to \infty`, :math:`\sigma_h^2 \to \sigma^2` of `eq:Sigma` with an error
:math:`O((n\Delta s)^2)` (second-order box scheme); at P = 0 the limit is Hoppe's
frequencies :math:`\omega^2 = n^2(n^2-1)^2/(n^2+1)`. Measured: the grid lowers the
growth rate of high modes (mode 14 at P = 256: −2.30 % at N = 256, −0.55 % at N = 512, −11 % at N = 128) and
slightly raises the low ones (+0.1 to +0.8 % for n = 3-10 at N = 128).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from ..theory import linear

__all__ = ["discrete_circle", "mode_pencil", "sigma2_grid", "growth_rate_grid", "relative_error",
           "coarsest_nodes", "growth_from_rest_grid", "bdf2_rate"]


def _check_nodes(nodes):
    if isinstance(nodes, bool) or not isinstance(nodes, (int, np.integer)) or int(nodes) < 8:
        raise ValueError(f"nodes must be an integer >= 8, got {nodes!r}")
    return int(nodes)


def _check_pressure(pressure):
    P = float(pressure)
    if not math.isfinite(P):
        raise ValueError(f"pressure must be finite, got {pressure!r}")
    return P


def discrete_circle(nodes, pressure):
    r"""The box scheme's pressurised circle, shape (6, N): an exact static equilibrium (see module)."""
    nodes = _check_nodes(nodes)
    P = _check_pressure(pressure)
    ds = 2.0 * np.pi / nodes
    s = ds * np.arange(nodes)
    R = 0.5 * ds / math.sin(0.5 * ds)
    return np.array([R * np.sin(s), -R * np.cos(s), s, np.ones(nodes),
                     -P * R * np.cos(s), -P * R * np.sin(s)])


@functools.lru_cache(maxsize=64)
def _operators(nodes, pressure):
    """Sparse K and M at the discrete circle, the whole operator that :func:`mode_pencil` projects.

    Var-major ordering: rows e*N + i, columns k*N + j (that of ``DiscreteRing.jacobian_dense``).
    """
    from scipy import sparse

    from .physics import _PATTERN, DiscreteRing

    ring = DiscreteRing(nodes, pressure)
    z0 = discrete_circle(nodes, pressure)
    v1 = ring.jacobian_values(z0, 1.0)
    v2 = ring.jacobian_values(z0, 2.0)
    momentum = np.array([e >= 4 for e, _, _ in _PATTERN])[:, None]
    # scaled momentum rows are K/a - M: K = 2 (J1 - J2), M = J1 - 2 J2 there; other rows are K
    K = np.where(momentum, 2.0 * (v1 - v2), v1)
    M = np.where(momentum, v1 - 2.0 * v2, 0.0)
    iv = np.arange(nodes)
    rows = np.concatenate([e * nodes + iv for e, _, _ in _PATTERN])
    cols = np.concatenate([k * nodes + (iv if side == 0 else np.roll(iv, -1)) for _, k, side in _PATTERN])
    shape = (6 * nodes, 6 * nodes)
    return (sparse.csr_matrix((K.ravel(), (rows, cols)), shape=shape),
            sparse.csr_matrix((M.ravel(), (rows, cols)), shape=shape))


def _bases(nodes, n):
    """Trial (6N, 6) and test (6N, 6) bases of mode n, in the var-major ordering of physics.py.

    Trial columns (unknowns at the nodes, local frame of node i, times e^{i n s_i}):
    delta theta, delta kappa, u_t, u_r, F_t, F_r. Test columns (equations on the intervals,
    midpoint frame, times e^{i n s_{i+1/2}}): eq:a/eq:b along e_t and e_r, eq:c, the moment
    equation, the momentum equations along e_t and e_r.
    """
    X, Y, TH, KA, FX, FY = range(6)
    ds = 2.0 * np.pi / nodes
    s = ds * np.arange(nodes)
    sm = s + 0.5 * ds

    def basis(angle, scalars, vectors):
        ph = np.exp(1j * n * angle)
        c, si = np.cos(angle) * ph, np.sin(angle) * ph
        B = np.zeros((6, nodes, 6), dtype=complex)
        B[scalars[0], :, 2], B[scalars[1], :, 3] = ph, ph
        for col, (a, b) in zip((0, 4), vectors):
            B[a, :, col], B[b, :, col] = c, si            # e_t = (cos, sin)
            B[a, :, col + 1], B[b, :, col + 1] = si, -c   # e_r = (sin, -cos)
        return B

    # column order: (vector 1: t, r), (scalar, scalar), (vector 2: t, r)
    Q = basis(s, (TH, KA), ((X, Y), (FX, FY)))
    L = basis(sm, (2, 3), ((0, 1), (4, 5)))
    return Q.reshape(6 * nodes, 6), L.reshape(6 * nodes, 6)


def mode_pencil(n, pressure, nodes):
    r"""The 6 × 6 pencil :math:`(\hat K(n), \hat M(n))` of mode n, with the block residual.

    :math:`\hat K = L^H K Q / N`, :math:`\hat M = L^H M Q / N` for the trial basis Q of mode
    n (local-frame fields times :math:`e^{\mathrm i n s_i}`) and the test basis L (midpoint
    frame times :math:`e^{\mathrm i n s_{i+1/2}}`). ``residual`` is
    :math:`\max|KQ - L\hat K|/\max|KQ|` (same for M): zero to rounding iff the mode block
    diagonalises the operator, as the symmetry says it must.
    """
    nodes = _check_nodes(nodes)
    K, M = _operators(nodes, _check_pressure(pressure))
    Q, L = _bases(nodes, int(n))
    KQ, MQ = K @ Q, M @ Q
    Kh = L.conj().T @ KQ / nodes
    Mh = L.conj().T @ MQ / nodes
    res = max(np.abs(KQ - L @ Kh).max() / max(np.abs(KQ).max(), 1e-300),
              np.abs(MQ - L @ Mh).max() / max(np.abs(MQ).max(), 1e-300))
    return Kh, Mh, float(res)


@functools.lru_cache(maxsize=64)
def _interval_blocks(nodes, pressure):
    """6 x 6 blocks (equation x variable) of K and M on interval 0, for node 0 and node 1."""
    from .physics import _PATTERN, DiscreteRing

    ring = DiscreteRing(nodes, pressure)
    z0 = discrete_circle(nodes, pressure)
    v1 = ring.jacobian_values(z0, 1.0)[:, 0]
    v2 = ring.jacobian_values(z0, 2.0)[:, 0]
    K = np.zeros((2, 6, 6))
    M = np.zeros((2, 6, 6))
    for row, (e, k, side) in enumerate(_PATTERN):
        if e >= 4:      # scaled momentum rows are K/a - M
            K[side, e, k] += 2.0 * (v1[row] - v2[row])
            M[side, e, k] += v1[row] - 2.0 * v2[row]
        else:
            K[side, e, k] += v1[row]
    return K, M


def _pencils(modes, pressure, nodes):
    r"""Stacked mode pencils (len(modes), 6, 6) from one interval (O(1) per mode).

    By the shift-and-rotate invariance every interval contributes the same to
    :math:`L^H K Q / N` (:func:`mode_pencil`), so the pencil is interval 0's:
    :math:`\hat K = L_0^H (K_0 Q_0 + K_1 Q_1)`, with :math:`Q_j` the trial basis at node j
    and :math:`L_0` the test basis at the midpoint of interval 0.
    """
    n = np.asarray(modes, dtype=float)[:, None, None]
    ds = 2.0 * np.pi / nodes

    def local(angle, scalars, vectors):
        ph = np.exp(1j * n[:, 0, 0] * angle)
        c, si = math.cos(angle) * ph, math.sin(angle) * ph
        B = np.zeros((n.shape[0], 6, 6), dtype=complex)
        B[:, scalars[0], 2], B[:, scalars[1], 3] = ph, ph
        for col, (a, b) in zip((0, 4), vectors):
            B[:, a, col], B[:, b, col] = c, si
            B[:, a, col + 1], B[:, b, col + 1] = si, -c
        return B

    X, Y, TH, KA, FX, FY = range(6)
    Q0 = local(0.0, (TH, KA), ((X, Y), (FX, FY)))
    Q1 = local(ds, (TH, KA), ((X, Y), (FX, FY)))
    L0 = local(0.5 * ds, (2, 3), ((0, 1), (4, 5)))
    Kb, Mb = _interval_blocks(nodes, pressure)
    LH = np.conj(np.swapaxes(L0, 1, 2))
    return LH @ (Kb[0] @ Q0 + Kb[1] @ Q1), LH @ (Mb[0] @ Q0 + Mb[1] @ Q1)


def _sigma2_modes(modes, pressure, nodes):
    r"""The one finite eigenvalue of each mode pencil, from :math:`f(\lambda)=\det(\hat K-\lambda\hat M)`.

    f is linear in :math:`\lambda` (M has rank 2, but the constraints leave one degree of
    freedom per mode), so :math:`\lambda = -f(0)\,\lambda_s/(f(\lambda_s)-f(0))` for any
    :math:`\lambda_s`. A QZ eigensolver returns the finite eigenvalue with a tiny beta near
    the Nyquist mode, where :math:`|\sigma_h^2|` grows without bound (the midpoint average
    has the symbol :math:`\cos(n\Delta s/2)`); the secant is refined with :math:`\lambda_s`
    at the previous estimate, where it is well conditioned.
    """
    modes = np.asarray(modes, dtype=int)
    Kh, Mh = _pencils(modes, pressure, nodes)
    f0 = np.linalg.det(Kh)
    lam = np.abs(linear.sigma2(modes, pressure)) + 1.0
    for _ in range(3):
        f1 = np.linalg.det(Kh - lam[:, None, None] * Mh)
        if np.any(f1 == f0):
            raise ArithmeticError(f"N = {nodes}: a mode pencil has no finite eigenvalue")
        new = (-f0 * lam / (f1 - f0)).real
        lam = np.where(new == 0.0, 1.0, new)
    return np.where(new == 0.0, 0.0, lam)


@functools.lru_cache(maxsize=256)
def _sigma2_table(pressure, nodes):
    """sigma_h^2 of modes 0 .. N//2 (0 for modes 0, 1 and the Nyquist mode, which carry no shape)."""
    out = np.zeros(nodes // 2 + 1)
    modes = np.arange(2, (nodes - 1) // 2 + 1)
    out[modes] = _sigma2_modes(modes, pressure, nodes)
    out.flags.writeable = False
    return out


def sigma2_grid(n, pressure, nodes):
    r"""Squared growth rate :math:`\sigma_h^2(n, P; N)` of the box scheme (module docstring).

    ``n`` an integer or integer array with :math:`2 \le n < N/2`; cached per (P, N), so a
    table over all modes costs N/2 stacked 6 × 6 determinants (all modes of N = 4096 in ~0.05 s).
    """
    nodes = _check_nodes(nodes)
    P = _check_pressure(pressure)
    n_arr = np.asarray(n)
    if n_arr.dtype.kind not in "iu" and not np.all(n_arr == np.round(n_arr)):
        raise ValueError(f"n must be integer mode numbers, got {n!r}")
    n_arr = n_arr.astype(int)
    if np.any(n_arr < 2) or np.any(2 * n_arr >= nodes):
        raise ValueError(f"modes must satisfy 2 <= n < N/2 = {nodes / 2:g}, got {n!r}")
    return _sigma2_table(P, nodes)[n_arr]


def growth_rate_grid(n, pressure, nodes):
    r""":math:`\sigma_h = \sqrt{\max(\sigma_h^2, 0)}`, the box scheme's growth rate."""
    return np.sqrt(np.maximum(sigma2_grid(n, pressure, nodes), 0.0))


def relative_error(n, pressure, nodes):
    r""":math:`\sigma_h/\sigma - 1` of unstable modes (`eq:Sigma`): the grid's growth-rate error."""
    return growth_rate_grid(n, pressure, nodes) / linear.growth_rate(n, pressure) - 1.0


def growth_from_rest_grid(k, t, pressure, nodes):
    r"""As :func:`ringbuckle.theory.linear.growth_from_rest` with :math:`\sigma_h^2` for
    :math:`2\le k<N/2` (other k: :math:`\sigma^2` of `eq:Sigma`; the predictions drop 0 and 1).

    Returns ndarray (T, K).
    """
    k = np.atleast_1d(np.asarray(k, dtype=int))
    t = np.atleast_1d(np.asarray(t, dtype=float))[:, None]
    s2 = linear.sigma2(k, float(pressure))
    inside = (k >= 2) & (2 * k < int(nodes))
    s2[inside] = sigma2_grid(k[inside], pressure, nodes)
    s2 = s2[None, :]
    grow = np.cosh(np.sqrt(np.maximum(s2, 0.0)) * t)
    osc = np.cos(np.sqrt(np.maximum(-s2, 0.0)) * t)
    return np.where(s2 > 0, grow, osc)


def coarsest_nodes(pressure, modes, spread_fraction=0.25, candidates=(64, 128, 256, 512, 1024, 2048)):
    r"""The coarsest N whose growth-rate error on ``modes`` stays below a fraction of their spread.

    The competing modes' growth rates spread over
    :math:`\Delta\sigma = \max\sigma - \min\sigma` (`eq:Sigma`); the grid is fine enough
    when :math:`\max|\sigma_h - \sigma| \le` ``spread_fraction`` :math:`\cdot\Delta\sigma`,
    so that the grid cannot reorder modes whose rates differ by more than that share.
    Returns (N, max error, spread); N is None if no candidate qualifies.
    """
    modes = np.asarray(sorted(set(int(m) for m in modes)))
    sig = linear.growth_rate(modes, pressure)
    spread = float(sig.max() - sig.min())
    err = np.nan
    for N in candidates:
        if 2 * modes.max() >= N:
            continue
        err = float(np.max(np.abs(growth_rate_grid(modes, pressure, N) - sig)))
        if err <= spread_fraction * spread:
            return int(N), err, spread
    return None, err, spread


def bdf2_rate(sigma, dt):
    r"""Growth rate per unit time of a mode of rate :math:`\sigma` under BDF2 with a constant step.

    The pipeline's stepper applies `eq:vxdef` twice, :math:`a_j = \rho(E)^2 x_j/\Delta t^2`
    with :math:`\rho(g) = (3 - 4g^{-1} + g^{-2})/2`; a mode :math:`x_j \propto g^j` of
    :math:`\ddot x = \sigma^2 x` has :math:`\rho(g) = \sigma\Delta t`, whose growing root is
    :math:`g = 1/(2 - \sqrt{1 + 2\sigma\Delta t})`. Returns :math:`\ln g/\Delta t =
    \sigma\,(1 + (\sigma\Delta t)^2/3 + O(\Delta t^3))`: the time step *raises* the rate.
    """
    x = np.asarray(sigma, dtype=float) * float(dt)
    return -np.log(2.0 - np.sqrt(1.0 + 2.0 * x)) / float(dt)
