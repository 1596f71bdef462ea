r"""Initial conditions and the consistent start.

Two shapes are provided, both at rest:

* ``noise``: the circle with a uniformly distributed random number
  :math:`\mathcal R_i\in[-\varepsilon,\varepsilon]` added to the radius at each
  node (`eq:Init_Conditions`), drawn from ``numpy.random.default_rng(seed)``;
  with ``noise_nodes`` = M the numbers are drawn on M nodes and carried to the
  run's N by Fourier resampling (:func:`noise_radius`), so that one seed is one
  noise on every grid (the N-sensitivity runs of the mode statistics);
* ``mode``: the weakly nonlinear seed of mode n with amplitude
  :math:`\alpha(0)` (`eqn:WNA_IC`, :func:`ringbuckle.theory.wna.initial_shape`).

A sampled shape does not satisfy the discrete constraints `eq:a`–`eq:c`
(a sampled circle has chords :math:`2\sin(\Delta s/2)`, not :math:`\Delta s`;
noise changes chord lengths at O(ε²/Δs²)), so the first Newton solve would
snap it in one step, with spurious velocities and forces of order
(chord defect)/Δt². Two starts are therefore offered:

``consistent`` (default)
    The displacements u, v of the target shape from the unit circle
    (`eqn:WNA_ShapeX`–`eqn:WNA_ShapeY`) are first low-pass filtered to Fourier
    modes |k| ≤ min(N/4, 32) (``LOWPASS_KMAX``): the upper half of the grid's spectrum cannot be carried
    by the discrete constraint without tangent angles of O(ε/Δs) and
    curvatures of O(ε/Δs²) (the midpoint average θ_{i+1/2} has the symbol
    cos(kΔs/2), which vanishes at the Nyquist mode), and it is damped within
    the first steps anyway; the fixed cap of 32 keeps the first Newton solve
    within reach (modes up to N/4 carry bending forces of O(ε k⁴/√N); with a
    cap of 64, 3 of 54 first steps at N = 128–512 failed). Modes above 32 have
    Hoppe frequencies ω_k ≈ k² > 1/Δt at Δt = 1e-3, so the paper's own first
    implicit step damps them by a factor 1/(1 + (ω_kΔt)²) or more; the
    unstable band, n ≤ (P+1)^{1/2} ≈ 17 at P = 300, is far below. The smooth shape is then *projected* onto the
    discrete constraint manifold: nodal
    angles θ_i are found whose midpoint averages θ_{i+1/2} match the chord
    directions of the target shape in the least-squares sense (solved in
    Fourier space, the unresolvable alternating component set to zero), then
    corrected by Gauss–Newton with minimal norm so that the polygon closes
    (Σ cos θ_{i+1/2} = Σ sin θ_{i+1/2} = 0); positions follow from
    `eq:a`–`eq:b` with chords of length Δs exactly, translated to the target's
    centroid; κ from `eq:c`. The result satisfies `eq:a`–`eq:c` to rounding.
``paper``
    The sampled shape as printed, with θ = s, κ = 1 for the noise start
    (`eq:Init_Conditions`) and θ, κ of Appendix B for the mode start.

In both cases the t = 0 force is that of the ring at rest
(:func:`rest_force`: the tension from the tangential equation with zero
velocity, then `eq:Force`; for a circle it is −P t). It is the state reported
at t = 0; the first Newton guess of the first step is the pressurised
circle's force (:func:`equilibrium_force`), which the noise does not disturb
(:mod:`ringbuckle.integrate.run`).
"""

from __future__ import annotations

import numpy as np

from . import _kernels
from .physics import DiscreteRing, NVAR

CLOSURE_TOL = 1e-14
LOWPASS_KMAX = 32
CLOSURE_MAXITER = 20


def resample_periodic(f: np.ndarray, nodes: int) -> np.ndarray:
    """Fourier resampling of a periodic sequence f (M values) to ``nodes`` equispaced values.

    Keeps the modes |k| < min(M, nodes)/2 with their amplitudes (the Nyquist mode of an
    even grid is dropped: its phase is not defined on the other grid) and sets the rest to
    zero; for nodes > M it is band-limited (zero-padding) interpolation, for nodes < M the
    truncation of the spectrum. The result is the trigonometric polynomial of those modes
    sampled at s_i = 2π i / nodes.
    """
    f = np.asarray(f, float)
    m = f.size
    kmax = (min(m, nodes) - 1) // 2          # the largest |k| < min(M, nodes)/2
    fh = np.zeros(nodes // 2 + 1, dtype=complex)
    fh[:kmax + 1] = np.fft.rfft(f)[:kmax + 1] * (nodes / m)
    return np.fft.irfft(fh, n=nodes)


def noise_radius(nodes: int, eps: float, seed: int, noise_nodes: int | None = None) -> np.ndarray:
    r"""The radius perturbation :math:`\mathcal R_i` of `eq:Init_Conditions` on ``nodes`` nodes.

    ``noise_nodes`` None (or equal to ``nodes``): one uniform number in [−ε, ε] per node from
    ``numpy.random.default_rng(seed)``, as printed. Otherwise the numbers are drawn, the same
    way, on ``noise_nodes`` nodes and carried to ``nodes`` by :func:`resample_periodic`, so
    that runs on different grids with the same seed and ``noise_nodes`` start from the same
    function R(s) (up to the modes one of the grids cannot hold); the resampled values are
    no longer bounded by ε (band-limited overshoot) but have the same low modes.
    """
    rng = np.random.default_rng(seed)
    if noise_nodes is None or noise_nodes == nodes:
        return rng.uniform(-eps, eps, size=nodes)
    return resample_periodic(rng.uniform(-eps, eps, size=noise_nodes), nodes)


def noise_shape(s: np.ndarray, eps: float, seed: int, noise_nodes: int | None = None):
    """`eq:Init_Conditions`: x = (1+R_i) sin s_i, y = −(1+R_i) cos s_i (R_i by :func:`noise_radius`)."""
    radius = 1.0 + noise_radius(s.size, eps, seed, noise_nodes)
    if radius.min() <= 0:        # only possible when resampled (eps < 1 is checked in RunParams)
        raise ValueError(f"the noise resampled from noise_nodes={noise_nodes} to {s.size} nodes "
                         f"makes the radius negative (eps = {eps} is too large)")
    return radius * np.sin(s), -radius * np.cos(s)


def mode_displacement(s: np.ndarray, perturb) -> tuple:
    r"""The shift (dx, dy) of the unit circle by the inextensible modes ``perturb = ((n, a), ...)``.

    Mode n with amplitude a, cosine phase: radial displacement :math:`w = a\cos ns` and
    tangential :math:`v = -(a/n)\sin ns`, so that :math:`v' + w = 0` (the ring's linear
    inextensibility; the linear eigenmode of `eq:Sigma`, as the first order of `eqn:WNA_IC`
    with the phase turned by a quarter period). Added to a target shape before the
    consistent start's projection, which keeps it: the radius of the start gains
    :math:`a\cos ns` to O(a^2). A purely radial shift would lose the fraction
    :math:`1/(n^2+1)` of its amplitude in the projection (the chord angles carry
    :math:`w' - v`, not w).
    """
    w = np.zeros_like(s)
    v = np.zeros_like(s)
    for n, a in perturb:
        w += a * np.cos(n * s)
        v -= (a / n) * np.sin(n * s)
    # e_r = (sin s, -cos s), e_theta = (cos s, sin s) on the circle x = sin s, y = -cos s
    return w * np.sin(s) + v * np.cos(s), -w * np.cos(s) + v * np.sin(s)


def lowpass_shape(x, y, kmax=None):
    """Keep the Fourier modes |k| <= kmax (default min(N/4, LOWPASS_KMAX)) of the displacements u, v."""
    n = x.size
    s = 2.0 * np.pi * np.arange(n) / n
    kmax = min(n // 4, LOWPASS_KMAX) if kmax is None else kmax
    u = 1.0 - (x * np.sin(s) - y * np.cos(s))
    v = x * np.cos(s) + y * np.sin(s)
    k = np.abs(np.fft.fftfreq(n, d=1.0 / n))
    keep = k <= kmax
    u = np.fft.ifft(np.fft.fft(u) * keep).real
    v = np.fft.ifft(np.fft.fft(v) * keep).real
    return (1.0 - u) * np.sin(s) + v * np.cos(s), (u - 1.0) * np.cos(s) + v * np.sin(s)


def _average_factor(n):
    """Fourier symbol of f -> (f_i + f_{i+1})/2 on n periodic nodes."""
    k = np.fft.fftfreq(n, d=1.0 / n)
    return 0.5 * (1.0 + np.exp(2j * np.pi * k / n))


def _invert_average(g):
    """Least-squares periodic f with (f_i + f_{i+1})/2 = g_i; alternating part set to 0."""
    n = g.size
    sym = _average_factor(n)
    gh = np.fft.fft(g)
    fh = np.zeros_like(gh)
    ok = np.abs(sym) > 1e-12
    fh[ok] = gh[ok] / sym[ok]
    return np.fft.ifft(fh).real


def project_shape(x_target, y_target):
    """Project a closed curve sampled on N nodes onto the discrete constraints.

    Returns ``(x, y, theta, kappa)`` satisfying `eq:a`–`eq:c` and closure.
    """
    x_target = np.asarray(x_target, float)
    y_target = np.asarray(y_target, float)
    n = x_target.size
    ds = 2.0 * np.pi / n
    s = ds * np.arange(n)
    smid = s + 0.5 * ds
    dx = np.roll(x_target, -1) - x_target
    dy = np.roll(y_target, -1) - y_target
    psi = np.arctan2(dy, dx)
    g = np.angle(np.exp(1j * (psi - smid)))            # chord angle minus circle's
    phi = _invert_average(g)                            # theta = s + phi
    # closure by minimal-norm Gauss-Newton on C(phi) = sum exp(i m) = 0
    for _ in range(CLOSURE_MAXITER):
        m = smid + 0.5 * (phi + np.roll(phi, -1))
        e = np.exp(1j * m)
        C = e.sum() * ds
        if abs(C) < CLOSURE_TOL:
            break
        # d C / d phi_j = (i ds / 2)(e_{j-1} + e_j)
        dC = 0.5j * ds * (np.roll(e, 1) + e)
        J = np.vstack([dC.real, dC.imag])               # (2, n)
        rhs = -np.array([C.real, C.imag])
        phi = phi + J.T @ np.linalg.solve(J @ J.T, rhs)
    else:
        raise ValueError("initial shape could not be closed: is it a simple closed curve?")
    theta = s + phi
    m = smid + 0.5 * (phi + np.roll(phi, -1))
    x = np.concatenate([[0.0], np.cumsum(ds * np.cos(m))[:-1]])
    y = np.concatenate([[0.0], np.cumsum(ds * np.sin(m))[:-1]])
    x += x_target.mean() - x.mean()
    y += y_target.mean() - y.mean()
    # kappa_{i+1/2} = (theta_{i+1} - theta_i)/ds
    dtheta = (np.roll(phi, -1) - phi) / ds + 1.0
    kappa = 1.0 + _invert_average(dtheta - 1.0)
    return x, y, theta, kappa


def equilibrium_force(theta, pressure, n):
    """Force of the pressurised regular polygon, −P R t_i (a Newton guess)."""
    ds = 2.0 * np.pi / n
    R = ds / (2.0 * np.sin(0.5 * ds))
    return -pressure * R * np.cos(theta), -pressure * R * np.sin(theta)


def rest_force(theta, kappa, pressure):
    r"""Internal force of a ring at rest under pressure, consistent with inextensibility.

    At rest (:math:`\dot\phi = 0`) the tangential equation `eq:GOE-Polar-End`
    determines the tension,

    .. math:: \lambda'' - \kappa^2\lambda = \kappa^4 - 3\kappa'^2 - 4\kappa\kappa'' + P\kappa,

    solved with periodic second differences; `eq:Force` then gives
    :math:`\mathbf F = -\kappa'\mathbf n + (\kappa^2+\lambda)\mathbf t`.
    For the circle λ = −P − 1 and F = −P t. Used as the t = 0 force and the
    first Newton guess.
    """
    n = kappa.size
    ds = 2.0 * np.pi / n
    kp = (np.roll(kappa, -1) - np.roll(kappa, 1)) / (2 * ds)
    kpp = (np.roll(kappa, -1) - 2 * kappa + np.roll(kappa, 1)) / ds**2
    rhs = kappa**4 - 3 * kp**2 - 4 * kappa * kpp + pressure * kappa
    diag = -2.0 / ds**2 - kappa**2
    if _kernels.AVAILABLE:
        # the cyclic tridiagonal system by Thomas + Sherman-Morrison (diagonally dominant:
        # |diag| = 2/ds^2 + kappa^2 >= the off-diagonals' sum), compiled: without scipy.sparse,
        # whose import (0.34 s) every simulate job paid for this one solve
        off = np.full(n, 1.0 / ds**2)
        lam = np.empty(n)
        _kernels.solve_cyclic(off, np.ascontiguousarray(diag), off, np.ascontiguousarray(rhs), lam)
    else:
        from scipy.sparse import diags
        from scipy.sparse.linalg import spsolve

        off = np.full(n - 1, 1.0 / ds**2)
        A = diags([off, diag, off, [1.0 / ds**2], [1.0 / ds**2]], [-1, 0, 1, n - 1, -(n - 1)], format="csc")
        lam = spsolve(A, rhs)
    c, sn = np.cos(theta), np.sin(theta)
    fx = kp * sn + (kappa**2 + lam) * c
    fy = -kp * c + (kappa**2 + lam) * sn
    return fx, fy


def _spectral_derivative(f, ds):
    n = f.size
    fh = np.fft.fft(f) * 2j * np.pi * np.fft.fftfreq(n, d=ds)
    if n % 2 == 0:
        fh[n // 2] = 0.0
    return np.fft.ifft(fh).real


def initial_state(ring: DiscreteRing, init: str = "noise", *, eps: float = 5e-3, seed: int = 0,
                  mode: int = 2, alpha0: float = 0.01, start: str = "consistent",
                  pressure: float | None = None, noise_nodes: int | None = None,
                  perturb=()) -> np.ndarray:
    """The (6, N) initial state (x, y, theta, kappa, Fx, Fy) of a run.

    Parameters
    ----------
    ring : DiscreteRing
    init : ``"noise"`` (`eq:Init_Conditions`) or ``"mode"`` (`eqn:WNA_IC`)
    eps, seed : noise amplitude and integer seed (``init="noise"``)
    noise_nodes : int, optional
        Draw the noise on this many nodes and carry it to ``ring.nodes`` by Fourier
        resampling (:func:`noise_radius`; default: on the run's own nodes, as
        `eq:Init_Conditions`). The consistent start's low-pass then acts on it as on
        any shape.
    mode, alpha0 : mode number n and amplitude α(0) (``init="mode"``)
    start : ``"consistent"`` (projected, default) or ``"paper"`` (as printed)
    pressure : float, optional
        The pressure at t = 0 that the rest force balances (default ``ring.pressure``;
        0 for a ramped load, :class:`ringbuckle.model.loads.RampPressure`).
    perturb : sequence of (n, a), optional
        Modes added explicitly on top of the shape (:func:`mode_displacement`), before the
        consistent start's projection; ``start="paper"`` refuses them (it is the printed shape).

    The force is that of the ring at rest (:func:`rest_force`), the physical
    t = 0 state that is reported; run control starts Newton from the
    pressurised circle's force instead (:func:`equilibrium_force`).
    """
    s = ring.s
    if init == "noise":
        xt, yt = noise_shape(s, eps, seed, noise_nodes)
    elif init == "mode":
        from ..theory import wna
        xt, yt = wna.initial_shape(s, mode, alpha0)
    else:
        raise ValueError(f"unknown init {init!r} (expected 'noise' or 'mode')")
    if perturb:
        if start != "consistent":
            raise ValueError("perturb needs start 'consistent' (the paper start is the shape as printed)")
        dx, dy = mode_displacement(s, perturb)
        xt, yt = xt + dx, yt + dy
    if start == "consistent":
        x, y, theta, kappa = project_shape(*lowpass_shape(xt, yt))
    elif start == "paper":
        x, y = xt, yt
        if init == "noise":
            theta, kappa = s.copy(), np.ones_like(s)
        else:
            from ..theory import wna
            theta = wna.theta(s, alpha0, mode)
            kappa = 1.0 + _spectral_derivative(theta - s, ring.ds)
    else:
        raise ValueError(f"unknown start {start!r} (expected 'consistent' or 'paper')")
    fx, fy = rest_force(theta, kappa, ring.pressure if pressure is None else float(pressure))
    z = np.empty((NVAR, ring.nodes))
    z[:] = x, y, theta, kappa, fx, fy
    return z
