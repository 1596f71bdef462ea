r"""When Newton's iteration stops: the two stopping rules and their constants.

:class:`~ringbuckle.integrate.newton.BandedNewton` (the Python loop) and
:func:`~ringbuckle.integrate._kernels.newton_solve` (its compiled twin) read
every limit from here, so the two copies cannot disagree on a number.

The rounding-floor rule (every run; the only one of seeded fixed-step runs)
---------------------------------------------------------------------------
Every row of the residual is below ``NEWTON_RTOL`` times its scale
(:func:`row_scales`). The geometric rows (`eq:a`–`eq:c`) and the moment row are
scaled by ``(1 + max|field|)/Δs``, so ``NEWTON_RTOL`` is a relative error of the
positions, angles and curvature near machine precision. The momentum rows are
divided by ``a_coef`` in the residual
(:meth:`~ringbuckle.model.physics.DiscreteRing.residual`) and scaled by
``NEWTON_MOMENTUM_SCALE``, so their tolerance, in units of force per length, is
``NEWTON_MOMENTUM_SCALE · NEWTON_RTOL · a_coef`` (``a_coef = 9/(4Δt²)`` for
BDF2): it grows as Δt⁻² in force and stays fixed in position, the quantity it
multiplies. An iteration that stalls at the rounding floor (contraction rate
≥ ``NEWTON_STALL_RATE`` with the scaled residual below ``NEWTON_STALL_RTOL``) is
accepted and counted (``NewtonStats.stalled``), so a run file says how often
this happened. The factorisation is refreshed when the residual contracts by
less than ``NEWTON_RATE`` per iteration (or, under this rule alone, when the
remaining iterations at the present rate could not reach ``NEWTON_RTOL``).

The tolerance rule (error-controlled runs, ``--rtol``)
------------------------------------------------------
The iteration only has to be exact against the local error the controller
accepts (Hairer & Wanner, *Solving ODEs II*, §IV.8, the stopping criterion of
simplified Newton; scipy's ``BDF`` and RADAU5 do the same). The state of the
scheme is the positions: θ, κ and F are fixed by them through `eq:a`–`eq:z`, and
the history of BDF2 (`eq:vxdef`, `eq:vydef`) keeps positions and their
velocities only. So after each update :math:`\Delta_k` the iteration stops when

.. math::

    \eta_k\,\|\Delta x_k\| \le \kappa\,(\mathrm{atol} + \mathrm{rtol}\,A),\qquad
    \eta_k = \frac{\theta_k}{1-\theta_k},\quad \theta_k = \frac{\|\Delta x_k\|}{\|\Delta x_{k-1}\|},

:math:`\eta_k\|\Delta x_k\|` being the estimate of the error left in the
positions by a linearly convergent iteration of rate θ_k, and
``atol + rtol A`` the controller's own position scale
(:meth:`~ringbuckle.integrate.control.ErrorNorm.scale`, A the shape amplitude
of the last positions the controller measured, i.e. of the previous step: A
changes by O(σh) per step). ‖·‖ is :func:`update_rms`, the RMS over the nodes
of the position part of the update, all Fourier modes: never smaller than the
controller's low-pass RMS, so the iteration error is at most κ of the tolerance
in the controller's norm. κ is :func:`newton_kappa`, scipy's
``newton_tol = max(10 EPS / rtol, min(0.03, √rtol))`` with the cap lowered to
``NEWTON_KAPPA_MAX``. Why the smaller cap: in a noise run the slow unstable
modes start far below the amplitude A that sets the tolerance; their truncation
error is proportional to their own dynamics, the iteration error is not, so an
iteration error of 0.03 rtol A per step is a random walk in the seed of a slow
mode (at P = 8, rtol = 1e-2, it moved the contact time by 4 %; 0.01 by 0.2 %;
the measurements are in ``docs/solver.md``). Before a rate is known (the first
update) η = ``NEWTON_FIRST_ETA``, and only with a factorisation made for this
step size. The floor rule still ends the iteration when it is met first; the
positions left by a stop of this rule are projected onto the length constraint
(:mod:`~ringbuckle.integrate.projection`).

The same rule at the fixed steps of a noise run (:class:`~ringbuckle.integrate.control.StepError`):
the tolerance is ``STEP_KAPPA`` (= ``NEWTON_KAPPA_MAX``) times the low-pass RMS of the last
step's own local error (Milne's estimate, which a fixed step computes but does not act on),
so the iteration error is 1 % of the error the step makes anyway. Measured against the
discretisation (``tests/test_newton_tolerance.py``): the positions move by 0.1–2.3 % of what
halving Δt moves them. Seeded (``--init mode``) fixed-step runs keep the floor: an
oscillation loses amplitude under BDF2 by O(h⁴) per step, an order below the local error,
so there 1 % of the local error is not small against what is measured (BDF2's damping of a
free oscillation came out 40 % larger; :func:`ringbuckle.integrate.run._stepper`).

When the factorisation is refreshed at these fixed steps: when the position updates contract
by less than ``NEWTON_RATE`` (θ above; H&W's test), not when the residual does. The residual's
largest row is the curvature row (`eq:c`), where the stiff modes of the noise sit: with the
last step's LU it often shrinks by only 0.3, or grows, while the positions converge by a
factor 10 per update, and refreshing on it cost one LU per step (``benchmarks/newton_refresh.py``:
1.01 against 0.19 LU per step). Error-controlled runs keep the residual test: the same change
there saved 0.2 LU per step (4 s of a build's CPU) and moved every adaptive run within its
tolerance, so it was left out.

The factorisation under the tolerance rule: a step-size change (a new
``a_coef``) refactorises only if the last solve contracted by more than
``LU_KEEP_THETA`` per update or ``a_coef`` changed by more than
``LU_KEEP_RATIO`` (:func:`keep_factorisation`). The Jacobian's dependence on
``a_coef`` (the ``1/a_coef`` of the force columns of the momentum rows) is no
row or column scaling, so the kept LU is a simplified-Newton matrix, used while
it contracts well; a slow contraction refreshes it as always.
"""

from __future__ import annotations

import numpy as np

from ..model.physics import KAPPA, NVAR, THETA, X, Y

EPS = float(np.finfo(float).eps)

NEWTON_MAXITER = 10      # iterations per attempt before the step is retried
NEWTON_RATE = 0.2        # refresh the Jacobian when |R_k| > NEWTON_RATE |R_{k-1}|
NEWTON_RTOL = 4e-15      # convergence: |R_e| <= NEWTON_RTOL * scale_e on every row
NEWTON_STALL_RTOL = 1e-13  # accept a stalled iteration below this (rounding floor), counted
# an iteration "stalls" at the floor when the residual falls by less than half per iteration:
# below NEWTON_STALL_RTOL that is rounding noise, not a slow contraction a new LU would cure
NEWTON_STALL_RATE = 0.5
# a residual that grows (rate above 1) with a factorisation made at this iterate diverges:
# a fresh LU cannot help, the step is retried smaller
NEWTON_DIVERGE_RATE = 1.0
# the scale of the momentum rows (`eq:vxdef`, `eq:vydef` divided by a_coef in the residual: units
# of position, coefficient 1 on x): a fixed number, not relative to the fields, so their floor is
# 10 NEWTON_RTOL = 4e-14 of a unit displacement at every dt. 10 since the first solver (cf03723,
# no optimum measured); it is part of the floor rule that every fixed-step run file depends on
NEWTON_MOMENTUM_SCALE = 10.0
# eta of the first update, before a contraction rate is known: theta / (1 - theta) at an assumed
# theta = 1/2 (the first update is accepted alone only if it is already half the tolerance)
NEWTON_FIRST_ETA = 1.0
# kappa never asks for an iteration error below this many rounding units of the tolerance
# (scipy's BDF: 10 EPS / rtol), so a tight rtol cannot demand an error below the floor
NEWTON_KAPPA_EPS = 10.0
NEWTON_KAPPA_MAX = 0.01   # the largest kappa (scipy: 0.03): module docstring
# fixed-step BDF2 runs: Newton stops at this fraction of the last step's own local error
# (control.StepError; module docstring), the cap of the error-controlled runs' kappa
STEP_KAPPA = NEWTON_KAPPA_MAX
LU_KEEP_THETA = 3e-3      # tolerance rule: keep the LU over a step-size change if the last contraction
LU_KEEP_RATIO = 2.0       # was below LU_KEEP_THETA and a_coef changed by at most this factor


def newton_kappa(rtol: float) -> float:
    """Newton's tolerance as a fraction of the local error tolerance (scipy's ``BDF``, capped
    at ``NEWTON_KAPPA_MAX`` instead of 0.03: module docstring)."""
    return max(NEWTON_KAPPA_EPS * EPS / rtol, min(NEWTON_KAPPA_MAX, rtol ** 0.5))


def update_rms(z, znew) -> float:
    """RMS over the nodes of the position change ``znew - z`` (the error norm's RMS, all modes)."""
    d = znew[X:Y + 1] - z[X:Y + 1]
    return float(np.sqrt(0.5 * np.mean(d[0] * d[0] + d[1] * d[1])))


def row_scales(z, ds):
    """The (6, 1) residual row scales of the floor rule (module docstring)."""
    sc = np.empty((NVAR, 1))
    sc[0] = sc[1] = (1.0 + np.max(np.abs(z[X:Y + 1]))) / ds
    sc[2] = (1.0 + np.max(np.abs(z[THETA]))) / ds
    sc[3] = (1.0 + np.max(np.abs(z[KAPPA]))) / ds
    sc[4] = sc[5] = NEWTON_MOMENTUM_SCALE
    return sc


def keep_factorisation(theta: float, a_coef: float, lu_coef: float) -> bool:
    """Keep an LU made for ``lu_coef`` at a step of ``a_coef`` (the tolerance rule; module docstring)?"""
    q = a_coef / lu_coef
    return theta <= LU_KEEP_THETA and 1.0 / LU_KEEP_RATIO <= q <= LU_KEEP_RATIO


def first_eta(same_step_size: bool) -> float:
    """η of the first update: ``NEWTON_FIRST_ETA`` with an LU made for this step size, else ∞."""
    return NEWTON_FIRST_ETA if same_step_size else np.inf
