"""Compiled kernels (numba) of the integrator: residual norm, band LU and solve.

LAPACK's unblocked band LU (``dgbtf2``) makes four BLAS calls per column, so at
N = 256 the factorisation is dominated by call overhead; :func:`band_lu` and
:func:`band_solve` are the same algorithm (partial pivoting within the band)
on the same band storage in one compiled loop each (the tests compare pivots
and factors with ``scipy.linalg.lapack.dgbtrf``).

If numba is not importable (``AVAILABLE`` False) the stepper uses LAPACK.
"""

from __future__ import annotations

from .._numba import AVAILABLE, njit  # noqa: F401  (AVAILABLE is re-exported)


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
def band_lu(ab, kl, ku, ipiv):
    """In-place LU with partial pivoting of a band matrix in LAPACK ``dgbtrf`` storage.

    ``A[i, j]`` is ``ab[kl + ku + i - j, j]``; rows 0..kl-1 of ``ab`` hold fill-in.
    Same algorithm as LAPACK ``dgbtf2``. Returns 0, or j+1 if U[j, j] = 0.
    """
    n = ab.shape[1]
    kv = kl + ku
    ju = 0
    info = 0
    for j in range(n):
        km = min(kl, n - 1 - j)
        p = j
        best = abs(ab[kv, j])
        for i in range(j + 1, j + km + 1):
            v = abs(ab[kv + i - j, j])
            if v > best:
                best = v
                p = i
        ipiv[j] = p
        if ab[kv + p - j, j] == 0.0:
            if info == 0:
                info = j + 1
            continue
        ju = max(ju, min(j + ku + p - j, n - 1))
        if p != j:
            for c in range(j, ju + 1):
                a = ab[kv + j - c, c]
                ab[kv + j - c, c] = ab[kv + p - c, c]
                ab[kv + p - c, c] = a
        piv = 1.0 / ab[kv, j]
        for i in range(j + 1, j + km + 1):
            ab[kv + i - j, j] *= piv
        for c in range(j + 1, ju + 1):
            a = ab[kv + j - c, c]
            if a != 0.0:
                for i in range(j + 1, j + km + 1):
                    ab[kv + i - c, c] -= ab[kv + i - j, j] * a
    return info


@njit(cache=True)
def band_solve(ab, kl, ku, ipiv, b):
    """Solve A x = b in place with the factors of :func:`band_lu` (LAPACK ``dgbtrs``, 'N')."""
    n = ab.shape[1]
    kv = kl + ku
    for j in range(n - 1):
        km = min(kl, n - 1 - j)
        p = ipiv[j]
        if p != j:
            a = b[p]
            b[p] = b[j]
            b[j] = a
        bj = b[j]
        if bj != 0.0:
            for i in range(j + 1, j + km + 1):
                b[i] -= ab[kv + i - j, j] * bj
    for j in range(n - 1, -1, -1):
        b[j] /= ab[kv, j]
        bj = b[j]
        if bj != 0.0:
            for i in range(max(0, j - kv), j):
                b[i] -= ab[kv + i - j, j] * bj


@njit(cache=True)
def newton_update(ab, kl, ku, ipiv, r, row_index, col_index, z, b, out):
    """``out = z - J^{-1} r`` for (6, N) fields: the permutation into the band order,
    :func:`band_solve` and the permutation back fused in one call (the same floating-point
    operations as ``z - unknowns_from_vector(solve(residual_to_vector(r)))``)."""
    ne, n = r.shape
    for e in range(ne):
        for i in range(n):
            b[row_index[e, i]] = r[e, i]
    band_solve(ab, kl, ku, ipiv, b)
    for e in range(ne):
        for i in range(n):
            out[e, i] = z[e, i] - b[col_index[e, i]]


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
    out[4] = out[5] = 10.0
