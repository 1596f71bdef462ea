r"""Newton's method on the banded Jacobian of the discrete ring.

Every implicit time scheme of :mod:`ringbuckle.integrate` reduces a step to the
same nonlinear system: `eq:a`–`eq:z` at the new time level, with the
acceleration linear in the new positions, :math:`a = a_{\rm coef}\,x + h`
(:mod:`ringbuckle.model.physics`). :class:`BandedNewton` solves it.

The Jacobian (analytic) is factorised in the interleaved band ordering, by the
compiled band LU (:mod:`ringbuckle.integrate._kernels`) or LAPACK ``dgbtrf``,
and the factorisation is reused across iterations and steps (simplified
Newton): a factorisation costs about three iterations at N = 256. It is
refreshed when the residual (under the tolerance rule: the position update)
contracts by less than ``NEWTON_RATE`` per iteration, or when ``a_coef``
changes (under error control only if the last contraction was slow). When the
iteration stops, with which limits, and why: :mod:`~ringbuckle.integrate.stopping`
(the rounding floor for every run; the run's own tolerance for error-controlled
runs, and a fraction of each step's local error at the fixed steps of noise
runs, both followed by :func:`~ringbuckle.integrate.projection.project_length`). With numba the
iterations between two factorisations are one compiled call,
:func:`~ringbuckle.integrate._kernels.newton_solve`, which makes the same
decisions as the Python loop of :meth:`BandedNewton.solve_step` (kept for the
numpy + LAPACK path): bit-identical under the floor rule; under the tolerance
rule the RMS of an update is summed in another order, so a stop may come one
update apart, within the tolerance. Where the iterations of a step go, what was
tried: ``docs/solver.md`` (Newton's iterations).
"""

from __future__ import annotations

import os

import numpy as np
from . import _kernels
from ..model import _kernels as _model_kernels
from ..model.physics import NVAR, X, Y
from .projection import PROJECT_CLOSURE, PROJECT_MAXITER, project_length
from .stopping import (EPS, LU_KEEP_RATIO, LU_KEEP_THETA, NEWTON_DIVERGE_RATE, NEWTON_KAPPA_MAX,  # noqa: F401
                       NEWTON_MAXITER, NEWTON_RATE, NEWTON_RTOL, NEWTON_STALL_RATE, NEWTON_STALL_RTOL,
                       first_eta, keep_factorisation, newton_kappa, row_scales, update_rms)

#: error-controlled runs stop Newton at their tolerance, noise runs' fixed steps at a fraction of
#: their local error (:mod:`.stopping`); False: every run at the rounding floor
#: (``benchmarks/newton.py`` and ``benchmarks/newton_build.py`` compare the two)
TOLERANCE_RULE = True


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
        #: Newton stops at its tolerance (:mod:`.stopping`); None: at the rounding floor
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

    def project(self, z):
        """``z`` with its positions on the length constraint (:func:`project_length`, compiled
        when the kernels are): a new array."""
        if not self.compiled:
            return project_length(z, self.ring.ds)
        zp = np.empty_like(z)
        _kernels.project_length(np.ascontiguousarray(z), self.ring.ds, PROJECT_MAXITER, PROJECT_CLOSURE, zp)
        return zp

    # -- linear algebra ---------------------------------------------------------
    def factor(self, z, a_coef, pressure, count=True):
        ring = self.ring
        if self.compiled:
            ab = self._ab
            _model_kernels.jacobian_band(z, a_coef, pressure, ring.ds, ring._flat_2d, self._ab_flat)
            info = _kernels.band_lu(ab, ring.kl, ring.ku, self._ipiv)
            lu, piv = ab, self._ipiv
        else:
            from scipy.linalg import lapack     # the numpy path only: scipy.linalg costs 0.26 s to import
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
        from scipy.linalg import lapack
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
        return row_scales(z, ds)

    # -- the iteration ----------------------------------------------------------
    def _keep(self, a_coef, tol) -> bool:
        """Keep a factorisation made for another step size (``a_coef``)? :mod:`.stopping`."""
        return tol is not None and keep_factorisation(self._theta, a_coef, self._lu_coef)

    def position_tolerance(self, z) -> float | None:
        """The tolerance's ``newton_tolerance(z)``, or None (floor rule): under error control
        κ (atol + rtol A), A of the last positions the controller saw (the previous step's, or a
        rejected attempt's: A changes by O(σh) per step, and it costs nothing); at fixed steps
        ``STEP_KAPPA`` times the last step's local error (:class:`~.control.StepError`)."""
        if self.tolerance is None or not TOLERANCE_RULE:
            return None
        return self.tolerance.newton_tolerance(z)

    def _on_updates(self) -> bool:
        """Refresh on the position updates' contraction (the fixed steps of noise runs), not the residual's."""
        return bool(getattr(self.tolerance, "refresh_on_updates", False))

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
        (:func:`project_length`; :mod:`.stopping`).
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
        theta = 0.0                  # contraction of the last update (tolerance rule)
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
            elif self._on_updates():     # the contraction of the positions (stopping.py)
                slow = theta > NEWTON_RATE
            else:
                slow = rate > NEWTON_RATE
            if slow:
                if err <= NEWTON_STALL_RTOL and rate >= NEWTON_STALL_RATE:
                    self.stats.stalled += 1
                    return True, z, k + 1, ""          # stalled at the rounding floor
                if age > 0:
                    self.factor(z, a_coef, pressure)
                    age = 0
                elif rate > NEWTON_DIVERGE_RATE:
                    return False, z, k + 1, "Newton diverged"
            r_prev = err
            znew = self.update(z, R)
            age += 1
            if tol is not None:
                dx = update_rms(z, znew)
                theta = dx / dx_prev
                # the iteration error left after this update, eta |dz| (Hairer & Wanner);
                # before a rate is known, NEWTON_FIRST_ETA (a contraction of 1/2 assumed)
                if k == 0:
                    eta = first_eta(self._lu_coef == a_coef)
                else:
                    eta = theta / (1.0 - theta) if theta < 1.0 else np.inf
                if eta * dx <= tol:
                    self.stats.tolerance_stops += 1
                    self._theta = theta if k > 0 else np.inf
                    return True, self.project(znew), k + 1, ""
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
                    pos_tol, dx, self._lu_coef == a_coef, self._on_updates())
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
            return True, self.project(z), nit, ""
        if out in (_kernels.CONVERGED, _kernels.STALLED):
            return True, z, nit, ""
        msg = {_kernels.NONFINITE: "non-finite residual", _kernels.DIVERGED: "Newton diverged"}
        return False, z, nit, msg.get(out, f"no convergence in {self.max_iter} Newton iterations")
