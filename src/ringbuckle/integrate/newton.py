r"""Newton's method on the banded Jacobian of the discrete ring.

Every implicit time scheme of :mod:`ringbuckle.integrate` reduces a step to the
same nonlinear system: `eq:a`–`eq:z` at the new time level, with the
acceleration linear in the new positions, :math:`a = a_{\rm coef}\,x + h`
(:mod:`ringbuckle.model.physics`). :class:`BandedNewton` solves it.

The Jacobian (analytic) is factorised in the interleaved band ordering, by the
compiled band LU (:mod:`ringbuckle.integrate._kernels`) or LAPACK ``dgbtrf``,
and the factorisation is reused across iterations and steps (simplified
Newton); it is refreshed when the residual contracts by less than
``NEWTON_RATE`` per iteration, or when ``a_coef`` changes (under error control
only if the last contraction was slow, below).

Convergence, fixed steps (``NEWTON_RTOL``): every row of the residual is below
``NEWTON_RTOL`` times its scale (:meth:`BandedNewton.scales`). The geometric
rows (`eq:a`–`eq:c`) and the moment row are scaled by ``(1 + max|field|)/Δs``,
so ``NEWTON_RTOL`` is a relative error of the positions, angles and curvature
near machine precision. The momentum rows are divided by ``a_coef`` in the
residual (:meth:`~ringbuckle.model.physics.DiscreteRing.residual`) and scaled
by a fixed 10, so their tolerance, in units of force per length, is
``10 NEWTON_RTOL a_coef`` (``a_coef = 9/(4Δt²)`` for BDF2), i.e. it grows as
Δt⁻² in force and stays fixed in position (the quantity it multiplies).
An iteration that stalls at the rounding floor (contraction rate ≥ 0.5 and the
scaled residual below ``NEWTON_STALL_RTOL``) is accepted and counted in
:attr:`NewtonStats.stalled`, so that a run file says how often this happened.
Fixed-step runs use only this rule (their run files are those of before).

Convergence, error-controlled runs (the tolerance rule)
--------------------------------------------------------
The iteration only has to be exact against the local error the controller
accepts (Hairer & Wanner, *Solving ODEs II*, §IV.8, the stopping criterion of
simplified Newton; scipy's ``BDF`` and RADAU5 do the same). The state of the
scheme is the positions: θ, κ and F are fixed by them through `eq:a`–`eq:z`,
and the history of BDF2 (`eq:vxdef`, `eq:vydef`) keeps positions and their
velocities only. So after each update :math:`\Delta_k` the iteration stops when

.. math::

    \eta_k\,\|\Delta x_k\| \le \kappa\,(\mathrm{atol} + \mathrm{rtol}\,A),\qquad
    \eta_k = \frac{\theta_k}{1-\theta_k},\quad \theta_k = \frac{\|\Delta x_k\|}{\|\Delta x_{k-1}\|},

:math:`\eta_k\|\Delta x_k\|` being the estimate of the error left in the
positions by a linearly convergent iteration of rate θ_k, and
``atol + rtol A`` the controller's own position scale
(:meth:`~ringbuckle.integrate.control.ErrorNorm.scale`, A the shape amplitude of
the last positions the controller measured, i.e. of the previous step: A changes
by O(σh) per step). ‖·‖ is the RMS over the nodes of the position part of the update,
all Fourier modes: never smaller than the controller's low-pass RMS, so the
iteration error is at most κ of the tolerance in the controller's norm, and
the local error estimate (the converged positions minus the guess) moves by
at most κ. κ is scipy's ``newton_tol = max(10 EPS / rtol, min(0.03, √rtol))`` with 0.01
for 0.03 (:func:`newton_kappa`: 0.01 at rtol = 1e-2 and 1e-4, 3.2e-3 at 1e-5).
Why the smaller cap: in a noise run the slow unstable modes (mode 2 at P = 8)
start far below the shape amplitude A that sets the tolerance. The truncation
error of a mode is proportional to its own dynamics, the iteration error is not,
so an iteration error of 0.03 rtol A per step is a random walk in the seed of the
slow mode: at P = 8 (N = 256, rtol = 1e-2) it moved the contact time by 4 % (2.534
against 2.633 with Newton to the floor and 2.634 at fixed Δt = 1e-3); with 0.01
by 0.2 % (2.628), for 2.17 instead of 1.90 iterations per step. Before a rate is known
(the first update) η = 1, a contraction of 1/2 assumed, and only with a
factorisation made for this step size. The floor rule above still ends the
iteration when it is met first, and the refresh of the factorisation keeps
``NEWTON_RATE`` (without the prediction to the floor, which no longer decides).

The constraint stays exact: the positions left within κ·tol of the solution
would have a length defect of that size (first order), so after a stop by the
tolerance rule they are projected onto the constraint
(:func:`project_length`: every segment of length Δs, the ring closed by a
least-norm rotation of the segment directions). The length
:math:`\ell` (`eq:elltj`) is then 2π to rounding (measured ≤ 6e-16, as with the
floor rule), and the nodes move by the length defects, a fraction of the
position tolerance. The residual of `eq:a`, `eq:b` is then of the order of the
iteration error over Δs, as for any iterate within the tolerance.

The factorisation under the tolerance rule: a step-size change (a new
``a_coef``) refactorises only if the last solve contracted by more than
``LU_KEEP_THETA`` per update or ``a_coef`` changed by more than
``LU_KEEP_RATIO``; a slow contraction refactorises as always. The Jacobian's
dependence on ``a_coef`` (the ``1/a_coef`` of the force columns of the
momentum rows) is no row or column scaling, so the kept LU is a simplified
Newton matrix, used while it contracts well. Measured (``benchmarks/newton.py``,
N = 256, whole runs): the growth case (mode-3 seed, P = 8.7, rtol = 1e-5) 3.04 →
2.00 iterations and 0.72 → 0.06 factorisations per step; noise runs at the
pipeline's rtol = 1e-2 (P = 8, 32, 128) 4.8–7.3 → 2.2–2.7 iterations and
1.2–1.9 → 0.5–1.2 factorisations per step (their step size changes at almost
every step early on, and the factorisation is then refreshed when the last
contraction was slow: keeping it regardless saves 0.2 factorisations per step
and costs 0.7 iterations, at about 3 iterations per factorisation no gain).

Why the iterations rise with Δt (N = 256, measured over whole runs)
---------------------------------------------------------------------------
* Growth case (mode-3 seed α0 = 1e-4, P = 8.7, T = 2): at Δt = 1e-3, 2.0 → 2.75
  iterations per step from the first to the last quarter of the run and at most
  0.07 factorisations per step; at Δt = 1e-2, 2.8 → 4.0 iterations and
  0.04 → 1.0 factorisations per step. Noise case (P = 32): 5.5, 5.0, 4.8, 4.6
  iterations and 1.0 factorisation per step at Δt = 1, 2, 5, 10 × 1e-3.
* The factorisation goes stale. Simplified Newton contracts at about
  :math:`\|J^{-1}\,\Delta J\|`, ΔJ the change of the Jacobian since it was
  factorised: through cos, sin of the midpoint angle (Δθ ≈ Δt θ_t) and through
  the normal force :math:`F\cdot n` (entry ``d3``), the index-3 multiplier.
  Both change per step in proportion to Δt and to the amplitude (θ_t ∝ σα),
  so at Δt = 1e-2 the LU is refreshed every step once α has grown. In the
  noise runs the multiplier carries the grid-scale modes (ω_k ≈ k², k ≤ 32,
  ω Δt ≈ 1 at Δt = 1e-3): the normal force changes by O(itself) per step at
  any Δt, hence one factorisation per step whatever Δt.
* The guess error sets how many contractions are needed to reach
  ``NEWTON_RTOL`` (the rounding floor): log(e_0/NEWTON_RTOL)/log(1/rate). The
  extrapolant's position error is O(Δt³ x'''), but a position defect δx costs
  a force correction ``a_coef`` δx ∝ δx/Δt² in the momentum rows (the
  multiplier's sensitivity grows like Δt⁻²), so e_0 in the force rows falls
  only like Δt, not Δt³; with a fresh LU the rate is small, with a stale one
  it is the ΔJ above. Changing ``NEWTON_RATE`` from 0.2 to 0.6 changes
  nothing measurable: the remaining-iterations prediction fires first.
* Done: the first guess is the extrapolant for unequal steps too (Lagrange
  weights in :meth:`BDF2Stepper._predict`; before, any change of h fell back
  to the previous state, an O(h v) guess); the error controller holds h when
  it would grow by less than ``control.HOLD`` so that ``a_coef`` and the LU
  survive; with numba the iterations between factorisations (residual,
  norm, band solves) are one compiled call,
  :func:`~ringbuckle.integrate._kernels.newton_solve`, which makes the same
  decisions as the Python loop of :meth:`BandedNewton.solve_step` (kept for
  the numpy + LAPACK path; the runs are bit-identical to that loop with the
  compiled kernels under the floor rule; under the tolerance rule the RMS of an update is
  summed in another order, so a stop may come one update apart, within the tolerance); the refresh returns to Python (with the Jacobian and LU
  inside, the same speed but twice the first compile time). Done later: the
  tolerance rule above, for error-controlled runs only (fixed-step runs keep
  every bit).
* Tried, does not pay: factorising at the guess whenever the previous step
  found its old factorisation stale (saving the one stale solve per step).
  The guess is far from the solution in the multiplier, and an LU made there
  contracts at ~1e-2 per iteration, against ~1e-4 for the LU made at the first
  iterate (after one stale solve); noise run P = 32, N = 256, 500 steps: 5.37
  instead of 4.98 iterations and 1.36 instead of 1.01 factorisations per step.
  With the LU made at the first iterate the errors fall as e_{k+1} ≈ C e₁ e_k
  (C ≈ 2, measured), so the three fresh solves per step are what the
  rounding-floor tolerance costs.
"""

from __future__ import annotations

import math
import os

import numpy as np
from scipy.linalg import lapack

from . import _kernels
from ..model import _kernels as _model_kernels
from ..model.physics import KAPPA, NVAR, THETA, X, Y

NEWTON_MAXITER = 10      # iterations per attempt before the step is retried
NEWTON_RATE = 0.2        # refresh the Jacobian when |R_k| > NEWTON_RATE |R_{k-1}|
NEWTON_RTOL = 4e-15      # convergence: |R_e| <= NEWTON_RTOL * scale_e on every row
NEWTON_STALL_RTOL = 1e-13  # accept a stalled iteration below this (rounding floor), counted
EPS = float(np.finfo(float).eps)
PROJECT_MAXITER = 4         # closure iterations of project_length (quadratic: 2 suffice)
PROJECT_CLOSURE = 4 * EPS   # |sum of the unit segment vectors| / N accepted as closed
NEWTON_KAPPA_MAX = 0.01   # the largest kappa (scipy: 0.03), module docstring
TOLERANCE_RULE = True     # error-controlled runs stop Newton at their tolerance (False: the floor, benchmarks)
LU_KEEP_THETA = 3e-3      # tolerance rule: keep the LU over a step-size change if the last contraction
LU_KEEP_RATIO = 2.0       # was below LU_KEEP_THETA and a_coef changed by at most this factor


def newton_kappa(rtol: float) -> float:
    """Newton's tolerance as a fraction of the local error tolerance (scipy's ``BDF``, capped
    at ``NEWTON_KAPPA_MAX`` instead of 0.03: module docstring)."""
    return max(10.0 * EPS / rtol, min(NEWTON_KAPPA_MAX, rtol ** 0.5))


def update_rms(z, znew) -> float:
    """RMS over the nodes of the position change ``znew - z`` (the error norm's RMS, all modes)."""
    d = znew[X:Y + 1] - z[X:Y + 1]
    return float(np.sqrt(0.5 * np.mean(d[0] * d[0] + d[1] * d[1])))


def project_length(z, ds, max_iter: int = PROJECT_MAXITER):
    r"""The positions moved onto the length constraint: every segment of length Δs, the ring closed.

    The tolerance rule leaves a position error of order κ·tol in the positions, hence a
    length defect of that order. Each segment keeps its direction :math:`\varphi_i` and gets
    the length Δs; the directions are then turned by the least-norm rotation
    :math:`\delta\varphi_i = q\cos\varphi_i - p\sin\varphi_i` that closes the ring,
    :math:`\sum_i e^{i\varphi_i} = 0` (a 2×2 Newton iteration in (p, q), each turn by atan(δφ), quadratic; the
    defect it removes is first order in the length defects). The nodes keep their mean.
    The length :math:`\ell = N\Delta s` holds to rounding; the nodes move by the length
    defects (a fraction of the position tolerance). θ, κ, F are unchanged. Returns a new array.
    """
    z = np.array(z)
    dx, dy = np.roll(z[X], -1) - z[X], np.roll(z[Y], -1) - z[Y]
    norm = np.sqrt(dx * dx + dy * dy)
    c, s = dx / norm, dy / norm                         # the segment directions, unit vectors
    n = c.size
    for _ in range(max_iter):
        sx, sy = c.sum(), s.sum()
        if math.hypot(sx, sy) <= PROJECT_CLOSURE * n:
            break
        a11, a12, a22 = np.dot(s, s), -np.dot(s, c), np.dot(c, c)
        det = a11 * a22 - a12 * a12
        p = (-sx * a22 + sy * a12) / det
        q = (-sy * a11 + sx * a12) / det
        d = q * c - p * s                               # turn by atan(d): unit vectors again
        inv = 1.0 / np.sqrt(1.0 + d * d)
        c, s = (c - d * s) * inv, (s + d * c) * inv
    for e, seg in ((X, ds * c), (Y, ds * s)):
        pos = np.empty(n)
        pos[0] = 0.0
        np.cumsum(seg[:-1], out=pos[1:])
        z[e] = pos + (z[e].mean() - pos.mean())
    return z


class ConvergenceError(RuntimeError):
    """Newton failed to converge, even with the smallest allowed sub-steps."""


class NewtonStats:
    """Counters of the nonlinear solves (scipy-style cost bookkeeping)."""

    def __init__(self):
        self.steps = 0            # accepted (sub-)steps
        self.iterations = 0       # Newton iterations (residual evaluations)
        self.factorizations = 0   # banded LU factorisations (Jacobian evaluations)
        self.retries = 0          # step halvings after a failed attempt
        self.max_iterations = 0   # worst iterations in one step
        self.stalled = 0          # steps accepted at the rounding floor (NEWTON_STALL_RTOL)
        self.tolerance_stops = 0  # steps stopped at the run's tolerance (then projected)

    def as_dict(self) -> dict:
        d = dict(vars(self))
        if not d["tolerance_stops"]:   # fixed-step runs: the meta of before, key for key
            del d["tolerance_stops"]
        d["mean_iterations"] = self.iterations / self.steps if self.steps else 0.0
        return d


def use_compiled(compiled: bool | None = None) -> bool:
    """Compiled kernels when numba is there, unless ``RINGBUCKLE_NO_NUMBA=1``."""
    if compiled is None:
        compiled = _kernels.AVAILABLE and os.environ.get("RINGBUCKLE_NO_NUMBA", "") in ("", "0")
    return bool(compiled)


class BandedNewton:
    """Simplified Newton for `eq:a`–`eq:z` at one time level.

    Parameters
    ----------
    ring : DiscreteRing
    max_iter : int
        Newton iterations per attempt.
    stats : NewtonStats
        Where the cost is counted (shared with the time scheme).
    compiled : bool, optional
        Use the numba kernels (default: when available).
    """

    def __init__(self, ring, max_iter: int = NEWTON_MAXITER, stats: NewtonStats | None = None,
                 compiled: bool | None = None):
        self.ring = ring
        self.compiled = use_compiled(compiled)
        self.max_iter = int(max_iter)
        self.stats = stats if stats is not None else NewtonStats()
        self._lu = self._piv = self._lu_coef = self._lu_z = None
        self._lu_pressure = None
        #: the run's :class:`~ringbuckle.integrate.control.ErrorNorm` (error-controlled runs):
        #: Newton stops at its tolerance (module docstring); None: at the rounding floor
        self.tolerance = None
        self._theta = np.inf           # the contraction rate of the last solve (tolerance rule)
        self._ab = np.zeros((ring.band_rows, ring.size), order="F")
        self._ab_flat = self._ab.reshape(-1, order="F")    # a view (Fortran order)
        self._ipiv = np.zeros(ring.size, dtype=np.int64)
        self._r = np.empty((NVAR, ring.nodes))
        self._b = np.empty(ring.size)
        self._row_index = np.ascontiguousarray(ring._row_index, dtype=np.int64)
        self._col_index = np.ascontiguousarray(ring._col_index, dtype=np.int64)

    # -- the factorisation, for checkpoint / resume -----------------------------
    def get_state(self) -> dict:
        if self._lu_z is None:
            return {}
        state = {"lu_z": self._lu_z, "lu_a_coef": np.array(self._lu_coef),
                 "lu_pressure": np.array(self._lu_pressure)}
        if self.tolerance is not None:    # the tolerance rule's memory (LU kept over an h change)
            state["lu_theta"] = np.array(self._theta)
        return state

    def set_state(self, state: dict) -> None:
        if "lu_z" in state:
            pressure = float(state["lu_pressure"]) if "lu_pressure" in state else self.ring.pressure
            self.factor(np.array(state["lu_z"]), float(state["lu_a_coef"]), pressure, count=False)
        if "lu_theta" in state:
            self._theta = float(state["lu_theta"])

    def invalidate(self) -> None:
        self._lu = self._lu_z = self._lu_coef = self._lu_pressure = None

    # -- linear algebra ---------------------------------------------------------
    def factor(self, z, a_coef, pressure, count=True):
        ring = self.ring
        if self.compiled:
            ab = self._ab
            _model_kernels.jacobian_band(z, a_coef, pressure, ring.ds, ring._flat_2d, self._ab_flat)
            info = _kernels.band_lu(ab, ring.kl, ring.ku, self._ipiv)
            lu, piv = ab, self._ipiv
        else:
            ab = ring.jacobian_band(z, a_coef, out=self._ab, pressure=pressure)
            lu, piv, info = lapack.dgbtrf(ab, ring.kl, ring.ku, overwrite_ab=False)
        if info != 0:
            self.invalidate()
            raise np.linalg.LinAlgError(f"singular Jacobian (band LU info={info})")
        self._lu, self._piv, self._lu_coef, self._lu_z = lu, piv, a_coef, z.copy()
        self._lu_pressure = pressure
        if count:
            self.stats.factorizations += 1

    def solve(self, rhs_fields):
        ring = self.ring
        b = ring.residual_to_vector(rhs_fields)
        if self.compiled:
            _kernels.band_solve(self._lu, ring.kl, ring.ku, self._piv, b)
            return ring.unknowns_from_vector(b)
        sol, info = lapack.dgbtrs(self._lu, ring.kl, ring.ku, b, self._piv, overwrite_b=True)
        return ring.unknowns_from_vector(sol)

    def residual(self, z, a_coef, hx, hy, pressure):
        if self.compiled:
            ring = self.ring
            _model_kernels.residual(z, a_coef, hx, hy, pressure, ring.ds, self._r)
            return self._r
        return self.ring.residual(z, a_coef, hx, hy, pressure=pressure)

    def error(self, R, scales):
        """max over rows of |R| / scale; NaN if any entry is NaN."""
        if self.compiled:
            return _kernels.scaled_max(R, scales.ravel())
        err = np.abs(R) / scales
        return float("nan") if np.isnan(err).any() else float(np.max(err))

    def update(self, z, R):
        """The Newton update ``z - J^{-1} R`` (a new array)."""
        if self.compiled:
            out = np.empty_like(z)
            _kernels.newton_update(self._lu, self.ring.kl, self.ring.ku, self._piv, R,
                                   self._row_index, self._col_index, z, self._b, out)
            return out
        return z - self.solve(R)

    def scales(self, z):
        ds = self.ring.ds
        if self.compiled:
            sc = np.empty((NVAR, 1))
            _kernels.row_scales(z, ds, sc.reshape(-1))
            return sc
        sc = np.empty((NVAR, 1))
        sc[0] = sc[1] = (1.0 + np.max(np.abs(z[X:Y + 1]))) / ds
        sc[2] = (1.0 + np.max(np.abs(z[THETA]))) / ds
        sc[3] = (1.0 + np.max(np.abs(z[KAPPA]))) / ds
        sc[4] = sc[5] = 10.0
        return sc

    # -- the iteration ----------------------------------------------------------
    def _keep(self, a_coef, tol) -> bool:
        """Keep a factorisation made for another step size (``a_coef``)? Module docstring."""
        if tol is None:
            return False
        q = a_coef / self._lu_coef
        return self._theta <= LU_KEEP_THETA and 1.0 / LU_KEEP_RATIO <= q <= LU_KEEP_RATIO

    def position_tolerance(self, z) -> float | None:
        """κ (atol + rtol A), A of the last positions measured (else of ``z``), or None (floor rule)."""
        norm = self.tolerance
        if norm is None or not TOLERANCE_RULE:
            return None
        # the scale of the last positions the controller saw (the previous step's, or a
        # rejected attempt's): A changes by O(sigma h) per step, and it costs nothing
        scale = norm.last_scale if norm.last_scale is not None else norm.scale(z[X:Y + 1])
        return newton_kappa(norm.rtol) * scale

    def solve_step(self, z, a_coef, hx, hy, pressure):
        """Solve R(z) = 0 from the guess z. Returns (converged, z, n_iter, message).

        The stored factorisation is used while the residual contracts by
        ``NEWTON_RATE`` per iteration; otherwise the Jacobian is re-evaluated at
        the current iterate (so a poor guess gets full Newton). With numba the
        loop below runs as one compiled call (:meth:`_solve_compiled`); any change
        to it must be made in :func:`_kernels.newton_solve` too. With a
        ``tolerance`` (error-controlled runs) the iteration also stops once the
        position part of an update is small against the local error tolerance,
        and the positions are then projected onto the length constraint
        (:func:`project_length`; module docstring).
        """
        age = 1                      # solves since the factorisation was made
        # a changed pressure (a ramped load) keeps the factorisation: the Jacobian
        # depends on P only through small terms, and a slow contraction refreshes it
        tol = self.position_tolerance(z)
        if self._lu is None or (self._lu_coef != a_coef and not self._keep(a_coef, tol)):
            self.factor(z, a_coef, pressure)
            age = 0
        scales = self.scales(z)
        if self.compiled:
            return self._solve_compiled(z, a_coef, hx, hy, pressure, scales, age == 0, tol)
        r_prev = np.inf
        dx_prev = np.inf
        for k in range(self.max_iter):
            R = self.residual(z, a_coef, hx, hy, pressure)
            self.stats.iterations += 1
            err = self.error(R, scales)
            if not np.isfinite(err):
                return False, z, k + 1, "non-finite residual"
            if err <= NEWTON_RTOL:
                return True, z, k + 1, ""
            rate = err / r_prev
            if tol is None:
                slow = rate > NEWTON_RATE or err * rate ** (self.max_iter - k - 1) > NEWTON_RTOL
            else:
                slow = rate > NEWTON_RATE
            if slow:
                if err <= NEWTON_STALL_RTOL and rate >= 0.5:
                    self.stats.stalled += 1
                    return True, z, k + 1, ""          # stalled at the rounding floor
                if age > 0:
                    self.factor(z, a_coef, pressure)
                    age = 0
                elif rate > 1.0:
                    return False, z, k + 1, "Newton diverged"
            r_prev = err
            znew = self.update(z, R)
            age += 1
            if tol is not None:
                dx = update_rms(z, znew)
                theta = dx / dx_prev
                # the iteration error left after this update, eta |dz| (Hairer & Wanner);
                # before a rate is known, eta = 1 (a contraction of 1/2 assumed)
                if k == 0:
                    eta = 1.0 if self._lu_coef == a_coef else np.inf
                else:
                    eta = theta / (1.0 - theta) if theta < 1.0 else np.inf
                if eta * dx <= tol:
                    self.stats.tolerance_stops += 1
                    self._theta = theta if k > 0 else np.inf
                    return True, project_length(znew, self.ring.ds), k + 1, ""
                dx_prev = dx
            z = znew
        return False, z, self.max_iter, f"no convergence in {self.max_iter} Newton iterations"

    def _solve_compiled(self, z, a_coef, hx, hy, pressure, scales, fresh, tol=None):
        """The loop of :meth:`solve_step` as compiled calls (:func:`_kernels.newton_solve`),
        one per factorisation."""
        ring = self.ring
        z = np.array(z, dtype=float, order="C")          # the iterate, updated in place
        k0, err, resume, nit, dx = 0, 0.0, False, 0, np.inf
        pos_tol = -1.0 if tol is None else tol
        try:
            while True:
                out, nit, err, dx = _kernels.newton_solve(
                    z, a_coef, hx, hy, pressure, ring.ds, self._ab, ring.kl, ring.ku, self._ipiv,
                    self._row_index, self._col_index, self._r, self._b, scales.reshape(-1), k0, err,
                    fresh, resume, self.max_iter, NEWTON_RATE, NEWTON_RTOL, NEWTON_STALL_RTOL,
                    pos_tol, dx, self._lu_coef == a_coef)
                if out != _kernels.REFRESH:
                    break
                self.factor(z, a_coef, pressure)          # at the iterate; then the same update
                k0, fresh, resume = nit - 1, True, True
        finally:
            self.stats.iterations += nit
        if out == _kernels.STALLED:
            self.stats.stalled += 1
        if out == _kernels.TOLERANCE:
            self.stats.tolerance_stops += 1
            self._theta = dx
            zp = np.empty_like(z)
            _kernels.project_length(z, ring.ds, PROJECT_MAXITER, PROJECT_CLOSURE, zp)
            return True, zp, nit, ""
        if out in (_kernels.CONVERGED, _kernels.STALLED):
            return True, z, nit, ""
        msg = {_kernels.NONFINITE: "non-finite residual", _kernels.DIVERGED: "Newton diverged"}
        return False, z, nit, msg.get(out, f"no convergence in {self.max_iter} Newton iterations")
