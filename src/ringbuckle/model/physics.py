r"""The discrete ring of Appendix A: residual, analytic Jacobian, banded layout.

The unknowns at time level :math:`t_j` are, at each of the N periodic nodes
:math:`s_i = i\,\Delta s` (:math:`\Delta s = 2\pi/N`, i = 0 … N−1),

.. math:: z_i = (x_i, y_i, \theta_i, \kappa_i, F_{x,i}, F_{y,i}),

with :math:`\theta` wrapping by :math:`2\pi` (:math:`\theta_N = \theta_0 + 2\pi`)
and all other fields periodic. On every interval (i, i+1) six equations hold
(Appendix A, `eq:a`–`eq:z`, with :math:`f_{i+1/2} = (f_i + f_{i+1})/2`):

.. math::

    (x_{i+1}-x_i)/\Delta s &= \cos\theta_{i+1/2}                          && \text{(eq:a)}\\
    (y_{i+1}-y_i)/\Delta s &= \sin\theta_{i+1/2}                          && \text{(eq:b)}\\
    (\theta_{i+1}-\theta_i)/\Delta s &= \kappa_{i+1/2}                    && \text{(eq:c)}\\
    (\kappa_{i+1}-\kappa_i)/\Delta s &= F_{x,i+1/2}\sin\theta_{i+1/2}
                                       - F_{y,i+1/2}\cos\theta_{i+1/2}   \\
    (F_{x,i+1}-F_{x,i})/\Delta s - P\sin\theta_{i+1/2} &= a_{x,i+1/2}     \\
    (F_{y,i+1}-F_{y,i})/\Delta s + P\cos\theta_{i+1/2} &= a_{y,i+1/2}     && \text{(eq:z)}

The accelerations are linear in the new positions: the time stepper
(:mod:`ringbuckle.integrate`) supplies ``a_coef`` and ``hx``, ``hy`` such that
:math:`a = a_{\rm coef}\,x + h_x` (for BDF2 with a constant step, `eq:vxdef` applied
twice, :math:`a_{\rm coef} = 9/(4\Delta t^2)`). The two momentum rows are divided by
``a_coef`` so that every row is O(1) in its dominant unknowns; this keeps the
residual's rounding floor near machine precision at small ``dt``.

The Jacobian is block-bidiagonal and cyclic (interval i couples nodes i and
i+1, interval N−1 couples N−1 and 0). Ordering the nodes as 0, N−1, 1, N−2, 2, …
(:func:`interleave_order`) and giving each interval's six equations the row
block between its two nodes' slots (:func:`interval_rows`) turns it into a pure
band matrix, every row block at most one block from its unknowns (kl = 7,
ku = 10 for every N), which LAPACK's banded LU (``dgbtrf``/``dgbtrs``) or the
compiled band LU factorises in O(N).
"""

from __future__ import annotations

import numpy as np

NVAR = 6
X, Y, THETA, KAPPA, FX, FY = range(NVAR)
VAR_NAMES = ("x", "y", "theta", "kappa", "Fx", "Fy")

# Jacobian sparsity: (equation, variable, side) with side 0 = node i, 1 = node i+1.
_PATTERN = (
    (0, X, 0), (0, X, 1), (0, THETA, 0), (0, THETA, 1),
    (1, Y, 0), (1, Y, 1), (1, THETA, 0), (1, THETA, 1),
    (2, THETA, 0), (2, THETA, 1), (2, KAPPA, 0), (2, KAPPA, 1),
    (3, KAPPA, 0), (3, KAPPA, 1), (3, FX, 0), (3, FX, 1), (3, FY, 0), (3, FY, 1),
    (3, THETA, 0), (3, THETA, 1),
    (4, FX, 0), (4, FX, 1), (4, THETA, 0), (4, THETA, 1), (4, X, 0), (4, X, 1),
    (5, FY, 0), (5, FY, 1), (5, THETA, 0), (5, THETA, 1), (5, Y, 0), (5, Y, 1),
)


# Position of each equation / variable inside its 6-block of the band ordering,
# chosen (by exhaustive search over the 720 x 720 orderings) to minimise the
# factorisation cost kl (kl + ku): kl = 7, ku = 10.
_EQ_POS = np.array([0, 4, 5, 2, 1, 3])
_VAR_POS = np.array([0, 3, 4, 5, 1, 2])


def interleave_order(nodes: int) -> np.ndarray:
    """Node order 0, N−1, 1, N−2, … ; returns ``pos`` with ``pos[i]`` = slot of node i."""
    order = np.empty(nodes, dtype=np.intp)
    order[0::2] = np.arange((nodes + 1) // 2)
    order[1::2] = nodes - 1 - np.arange(nodes // 2)
    pos = np.empty(nodes, dtype=np.intp)
    pos[order] = np.arange(nodes)
    return pos


def interval_rows(pos: np.ndarray) -> np.ndarray:
    """Row block of each interval (i, i+1): the slot between its two nodes' slots.

    Interior intervals join slots two apart and take the slot in between; the
    two end intervals (slots 0–1 and N−2–N−1) take the outer slot. This is a
    bijection, so every row block is at most one block from its unknowns.
    """
    n = pos.size
    a, b = pos, np.roll(pos, -1)
    rows = (a + b) // 2
    ends = np.abs(a - b) == 1
    rows[ends] = np.where(np.minimum(a, b)[ends] == 0, 0, np.maximum(a, b)[ends])
    if np.unique(rows).size != n:
        raise AssertionError("interval row assignment is not a bijection")
    return rows


class DiscreteRing:
    """Residual and banded Jacobian of the Appendix A system on N nodes.

    Parameters
    ----------
    nodes : int
        Number of periodic nodes N (Δs = 2π/N).
    pressure : float
        Dimensionless pressure P (`eqn:Pdefn`).
    """

    def __init__(self, nodes: int, pressure: float):
        self.nodes = int(nodes)
        self.pressure = float(pressure)
        self.ds = 2.0 * np.pi / self.nodes
        self.s = self.ds * np.arange(self.nodes)
        n = self.nodes
        self.ip = np.roll(np.arange(n), -1)          # node i+1
        self.wrap = np.zeros(n)
        self.wrap[-1] = 2.0 * np.pi                   # theta_N = theta_0 + 2 pi
        pos = interleave_order(n)
        self.pos = pos
        # global indices in the banded ordering
        eq = np.array([p[0] for p in _PATTERN])
        var = np.array([p[1] for p in _PATTERN])
        side = np.array([p[2] for p in _PATTERN])
        intervals = np.arange(n)
        nodes = np.where(side[:, None] == 0, intervals[None, :], self.ip[None, :])
        rblock = interval_rows(pos)
        rows = NVAR * rblock[intervals][None, :] + _EQ_POS[eq][:, None]
        cols = NVAR * pos[nodes] + _VAR_POS[var][:, None]
        self.size = NVAR * n
        self.kl = int(np.max(rows - cols))
        self.ku = int(np.max(cols - rows))
        self.band_rows = 2 * self.kl + self.ku + 1
        # Fortran-ordered band storage: A[r, c] -> ab[kl + ku + r - c, c]
        self._flat_2d = cols * self.band_rows + (self.kl + self.ku + rows - cols)   # (32, N)
        self._flat = self._flat_2d.ravel()
        self._rows, self._cols = rows, cols
        # permutations between (6, N) arrays and banded vectors
        self._col_index = NVAR * pos[None, :] + _VAR_POS[:, None]       # unknowns
        self._row_index = NVAR * rblock[None, :] + _EQ_POS[:, None]     # equations

    # -- layout -------------------------------------------------------------
    def residual_to_vector(self, residual: np.ndarray) -> np.ndarray:
        """(6, N) residual -> right-hand side in the banded row order."""
        out = np.empty(self.size)
        out[self._row_index] = residual
        return out

    def unknowns_to_vector(self, fields: np.ndarray) -> np.ndarray:
        """(6, N) unknowns -> vector in the banded column order."""
        out = np.empty(self.size)
        out[self._col_index] = fields
        return out

    def unknowns_from_vector(self, vec: np.ndarray) -> np.ndarray:
        """Vector in the banded column order -> (6, N) unknowns."""
        return vec[self._col_index]

    # -- equations ----------------------------------------------------------
    def residual(self, z: np.ndarray, a_coef: float, hx: np.ndarray, hy: np.ndarray,
                 pressure: float | None = None) -> np.ndarray:
        """Scaled residual, shape (6, N): row e is equation e on every interval.

        Parameters
        ----------
        z : (6, N) array  (x, y, theta, kappa, Fx, Fy)
        a_coef, hx, hy : acceleration a = a_coef * (x, y) + (hx, hy) at the nodes.
        pressure : float, optional
            P at the new time level (a load's value); default ``self.pressure``.
        """
        ds = self.ds
        zn = np.concatenate([z[:, 1:], z[:, :1]], axis=1)     # node i+1
        D = (zn - z) * (1.0 / ds)
        A = 0.5 * (z + zn)
        m = A[THETA]
        m[-1] += np.pi                                        # theta_N = theta_0 + 2 pi
        D[THETA, -1] += 2.0 * np.pi / ds
        cm, sm = np.cos(m), np.sin(m)
        inv = 1.0 / a_coef
        P = self.pressure if pressure is None else float(pressure)
        r = np.empty((NVAR, self.nodes))
        r[0] = D[X] - cm
        r[1] = D[Y] - sm
        r[2] = D[THETA] - A[KAPPA]
        r[3] = D[KAPPA] - (A[FX] * sm - A[FY] * cm)
        r[4] = (D[FX] - P * sm) * inv - A[X] - 0.5 * inv * (hx + np.roll(hx, -1))
        r[5] = (D[FY] + P * cm) * inv - A[Y] - 0.5 * inv * (hy + np.roll(hy, -1))
        return r

    def jacobian_values(self, z: np.ndarray, a_coef: float, pressure: float | None = None) -> np.ndarray:
        """Analytic Jacobian entries in the order of ``_PATTERN``, shape (32, N)."""
        ip, ds, n = self.ip, self.ds, self.nodes
        th = z[THETA]
        m = 0.5 * (th + th[ip] + self.wrap)
        cm, sm = np.cos(m), np.sin(m)
        fxm = 0.5 * (z[FX] + z[FX][ip])
        fym = 0.5 * (z[FY] + z[FY][ip])
        inv = 1.0 / a_coef
        P = self.pressure if pressure is None else float(pressure)
        one = np.full(n, 1.0 / ds)
        half = np.full(n, -0.5)
        f_ds = np.full(n, inv / ds)
        d3 = -0.5 * (fxm * cm + fym * sm)
        return np.stack([
            -one, one, 0.5 * sm, 0.5 * sm,
            -one, one, -0.5 * cm, -0.5 * cm,
            -one, one, half, half,
            -one, one, -0.5 * sm, -0.5 * sm, 0.5 * cm, 0.5 * cm, d3, d3,
            -f_ds, f_ds, -0.5 * P * inv * cm, -0.5 * P * inv * cm, half, half,
            -f_ds, f_ds, -0.5 * P * inv * sm, -0.5 * P * inv * sm, half, half,
        ])

    def jacobian_band(self, z: np.ndarray, a_coef: float, out: np.ndarray | None = None,
                      pressure: float | None = None) -> np.ndarray:
        """The Jacobian in LAPACK ``dgbtrf`` band storage, shape (2kl+ku+1, 6N)."""
        if out is None:
            out = np.zeros((self.band_rows, self.size), order="F")
        else:
            out.fill(0.0)
        out.reshape(-1, order="F")[self._flat] = self.jacobian_values(z, a_coef, pressure).ravel()
        return out

    def jacobian_dense(self, z: np.ndarray, a_coef: float, pressure: float | None = None) -> np.ndarray:
        """Dense Jacobian in (var, node) ordering: d residual[e, i] / d z[k, j] (for tests)."""
        vals = self.jacobian_values(z, a_coef, pressure)
        J = np.zeros((NVAR, self.nodes, NVAR, self.nodes))
        intervals = np.arange(self.nodes)
        for row, (e, k, side) in enumerate(_PATTERN):
            nodes = intervals if side == 0 else self.ip
            np.add.at(J, (e, intervals, k, nodes), vals[row])
        return J.reshape(NVAR * self.nodes, NVAR * self.nodes)

    # -- derived fields -----------------------------------------------------
    @staticmethod
    def tension(z: np.ndarray) -> np.ndarray:
        r"""Internal tension :math:`\lambda = \mathbf{F}\cdot\mathbf{t} - \kappa^2` (from `eq:Force`)."""
        x, y, th, ka, fx, fy = z
        return fx * np.cos(th) + fy * np.sin(th) - ka * ka
