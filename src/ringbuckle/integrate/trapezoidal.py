r"""A non-dissipative scheme: the trapezoidal (average-acceleration Newmark) rule.

Why this method. Appendix A ends on BDF2's limitation: it damps every
oscillation (its characteristic roots lie inside the unit circle), "a
limitation that might be overcome by using a symplectic integrator or, in
general, a geometric integrator". The trapezoidal rule in Newmark form
(:math:`\beta = 1/4`, :math:`\gamma = 1/2`),

.. math::

    \bm x^{n+1} = \bm x^n + \Delta t\,\bm v^n + \tfrac{\Delta t^2}{4}(\bm a^n + \bm a^{n+1}),\qquad
    \bm v^{n+1} = \bm v^n + \tfrac{\Delta t}{2}(\bm a^n + \bm a^{n+1}),

is second order, A-stable, and conserves the energy of every linear
oscillation exactly (its amplification factor has modulus 1 for
:math:`\ddot x = -\omega^2 x` at any :math:`\omega\Delta t`; its only error is a
phase lag :math:`\omega\Delta t - 2\arctan(\omega\Delta t/2) \approx
(\omega\Delta t)^3/12` per step, i.e. a relative frequency error
:math:`-(\omega\Delta t)^2/12`). It is implicit, so the stiff bending modes
(:math:`\omega_k \sim k^2`) do not limit Δt, and it fits the box scheme
unchanged: all of `eq:a`–`eq:z` hold at the new level, with

.. math:: \bm a^{n+1} = \frac{4}{\Delta t^2}(\bm x^{n+1} - \bm x^n - \Delta t\,\bm v^n) - \bm a^n,

i.e. ``a_coef = 4/Δt²`` for :class:`~ringbuckle.integrate.newton.BandedNewton`.
The constraints `eq:a`–`eq:c` are solved at every level, so the length is exact
to Newton's tolerance, as with BDF2. (The implicit midpoint rule is symplectic
too but would impose the constraints at midpoints, not at the levels.)
Variable steps (a retried step) need nothing special: the rule is one-step.

Start-up. At rest the acceleration :math:`\bm a^0` is unknown (it follows from the
forces of the first solve). The first step therefore uses the Taylor form
:math:`\bm x^1 = \bm x^0 + \Delta t\,\bm v^0 + \tfrac{\Delta t^2}{2}\bm a^1`
(``a_coef = 2/Δt²``), with :math:`\bm v^1 = 2(\bm x^1-\bm x^0)/\Delta t - \bm v^0`;
its local error is O(Δt³), so the scheme stays second order.

The tension (index 3). The force :math:`\mathbf F` (hence :math:`\lambda`, `eq:Force`) is
the multiplier of the constraints: the new positions' component normal to the
constraint manifold is fixed by `eq:a`–`eq:c`, so that component of
:math:`\bm a^{n+1}` is :math:`-\bm a^n` plus a smooth part. The rule's
amplification factor at infinity is :math:`R(\infty) = -1`, so nothing damps an
error there: it alternates as :math:`(-1)^n` in :math:`\bm a`, :math:`\mathbf F`
and :math:`\lambda`, and on this index-3 system it is **not** merely carried
along but amplified. This is the known weak instability of the trapezoidal /
Newmark (:math:`\beta = 1/4`, :math:`\gamma = 1/2`) rule on constrained
mechanical systems (Cardona & Géradin 1989, "Time integration of the equations
of motion in mechanism analysis", *Comput. Struct.* 33, 801–820; Hairer &
Wanner, *Solving ODEs II*, ch. VII: for index-3 systems the multiplier's
errors are damped only by a method with :math:`|R(\infty)| < 1`). On this
problem the undamped error does not stay put but grows (the mechanism was
not analysed here); it is not physical, since RATTLE on the same problem
(:mod:`ringbuckle.integrate.rattle`, ``tests/test_geometric.py``) keeps its
alternating part flat over 1000 periods. Measured (mode-3 free vibration, P = 0,
N = 64, α₀ = 0.01; max over the nodes of :math:`|\lambda^{n+1} - 2\lambda^n +
\lambda^{n-1}|/4`): 1.2e-4 at t = 1, 1.4e-3 at t = 20, 0.26 at t = 40, 22 at
t = 57 for Δt = 5e-3, a growth rate of 0.238 per unit time (0.241 at
Δt = 2.5e-3: the rate does not shrink with Δt), e^{0.24 t}; the energy shows
it last, and Newton fails near t ≈ 61 (Δt = 5e-3) to 69 (2.5e-3).
:func:`lam_midpoint` reports λ averaged over adjacent levels,
:math:`\lambda^{n+1/2} = (\lambda^n + \lambda^{n+1})/2`, which hides the
oscillation while it is small but cannot stop its growth. No damping is added.
A scheme without this defect is :mod:`ringbuckle.integrate.rattle` (RATTLE:
constraints and hidden constraints imposed at every level, symplectic).

Limitation (measured, not hidden): nothing damps the unresolved or rough part of
the solution either. From the paper's noisy circle at P = 128 (N = 128,
ε = 5e-3 or 1e-3, `eq:Init_Conditions`) the first steps excite modes up to
k = 32 with O(1) velocities; BDF2 damps them, this scheme keeps them and Newton
fails within the first 0.01–0.03 time units, at Δt = 1e-3 as at 2.5e-4; with
ε = 1e-4 it runs to self-contact. Mode-3 free vibration at P = 0 (α₀ = 0.01)
is not stable over 100 periods (the instability above): high modes (k ≈ 16–19)
grow from round-off, E leaves ±1e-6 at t ≈ 46–58 and Newton fails at t ≈ 61–69
(N = 64, 128; Δt = 5e-3 … 1.25e-3; ``benchmarks/long_time.py``), while mode 2
runs 100 periods within 5e-11. The scheme is kept as the documented negative
result; for smooth starts and long times use ``--scheme rattle``.
"""

from __future__ import annotations

import numpy as np

from ..model.physics import X, Y
from .base import TimeStepper


class NondissipativeStepper(TimeStepper):
    """Trapezoidal / average-acceleration Newmark rule: no numerical dissipation."""

    name = "nondissipative"
    start_up = "first step Taylor (x1 = x0 + dt^2/2 a1) from rest, trapezoidal after"
    error_estimate = False         # no embedded estimate: fixed steps only
    label = "the trapezoidal rule"

    @staticmethod
    def growth_root(h):
        """|z| = |1 + h/2| / |1 - h/2| (average acceleration on x'' = sigma^2 x); unbounded at h = 2."""
        return abs(1.0 + 0.5 * h) / abs(1.0 - 0.5 * h) if h != 2.0 else float("inf")

    def _init_history(self):
        self._x = self.z[X:Y + 1].copy()
        self._a = None                       # unknown at rest: Taylor first step
        self._zh = [self.z.copy()]           # states for the predictor, newest first
        self._h_prev = None

    def _history_state(self) -> dict:
        nan = np.full_like(self._x, np.nan)
        return {"x": self._x.copy(), "v": self.v.copy(),
                "a": nan if self._a is None else self._a.copy(),
                "zh": np.array(self._zh),
                "h_prev": np.array(np.nan if self._h_prev is None else self._h_prev)}

    def _set_history(self, state: dict) -> None:
        self._x = np.array(state["x"], dtype=float)
        self.v = np.array(state["v"], dtype=float)
        a = np.array(state["a"], dtype=float)
        self._a = None if np.isnan(a).all() else a
        self._zh = [np.array(z) for z in state["zh"]]
        self.z = self._zh[0].copy()
        h = float(state["h_prev"])
        self._h_prev = None if np.isnan(h) else h

    def _snapshot(self):
        # arrays are replaced, never mutated, on acceptance: references suffice
        return (self._x, self.v, self._a, self._zh, self._h_prev, self.z), self.t

    def _restore(self, saved):
        (self._x, self.v, self._a, self._zh, self._h_prev, self.z), self.t = saved

    def _coefficients(self, h):
        if self._a is None:                                    # Taylor start
            c = 2.0 / (h * h)
            hxy = -c * (self._x + h * self.v)
        else:
            c = 4.0 / (h * h)
            hxy = -c * (self._x + h * self.v) - self._a
        return c, hxy[0], hxy[1]

    def _predict(self, h):
        zh = self._zh
        if len(zh) >= 3 and self._h_prev == h:
            return 3.0 * zh[0] - 3.0 * zh[1] + zh[2]
        if len(zh) >= 2 and self._h_prev == h:
            return 2.0 * zh[0] - zh[1]
        return zh[0].copy()

    def _accept(self, z, h):
        c, hx, hy = self._coefficients(h)
        x1 = z[X:Y + 1].copy()
        a1 = c * x1 + np.array([hx, hy])
        if self._a is None:
            v1 = 2.0 * (x1 - self._x) / h - self.v
        else:
            v1 = self.v + 0.5 * h * (self._a + a1)
        self._x, self._a, self.v = x1, a1, v1
        self._zh = [z] + self._zh[:2]
        self._h_prev = h
        self.z = z


def lam_midpoint(lam):
    r"""λ averaged over adjacent saved levels, :math:`(\lambda^n+\lambda^{n+1})/2`, shape (T-1, N).

    Removes the :math:`(-1)^n` multiplier oscillation of the trapezoidal rule
    exactly when every step is saved (``save_every = 1``); the value belongs to
    :math:`t_{n+1/2}`.
    """
    lam = np.asarray(lam, dtype=float)
    return 0.5 * (lam[1:] + lam[:-1])


#: the earlier name of :class:`NondissipativeStepper` (kept for importers)
TrapezoidalStepper = NondissipativeStepper
