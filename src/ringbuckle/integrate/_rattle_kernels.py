"""Compiled kernels of :mod:`ringbuckle.integrate.rattle`: whole RATTLE steps in one call.

The numpy implementation in :mod:`.rattle` is the reference (``compiled=False``);
these loops do the same arithmetic in the same order up to rounding (tested in
``tests/test_geometric.py``). Without numba they run as (slow) plain Python.
"""

from __future__ import annotations

import math

import numpy as np

from .._numba import njit
from ..model._kernels import solve_cyclic  # noqa: F401  (the cyclic solve of the chain and of the rest force)


@njit(cache=True)
def _chords(q, ex, ey):
    """The chord vectors e_i = q_{i+1} - q_i (closed ring) into ex, ey."""
    n = q.shape[1]
    for i in range(n):
        j = i + 1 if i + 1 < n else 0
        ex[i] = q[0, j] - q[0, i]
        ey[i] = q[1, j] - q[1, i]


@njit(cache=True)
def _ggt_bands(ex, ey, sub, dia, sup):
    """The cyclic tridiagonal G G^T of the chord constraints (G_j = d|e_j|^2/dq / 2) into sub, dia, sup."""
    n = ex.size
    for j in range(n):
        k = j - 1 if j > 0 else n - 1
        i = j + 1 if j + 1 < n else 0
        dia[j] = 2.0 * (ex[j] * ex[j] + ey[j] * ey[j])
        sup[j] = -(ex[j] * ex[i] + ey[j] * ey[i])
        sub[j] = -(ex[j] * ex[k] + ey[j] * ey[k])


@njit(cache=True)
def gradient(q, pressure, ds, out):
    """grad (B_h + P A_h) into out (2, N); returns nothing."""
    n = q.shape[1]
    ex = np.empty(n)
    ey = np.empty(n)
    phi = np.empty(n)
    _chords(q, ex, ey)
    for i in range(n):
        k = i - 1 if i > 0 else n - 1
        phi[i] = math.atan2(ex[k] * ey[i] - ey[k] * ex[i], ex[k] * ex[i] + ey[k] * ey[i])
    cx = np.empty(n)
    cy = np.empty(n)
    for i in range(n):
        j = i + 1 if i + 1 < n else 0
        f = (phi[i] - phi[j]) / ds / (ex[i] * ex[i] + ey[i] * ey[i])
        cx[i] = -ey[i] * f
        cy[i] = ex[i] * f
    for i in range(n):
        k = i - 1 if i > 0 else n - 1
        j = i + 1 if i + 1 < n else 0
        out[0, i] = cx[k] - cx[i] + 0.5 * pressure * (q[1, j] - q[1, k])
        out[1, i] = cy[k] - cy[i] + 0.5 * pressure * (q[0, k] - q[0, j])


@njit(cache=True)
def _gt_chords(ex, ey, lam, ox, oy):
    """chords(G^T lam) for G of the chords (ex, ey).

    Chord j gets 2 lam_j e_j - lam_{j+1} e_{j+1} - lam_{j-1} e_{j-1}.
    """
    n = ex.size
    for j in range(n):
        k = j - 1 if j > 0 else n - 1
        i = j + 1 if j + 1 < n else 0
        ox[j] = 2.0 * lam[j] * ex[j] - lam[i] * ex[i] - lam[k] * ex[k]
        oy[j] = 2.0 * lam[j] * ey[j] - lam[i] * ey[i] - lam[k] * ey[k]


@njit(cache=True, inline="always")
def _shake(ex, ey, sx, sy, lam, c, ds, tol, maxiter, gx, gy, nx, ny, g, sub, dia, sup, dl):
    """SHAKE's Newton iteration on the position multipliers ``lam`` (in place, warm start).

    The new chords are ``s - c chords(G^T lam)`` (``s`` = the unconstrained ones, ``e`` the
    old, in ex/ey); iterate until every ``g_j = (|e_j'|^2 - ds^2)/2`` is within ``tol``.
    Returns (status, iterations): 0 converged, 1 not in ``maxiter``, 2 non-finite; the
    rest of the arguments are work arrays.
    """
    n = ex.size
    for it in range(maxiter):
        _gt_chords(ex, ey, lam, gx, gy)
        err = 0.0
        for j in range(n):
            nx[j] = sx[j] - c * gx[j]
            ny[j] = sy[j] - c * gy[j]
            g[j] = 0.5 * (nx[j] * nx[j] + ny[j] * ny[j] - ds * ds)
            a = abs(g[j])
            if not a <= err:          # also catches NaN
                err = a
        if not math.isfinite(err):
            return 2, it
        if err <= tol:
            return 0, it
        for j in range(n):
            k = j - 1 if j > 0 else n - 1
            i = j + 1 if j + 1 < n else 0
            dia[j] = -c * 2.0 * (nx[j] * ex[j] + ny[j] * ey[j])
            sup[j] = c * (nx[j] * ex[i] + ny[j] * ey[i])
            sub[j] = c * (nx[j] * ex[k] + ny[j] * ey[k])
            g[j] = -g[j]
        solve_cyclic(sub, dia, sup, g, dl)
        for j in range(n):
            lam[j] += dl[j]
    return 1, maxiter


@njit(cache=True)
def rattle_steps(q, v, lam, pressures, h, ds, tol, maxiter):
    """len(pressures) - 1 RATTLE steps of size h in place on q, v (2, N); lam (N) the warm start.

    ``pressures[k]`` is P at the k-th level. Returns (status, iterations, mu):
    status 0 = ok, 1 = SHAKE did not converge, 2 = non-finite.
    """
    n = q.shape[1]
    c = h * h / (2.0 * ds)
    grad = np.empty((2, n))
    ex = np.empty(n)
    ey = np.empty(n)
    sx = np.empty(n)
    sy = np.empty(n)
    nx = np.empty(n)
    ny = np.empty(n)
    gx = np.empty(n)
    gy = np.empty(n)
    g = np.empty(n)
    sub = np.empty(n)
    dia = np.empty(n)
    sup = np.empty(n)
    dl = np.empty(n)
    mu = np.zeros(n)
    vh = np.empty((2, n))
    iters = 0
    gradient(q, pressures[0], ds, grad)
    for step in range(pressures.size - 1):
        for i in range(n):
            vh[0, i] = v[0, i] - h / (2.0 * ds) * grad[0, i]
            vh[1, i] = v[1, i] - h / (2.0 * ds) * grad[1, i]
        _chords(q, ex, ey)
        for i in range(n):
            j = i + 1 if i + 1 < n else 0
            sx[i] = ex[i] + h * (vh[0, j] - vh[0, i])
            sy[i] = ey[i] + h * (vh[1, j] - vh[1, i])
        status, it = _shake(ex, ey, sx, sy, lam, c, ds, tol, maxiter, gx, gy, nx, ny, g, sub, dia, sup, dl)
        if status != 0:
            return status, iters, mu
        iters += it
        # q1 = q + h vh - c G^T lam ;  vh = (q1 - q) / h
        for i in range(n):
            k = i - 1 if i > 0 else n - 1
            dx = -c * (lam[k] * ex[k] - lam[i] * ex[i])
            dy = -c * (lam[k] * ey[k] - lam[i] * ey[i])
            qx = q[0, i] + h * vh[0, i] + dx
            qy = q[1, i] + h * vh[1, i] + dy
            vh[0, i] = (qx - q[0, i]) / h
            vh[1, i] = (qy - q[1, i]) / h
            q[0, i] = qx
            q[1, i] = qy
        gradient(q, pressures[step + 1], ds, grad)
        for i in range(n):
            vh[0, i] -= h / (2.0 * ds) * grad[0, i]
            vh[1, i] -= h / (2.0 * ds) * grad[1, i]
        # velocity projection: G G^T mu = (2 ds / h) G vs
        _chords(q, ex, ey)
        _ggt_bands(ex, ey, sub, dia, sup)
        for j in range(n):
            i = j + 1 if j + 1 < n else 0
            g[j] = (2.0 * ds / h) * (ex[j] * (vh[0, i] - vh[0, j]) + ey[j] * (vh[1, i] - vh[1, j]))
        solve_cyclic(sub, dia, sup, g, mu)
        for i in range(n):
            k = i - 1 if i > 0 else n - 1
            v[0, i] = vh[0, i] - h / (2.0 * ds) * (mu[k] * ex[k] - mu[i] * ex[i])
            v[1, i] = vh[1, i] - h / (2.0 * ds) * (mu[k] * ey[k] - mu[i] * ey[i])
    return 0, iters, mu


@njit(cache=True)
def chain_fields(q, v, pressure, ds, theta_ref, z):
    """The (6, N) nodal fields of :func:`ringbuckle.integrate.chain.chain_fields` into z."""
    n = q.shape[1]
    ex = np.empty(n)
    ey = np.empty(n)
    grad = np.empty((2, n))
    gradient(q, pressure, ds, grad)
    sub = np.empty(n)
    dia = np.empty(n)
    sup = np.empty(n)
    rhs = np.empty(n)
    lam = np.empty(n)
    _chords(q, ex, ey)
    _ggt_bands(ex, ey, sub, dia, sup)
    for j in range(n):
        i = j + 1 if j + 1 < n else 0
        dvx = v[0, i] - v[0, j]
        dvy = v[1, i] - v[1, j]
        rhs[j] = ds * (dvx * dvx + dvy * dvy) - (ex[j] * (grad[0, i] - grad[0, j]) + ey[j] * (grad[1, i] - grad[1, j]))
    solve_cyclic(sub, dia, sup, rhs, lam)
    for j in range(n):
        lam[j] *= math.sqrt(ex[j] * ex[j] + ey[j] * ey[j])     # chord tension F.t
    for i in range(n):
        k = i - 1 if i > 0 else n - 1
        phi = math.atan2(ex[k] * ey[i] - ey[k] * ex[i], ex[k] * ex[i] + ey[k] * ey[i])
        th = math.atan2(ey[k], ex[k]) + 0.5 * phi
        th += 2.0 * math.pi * np.round((theta_ref[i] - th) / (2.0 * math.pi))
        z[0, i] = q[0, i]
        z[1, i] = q[1, i]
        z[2, i] = th
        z[3, i] = phi / ds
    for i in range(n):
        k = i - 1 if i > 0 else n - 1
        j = i + 1 if i + 1 < n else 0
        ft = 0.5 * (lam[i] + lam[k])
        fn = -(z[3, j] - z[3, k]) / (2.0 * ds)
        c = math.cos(z[2, i])
        s = math.sin(z[2, i])
        z[4, i] = ft * c - fn * s
        z[5, i] = ft * s + fn * c
