r"""Time stepping of the discrete ring: BDF2 with Newton on a banded LU.

Velocities and accelerations use the backward differentiation formula of
Appendix A (`eq:vxdef`, `eq:vydef`, and its second application in `eq:z`):

.. math::

    v^j = \frac{3x^j - 4x^{j-1} + x^{j-2}}{2\Delta t},\qquad
    a^j = \frac{3v^j - 4v^{j-1} + v^{j-2}}{2\Delta t},

so :math:`a^j = c_2 x^j + h` with :math:`c_2 = 9/(4\Delta t^2)` and ``h`` built
from the history. Steps of unequal length (only used when a step is retried
with sub-steps) use the variable-step BDF2 coefficients with
:math:`\omega = h_j/h_{j-1}`:
:math:`v^j = [\tfrac{1+2\omega}{1+\omega}x^j - (1+\omega)x^{j-1}
+ \tfrac{\omega^2}{1+\omega}x^{j-2}]/h_j`.

Start-up (the paper does not say): the ring is at rest for t ≤ 0, and the
first step is a backward-Euler (BDF1) step, :math:`v^1 = (x^1-x^0)/\Delta t`,
:math:`a^1 = (v^1 - v^0)/\Delta t` with :math:`v^0 = 0`; its local error is
O(Δt²), so the scheme stays second order globally. BDF2 is used from the
second step on.

Newton: the Jacobian (analytic, :mod:`ringbuckle.physics`) is factorised with
LAPACK ``dgbtrf`` in the interleaved band ordering and the factorisation is
reused across iterations and steps (simplified Newton); it is refreshed when
the residual contracts by less than ``NEWTON_RATE`` per iteration, or when
the step coefficients change. A step whose Newton iteration fails (too many
iterations, divergence, NaN, singular factorisation) is retried as two
half-steps, recursively, at most ``MAX_HALVINGS`` times.
"""

from __future__ import annotations

import os

import numpy as np
from scipy.linalg import lapack

from . import _kernels
from .physics import DiscreteRing, NVAR, X, Y, THETA, KAPPA

NEWTON_MAXITER = 10      # iterations per attempt before the step is retried
NEWTON_RATE = 0.2        # refresh the Jacobian when |R_k| > NEWTON_RATE |R_{k-1}|
NEWTON_RTOL = 4e-15      # convergence: |R_e| <= NEWTON_RTOL * scale_e on every row
NEWTON_STALL_RTOL = 1e-13  # accept a stalled iteration below this (rounding floor)
MAX_HALVINGS = 4         # a failed step is retried as 2, 4, 8, 16 sub-steps


class ConvergenceError(RuntimeError):
    """Newton failed to converge, even with the smallest allowed sub-steps."""


class ContactStop(Exception):
    """Raised by run control when self-contact stops a run."""


class NewtonStats:
    """Counters of the nonlinear solves (scipy-style cost bookkeeping)."""

    def __init__(self):
        self.steps = 0            # accepted (sub-)steps
        self.iterations = 0       # Newton iterations (residual evaluations)
        self.factorizations = 0   # banded LU factorisations (Jacobian evaluations)
        self.retries = 0          # step halvings after a failed attempt
        self.max_iterations = 0   # worst iterations in one step

    def as_dict(self) -> dict:
        d = dict(vars(self))
        d["mean_iterations"] = self.iterations / self.steps if self.steps else 0.0
        return d


class RingStepper:
    """Advance the discrete ring in time.

    Parameters
    ----------
    ring : DiscreteRing
    z0 : (6, N) array
        Initial state (x, y, theta, kappa, Fx, Fy); the ring starts at rest.
    dt : float
        Time step.
    max_iter : int
        Newton iterations per attempt (default ``NEWTON_MAXITER``).

    Attributes
    ----------
    t : float, z : (6, N) array, v : (2, N) array (velocity of x, y),
    stats : NewtonStats
    """

    def __init__(self, ring: DiscreteRing, z0: np.ndarray, dt: float, max_iter: int = NEWTON_MAXITER,
                 compiled: bool | None = None):
        self.ring = ring
        # compiled kernels (numba) when available; RINGBUCKLE_NO_NUMBA=1 forces numpy + LAPACK
        if compiled is None:
            compiled = _kernels.AVAILABLE and os.environ.get("RINGBUCKLE_NO_NUMBA", "") in ("", "0")
        self.compiled = bool(compiled)
        self.dt = float(dt)
        self.max_iter = int(max_iter)
        self.t = 0.0
        self.z = np.array(z0, dtype=float)
        self.v = np.zeros((2, ring.n))
        self.stats = NewtonStats()
        # history: previous two positions/velocities and step size
        self._xh = [self.z[X:Y + 1].copy()]           # x^{j-1}, x^{j-2}, ... (newest first)
        self._vh = [self.v.copy()]
        self._zh = [self.z.copy()]                    # states for the predictor
        self._h_prev = None
        self._lu = None
        self._piv = None
        self._lu_c2 = None
        self._lu_z = None
        self._ab = np.zeros((ring.band_rows, ring.size), order="F")
        self._ab_flat = self._ab.reshape(-1, order="F")    # a view (Fortran order)
        self._ipiv = np.zeros(ring.size, dtype=np.int64)
        self._r = np.empty((NVAR, ring.n))

    # -- history (for checkpoint / resume) ------------------------------------
    def get_state(self) -> dict:
        """Everything needed to continue bit for bit (arrays only)."""
        k = len(self._xh)
        state = {
            "t": np.array(self.t),
            "xh": np.array(self._xh), "vh": np.array(self._vh), "zh": np.array(self._zh),
            "h_prev": np.array(np.nan if self._h_prev is None else self._h_prev),
            "nhist": np.array(k),
        }
        if self._lu_z is not None:
            state["lu_z"] = self._lu_z
            state["lu_c2"] = np.array(self._lu_c2)
        return state

    def set_state(self, state: dict) -> None:
        self.t = float(state["t"])
        self._xh = [a.copy() for a in state["xh"]]
        self._vh = [a.copy() for a in state["vh"]]
        self._zh = [a.copy() for a in state["zh"]]
        self.z = self._zh[0].copy()
        self.v = self._vh[0].copy()
        h = float(state["h_prev"])
        self._h_prev = None if np.isnan(h) else h
        if "lu_z" in state:
            self._factor(np.array(state["lu_z"]), float(state["lu_c2"]), count=False)

    # -- Newton ---------------------------------------------------------------
    def _factor(self, z, c2, count=True):
        ring = self.ring
        if self.compiled:
            ab = self._ab
            _kernels.jacobian_band(z, c2, ring.pressure, ring.ds, ring._flat_2d, self._ab_flat)
            info = _kernels.band_lu(ab, ring.kl, ring.ku, self._ipiv)
            lu, piv = ab, self._ipiv
        else:
            ab = ring.jacobian_band(z, c2, out=self._ab)
            lu, piv, info = lapack.dgbtrf(ab, ring.kl, ring.ku, overwrite_ab=False)
        if info != 0:
            self._lu = self._lu_z = self._lu_c2 = None
            raise np.linalg.LinAlgError(f"singular Jacobian (band LU info={info})")
        self._lu, self._piv, self._lu_c2, self._lu_z = lu, piv, c2, z.copy()
        if count:
            self.stats.factorizations += 1

    def _solve(self, rhs_fields):
        ring = self.ring
        b = ring.residual_to_vector(rhs_fields)
        if self.compiled:
            _kernels.band_solve(self._lu, ring.kl, ring.ku, self._piv, b)
            return ring.unknowns_from_vector(b)
        sol, info = lapack.dgbtrs(self._lu, ring.kl, ring.ku, b, self._piv, overwrite_b=True)
        return ring.unknowns_from_vector(sol)

    def _residual(self, z, c2, hx, hy):
        if self.compiled:
            ring = self.ring
            _kernels.residual(z, c2, hx, hy, ring.pressure, ring.ds, self._r)
            return self._r
        return self.ring.residual(z, c2, hx, hy)

    def _error(self, R, scales):
        if self.compiled:
            return _kernels.scaled_max(R, scales.ravel())
        return np.max(np.abs(R) / scales)

    def _scales(self, z):
        ds = self.ring.ds
        sc = np.empty((NVAR, 1))
        sc[0] = sc[1] = (1.0 + np.max(np.abs(z[X:Y + 1]))) / ds
        sc[2] = (1.0 + np.max(np.abs(z[THETA]))) / ds
        sc[3] = (1.0 + np.max(np.abs(z[KAPPA]))) / ds
        sc[4] = sc[5] = 10.0
        return sc

    def _newton(self, z, c2, hx, hy):
        """Solve R(z) = 0 from the guess z. Returns (converged, z, n_iter, message).

        Simplified Newton: the stored factorisation is used while the residual
        contracts by ``NEWTON_RATE`` per iteration; otherwise the Jacobian is
        re-evaluated at the current iterate (so a poor guess gets full Newton).
        """
        ring = self.ring
        age = 1                      # solves since the factorisation was made
        if self._lu is None or self._lu_c2 != c2:
            self._factor(z, c2)
            age = 0
        scales = self._scales(z)
        r_prev = np.inf
        for k in range(self.max_iter):
            R = self._residual(z, c2, hx, hy)
            self.stats.iterations += 1
            err = self._error(R, scales)
            if not np.isfinite(err):
                return False, z, k + 1, "non-finite residual"
            if err <= NEWTON_RTOL:
                return True, z, k + 1, ""
            rate = err / r_prev
            slow = rate > NEWTON_RATE or err * rate ** (self.max_iter - k - 1) > NEWTON_RTOL
            if slow:
                if err <= NEWTON_STALL_RTOL and rate >= 0.5:
                    return True, z, k + 1, ""          # stalled at the rounding floor
                if age > 0:
                    self._factor(z, c2)
                    age = 0
                elif rate > 1.0:
                    return False, z, k + 1, "Newton diverged"
            r_prev = err
            z = z - self._solve(R)
            age += 1
        return False, z, self.max_iter, f"no convergence in {self.max_iter} Newton iterations"

    # -- stepping -------------------------------------------------------------
    def _coefficients(self, h):
        """(beta0, hist_x, hist_v) so that v = beta0*x + gx, a = beta0*v + gv."""
        xh, vh = self._xh, self._vh
        if len(xh) < 2 or self._h_prev is None:            # BDF1 start
            b0 = 1.0 / h
            gx = -xh[0] / h
            gv = -vh[0] / h
        else:
            w = h / self._h_prev
            b0 = (1.0 + 2.0 * w) / ((1.0 + w) * h)
            c1, c2_ = -(1.0 + w) / h, w * w / ((1.0 + w) * h)
            gx = c1 * xh[0] + c2_ * xh[1]
            gv = c1 * vh[0] + c2_ * vh[1]
        return b0, gx, gv

    def _predict(self, h):
        zh = self._zh
        if len(zh) >= 3 and self._h_prev == h:
            return 3.0 * zh[0] - 3.0 * zh[1] + zh[2]
        if len(zh) >= 2 and self._h_prev == h:
            return 2.0 * zh[0] - zh[1]
        return zh[0].copy()

    def _attempt(self, h):
        b0, gx, gv = self._coefficients(h)
        c2 = b0 * b0
        hxy = b0 * gx + gv
        try:
            ok, z, nit, msg = self._newton(self._predict(h), c2, hxy[0], hxy[1])
        except np.linalg.LinAlgError as exc:
            return False, str(exc)
        if not ok:
            return False, msg
        self.stats.steps += 1
        self.stats.max_iterations = max(self.stats.max_iterations, nit)
        v = b0 * z[X:Y + 1] + gx
        self._xh = [z[X:Y + 1].copy()] + self._xh[:1]
        self._vh = [v] + self._vh[:1]
        self._zh = [z] + self._zh[:2]
        self._h_prev = h
        self.z, self.v = z, v
        self.t += h
        return True, ""

    def _advance(self, h, depth):
        saved = (self._xh, self._vh, self._zh, self._h_prev, self.t)
        ok, msg = self._attempt(h)
        if ok:
            return
        if depth >= MAX_HALVINGS:
            raise ConvergenceError(f"step at t={self.t:.6g} failed with dt={h:.3g}: {msg}")
        self._xh, self._vh, self._zh, self._h_prev, self.t = saved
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
