r"""Time stepping of the discrete ring: BDF2 with Newton on a banded LU.

Velocities and accelerations use the backward differentiation formula of
Appendix A (`eq:vxdef`, `eq:vydef`, and its second application in `eq:z`):

.. math::

    v^j = \frac{3x^j - 4x^{j-1} + x^{j-2}}{2\Delta t},\qquad
    a^j = \frac{3v^j - 4v^{j-1} + v^{j-2}}{2\Delta t},

so :math:`a^j = a_{\rm coef}\, x^j + h` with :math:`a_{\rm coef} = 9/(4\Delta t^2)`
and ``h`` built from the history. Steps of unequal length (error-controlled runs,
:mod:`ringbuckle.integrate.control`, and the sub-steps after a Newton failure)
use the variable-step BDF2 coefficients with :math:`\omega = h_j/h_{j-1}`:
:math:`v^j = [\tfrac{1+2\omega}{1+\omega}x^j - (1+\omega)x^{j-1}
+ \tfrac{\omega^2}{1+\omega}x^{j-2}]/h_j`.

Start-up (the paper does not say): the ring is at rest for t ≤ 0, and the
first step is a backward-Euler (BDF1) step, :math:`v^1 = (x^1-x^0)/\Delta t`,
:math:`a^1 = (v^1 - v^0)/\Delta t` with :math:`v^0 = 0`; its local error is
O(Δt²), so the scheme stays second order globally. BDF2 is used from the
second step on.

Newton's first guess is the extrapolant of the last three states (the quadratic
through them at the new time, Lagrange weights for unequal steps; linear, then
constant, while the history is shorter); its difference from the converged
positions is the local error estimate (Milne's device, :mod:`.control`).

Newton (:mod:`ringbuckle.integrate.newton`) and the retry of a failed step
(:mod:`ringbuckle.integrate.base`) are shared with every scheme.
"""

from __future__ import annotations

import numpy as np

from .._numba import njit
from ..model.physics import X, Y
from . import control
from .base import TimeStepper


@njit(cache=True)
def _combine(z0, z1, z2, w, d, z, v):
    """``z = w0 z0 + w1 z1 + w2 z2`` and ``v`` the same with ``d`` over the positions (rows 0, 1):
    the dense output of :meth:`BDF2Stepper.dense` in one compiled pass (a numpy expression of
    the three levels took 50 us a frame at N = 256, a run that saves every dt two frames a step)."""
    for e in range(z0.shape[0]):
        for i in range(z0.shape[1]):
            z[e, i] = w[0] * z0[e, i] + w[1] * z1[e, i] + w[2] * z2[e, i]
            if e < 2:
                v[e, i] = d[0] * z0[e, i] + d[1] * z1[e, i] + d[2] * z2[e, i]


class BDF2Stepper(TimeStepper):
    """BDF2 (`eq:vxdef`, `eq:vydef`, `eq:z`), backward Euler for the first step."""

    name = "bdf2"
    start_up = "first step backward Euler from rest, BDF2 after"
    error_estimate = True          # Milne's device: predictor minus corrector (control.py)
    label = "BDF2"

    @staticmethod
    def growth_root(h):
        """BDF2 applied twice (`eq:vxdef`, `eq:z`): z = (2 + sqrt(1 + 2h)) / (3 - 2h), below 1 past h = 3/2."""
        return (2.0 + (1.0 + 2.0 * h) ** 0.5) / (3.0 - 2.0 * h) if h != 1.5 else float("inf")

    def _init_history(self):
        # previous positions/velocities/states (newest first) and the last step size
        self._xh = [self.z[X:Y + 1].copy()]
        self._vh = [self.v.copy()]
        self._zh = [self.z.copy()]                    # states for the predictor
        self._h_prev = None
        self._h_prev2 = None                          # the step before (predictor, error estimate)

    def _history_state(self) -> dict:
        return {"xh": np.array(self._xh), "vh": np.array(self._vh), "zh": np.array(self._zh),
                "h_prev": np.array(np.nan if self._h_prev is None else self._h_prev),
                "h_prev2": np.array(np.nan if self._h_prev2 is None else self._h_prev2),
                "nhist": np.array(len(self._xh))}

    def _set_history(self, state: dict) -> None:
        self._xh = [a.copy() for a in state["xh"]]
        self._vh = [a.copy() for a in state["vh"]]
        self._zh = [a.copy() for a in state["zh"]]
        self.z = self._zh[0].copy()
        self.v = self._vh[0].copy()
        h = float(state["h_prev"])
        self._h_prev = None if np.isnan(h) else h
        # runs saved by earlier versions had equal steps (or no history) behind them
        h2 = float(state["h_prev2"]) if "h_prev2" in state else h
        self._h_prev2 = None if np.isnan(h2) or len(self._zh) < 3 else h2

    def _snapshot(self):
        # the lists are replaced, never mutated, on acceptance: references suffice
        return (self._xh, self._vh, self._zh, self._h_prev, self._h_prev2, self.z, self.v), self.t

    def _restore(self, saved):
        (self._xh, self._vh, self._zh, self._h_prev, self._h_prev2, self.z, self.v), self.t = saved

    def _bdf(self, h):
        """(beta0, gx, gv) so that v = beta0*x + gx and a = beta0*v + gv.

        Kept for the history it was made from: a step's ``_coefficients`` and its ``_accept``
        ask for the same one (the history lists are replaced, never mutated, on acceptance).
        """
        c = getattr(self, "_bdf_cache", None)
        if c is not None and c[0] == h and c[1] == self._h_prev and c[2] is self._xh and c[3] is self._vh:
            return c[4]
        out = self._bdf_new(h)
        self._bdf_cache = (h, self._h_prev, self._xh, self._vh, out)
        return out

    def _bdf_new(self, h):
        xh, vh = self._xh, self._vh
        if len(xh) < 2 or self._h_prev is None:            # BDF1 start
            b0 = 1.0 / h
            gx = -xh[0] / h
            gv = -vh[0] / h
        else:
            w = h / self._h_prev
            b0 = (1.0 + 2.0 * w) / ((1.0 + w) * h)
            b1, b2 = -(1.0 + w) / h, w * w / ((1.0 + w) * h)
            gx = b1 * xh[0] + b2 * xh[1]
            gv = b1 * vh[0] + b2 * vh[1]
        return b0, gx, gv

    def _coefficients(self, h):
        b0, gx, gv = self._bdf(h)
        hxy = b0 * gx + gv
        return b0 * b0, hxy[0], hxy[1]

    def _predict(self, h):
        """Extrapolant of the last three states at t + h (the Newton guess)."""
        zh, h1, h2 = self._zh, self._h_prev, self._h_prev2
        if len(zh) >= 3 and h2 is not None:
            if h1 == h and h2 == h:                  # equal steps (the fixed-step formula)
                return 3.0 * zh[0] - 3.0 * zh[1] + zh[2]
            # Lagrange weights of the quadratic through t - h1 - h2, t - h1, t, at t + h
            l0 = (h + h1) * (h + h1 + h2) / (h1 * (h1 + h2))
            l1 = -h * (h + h1 + h2) / (h1 * h2)
            l2 = h * (h + h1) / ((h1 + h2) * h2)
            return l0 * zh[0] + l1 * zh[1] + l2 * zh[2]
        if len(zh) >= 2 and h1 == h:
            return 2.0 * zh[0] - zh[1]
        if len(zh) >= 2:
            return zh[0] + (h / h1) * (zh[0] - zh[1])
        return zh[0].copy()

    def dense(self, t):
        """``(z, v)`` at a time ``t`` inside the last accepted step: BDF2's dense output.

        The quadratic through the last three levels (the Lagrange polynomial of
        :meth:`_predict`, here evaluated between the levels), and its derivative, which at
        the newest level is the scheme's own velocity (`eq:vxdef`, `eq:vydef`); over the
        first step (two levels) the straight line and backward Euler's velocity. Its error
        inside a step is of the order of the step's local error (the third derivative
        times h³), which the controller holds to its tolerance. The positions are not on
        the length constraint: :func:`~ringbuckle.integrate.projection.project_length`
        puts them there. Over the first two steps the oldest level is the stepper's start,
        whose forces are the first Newton guess (the circle's at P(dt)), not the rest forces
        the t = 0 frame reports (the load is switched on at t = 0, where the force jumps), so
        a frame inside them (only when frames come faster than dt) has its forces, not its
        positions, interpolated towards that guess (found by review; the pipeline's frames
        fall on those steps' ends).
        """
        zh, h, h1 = self._zh, self._h_prev, self._h_prev2
        s = float(t) - self.t                          # in [-h, 0]
        if len(zh) >= 3 and h1 is not None:
            a, b = s + h, s + h + h1                   # the Lagrange weights' factors
            w = np.array([a * b / (h * (h + h1)), -s * b / (h * h1), s * a / ((h + h1) * h1)])
            d = np.array([(a + b) / (h * (h + h1)), -(s + b) / (h * h1), (s + a) / ((h + h1) * h1)])
            levels = (zh[0], zh[1], zh[2])
        else:
            w = np.array([(s + h) / h, -s / h, 0.0])
            d = np.array([1.0 / h, -1.0 / h, 0.0])
            levels = (zh[0], zh[1], zh[1])
        z, v = np.empty_like(zh[0]), np.empty((2, zh[0].shape[1]))
        _combine(*levels, w, d, z, v)
        return z, v

    def _local_error(self, z, guess, h):
        """Local error of the new positions, ``c (x_n - x_pred)`` (:func:`control.error_constant`).

        None for the first two steps (no quadratic predictor yet): they are
        taken at the given first step ``dt`` without control.
        """
        if len(self._zh) < 3 or self._h_prev2 is None:
            return None
        c = control.error_constant(h, self._h_prev, self._h_prev2)
        return c * (z[X:Y + 1] - guess[X:Y + 1])

    def _accept(self, z, h):
        b0, gx, _ = self._bdf(h)
        v = b0 * z[X:Y + 1] + gx
        self._xh = [z[X:Y + 1].copy()] + self._xh[:1]
        self._vh = [v] + self._vh[:1]
        self._zh = [z] + self._zh[:2]
        self._h_prev2 = self._h_prev
        self._h_prev = h
        self.z, self.v = z, v
