r"""A geometric integrator for the ring: RATTLE on the chain of inextensible chords.

Why this method: Appendix A ends on BDF2's limitation ("the solutions reported
in this paper cannot be expected to be accurate at very late time --- a
limitation that might be overcome by using a symplectic integrator or, in
general, a geometric integrator"). RATTLE (SHAKE with the velocities projected
onto the hidden constraint; Andersen 1983; Leimkuhler & Skeel 1994; Hairer,
Lubich & Wanner, *Geometric Numerical Integration*, 2nd ed., §VII.1) is the
variational integrator of the constrained Störmer--Verlet Lagrangian:
symplectic on the constraint manifold, time-reversible, second order, the
constraints :math:`g(q_{n+1}) = 0` and the hidden constraints
:math:`G(q_{n+1})\dot q_{n+1} = 0` exact (to the solve's tolerance) at every
level, and by backward error analysis (HLW ch. IX) the energy error stays
:math:`O(h^2)` without drift over exponentially long times. The forces are
explicit, so a step is two force evaluations and a few solves of a cyclic
tridiagonal system (the chord constraints couple neighbours only). The other
candidates weighed (an energy--momentum method, a general variational
integrator): ``docs/solver.md``. The chain it integrates, its potential, forces,
tension, energy and nodal fields: :mod:`~ringbuckle.integrate.chain`.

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
Sherman--Morrison correction, O(N). The scheme's own kick multipliers
:math:`\Delta s\,\mu_n` (the velocity projection's, at :math:`q_{n+1}`) are kept
in :attr:`RattleStepper.kick_tension`.

Stability: the bending modes' frequency reaches :math:`\omega_{\max} =
4/\Delta s^2` (the zigzag k = N/2), and Störmer--Verlet needs :math:`h\,\omega_{\max}
< 2`, :math:`h < \Delta s^2/2`. The stepper therefore divides each macro step
``dt`` (the run's cadence) into ``m = ceil(dt / (COURANT Δs²))`` equal inner
steps. Fixed equal steps keep the method symplectic; a failed SHAKE solve (only
past the stability limit) falls back on the base class's halving, which then is
a variable-step (still reversible per step) integrator.

Start-up: none needed; the scheme is one-step and the ring starts at rest with
:math:`v = 0` on the hidden constraint; an initial shape that violates the
chords (``start="paper"``) is first projected onto them
(:func:`~ringbuckle.integrate.chain.project`). No numerical damping: the
unresolved grid modes of the noisy start are kept, bounded by the conserved
energy, not damped.
"""

from __future__ import annotations

import math

import numpy as np

from ..model.physics import THETA, X, Y
from . import _rattle_kernels as _k
from .base import TimeStepper
# the chain's physics; re-exported, the names of this module before the chain had its own
from .chain import (SHAKE_TOL, chain_fields, chords, energy, ggt, gradient, gt, hidden,  # noqa: F401
                    potential, project, solve_cyclic, state_tension, turning_angles)

#: inner step h <= COURANT * ds^2. The linear limit of the zigzag bending mode is ds^2/2 (0.5); the
#: rough noisy start raises omega_max through its tension: measured (eps = 5e-3, N = 64-256,
#: P = 0-300) every run is stable at 0.4, one blew up at 0.45 (N = 128, P = 0); 0.3 keeps a 1.5x margin
COURANT = 0.3
SHAKE_MAXITER = 12           # Newton iterations for the position multipliers
# a start shape whose chords are all within this of Δs (|e|^2/ds^2 - 1) is kept as it is (the
# consistent start's chords are exact to ~1e-15); beyond it, it is projected onto the chords
START_CHORD_TOL = 1e-13
# dt / (COURANT ds^2) within this of an integer counts as that integer: a dt set to an exact
# multiple of the limit must not get one more substep from the rounding of the division
SUBSTEP_SLACK = 1e-9


class ShakeError(RuntimeError):
    """The position multipliers did not converge (a step beyond the stability limit)."""


class RattleStepper(TimeStepper):
    """RATTLE (symplectic, reversible, constraints exact) on the chord chain (:mod:`.chain`); module docstring.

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
        return max(1, math.ceil(h / (self.courant * self.ring.ds ** 2) - SUBSTEP_SLACK))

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
        if np.max(np.abs(np.sum(e * e, axis=0) / ds ** 2 - 1.0)) > START_CHORD_TOL:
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
            enew = estar - c * chords(gt(e, lam))
            g = 0.5 * (np.sum(enew * enew, axis=0) - ds * ds)
            err = np.max(np.abs(g))
            if not np.isfinite(err):
                break
            if err <= tol:
                self.stats.iterations += it
                self.stats.max_iterations = max(self.stats.max_iterations, it)
                return q + h * vh - c * gt(e, lam), lam
            sub, diag, sup = ggt(enew, e)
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
        mu = solve_cyclic(*ggt(e1, e1), (2.0 * ds / h) * np.sum(e1 * chords(vs), axis=0))
        v1 = vs - (h / (2.0 * ds)) * gt(e1, mu)
        return q1, v1, lam, mu

    def _attempt(self, h, control_norm=None, monitor=None):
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
