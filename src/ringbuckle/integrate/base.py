"""What every time scheme of the ring shares: state, Newton, retry on failure.

A scheme (:mod:`ringbuckle.integrate.bdf2`, …) turns one step of length ``h``
into the nonlinear system of :class:`~ringbuckle.integrate.newton.BandedNewton`
by saying how the new acceleration depends on the new positions
(``_coefficients``), where Newton starts (``_predict``) and what it keeps once
the step is accepted (``_accept``), and how its history is saved
(``_history_state`` / ``_set_history``). The public :meth:`TimeStepper.step`
(scipy's ``OdeSolver.step``) owns ``t``, the counters and the retry: a step
whose Newton iteration fails (too many iterations, divergence, NaN, singular
factorisation) is retried as two half-steps, recursively, at most
``MAX_HALVINGS`` times.
"""

from __future__ import annotations

import numpy as np

from ..model.loads import ConstantPressure
from .newton import NEWTON_MAXITER, BandedNewton, ConvergenceError, NewtonStats

MAX_HALVINGS = 4         # a failed step is retried as 2, 4, 8, 16 sub-steps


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

    name = "base"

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

    # -- checkpoint / resume -------------------------------------------------------
    def get_state(self) -> dict:
        """Everything needed to continue bit for bit (arrays only)."""
        state = {"t": np.array(self.t), **self._history_state()}
        state.update(self.newton.get_state())
        return state

    def set_state(self, state: dict) -> None:
        self.t = float(state["t"])
        self._set_history(state)
        self.newton.set_state(state)

    # -- stepping -------------------------------------------------------------------
    def _attempt(self, h):
        a_coef, hx, hy = self._coefficients(h)
        try:
            ok, z, nit, msg = self.newton.solve_step(self._predict(h), a_coef, hx, hy,
                                                     float(self.load(self.t + h)))
        except np.linalg.LinAlgError as exc:
            return False, str(exc)
        if not ok:
            return False, msg
        self.stats.steps += 1
        self.stats.max_iterations = max(self.stats.max_iterations, nit)
        self._accept(z, h)
        self.t += h
        return True, ""

    def _advance(self, h, depth):
        saved = self._snapshot()
        ok, msg = self._attempt(h)
        if ok:
            return
        if depth >= MAX_HALVINGS:
            raise ConvergenceError(f"step at t={self.t:.6g} failed with dt={h:.3g}: {msg}")
        self._restore(saved)
        self.stats.retries += 1
        self._advance(0.5 * h, depth + 1)
        self._advance(0.5 * h, depth + 1)

    def step(self, t_target=None):
        """Advance by one macro step ``dt`` (sub-stepping on failure).

        ``t_target`` (optional) is the exact time to land on, to avoid drift of
        ``t`` by rounding; it does not change the step size used.
        """
        self._advance(self.dt, 0)
        if t_target is not None:
            self.t = float(t_target)
