"""Compiled kernels (numba) of the integrator: residual norm, band LU and solve, Newton's loop.

LAPACK's unblocked band LU (``dgbtf2``) makes four BLAS calls per column, so at
N = 256 the factorisation is dominated by call overhead; :func:`band_lu` and
:func:`band_solve` are the same algorithm (partial pivoting within the band)
on the same band storage in one compiled loop each (the tests compare pivots
and factors with ``scipy.linalg.lapack.dgbtrf``). :func:`newton_solve` is the
iteration of ``BandedNewton.solve_step`` in one call (both stopping rules), and
:func:`project_length` the projection onto the length constraint after a stop by the
tolerance rule.

If numba is not importable (``AVAILABLE`` False) the stepper uses LAPACK.
"""

from __future__ import annotations

import numpy as np

from .._numba import AVAILABLE, njit, uint64  # noqa: F401  (AVAILABLE is re-exported)
from ..model import _kernels as _model_kernels
# numba freezes these module globals as compile-time constants (the values of stopping.py)
from .stopping import NEWTON_DIVERGE_RATE, NEWTON_FIRST_ETA, NEWTON_MOMENTUM_SCALE, NEWTON_STALL_RATE

# outcomes of :func:`newton_solve`
CONVERGED, STALLED, NONFINITE, DIVERGED, MAXITER, REFRESH, TOLERANCE = range(7)


@njit(cache=True)
def scaled_max(r, scales):
    """max_e,i |r[e, i]| / scales[e]."""
    best = 0.0
    for e in range(r.shape[0]):
        s = 1.0 / scales[e]
        for i in range(r.shape[1]):
            v = abs(r[e, i]) * s
            if v != v:                 # NaN: the step must be rejected, whatever follows
                return v
            if v > best:
                best = v
    return best


@njit(cache=True)
def lowpass_rms(err, cos_t, sin_t, w):
    """``control.ErrorNorm.rms`` as a direct DFT over the modes k <= k_c (rows of ``cos_t``,
    ``sin_t``: cos and sin of 2 pi k i / N; ``w`` the Parseval weights): 8 us at N = 256,
    against 100 us for numpy's rfft and its Python around it."""
    n = err.shape[1]
    ms = 0.0
    for r in range(err.shape[0]):
        for k in range(cos_t.shape[0]):
            re = 0.0
            im = 0.0
            for i in range(n):
                re += err[r, i] * cos_t[k, i]
                im += err[r, i] * sin_t[k, i]
            ms += w[k] * (re * re + im * im)
    return np.sqrt(0.5 * ms) / n


# The band widths of the ring's Jacobian (``DiscreteRing``: kl = 7, ku = 10 for every N).
# For them the (inlined) LU and solve are compiled with the widths as constants, so the
# short loops have fixed trip counts and unroll (the LU 1.5x faster than with the widths
# as variables); other widths take the same code with variables. Both do the same
# floating-point operations in the same order as LAPACK ``dgbtf2``/``dgbtrs``.
KL_RING = 7
KU_RING = 10

# Indices are unsigned (``uint64``) on the flat column-major storage: numba adds a
# negative-index wraparound test to every access with a signed index, which here cost
# more than the arithmetic (the band LU ran 3x slower, the solve 2x).


@njit(cache=True, inline="always")
def _lu(f, kl, ku, n, ipiv):
    """The band LU on the flat column-major storage ``f`` (inlined: constant kl, ku fold)."""
    kv = kl + ku
    ukv = uint64(kv)
    ubr = uint64(2 * kl + ku + 1)
    ustep = ubr - uint64(1)            # A[r, c] -> A[r, c + 1] in f
    ju = 0
    info = 0
    for j in range(n):
        uj = uint64(j)
        cj = uj * ubr + ukv            # A[j, j]
        km = min(kl, n - 1 - j)
        p = j
        best = abs(f[cj])
        for i in range(1, km + 1):
            v = abs(f[cj + uint64(i)])
            if v > best:
                best = v
                p = j + i
        ipiv[j] = p
        if f[cj + uint64(p - j)] == 0.0:
            if info == 0:
                info = j + 1
            continue
        ju = max(ju, min(p + ku, n - 1))
        if p != j:
            d = uint64(p - j)
            for c in range(j, ju + 1):
                q = uint64(c) * ustep + ukv + uj       # A[j, c]
                a = f[q]
                f[q] = f[q + d]
                f[q + d] = a
        piv = 1.0 / f[cj]
        if km == kl:                   # a fixed trip count (all but the last kl columns)
            _eliminate(f, cj, j, ju, ukv, ustep, kl, piv)
        else:
            _eliminate(f, cj, j, ju, ukv, ustep, km, piv)
    return info


@njit(cache=True, inline="always")
def _eliminate(f, cj, j, ju, ukv, ustep, km, piv):
    """Scale the multipliers of column j and update columns j+1..ju (``dgbtf2``'s dscal, dger)."""
    uj = uint64(j)
    for i in range(1, km + 1):
        f[cj + uint64(i)] *= piv
    for c in range(j + 1, ju + 1):
        q = uint64(c) * ustep + ukv + uj
        a = f[q]
        if a != 0.0:
            for i in range(1, km + 1):
                f[q + uint64(i)] -= f[cj + uint64(i)] * a


@njit(cache=True)
def band_lu(ab, kl, ku, ipiv):
    """In-place LU with partial pivoting of a band matrix in LAPACK ``dgbtrf`` storage.

    ``A[i, j]`` is ``ab[kl + ku + i - j, j]``; rows 0..kl-1 of ``ab`` hold fill-in.
    ``ab`` must be Fortran-ordered, shape (2 kl + ku + 1, n). Same algorithm as LAPACK
    ``dgbtf2`` (same pivots, same operations). Returns 0, or j+1 if U[j, j] = 0.
    """
    n = ab.shape[1]
    f = ab.T.reshape(ab.size)          # the column-major storage, a view
    if kl == KL_RING and ku == KU_RING:
        return _lu(f, KL_RING, KU_RING, n, ipiv)
    return _lu(f, kl, ku, n, ipiv)


@njit(cache=True, inline="always")
def _solve(f, kl, ku, n, ipiv, b):
    """The band solve on the flat column-major storage ``f`` (inlined: constant kl, ku fold)."""
    kv = kl + ku
    ukv = uint64(kv)
    ubr = uint64(2 * kl + ku + 1)
    for j in range(n - 1):             # L: the row interchanges and the multipliers
        uj = uint64(j)
        cj = uj * ubr + ukv
        km = min(kl, n - 1 - j)
        p = uint64(ipiv[j])
        if p != uj:
            a = b[p]
            b[p] = b[uj]
            b[uj] = a
        bj = b[uj]
        if bj != 0.0:
            if km == kl:
                _axpy(b, uj + uint64(1), f, cj + uint64(1), kl, bj)
            else:
                _axpy(b, uj + uint64(1), f, cj + uint64(1), km, bj)
    # U, by columns, two at a time: b[j], then b[j-1], then each entry above gets column
    # j's and column j-1's terms in one pass, in that order (dgbtrs' operations, in the
    # same order for every entry, with half the loads and stores of b)
    j = n - 1
    one = uint64(1)
    while j > kv:
        uj = uint64(j)
        cj = uj * ubr                  # ab[0, j] = A[j - kv, j]
        ck = cj - ubr                  # ab[0, j - 1] = A[j - 1 - kv, j - 1]
        b[uj] /= f[cj + ukv]
        bj = b[uj]
        if bj != 0.0:
            b[uj - one] -= f[cj + ukv - one] * bj
        b[uj - one] /= f[ck + ukv]
        bk = b[uj - one]
        r0 = uj - ukv                  # rows j-kv .. j-2: both columns
        if bj != 0.0 and bk != 0.0:
            b[r0 - one] -= f[ck] * bk
            for i in range(kv - 1):
                b[r0 + uint64(i)] = (b[r0 + uint64(i)] - f[cj + uint64(i)] * bj) - f[ck + uint64(i + 1)] * bk
        elif bj != 0.0:
            _axpy(b, r0, f, cj, kv - 1, bj)
        elif bk != 0.0:
            _axpy(b, r0 - one, f, ck, kv, bk)
        j -= 2
    while j >= 0:
        uj = uint64(j)
        cj = uj * ubr
        b[uj] /= f[cj + ukv]
        bj = b[uj]
        if bj != 0.0:
            if j >= kv:
                _axpy(b, uj - ukv, f, cj, kv, bj)
            else:
                _axpy(b, uint64(0), f, cj + ukv - uj, j, bj)
        j -= 1


@njit(cache=True, inline="always")
def _axpy(b, ib, f, jf, m, s):
    """b[ib:ib+m] -= f[jf:jf+m] * s."""
    for i in range(m):
        b[ib + uint64(i)] -= f[jf + uint64(i)] * s


@njit(cache=True)
def band_solve(ab, kl, ku, ipiv, b):
    """Solve A x = b in place with the factors of :func:`band_lu` (LAPACK ``dgbtrs``, 'N')."""
    n = ab.shape[1]
    f = ab.T.reshape(ab.size)
    if kl == KL_RING and ku == KU_RING:
        _solve(f, KL_RING, KU_RING, n, ipiv, b)
    else:
        _solve(f, kl, ku, n, ipiv, b)


@njit(cache=True)
def newton_update(ab, kl, ku, ipiv, r, row_index, col_index, z, b, out):
    """``out = z - J^{-1} r`` for (6, N) fields: the permutation into the band order,
    :func:`band_solve` and the permutation back fused in one call (the same floating-point
    operations as ``z - unknowns_from_vector(solve(residual_to_vector(r)))``)."""
    ne, n = r.shape
    for e in range(ne):
        for i in range(n):
            b[uint64(row_index[e, i])] = r[e, i]
    band_solve(ab, kl, ku, ipiv, b)
    for e in range(ne):
        for i in range(n):
            out[e, i] = z[e, i] - b[uint64(col_index[e, i])]


@njit(cache=True)
def row_scales(z, ds, out):
    """The residual row scales of ``BandedNewton.scales`` into ``out`` (6,)."""
    n = z.shape[1]
    mxy = 0.0
    mt = 0.0
    mk = 0.0
    for i in range(n):
        mxy = max(mxy, abs(z[0, i]), abs(z[1, i]))
        mt = max(mt, abs(z[2, i]))
        mk = max(mk, abs(z[3, i]))
    out[0] = out[1] = (1.0 + mxy) / ds
    out[2] = (1.0 + mt) / ds
    out[3] = (1.0 + mk) / ds
    out[4] = out[5] = NEWTON_MOMENTUM_SCALE


@njit(cache=True)
def newton_update_rms(ab, kl, ku, ipiv, r, row_index, col_index, z, b):
    """:func:`newton_update` in place (``z -= J^{-1} r``), returning the RMS over the nodes of
    the change of the positions (rows x, y): ``sqrt(mean(dx^2 + dy^2) / 2)``."""
    ne, n = r.shape
    for e in range(ne):
        for i in range(n):
            b[uint64(row_index[e, i])] = r[e, i]
    band_solve(ab, kl, ku, ipiv, b)
    acc = 0.0
    for e in range(ne):
        for i in range(n):
            old = z[e, i]
            z[e, i] = old - b[uint64(col_index[e, i])]
            if e < 2:
                d = z[e, i] - old
                acc += d * d
    return np.sqrt(0.5 * acc / n)


@njit(cache=True)
def newton_solve(z, a_coef, hx, hy, pressure, ds, ab, kl, ku, ipiv, row_index, col_index,
                 r, b, scales, k0, err0, fresh, resume, max_iter, rate_max, rtol, stall_rtol,
                 pos_tol, dx0, first_ok, on_updates):
    """The iteration of ``BandedNewton.solve_step`` in one compiled call (same decisions, same
    operations; only the Python calls between the kernels are gone).

    ``z`` (6, N) is the iterate, updated in place; ``ab``/``ipiv`` hold the factorisation
    (made at ``z`` if ``fresh``). Returns (outcome, iterations so far, last scaled residual,
    last position update). On ``REFRESH`` the caller re-factorises at ``z`` and calls again
    with ``resume`` (the residual of iteration ``k0`` = iterations - 1 still in ``r``, its
    norm ``err0``, the last update's RMS ``dx0``): the Jacobian and LU stay out of this kernel,
    whose compile time grows with what it calls. ``pos_tol > 0``: the tolerance rule
    (``TOLERANCE`` when ``eta |dx| <= pos_tol``; after the first update only if ``first_ok``); ``pos_tol <= 0``: the rounding floor only.
    ``on_updates``: refresh when the position updates contract slowly, not the residual (the
    fixed steps of noise runs, :mod:`.stopping`).
    """
    age = 0 if fresh else 1
    r_prev = np.inf
    err = err0
    dx_prev = dx0
    theta = 0.0                        # contraction of the last update (tolerance rule)
    for k in range(k0, max_iter):
        if not resume:
            _model_kernels.residual(z, a_coef, hx, hy, pressure, ds, r)
            err = scaled_max(r, scales)
            if not np.isfinite(err):
                return NONFINITE, k + 1, err, dx_prev
            if err <= rtol:
                return CONVERGED, k + 1, err, dx_prev
            rate = err / r_prev
            if pos_tol > 0.0:
                slow = theta > rate_max if on_updates else rate > rate_max
            else:
                slow = rate > rate_max or err * rate ** float(max_iter - k - 1) > rtol
            if slow:
                if err <= stall_rtol and rate >= NEWTON_STALL_RATE:
                    return STALLED, k + 1, err, dx_prev
                if age > 0:
                    return REFRESH, k + 1, err, dx_prev
                elif rate > NEWTON_DIVERGE_RATE:
                    return DIVERGED, k + 1, err, dx_prev
        resume = False
        r_prev = err
        if pos_tol > 0.0:
            dx = newton_update_rms(ab, kl, ku, ipiv, r, row_index, col_index, z, b)   # in place
            age += 1
            theta = dx / dx_prev
            if k == 0:
                eta = NEWTON_FIRST_ETA if first_ok else np.inf
            elif theta < 1.0:
                eta = theta / (1.0 - theta)
            else:
                eta = np.inf
            if eta * dx <= pos_tol:
                return TOLERANCE, k + 1, err, theta if k > 0 else np.inf
            dx_prev = dx
        else:
            newton_update(ab, kl, ku, ipiv, r, row_index, col_index, z, b, z)     # in place
            age += 1
    return MAXITER, max_iter, err, dx_prev


@njit(cache=True)
def project_length(z, ds, max_iter, closure, out):
    """``projection.project_length`` in one compiled call: ``out`` (6, N) is ``z`` with the positions
    moved onto the length constraint (segments of length ``ds``, the ring closed)."""
    n = z.shape[1]
    ux = np.empty(n)
    uy = np.empty(n)
    for i in range(n):
        j = i + 1 if i + 1 < n else 0
        dx = z[0, j] - z[0, i]
        dy = z[1, j] - z[1, i]
        inv = 1.0 / np.sqrt(dx * dx + dy * dy)
        ux[i] = dx * inv
        uy[i] = dy * inv
    for _ in range(max_iter):
        sx = 0.0
        sy = 0.0
        a11 = 0.0
        a12 = 0.0
        a22 = 0.0
        for i in range(n):
            ci = ux[i]
            si = uy[i]
            sx += ci
            sy += si
            a11 += si * si
            a12 -= si * ci
            a22 += ci * ci
        if np.sqrt(sx * sx + sy * sy) <= closure * n:
            break
        det = a11 * a22 - a12 * a12
        p = (-sx * a22 + sy * a12) / det
        q = (-sy * a11 + sx * a12) / det
        for i in range(n):
            ci = ux[i]
            si = uy[i]
            d = q * ci - p * si                   # turn by atan(d): a unit vector again
            inv = 1.0 / np.sqrt(1.0 + d * d)
            ux[i] = (ci - d * si) * inv
            uy[i] = (si + d * ci) * inv
    for e in range(z.shape[0]):
        for i in range(n):
            out[e, i] = z[e, i]
    for e in range(2):
        mean_old = 0.0
        for i in range(n):
            mean_old += z[e, i]
        mean_old /= n
        pos = 0.0
        total = 0.0
        for i in range(n):
            out[e, i] = pos
            total += pos
            pos += ds * (ux[i] if e == 0 else uy[i])
        shift = mean_old - total / n
        for i in range(n):
            out[e, i] += shift
    return out
