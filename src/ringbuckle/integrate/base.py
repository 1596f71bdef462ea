"""What every time scheme of the ring shares: state, Newton, retry on failure, step control.

A scheme (:mod:`ringbuckle.integrate.bdf2`, …) turns one step of length ``h``
into the nonlinear system of :class:`~ringbuckle.integrate.newton.BandedNewton`
by saying how the new acceleration depends on the new positions
(``_coefficients``), where Newton starts (``_predict``), what it keeps once
the step is accepted (``_accept``), its local error estimate (``_local_error``)
and how its history is saved (``_history_state`` / ``_set_history``).

Two public ways to step (scipy's ``OdeSolver.step`` role: they own ``t``, the
counters and the retries):

* :meth:`TimeStepper.step` (fixed steps): one macro step ``dt``. A step whose
  Newton iteration fails (too many iterations, divergence, NaN, singular
  factorisation) is retried at half the size, down to ``dt / 2**MAX_HALVINGS``;
  afterwards the step grows back by at most ``RETRY_GROW = 2`` per accepted
  step (< 1 + √2, BDF2's zero-stability bound), landing on the macro-step
  times. (Growth 1.5 cannot return onto the Δt grid: after (Δt/2, Δt/2) a
  macro step would need a last sub-step ≥ 2Δt/3 after ones summing to ≤ Δt/3.)
  Before the retry grew back within the bound, the step after a retry returned to full size at once, a ratio
  of up to 16. A run without failures takes exactly the steps it took before.
* :meth:`TimeStepper.step_adaptive` (error control, :mod:`.control`): one
  accepted step towards a target time, rejected and retried while the local
  error exceeds the tolerance.
"""

from __future__ import annotations

import numpy as np

from ..model.loads import ConstantPressure
from . import control
from .newton import NEWTON_MAXITER, BandedNewton, ConvergenceError, NewtonStats

MAX_HALVINGS = 4         # a failed fixed step is retried down to dt / 16


class TimeStepper:
    """Advance the discrete ring in time (base class of the schemes).

    Parameters
    ----------
    ring : DiscreteRing
    z0 : (6, N) array
        Initial state (x, y, theta, kappa, Fx, Fy); the ring starts at rest.
    dt : float
        Time step.
    max_iter : int
        Newton iterations per attempt (default ``NEWTON_MAXITER``).
    compiled : bool, optional
        Use the numba kernels (default: when available).
    load : callable, optional
        ``load(t)`` is the pressure at time t (:mod:`ringbuckle.model.loads`);
        default: the ring's constant pressure.

    Attributes
    ----------
    t : float, z : (6, N) array, v : (2, N) array (velocity of x, y),
    stats : NewtonStats
    """

    #: the scheme's one name (``--scheme``, run ids, ``meta['scheme']``); registered in
    #: :mod:`ringbuckle.integrate.schemes`
    name = "base"
    #: how the run starts from rest (``meta['start_up']``)
    start_up = ""
    #: True if :meth:`_local_error` gives an estimate: the scheme takes ``rtol`` (error control)
    error_estimate = False
    #: the scheme's name in messages
    label = "base"

    @staticmethod
    def growth_root(h: float) -> float:  # pragma: no cover - abstract
        """|z| per step of the growing mode x'' = sigma^2 x under the scheme, h = sigma dt (exact: e^h)."""
        raise NotImplementedError

    def __init__(self, ring, z0: np.ndarray, dt: float, max_iter: int = NEWTON_MAXITER,
                 compiled: bool | None = None, load=None):
        self.ring = ring
        self.dt = float(dt)
        self.t = 0.0
        self.z = np.array(z0, dtype=float)
        self.v = np.zeros((2, ring.nodes))
        self.stats = NewtonStats()
        self.load = load if load is not None else ConstantPressure(ring.pressure)
        self.newton = BandedNewton(ring, max_iter=max_iter, stats=self.stats, compiled=compiled)
        self.compiled = self.newton.compiled
        self.h_next = self.dt          # the size of the next attempt (controller state)
        self.h_onto = False            # the next step may go onto a save time (control: landing)
        self.log = control.StepLog()
        #: fixed steps of a noise run: Newton stops at a fraction of the last step's local error
        #: (:meth:`use_step_error`); None: at the floor. Error control sets its own tolerance
        self.step_error = None
        self._init_history()

    # -- the scheme's part -------------------------------------------------------
    def _init_history(self):  # pragma: no cover - abstract
        raise NotImplementedError

    def _coefficients(self, h):  # pragma: no cover - abstract
        """(a_coef, hx, hy): the acceleration at t + h is a_coef * (x, y) + (hx, hy)."""
        raise NotImplementedError

    def _predict(self, h):  # pragma: no cover - abstract
        raise NotImplementedError

    def _accept(self, z, h):  # pragma: no cover - abstract
        raise NotImplementedError

    def _local_error(self, z, guess, h):  # pragma: no cover - abstract
        """(2, N) local error of the new positions, or None while the history is too short."""
        raise NotImplementedError

    def _history_state(self) -> dict:  # pragma: no cover - abstract
        raise NotImplementedError

    def _set_history(self, state: dict) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def _snapshot(self):
        """Everything a failed attempt may have changed (restored before a retry)."""
        return self._history_state(), self.t

    def _restore(self, saved):
        state, self.t = saved
        self._set_history(state)

    def snapshot(self):
        """The stepper's state and its next step size, for :meth:`restore` (to redo a step)."""
        return self._snapshot(), self.h_next

    def restore(self, snap, h_max: float | None = None) -> None:
        """Go back to a :meth:`snapshot`; with ``h_max``, the next step is at most ``h_max``
        and not stretched onto a save time (run control redoing a step more finely)."""
        saved, h_next = snap
        self._restore(saved)
        self.h_next = h_next if h_max is None else min(h_next, h_max)
        if h_max is not None:
            self.h_onto = False

    def use_step_error(self) -> None:
        """Stop Newton's fixed steps at ``STEP_KAPPA`` of each step's local error
        (:class:`~.control.StepError`; schemes with an estimate only)."""
        if self.error_estimate:
            self.step_error = control.StepError(self.ring.nodes, self.ring.pressure, compiled=self.compiled)

    # -- checkpoint / resume -------------------------------------------------------
    def get_state(self) -> dict:
        """Everything needed to continue bit for bit (arrays only)."""
        state = {"t": np.array(self.t), **self._history_state(), "h_next": np.array(self.h_next),
                 "h_onto": np.array(self.h_onto)}
        state.update(self.log.get_state())
        state.update(self.newton.get_state())
        if self.step_error is not None:
            state.update(self.step_error.get_state())
        return state

    def set_state(self, state: dict) -> None:
        self.t = float(state["t"])
        self._set_history(state)
        self.h_next = float(state["h_next"]) if "h_next" in state else self.dt
        self.h_onto = bool(state["h_onto"]) if "h_onto" in state else False
        self.log.set_state(state)
        self.newton.set_state(state)
        if self.step_error is not None:
            self.step_error.set_state(state)

    # -- stepping -------------------------------------------------------------------
    def _attempt(self, h, control_norm=None, monitor=None):
        """One attempt of size h. Returns (ok, message, scaled error or None).

        With ``control_norm`` the step is only kept if its scaled local error is
        <= 1; otherwise nothing is changed (the caller restores the snapshot).
        With ``monitor`` (a :class:`~.control.StepError`) the accepted step's local
        error estimate is handed to it.
        """
        a_coef, hx, hy = self._coefficients(h)
        guess = self._predict(h)
        try:
            ok, z, nit, msg = self.newton.solve_step(guess, a_coef, hx, hy,
                                                     float(self.load(self.t + h)))
        except np.linalg.LinAlgError as exc:
            return False, str(exc), None
        if not ok:
            return False, msg, None
        err = None                     # None: no estimate (start-up steps, or no control)
        if control_norm is not None:
            est = self._local_error(z, guess, h)
            err = None if est is None else control_norm(est, z[:2])
            if err is not None and err > 1.0:
                return True, "", err
        if monitor is not None:
            monitor.observe(self._local_error(z, guess, h))
        self.stats.steps += 1
        self.stats.max_iterations = max(self.stats.max_iterations, nit)
        self._accept(z, h)
        self.log.accept(h)
        self.t += h
        return True, "", err

    def step(self, t_target=None):
        """Advance by one macro step ``dt`` (smaller sub-steps after a Newton failure).

        ``t_target`` (optional) is the exact time to land on, to avoid drift of
        ``t`` by rounding; it does not change the step size of a normal step.
        """
        t_goal = self.t + self.dt if t_target is None else float(t_target)
        self.newton.tolerance = self.step_error        # Newton to a fraction of the step's own error
        if self.h_next == self.dt:                    # the normal case: one step of dt
            saved = self._snapshot()
            ok, msg, _ = self._attempt(self.dt, monitor=self.step_error)
            if ok:
                self.t = t_goal
                return
            self._restore(saved)
            self._fail(self.dt, msg)
        if self.step_error is not None:               # sub-steps: the floor, until a dt step estimates
            self.step_error.observe(None)
        h_floor = self.dt / 2 ** MAX_HALVINGS
        while True:
            remaining = t_goal - self.t
            h = control.land(self.h_next, remaining)
            saved = self._snapshot()
            ok, msg, _ = self._attempt(h)
            if not ok:
                self._restore(saved)
                if 0.5 * h < h_floor * (1.0 - 1e-12):
                    raise ConvergenceError(f"step at t={self.t:.6g} failed with dt={h:.3g}: {msg}")
                self._fail(h, msg)
                continue
            self.h_next = min(self.dt, control.RETRY_GROW * h)
            if h == remaining:
                self.t = t_goal
                return

    def _fail(self, h, msg):
        self.stats.retries += 1
        self.log.newton_failures += 1
        self.h_next = 0.5 * h

    def step_adaptive(self, t_target: float, ctl) -> None:
        """One accepted error-controlled step towards ``t_target`` (never past it).

        ``ctl`` is a :class:`~ringbuckle.integrate.control.ErrorControl`. The
        step lands exactly on ``t_target`` when it reaches it.
        """
        rejected = False
        self.newton.tolerance = ctl.norm               # Newton stops at the run's tolerance (stopping.py)
        for _ in range(control.MAX_REJECTIONS):
            remaining = t_target - self.t
            # onto the save time within LAND_GROW of the last step if the error allows growth
            reach = control.LAND_GROW * self.log.h_last if self.h_onto and not rejected else 0.0
            h = control.land(min(self.h_next, ctl.dt_max), remaining, min(reach, ctl.dt_max))
            saved = self._snapshot()
            ok, msg, err = self._attempt(h, ctl.norm)
            if not ok:                                 # Newton failed: halve, like a rejection
                self._restore(saved)
                self._fail(h, msg)
                rejected = True
                continue
            if err is not None and err > 1.0:
                self._restore(saved)
                self.log.rejected += 1
                self.h_next = h * ctl.factor(err)
                rejected = True
                continue
            # the proposal is a ratio of the step just taken, so the bound holds
            # whatever landing did; no growth right after a rejection; the start-up
            # steps (no estimate yet) keep the given first step
            f = 1.0 if err is None else ctl.factor(err)
            self.h_next = min(h * (min(f, 1.0) if rejected else f), ctl.dt_max)
            # the error would allow full growth: the next step may go onto a save time
            self.h_onto = not rejected and f >= control.GROW_MAX
            if h == remaining:
                self.t = float(t_target)
            return
        raise ConvergenceError(f"step at t={self.t:.6g}: {control.MAX_REJECTIONS} rejections in a row "
                               f"(last dt={h:.3g}{': ' + msg if msg else ''})")
