r"""The ring as a closed chain of inextensible chords: the physics RATTLE integrates.

RATTLE (:mod:`~ringbuckle.integrate.rattle`) needs a Lagrangian, not the box
scheme's first-order system `eq:a`–`eq:z`, so here the ring is a closed chain
of N point masses :math:`\bm q_i` (mass :math:`\Delta s`, at :math:`s_i =
i\Delta s`) joined by N chords of fixed length :math:`\Delta s` (the
constraints :math:`g_i = \tfrac12(|\bm e_i|^2 - \Delta s^2) = 0`,
:math:`\bm e_i = \bm q_{i+1} - \bm q_i`; on the box scheme's grid
`eq:a`–`eq:b` say exactly the same: every chord has length Δs): a different
discretisation of the same continuum. The discrete Lagrangian is

.. math::

    L_h = \tfrac12\Delta s\sum_i|\dot{\bm q}_i|^2 - B_h - P A_h,\qquad
    B_h = \frac{1}{2\Delta s}\sum_i\varphi_i^2,\qquad
    A_h = \tfrac12\sum_i(x_iy_{i+1} - x_{i+1}y_i),

with :math:`\varphi_i` the turning angle between chords i−1 and i (the
discrete curvature :math:`\kappa_i = \varphi_i/\Delta s`, the discrete elastic
rod of Bergou et al. 2008 with the angle itself as the bending measure) and
:math:`A_h` the shoelace area: the pressure is conservative, the gradient of
:math:`P A` (`eq:GOE`'s :math:`P\bm n` is :math:`-P\,\delta A/\delta\bm r`).
Its Euler--Lagrange equations are a consistent O(Δs²) discretisation of
`eq:GOE`: with the turning angle as bending measure the multiplier of the
chord constraint is the tangential force :math:`\mathbf F\cdot\bm t = \lambda +
\kappa^2` of `eq:Force` (because :math:`\bm r'''' = (\theta''\bm n)' -
(\kappa^2\bm t)'` on :math:`|\bm r'| = 1`), so the paper's tension is
recovered as :math:`\lambda = \Lambda - \kappa^2`. The convergence to the
continuum (σ of `eq:Sigma`, Hoppe's frequencies) is measured in
``tests/test_geometric.py`` and ``benchmarks/geometric.py``: O(Δs²).

Tension (:func:`state_tension`): the multiplier *of the state* :math:`(q, v)`
(the index-1 formula, :math:`\ddot g = 0`: :math:`G M^{-1}G^T\Lambda = -G
M^{-1}\nabla U + (|\dot{\bm e}_j|^2)_j`), a smooth function of the state, so a
step-alternating part in it can only come from the state itself. The nodal
fields of a run file (:func:`chain_fields`): θ the bisector of the two chords at
a node, κ = φ/Δs, and :math:`\mathbf F = (\lambda + \kappa^2)\bm t - \kappa'\bm
n` (`eq:Force`, κ' by central differences), so that
:meth:`~ringbuckle.model.physics.DiscreteRing.tension` returns λ.

Energy: :func:`energy` (:math:`\tfrac12\Delta s\sum|v_i|^2 + B_h + P A_h`,
nodal quadrature) is the one RATTLE conserves; it differs from the box scheme's
midpoint quadratures (:func:`ringbuckle.model.energy.energies`) by an O(Δs²)
exchange between K and B (2.7e-5 at the n = 2 seed, up to 1e-2 on the n = 2
orbit, N = 64). The compiled twins of :func:`gradient`, :func:`solve_cyclic`
and :func:`chain_fields` are in :mod:`~ringbuckle.integrate._rattle_kernels`.
"""

from __future__ import annotations

import numpy as np

from ..model.physics import FX, FY, KAPPA, THETA, X, Y

SHAKE_TOL = 1e-14            # on |e_j|^2 / ds^2 - 1 (so |e_j| = ds to ~5e-15 relative)
PROJECT_MAXITER = 30         # projection of a start shape that violates the chords


def _perp(e):
    """Rotate by +90°: (−e_y, e_x)."""
    return np.stack([-e[1], e[0]])


def chords(q):
    """Chord vectors e_i = q_{i+1} − q_i, shape (2, N)."""
    return np.roll(q, -1, axis=1) - q


def turning_angles(q):
    r"""Turning angle :math:`\varphi_i` at node i between chords i−1 and i, in (−π, π]."""
    e = chords(q)
    ep = np.roll(e, 1, axis=1)
    return np.arctan2(ep[0] * e[1] - ep[1] * e[0], ep[0] * e[0] + ep[1] * e[1])


def potential(q, pressure, ds):
    r""":math:`U = B_h + P A_h` of the chain."""
    phi = turning_angles(q)
    x, y = q
    area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    return 0.5 * np.sum(phi * phi) / ds + pressure * area


def gradient(q, pressure, ds):
    r""":math:`\nabla U(q)`, shape (2, N) (exact, also off the constraint manifold)."""
    e = chords(q)
    ep = np.roll(e, 1, axis=1)
    phi = np.arctan2(ep[0] * e[1] - ep[1] * e[0], ep[0] * e[0] + ep[1] * e[1])
    # dphi_i/de_i = J e_i/|e_i|^2, dphi_{i+1}/de_i = -J e_i/|e_i|^2
    c = ((phi - np.roll(phi, -1)) / ds) * _perp(e) / np.sum(e * e, axis=0)
    g = np.roll(c, 1, axis=1) - c                      # dB/dq_k = c_{k-1} - c_k
    x, y = q
    g[0] += 0.5 * pressure * (np.roll(y, -1) - np.roll(y, 1))
    g[1] += 0.5 * pressure * (np.roll(x, 1) - np.roll(x, -1))
    return g


def energy(q, v, pressure, ds):
    r"""The scheme's energy :math:`\tfrac12\Delta s\sum_i|\bm v_i|^2 + B_h + P A_h`."""
    return 0.5 * ds * float(np.sum(v * v)) + float(potential(q, pressure, ds))


def gt(e, lam):
    """G^T lam for g_j = (|e_j|^2 - ds^2)/2: node i gets lam_{i-1} e_{i-1} - lam_i e_i."""
    f = lam * e
    return np.roll(f, 1, axis=1) - f


def solve_cyclic(sub, diag, sup, rhs):
    """Solve the cyclic tridiagonal system A x = rhs.

    ``A[i, i-1] = sub[i]``, ``A[i, i] = diag[i]``, ``A[i, i+1] = sup[i]`` (indices mod N):
    one banded LU with two right-hand sides and a Sherman--Morrison correction.
    """
    n = diag.size
    gamma = -diag[0]
    ab = np.empty((3, n))
    ab[0, 1:] = sup[:-1]
    ab[0, 0] = 0.0
    ab[1] = diag
    ab[1, 0] = diag[0] - gamma
    ab[1, -1] = diag[-1] - sup[-1] * sub[0] / gamma
    ab[2, :-1] = sub[1:]
    ab[2, -1] = 0.0
    u = np.zeros(n)
    u[0], u[-1] = gamma, sup[-1]
    from scipy.linalg import solve_banded    # here: scipy.linalg costs 0.26 s to import per process

    yz = solve_banded((1, 1), ab, np.stack([rhs, u], axis=1), check_finite=False,
                      overwrite_ab=True, overwrite_b=True)
    y, z = yz[:, 0], yz[:, 1]
    vy = y[0] + sub[0] / gamma * y[-1]
    vz = z[0] + sub[0] / gamma * z[-1]
    return y - (vy / (1.0 + vz)) * z


def ggt(ea, eb):
    """The cyclic tridiagonal G(a) G(b)^T as (sub, diag, sup) from the chords of a and b."""
    diag = 2.0 * np.sum(ea * eb, axis=0)
    sup = -np.sum(ea * np.roll(eb, -1, axis=1), axis=0)
    sub = -np.sum(ea * np.roll(eb, 1, axis=1), axis=0)
    return sub, diag, sup


def hidden(q, v):
    """G(q) v: the rates of the chord constraints, shape (N,)."""
    return np.sum(chords(q) * chords(v), axis=0)


def state_tension(q, v, pressure, ds):
    r"""Chord tensions :math:`\Lambda_j = \mathbf F\cdot\bm t` of the state (q, v), shape (N,).

    From :math:`\ddot g_j = 0` with :math:`\Delta s\,\ddot q = -\nabla U - G^T\lambda`:
    :math:`G G^T\lambda = \Delta s\,|\dot{\bm e}_j|^2 - G\nabla U`, and
    :math:`\Lambda_j = \lambda_j|\bm e_j|` (a positive Λ pulls the chord's ends together).
    """
    e = chords(q)
    de = chords(v)
    rhs = ds * np.sum(de * de, axis=0) - np.sum(e * chords(gradient(q, pressure, ds)), axis=0)
    lam = solve_cyclic(*ggt(e, e), rhs)
    return lam * np.sqrt(np.sum(e * e, axis=0))


def project(q, ds, maxiter=PROJECT_MAXITER):
    """The nearest chain with every chord of length ds (Newton on q + G(q)^T d)."""
    q = np.array(q, dtype=float)
    e0 = chords(q)
    for _ in range(maxiter):
        e = chords(q)
        g = 0.5 * (np.sum(e * e, axis=0) - ds * ds)
        if np.max(np.abs(g)) <= SHAKE_TOL * ds * ds:
            return q
        # q_new = q0 + G(q0)^T d: new chords e0' = e0 + chords(G^T d)
        sub, diag, sup = ggt(e, e0)
        d = solve_cyclic(sub, diag, sup, g)
        q = q - gt(e0, d)
    raise ValueError("the initial shape cannot be projected onto the chord constraints")


def chain_fields(q, v, pressure, ds, theta_ref=None):
    """The (6, N) nodal fields (x, y, theta, kappa, Fx, Fy) of a chain state (module docstring)."""
    e = chords(q)
    alpha = np.arctan2(e[1], e[0])                     # chord angle, chord i between nodes i, i+1
    phi = turning_angles(q)
    theta = np.roll(alpha, 1) + 0.5 * phi               # bisector at node i
    if theta_ref is not None:                           # the branch of the run's theta (theta ~ s)
        theta = theta + 2.0 * np.pi * np.round((theta_ref - theta) / (2.0 * np.pi))
    kappa = phi / ds
    Lam = state_tension(q, v, pressure, ds)
    Ft = 0.5 * (Lam + np.roll(Lam, 1))                  # F.t at the node: the two chords' mean
    Fn = -(np.roll(kappa, -1) - np.roll(kappa, 1)) / (2.0 * ds)
    ct, st = np.cos(theta), np.sin(theta)
    z = np.empty((6, q.shape[1]))
    z[X], z[Y] = q
    z[THETA], z[KAPPA] = theta, kappa
    z[FX] = Ft * ct - Fn * st
    z[FY] = Ft * st + Fn * ct
    return z
