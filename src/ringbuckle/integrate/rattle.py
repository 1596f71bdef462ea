r"""A geometric integrator for the ring: RATTLE on the chain of inextensible chords.

Why this method. Appendix A ends on BDF2's limitation: it is dissipative, so
"the solutions reported in this paper cannot be expected to be accurate at very
late time --- a limitation that might be overcome by using a symplectic
integrator or, in general, a geometric integrator". Three candidates were
weighed:

* an energy--momentum / discrete-gradient method (Gonzalez 1996; Betsch &
  Steinmann 2002): energy exact and no stiff step limit, but implicit in the
  forces *and* the constraints (a Newton solve on all 3N unknowns per step,
  as costly as BDF2's), and not symplectic;
* a variational integrator (Marsden & West 2001, Acta Numerica) on a discrete
  Lagrangian: the general frame; with the trapezoidal discrete Lagrangian and
  holonomic constraints it *is* the scheme below (HLW §VI.6, §VII.1);
* **RATTLE** (SHAKE with the velocities projected onto the hidden constraint;
  Andersen 1983; Leimkuhler & Skeel 1994; Hairer, Lubich & Wanner,
  *Geometric Numerical Integration*, 2nd ed., §VII.1), chosen here.
  It is the variational integrator of the constrained Störmer--Verlet
  Lagrangian: symplectic on the constraint manifold, time-reversible, second
  order, the constraints :math:`g(q_{n+1}) = 0` and the hidden constraints
  :math:`G(q_{n+1})\dot q_{n+1} = 0` hold exactly (to the solve's
  tolerance) at every level, and by backward error analysis (HLW ch. IX,
  long-time energy conservation of symplectic methods) the energy error stays
  :math:`O(h^2)` without drift over exponentially long times. The forces are
  explicit, so a step is two force
  evaluations and a few solves of a cyclic tridiagonal system (the chord
  constraints couple neighbours only). The price is a stability limit: the
  bending modes' frequency reaches :math:`\omega_{\max} = 4/\Delta s^2` (the
  zigzag k = N/2), and Störmer--Verlet needs :math:`h\,\omega_{\max} < 2`,
  :math:`h < \Delta s^2/2`. The stepper therefore divides each macro step ``dt``
  (the run's cadence) into ``m = ceil(dt / (COURANT Δs²))`` equal inner steps.

Space: a different discretisation, the same continuum. RATTLE needs a
Lagrangian, not the box scheme's first-order system `eq:a`–`eq:z`, so the ring
is a closed chain of N point masses :math:`\bm q_i` (mass :math:`\Delta s`, at
:math:`s_i = i\Delta s`) joined by N chords of fixed length :math:`\Delta s`
(the constraints :math:`g_i = \tfrac12(|\bm e_i|^2 - \Delta s^2) = 0`,
:math:`\bm e_i = \bm q_{i+1} - \bm q_i`; on the box scheme's grid
`eq:a`–`eq:b` say exactly the same: every chord has length Δs). The
discrete Lagrangian is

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

The step (HLW VII.1.4, :math:`M = \Delta s\,I`, potential
:math:`U = B_h + P A_h`, :math:`G = \partial g/\partial q`):

.. math::

    v_{n+1/2} &= v_n - \tfrac h{2\Delta s}\bigl(\nabla U(q_n) + G(q_n)^T\lambda_n\bigr),\qquad
    q_{n+1} = q_n + h\,v_{n+1/2},\qquad g(q_{n+1}) = 0,\\
    v_{n+1} &= v_{n+1/2} - \tfrac h{2\Delta s}\bigl(\nabla U(q_{n+1}) + G(q_{n+1})^T\mu_n\bigr),
    \qquad G(q_{n+1})\,v_{n+1} = 0 .

The N multipliers :math:`\lambda_n` solve N quadratic equations (Newton on a
cyclic tridiagonal Jacobian, 2–3 iterations to round-off); :math:`\mu_n` one
linear cyclic tridiagonal system (symmetric positive definite,
:math:`G G^T`). Each cyclic system is one LAPACK banded solve plus a
Sherman--Morrison correction, O(N). Fixed equal steps keep the method
symplectic; a failed SHAKE solve (only past the stability limit) falls back on
the base class's halving, which then is a variable-step (still reversible per
step) integrator.

Tension. The saved :math:`\lambda` is the multiplier *of the state*
:math:`(q, v)` (the index-1 formula, :math:`\ddot g = 0`:
:math:`G M^{-1}G^T\Lambda = -G M^{-1}\nabla U + (|\dot{\bm e}_j|^2)_j`), a smooth
function of the state, so a step-alternating part in it can only come from
the state itself; the scheme's own kick multipliers
:math:`\Delta s\,\mu_n` (the velocity projection's, at :math:`q_{n+1}`) are kept in
:attr:`RattleStepper.kick_tension`.
The nodal fields of the run file: θ the bisector of the two chords at a node,
κ = φ/Δs, and :math:`\mathbf F = (\lambda + \kappa^2)\bm t - \kappa'\bm n`
(`eq:Force`, κ' by central differences), so that
:meth:`~ringbuckle.model.physics.DiscreteRing.tension` returns λ.

Energy. The scheme's own energy is :func:`energy`
(:math:`\tfrac12\Delta s\sum|v_i|^2 + B_h + P A_h`, nodal quadrature), the one
it conserves; :meth:`RattleStepper.energies` gives the four recorded values from
it. Run control records :func:`ringbuckle.model.energy.energies` (the box
scheme's midpoint quadratures), which differ from it by an O(Δs²) exchange
between K and B, 2.7e-5 at the n = 2 seed and up to 1e-2 on the n = 2 orbit
(N = 64): the run file's energy column is only the scheme's once run control
calls ``stepper.energies``.

Start-up. None needed: the scheme is one-step and the ring starts at rest
with :math:`v = 0` on the hidden constraint; an initial shape that violates
the chords (``start="paper"``) is first projected onto them (the nearest
point, Newton on :math:`G G^T`).

No numerical damping: the unresolved grid modes of the noisy start are kept,
bounded by the conserved energy, not damped.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import solve_banded

from ..model.physics import FX, FY, KAPPA, THETA, X, Y
from . import _rattle_kernels as _k
from .base import TimeStepper

#: inner step h <= COURANT * ds^2. The linear limit of the zigzag bending mode is ds^2/2 (0.5); the
#: rough noisy start raises omega_max through its tension: measured (eps = 5e-3, N = 64-256,
#: P = 0-300) every run is stable at 0.4, one blew up at 0.45 (N = 128, P = 0); 0.3 keeps a 1.5x margin
COURANT = 0.3
SHAKE_MAXITER = 12           # Newton iterations for the position multipliers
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


def _gt(e, lam):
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
    yz = solve_banded((1, 1), ab, np.stack([rhs, u], axis=1), check_finite=False,
                      overwrite_ab=True, overwrite_b=True)
    y, z = yz[:, 0], yz[:, 1]
    vy = y[0] + sub[0] / gamma * y[-1]
    vz = z[0] + sub[0] / gamma * z[-1]
    return y - (vy / (1.0 + vz)) * z


def _ggt(ea, eb):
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
    lam = solve_cyclic(*_ggt(e, e), rhs)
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
        sub, diag, sup = _ggt(e, e0)
        d = solve_cyclic(sub, diag, sup, g)
        q = q - _gt(e0, d)
    raise ValueError("the initial shape cannot be projected onto the chord constraints")


def chain_fields(q, v, pressure, ds, theta_ref=None):
    """The (6, N) nodal fields (x, y, theta, kappa, Fx, Fy) of a chain state (see the module doc)."""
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


class ShakeError(RuntimeError):
    """The position multipliers did not converge (a step beyond the stability limit)."""


class RattleStepper(TimeStepper):
    """RATTLE (symplectic, reversible, constraints exact) on the chord chain; see the module doc.

    Same constructor as the other schemes; ``dt`` is the macro step (the run's
    cadence), split into :attr:`substeps` equal inner steps of at most
    ``COURANT * ds**2``.
    """

    name = "rattle"
    #: what the run file's ``start_up`` says
    start_up = "none: one-step; starts at rest on the chords (projected if the shape violates them)"
    error_estimate = False         # no embedded estimate: fixed save steps (rtol refused)
    label = "RATTLE"

    @staticmethod
    def growth_root(h):
        """Per-step growth of an unstable linear mode, h = sigma dt (Stormer-Verlet, one step of dt).

        z + 1/z = 2 + h^2, so z = 1 + h^2/2 + h sqrt(1 + h^2/4): ln(z)/h -> 1 as h -> 0. The
        substeps of at most COURANT ds^2 make the real step smaller, so this bounds the error.
        """
        return 1.0 + 0.5 * h * h + h * (1.0 + 0.25 * h * h) ** 0.5

    def __init__(self, ring, z0, dt, max_iter=None, compiled=None, load=None, courant=COURANT):
        self.courant = float(courant)
        kw = {} if max_iter is None else {"max_iter": max_iter}
        super().__init__(ring, z0, dt, compiled=compiled, load=load, **kw)

    # -- the scheme's facts ------------------------------------------------------
    def substeps_for(self, h):
        return max(1, math.ceil(h / (self.courant * self.ring.ds ** 2) - 1e-9))

    @property
    def substeps(self):
        return self.substeps_for(self.dt)

    # -- history -------------------------------------------------------------------
    def _init_history(self):
        ds = self.ring.ds
        z0 = self.z
        self._theta_ref = z0[THETA].copy()
        q = np.array(z0[X:Y + 1], dtype=float)
        self.v = np.zeros_like(q)
        self._lam = None           # last kick multiplier (lambda_n of the next step's first kick)
        self.kick_tension = np.full(q.shape[1], np.nan)
        self._q = q
        e = chords(q)
        if not np.any(e):          # a placeholder (run control's resume sets the state next)
            self.z = np.array(z0, dtype=float)
            return
        if np.max(np.abs(np.sum(e * e, axis=0) / ds ** 2 - 1.0)) > 1e-13:
            self._q = q = project(q, ds)
        self.z = chain_fields(q, self.v, float(self.load(self.t)), ds, self._theta_ref)

    def _history_state(self) -> dict:
        return {"q": self._q.copy(), "v": self.v.copy(), "z": self.z.copy(),
                "lam": np.full(self._q.shape[1], np.nan) if self._lam is None else self._lam.copy(),
                "theta_ref": self._theta_ref.copy(), "kick_tension": self.kick_tension.copy()}

    def _set_history(self, state: dict) -> None:
        self._q = np.array(state["q"], dtype=float)
        self.v = np.array(state["v"], dtype=float)
        self.z = np.array(state["z"], dtype=float)
        lam = np.array(state["lam"], dtype=float)
        self._lam = None if np.isnan(lam).all() else lam
        self._theta_ref = np.array(state["theta_ref"], dtype=float)
        self.kick_tension = np.array(state["kick_tension"], dtype=float)

    def _snapshot(self):
        # arrays are replaced, never mutated, on acceptance: references suffice
        return (self._q, self.v, self.z, self._lam, self.kick_tension), self.t

    def _restore(self, saved):
        (self._q, self.v, self.z, self._lam, self.kick_tension), self.t = saved

    def energies(self, work: float) -> dict:
        """The four recorded values of the current level from the scheme's own energy (:func:`energy`).

        ``kinetic`` = ½Δs Σ|v_i|², ``bending`` = B_h, ``area`` = A_h, ``energy`` = K + B_h + ``work``
        (``work`` = P A_h for a constant load, :class:`~ringbuckle.model.energy.LoadWork`). Run
        control should record these instead of :func:`ringbuckle.model.energy.energies`, whose box
        scheme quadratures differ from the chain's by an O(Δs²) exchange (1e-2 at the n = 2
        orbit's large amplitudes, N = 64).
        """
        ds = self.ring.ds
        phi = turning_angles(self._q)
        x, y = self._q
        k = 0.5 * ds * float(np.sum(self.v * self.v))
        b = 0.5 * float(np.sum(phi * phi)) / ds
        a = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
        return {"kinetic": k, "bending": b, "area": a, "energy": k + b + float(work)}

    # -- one RATTLE step -------------------------------------------------------------
    def _shake(self, q, vh, h, lam0):
        """Position multipliers: q_new = q + h vh - c G(q)^T lam, g(q_new) = 0 (c = h^2 / 2 ds)."""
        ds = self.ring.ds
        c = h * h / (2.0 * ds)
        e = chords(q)
        estar = e + h * chords(vh)
        lam = np.zeros(q.shape[1]) if lam0 is None else lam0.copy()
        tol = SHAKE_TOL * ds * ds
        for it in range(SHAKE_MAXITER):
            enew = estar - c * chords(_gt(e, lam))
            g = 0.5 * (np.sum(enew * enew, axis=0) - ds * ds)
            err = np.max(np.abs(g))
            if not np.isfinite(err):
                break
            if err <= tol:
                self.stats.iterations += it
                self.stats.max_iterations = max(self.stats.max_iterations, it)
                return q + h * vh - c * _gt(e, lam), lam
            sub, diag, sup = _ggt(enew, e)
            lam = lam + solve_cyclic(-c * sub, -c * diag, -c * sup, -g)
            self.stats.factorizations += 1
        raise ShakeError(f"SHAKE did not converge in {SHAKE_MAXITER} iterations (step {h:.3g} "
                         f"beyond the stability limit ~{0.5 * ds * ds:.3g}?)")

    def _rattle(self, q, v, h, t):
        ds = self.ring.ds
        P0 = float(self.load(t))
        P1 = float(self.load(t + h))
        vh = v - (h / (2.0 * ds)) * gradient(q, P0, ds)
        q1, lam = self._shake(q, vh, h, self._lam)
        vh = (q1 - q) / h
        vs = vh - (h / (2.0 * ds)) * gradient(q1, P1, ds)
        e1 = chords(q1)
        # G v1 = 0 with v1 = vs - (h / 2 ds) G^T mu
        mu = solve_cyclic(*_ggt(e1, e1), (2.0 * ds / h) * np.sum(e1 * chords(vs), axis=0))
        v1 = vs - (h / (2.0 * ds)) * _gt(e1, mu)
        return q1, v1, lam, mu

    def _attempt(self, h, control_norm=None):
        if control_norm is not None:
            raise ValueError("scheme rattle has no error estimate (rtol needs scheme bdf2)")
        m = self.substeps_for(h)
        hi = h / m
        q, v, t, lam = self._q, self.v, self.t, self._lam
        if self.compiled:
            q, v = q.copy(), v.copy()
            lam = np.zeros(q.shape[1]) if lam is None else lam.copy()
            pressures = np.array([float(self.load(t + k * hi)) for k in range(m + 1)])
            ds = self.ring.ds
            status, nit, mu = _k.rattle_steps(q, v, lam, pressures, hi, ds, SHAKE_TOL * ds * ds,
                                              SHAKE_MAXITER)
            if status != 0:
                self._lam = None
                return False, ("SHAKE did not converge" if status == 1 else "non-finite state"), None
            self.stats.iterations += nit
            self._lam = lam
        else:
            try:
                for _ in range(m):
                    q, v, lam, mu = self._rattle(q, v, hi, t)
                    self._lam = lam
                    t += hi
            except (ShakeError, np.linalg.LinAlgError, FloatingPointError) as exc:
                self._lam = None
                return False, str(exc), None
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
            self._lam = None
            return False, "non-finite state", None
        ds = self.ring.ds
        e1 = chords(q)
        self.kick_tension = mu * np.sqrt(np.sum(e1 * e1, axis=0))
        self.stats.steps += m
        self._q, self.v = q, v
        if self.compiled:
            z = np.empty((6, q.shape[1]))
            _k.chain_fields(q, v, float(self.load(self.t + h)), ds, self._theta_ref, z)
            self.z = z
        else:
            self.z = chain_fields(q, v, float(self.load(self.t + h)), ds, self._theta_ref)
        self._theta_ref = self.z[THETA]
        self.log.accept(h)
        self.t += h
        return True, "", None
