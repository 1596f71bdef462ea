r"""Step-size control of the variable-step BDF2 scheme: error norm, controller, landing.

Local error estimate (Milne's device)
-------------------------------------
BDF2 applied to the positions and again to the velocities (`eq:vxdef`, `eq:vydef`,
`eq:z`) is BDF2 on the first-order system :math:`(x, v)' = (v, a)`. With step
:math:`h`, previous steps :math:`h_1, h_2` and :math:`\omega = h/h_1`, a Taylor
expansion of the variable-step formula gives the local error of the new
positions and of the quadratic extrapolant :math:`x^{(0)}` of the last three
positions (the Newton guess, :meth:`BDF2Stepper._predict`):

.. math::

    x_n - x(t_n) \approx \frac{x'''}{6}\, h^2 (h + h_1)\,\frac{1+\omega}{1+2\omega},\qquad
    x(t_n) - x^{(0)} = \frac{x'''}{6}\, h (h + h_1)(h + h_1 + h_2),

so that the local error is :math:`c\,(x_n - x^{(0)})` with
:math:`c = g/(h + h_1 + h_2 + g)`, :math:`g = h(1+\omega)/(1+2\omega)`
(:func:`error_constant`; :math:`c = 2/11` for equal steps). The constant assumes
the modes in the norm are resolved (:math:`\omega_k h \lesssim 1`).

The error norm (:class:`ErrorNorm`)
-----------------------------------
* **Positions only** (x, y). The forces :math:`F_x, F_y` and the tension
  :math:`\lambda` carry the index-3 multiplier of the inextensibility
  constraint: its error is one order lower than the positions' (BDF2 on an
  index-3 DAE) and it responds to a step change like :math:`h^{-2}`, so it
  would make the controller chase its own step changes. θ and κ are
  derivatives of the positions (`eq:a`–`eq:c`) and add nothing.
* **Low-pass in arc length**: only the Fourier modes :math:`k \le k_c` of the
  position difference enter, :math:`k_c = \max(6, \lfloor\sqrt{P+1}\rfloor + 3)`
  (:func:`cutoff`). Every linearly unstable mode n (:math:`n^2 - 1 < P`,
  `eq:Sigma`) appears in x and y as :math:`k = n \pm 1 \le \sqrt{P+1} + 1`, so
  the unstable band and two stable modes above it are controlled. The noise
  of `eq:Init_Conditions` (low-pass capped at k = 32) sits mostly in stiff
  stable modes, :math:`\omega_k \approx k^2`; BDF2 damps them when
  :math:`\omega_k h \gg 1` and so does the fixed-step run at Δt = 1e-3 for
  k ≳ 30. Left in the norm they would force :math:`h \sim \mathrm{rtol}^{1/3}/k^2`,
  smaller than the fixed step, for modes that decide neither the lobe count nor
  the growth rate nor the contact time (checked in ``benchmarks/adaptive.py``).
* **Relative to the shape**: the scale is ``atol + rtol * A`` with ``A`` the
  RMS amplitude of the modes 2 … k_c of the new positions (the deviation from
  the circle: k = 0, 1 in x, y are translation, rotation and the circle
  itself). A seed of amplitude 1e-4 is thus controlled to ``rtol`` of itself,
  not of the ring's radius; ``atol`` (in units of the radius; default
  ``ATOL_PER_RTOL * rtol``, i.e. a shape below 1e-6 of the radius counts as
  a circle) is the floor for a ring that is a circle.

The norm is the RMS (Parseval, from ``numpy.fft.rfft``) of the filtered error
divided by the scale; a step is accepted when it is ≤ 1.

The controller (:class:`ErrorControl`)
--------------------------------------
:math:`h_{\rm new} = h \min(\rho_{\max}, \max(\rho_{\min}, 0.9\,e^{-1/3}))`
(the error is O(h³)), capped at ``dt_max``; no growth on the step after a
rejection; a proposed growth below ``HOLD`` keeps the step as it is, so that
Newton's factorisation (which depends on h through :math:`a_{\rm coef}`) is
reused (RADAU5's rule). Step ratios: the variable-step BDF2 is zero-stable for
:math:`\omega < 1 + \sqrt 2` (Grigorieff 1983), where its parasitic root
:math:`\omega^2/(1+2\omega)` reaches 1. ``GROW_MAX = 1.5`` keeps that root at
0.56 and inside Becker's bound (2 + √13)/3 ≈ 1.87 for which the error
constants of variable BDF2 stay bounded (Becker 1998); shrinking is always
stable, and ``SHRINK_MIN = 0.2`` only stops one bad estimate from
collapsing the step.

Landing (:func:`land`): snapshots are taken by stepping onto the save times,
so every saved state is an exact solution of the scheme (no interpolation
error added to what the tables read); a step that would overshoot is clipped,
and one that would leave a sliver is split into two halves. Halving is a trap
once the error allows a whole save interval S: from S/2 the controller's
GROW_MAX = 1.5 reaches only 0.75 S, which lands as S/2 again, so such a run
took two steps per frame for good. Hence the one exception to GROW_MAX: when
the error would allow full growth and the save time is within ``LAND_GROW =
2`` steps of the last one, the step goes onto it (ratio ≤ 2, inside 1 + √2,
the same bound as the regrowth after a Newton failure; a single such step,
then ratio 1).
"""

from __future__ import annotations

import math

import numpy as np

from .stopping import STEP_KAPPA, newton_kappa

GROW_MAX = 1.5        # largest ratio h_new / h_old from the error controller
SHRINK_MIN = 0.2      # smallest ratio (on rejection)
SAFETY = 0.9
HOLD = 1.25           # keep h (and Newton's factorisation) when the proposed growth is below this
RETRY_GROW = 2.0      # growth back to Δt after a failed fixed step (see base.py), < 1 + √2
LAND_GROW = 2.0       # largest ratio of a step that goes onto a save time (module docstring), < 1 + √2
ATOL_PER_RTOL = 1e-6  # default atol = this * rtol (units of the radius)
MAX_REJECTIONS = 30   # consecutive rejections / Newton failures before giving up
ZERO_STABILITY_BOUND = 1.0 + math.sqrt(2.0)


def cutoff(pressure: float, nodes: int) -> int:
    """Highest Fourier mode k of x, y in the error norm (see the module docstring)."""
    k = max(6, int(math.floor(math.sqrt(max(pressure, 0.0) + 1.0))) + 3)
    return min(k, nodes // 2 - 1)


def error_constant(h: float, h1: float, h2: float) -> float:
    """c in ``local error = c (x_n - x_pred)`` for variable-step BDF2 (2/11 for equal steps)."""
    w = h / h1
    g = h * (1.0 + w) / (1.0 + 2.0 * w)
    return g / (h + h1 + h2 + g)


def land(h_want: float, remaining: float, reach: float = 0.0) -> float:
    """The step to take towards a target ``remaining`` away: clip onto it, never leave a sliver.

    ``reach``: how far a step may go onto the target beyond ``h_want`` (``LAND_GROW`` times the
    last step when the error would allow full growth, module docstring; 0 otherwise).
    """
    if h_want >= remaining or remaining <= reach:
        return remaining
    if 2.0 * h_want > remaining:
        return 0.5 * remaining
    return h_want


class ErrorNorm:
    """Low-pass, shape-relative RMS norm of a position error (module docstring).

    ``compiled``: the modes k <= k_c by a direct DFT in one compiled call
    (:func:`~ringbuckle.integrate._kernels.lowpass_rms`, 8 us at N = 256) instead of numpy's
    rfft and the Python around it (about 150 us a step); the same sums to rounding."""

    def __init__(self, nodes: int, pressure: float, rtol: float, atol: float, compiled: bool = False):
        self.nodes = int(nodes)
        self.k_c = cutoff(pressure, nodes)
        self.rtol, self.atol = float(rtol), float(atol)
        # Parseval weights of the rfft coefficients: |c_0|^2 + 2 sum_k |c_k|^2 = mean square
        w = np.zeros(self.k_c + 1)
        w[0] = 1.0
        w[1:] = 2.0
        self._w_err = w
        self._w_shape = w.copy()
        self._w_shape[:2] = 0.0                  # k = 0, 1: rigid motions and the circle
        self.last_scale = None                   # atol + rtol A of the last positions seen
        self._dft = None
        if compiled:                             # cos and sin of 2 pi k i / N, k <= k_c
            phase = 2.0 * np.pi / nodes * np.outer(np.arange(self.k_c + 1), np.arange(nodes))
            self._dft = (np.cos(phase), np.sin(phase))

    def _ms(self, f, w):
        c = np.fft.rfft(f, axis=-1)[..., : self.k_c + 1] / self.nodes
        return float(np.sum((c.real ** 2 + c.imag ** 2) * w))

    def _rms(self, f, w) -> float:
        """sqrt(mean square / 2) of the (2, N) ``f`` over the modes k <= k_c, weighted by ``w``."""
        if self._dft is None:
            return math.sqrt(0.5 * self._ms(f, w))
        from . import _kernels
        return float(_kernels.lowpass_rms(np.ascontiguousarray(f), *self._dft, w))

    def rms(self, err_xy: np.ndarray) -> float:
        """The low-pass RMS of a (2, N) position error (unscaled: units of the radius)."""
        return self._rms(err_xy, self._w_err)

    def newton_tolerance(self, z) -> float:
        """Newton's position tolerance under error control: κ (atol + rtol A) (:mod:`.stopping`)."""
        scale = self.last_scale if self.last_scale is not None else self.scale(z[:2])
        return newton_kappa(self.rtol) * scale

    def scale(self, xy: np.ndarray) -> float:
        """The absolute position tolerance ``atol + rtol * A`` for the positions ``xy`` (2, N)."""
        a = self._rms(xy, self._w_shape)
        self.last_scale = self.atol + self.rtol * a
        return self.last_scale

    def __call__(self, err_xy: np.ndarray, xy: np.ndarray) -> float:
        """Scaled error of the (2, N) position error ``err_xy`` for the new positions ``xy``.

        Also keeps the scale in ``last_scale`` (Newton's tolerance of the next step reads it).
        """
        if self._dft is not None:
            return self._rms(err_xy, self._w_err) / self.scale(xy)
        # one rfft of the four rows: the same coefficients as two calls of _ms, half the calls
        c = np.fft.rfft(np.concatenate((err_xy, xy)), axis=-1)[:, : self.k_c + 1] / self.nodes
        p = c.real ** 2 + c.imag ** 2
        e = math.sqrt(0.5 * float(np.sum(p[:2] * self._w_err)))
        a = math.sqrt(0.5 * float(np.sum(p[2:] * self._w_shape)))
        self.last_scale = self.atol + self.rtol * a
        return e / self.last_scale


class StepError:
    """Newton's tolerance at fixed steps: ``STEP_KAPPA`` times the last step's own local error.

    The error of a fixed BDF2 step is not asked for, it is what Δt gives; Milne's
    estimate (:meth:`~ringbuckle.integrate.bdf2.BDF2Stepper._local_error`) measures it
    each step in the controller's low-pass norm (:class:`ErrorNorm`, unscaled). The next
    step's iteration stops once its error is below ``STEP_KAPPA`` of it (the bound of
    the error-controlled runs, with the measured local error in place of the tolerance
    the controller holds it to; :mod:`.stopping`). No estimate (the first two steps, the
    sub-steps after a Newton failure and the step after them): the rounding floor.
    """

    #: Newton refreshes its LU when the position updates contract slowly (:mod:`.stopping`)
    refresh_on_updates = True

    def __init__(self, nodes: int, pressure: float, compiled: bool = False):
        # compiled: the norm's modes as a direct DFT (_kernels.lowpass_rms)
        self.norm = ErrorNorm(nodes, pressure, 1.0, 0.0, compiled=compiled)
        self.last = None               # low-pass RMS of the last full step's local error

    def observe(self, est) -> None:
        """Record the local error estimate of an accepted step (None: none, the floor next)."""
        self.last = None if est is None else self.norm.rms(est)

    def newton_tolerance(self, z) -> float | None:
        if not self.last:
            return None
        return STEP_KAPPA * self.last

    def get_state(self) -> dict:
        return {"step_error_last": np.array(np.nan if self.last is None else self.last)}

    def set_state(self, state: dict) -> None:
        if "step_error_last" in state:
            v = float(state["step_error_last"])
            self.last = None if math.isnan(v) else v


class StepLog:
    """Accepted / rejected steps and the extreme step sizes (recorded in the run meta)."""

    FIELDS = ("accepted", "rejected", "newton_failures", "contact_redone", "h_min", "h_max", "ratio_max")

    def __init__(self):
        self.accepted = 0
        self.rejected = 0          # error estimate above tolerance
        self.newton_failures = 0   # Newton did not converge: retried with a smaller step
        self.contact_redone = 0    # accepted steps redone with steps <= dt to time a contact
        self.h_min = math.inf
        self.h_max = 0.0
        self.ratio_max = 0.0       # largest h_j / h_{j-1} over accepted steps
        self.h_last = math.nan

    def accept(self, h: float) -> None:
        self.accepted += 1
        self.h_min = min(self.h_min, h)
        self.h_max = max(self.h_max, h)
        if math.isfinite(self.h_last):
            self.ratio_max = max(self.ratio_max, h / self.h_last)
        self.h_last = h

    def as_dict(self) -> dict:
        d = {k: getattr(self, k) for k in self.FIELDS}
        d["h_min"] = None if self.accepted == 0 else self.h_min
        return d

    def get_state(self) -> dict:
        return {f"log_{k}": np.array(getattr(self, k)) for k in self.FIELDS + ("h_last",)}

    def set_state(self, state: dict) -> None:
        for k in self.FIELDS + ("h_last",):
            if f"log_{k}" in state:
                v = state[f"log_{k}"].item()
                setattr(self, k, int(v) if k in ("accepted", "rejected", "newton_failures", "contact_redone")
                        else float(v))


class ErrorControl:
    """Error-controlled step sizes: the norm, the tolerances and ``dt_max``."""

    def __init__(self, nodes: int, pressure: float, rtol: float, atol: float | None = None,
                 dt_max: float | None = None, compiled: bool = False):
        self.norm = ErrorNorm(nodes, pressure, rtol, ATOL_PER_RTOL * rtol if atol is None else atol,
                              compiled=compiled)
        self.dt_max = math.inf if dt_max is None else float(dt_max)

    def factor(self, err: float) -> float:
        """Step ratio proposed after a step with scaled error ``err``."""
        if err <= 0.0:
            return GROW_MAX
        f = min(GROW_MAX, max(SHRINK_MIN, SAFETY * err ** (-1.0 / 3.0)))
        return 1.0 if 1.0 <= f < HOLD else f
