"""The certified scan's cheap fits and their proven error bounds (:mod:`flexshape.shaping._scan_kernels`).

Both fit ``(G + scale S^T diag(c) S) b = y`` at one ``T_f`` from the Cauchy
structure of the spectral term (``O(P L + L^2)``) and an in-place Cholesky
factorisation, and return a bound on ``||b - b*||_2``, with ``b*`` the exact fit:

* :func:`_bound_fit` from the residual against the exact matrix,
  ``||y - A b|| / lambda_min(G)`` (the previous scan's bound, kept as its reference);
* :func:`_lean_bound_fit` from the rounding of the assembly and of Cholesky's
  method, without the residual.  Its ``rho``-free sums (:func:`_lean_terms`)
  are apart from the solve (:func:`_lean_solve`), so a grid's solves at one
  ``T_s`` share them.
"""

from __future__ import annotations

import numpy as np

from flexshape._jit import njit
from flexshape.shaping._closed_forms import SINGULAR_RTOL
from flexshape.shaping._kernels import RAMPED_SINUSOID, _normalising_total  # the exact fit's scale, bit for bit

__all__ = ["_bound_fit", "_lean_bound_fit", "_lean_terms", "_lean_solve"]

# Reassociation may vectorise the sums here: the bound does not need the reference's bits, its
# residual accounts for its own rounding.  NaN and infinity keep their IEEE meaning.
_FAST = {"reassoc", "contract", "nsz", "arcp"}


@njit(cache=True, inline="always", fastmath=_FAST)
def _spectral_point(kind, poles, om):
    """``(ok, Omega^2, alpha)`` of a spectral point; not ``ok`` at zero or next to a pole (no cheap bound there)."""
    if abs(om) < 1e-6:
        return False, 0.0, 0.0
    near = False
    for l in range(poles.size):
        near |= abs(om - poles[l]) < SINGULAR_RTOL * poles[l]
    if near:
        return False, 0.0, 0.0
    sn = np.sin(0.5 * om)
    x = om * om
    if kind == RAMPED_SINUSOID:
        return True, x, (2.0 * sn - om * np.cos(0.5 * om)) / x
    return True, x, 2.0 * sn / om


@njit(cache=True, fastmath=_FAST)
def _bound_fit(kind, poles, p2, q, dinv, gram, projection, omega, weights, rho, normalize, t_f, lam_min, s, inv, c, a, b, u, v):
    """Cheap fit at ``T_f`` into ``b``; returns a bound on ``||b - b*||_2`` (``inf`` where it cannot tell)."""
    n_l = poles.size
    n_p = omega.size
    scale = rho
    if normalize:
        scale = rho / _normalising_total(kind, omega, weights, t_f)
    u[:] = 0.0
    v[:] = 0.0
    for i in range(n_p):
        ok, x, alpha = _spectral_point(kind, poles, omega[i] * t_f)
        if not ok:
            return np.inf
        ci = weights[i] * x
        c[i] = ci
        e = ci * alpha * alpha
        row = inv[i]
        for l in range(n_l):
            row[l] = 1.0 / (p2[l] - x)
        srow = s[i]
        for l in range(n_l):
            srow[l] = alpha * q[l] * row[l]
        for l in range(n_l):
            u[l] += e * row[l]
        for l in range(n_l):
            v[l] += e * row[l] * row[l]
    norm_a = 0.0
    for r in range(n_l):
        for l in range(n_l):
            m = q[r] * q[l] * (u[r] - u[l]) * dinv[r, l]
            a[r, l] = gram[r, l] + scale * m
        a[r, r] = gram[r, r] + scale * q[r] * q[r] * v[r]
        for l in range(n_l):
            norm_a += a[r, l] * a[r, l]
    if not _cholesky_solve(a, projection, b, n_l):
        return np.inf
    # residual y - (G + scale S^T diag(c) S) b, with S as the exact kernel defines it
    for i in range(n_p):
        t = 0.0
        for l in range(n_l):
            t += s[i, l] * b[l]
        inv[i, 0] = c[i] * t
    res = 0.0
    size = 0.0
    for r in range(n_l):
        t = projection[r]
        for l in range(n_l):
            t -= gram[r, l] * b[l]
        acc = 0.0
        for i in range(n_p):
            acc += s[i, r] * inv[i, 0]
        t -= scale * acc
        res += t * t
        size += b[r] * b[r]
    # the residual's own rounding, and the assembled matrix's, relative to ||A||
    err = (2.0 * np.sqrt(res) + 1e-13 * np.sqrt(norm_a * size)) / lam_min + 1e-12 * np.sqrt(size)
    return err if np.isfinite(err) else np.inf


@njit(cache=True, fastmath=_FAST)
def _lean_bound_fit(kind, poles, p2, q, dinv, gram, projection, omega, weights, rho, normalize, t_f, lam_min, inv, a, b, u, v, w):
    """:func:`_bound_fit` without the residual: the bound from the rounding of the assembly and of Cholesky's method.

    The computed ``b`` solves ``(A* + dA + dC) b = y`` with ``dA`` the
    assembly's rounding (bounded entrywise by the sums of absolute terms
    behind each entry) and ``dC`` Cholesky's backward error,
    ``||dC|| <= gamma_{3L+1} trace(A)`` (Higham, Thm 10.4), so
    ``||b - b*|| <= (||dA|| + ||dC||) ||b|| / lambda_min(G)``.
    """
    ok, total = _lean_terms(kind, poles, p2, omega, weights, normalize, t_f, inv, u, v, w)
    if not ok:
        return np.inf
    return _lean_solve(q, dinv, gram, projection, rho / total if normalize else rho, lam_min, omega.size, u, v, w, a, b)


@njit(cache=True, fastmath=_FAST)
def _lean_terms(kind, poles, p2, omega, weights, normalize, t_f, inv, u, v, w):
    """The sums of :func:`_lean_bound_fit` that do not depend on ``rho``: ``u``, ``v``, ``w``; ``(ok, normalising total)``."""
    n_l = poles.size
    n_p = omega.size
    total = 1.0
    if normalize:
        total = _normalising_total(kind, omega, weights, t_f)
    u[:] = 0.0
    v[:] = 0.0
    w[:] = 0.0
    for i in range(n_p):
        ok, x, alpha = _spectral_point(kind, poles, omega[i] * t_f)
        if not ok:
            return False, total
        e = weights[i] * x * alpha * alpha
        row = inv[i]
        for l in range(n_l):
            row[l] = 1.0 / (p2[l] - x)
        for l in range(n_l):
            u[l] += e * row[l]
        for l in range(n_l):
            v[l] += e * row[l] * row[l]
        for l in range(n_l):
            w[l] += e * abs(row[l])
    return True, total


@njit(cache=True, fastmath=_FAST)
def _lean_solve(q, dinv, gram, projection, scale, lam_min, n_p, u, v, w, a, b):
    """Assemble ``A`` from the sums, solve by Cholesky's method into ``b``; the error bound of :func:`_lean_bound_fit`."""
    n_l = q.size
    norm_a = 0.0
    spread = 0.0
    trace = 0.0
    for r in range(n_l):
        for l in range(n_l):
            qq = scale * q[r] * q[l]
            a[r, l] = gram[r, l] + qq * (u[r] - u[l]) * dinv[r, l]
            d = qq * abs(dinv[r, l]) * (w[r] + w[l])
            spread += d * d
        a[r, r] = gram[r, r] + scale * q[r] * q[r] * v[r]
        trace += abs(a[r, r])
        for l in range(n_l):
            norm_a += a[r, l] * a[r, l]
    if not _cholesky_solve(a, projection, b, n_l):
        return np.inf
    size = 0.0
    for i in range(n_l - 1, -1, -1):
        size += b[i] * b[i]
    unit = 1.2e-16  # the unit roundoff, rounded up
    d_a = (n_p + 16) * unit * (np.sqrt(spread) + trace)  # each entry's terms, each with a few roundings
    d_c = (3 * n_l + 1) * unit * trace + 1e-13 * np.sqrt(norm_a)  # Cholesky's backward error, and the reference's
    err = (d_a + d_c) * np.sqrt(size) / lam_min + 1e-12 * np.sqrt(size)
    return err if np.isfinite(err) else np.inf


@njit(cache=True, inline="always", fastmath=_FAST)
def _cholesky_solve(a, y, b, n_l):
    """``b = A^-1 y`` by Cholesky, ``A``'s lower triangle factorised in place; False when ``A`` is not positive definite."""
    for j in range(n_l):
        d = a[j, j]
        for k in range(j):
            d -= a[j, k] * a[j, k]
        if not d > 0.0:
            return False
        d = np.sqrt(d)
        a[j, j] = d
        for i in range(j + 1, n_l):
            t = a[i, j]
            for k in range(j):
                t -= a[i, k] * a[j, k]
            a[i, j] = t / d
    for i in range(n_l):
        t = y[i]
        for k in range(i):
            t -= a[i, k] * b[k]
        b[i] = t / a[i, i]
    for i in range(n_l - 1, -1, -1):
        t = b[i]
        for k in range(i + 1, n_l):
            t -= a[k, i] * b[k]
        b[i] = t / a[i, i]
    return True
