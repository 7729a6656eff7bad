"""Certified bracket scan: the robust Gamma solve with cheap, proven signs before the bracket.

The robust solve (:mod:`flexshape.shaping._solve_kernels`) scans
``h = Gamma - g(Gamma)`` on :data:`~flexshape.shaping.prepared.GAMMA_SCAN`
for the first sign change and polishes it with Brent's method.  Only the
bracket's two ends and Brent's steps need ``g`` to the last bit; at every
other scan point the scan only needs to know that ``h`` is *not* positive.
This module proves that with about a third of the work of an exact
evaluation:

* the spectral Gram term ``S^T diag(c) S`` is assembled in ``O(P L + L^2)``
  from its Cauchy structure.  ``S[i, l] = alpha_i q_l / (p_l^2 - x_i)`` with
  ``x_i = Omega_i^2``, and by partial fractions

  ``M[r, l] = q_r q_l (u_r - u_l) / (p_l^2 - p_r^2)``,  ``u_r = sum_i e_i / (p_r^2 - x_i)``,

  with the diagonal from ``sum_i e_i / (p_r^2 - x_i)^2``;
* the 20 x 20 system is solved by an in-place Cholesky factorisation;
* the fit's error is bounded by its residual against the exact matrix
  (applied without forming it): ``||b - b*|| <= ||y - A b|| / lambda_min(G)``,
  because ``A = G + (positive semidefinite)``;
* ``g`` is bounded from below by a few peak-grid samples near the last
  peak, each lowered by its row norm times that error, and the travel from
  above by ``||m||`` times it.

A point is skipped only when that bound proves ``g > Gamma (1 + 1e-9)``
(``h < 0``) or the travel negative (``h`` is NaN).  Every other point gets
the exact ``h``; a positive exact ``h`` after an exact non-positive one is
the reference's bracket, and Brent's method then runs on the very same
numbers (:func:`flexshape.shaping._solve_kernels._brent`), so the root is
bitwise the reference root.
"""

from __future__ import annotations

import numpy as np

from flexshape._jit import njit
from flexshape.shaping._closed_forms import SINGULAR_RTOL
from flexshape.shaping._kernels import RAMPED_SINUSOID, _target_sq
from flexshape.shaping._solve_kernels import _brent, _exact_peak, _fit, _g, _gamma_of_fit, _grid_abs, grid_peak_abs

__all__ = ["solve_segment", "solve_many"]

_MARGIN = 1e-9  # relative margin of the proven bound over Gamma
_WINDOW = 3  # peak-grid rows on each side of the last peak tried first
_STRIDE = 4  # stride of the wider fallback over the peak grid


# Reassociation may vectorise the sums here: the bound does not need the reference's bits, its
# residual accounts for its own rounding.  NaN and infinity keep their IEEE meaning.
_FAST = {"reassoc", "contract", "nsz", "arcp"}


@njit(cache=True, fastmath=_FAST)
def _bound_fit(kind, poles, p2, q, dinv, gram, projection, omega, weights, rho, normalize, t_f, lam_min, s, inv, c, a, b, u, v):
    """Cheap fit at ``T_f`` into ``b``; returns a bound on ``||b - b*||_2`` (``inf`` where it cannot tell)."""
    n_l = poles.size
    n_p = omega.size
    scale = rho
    if normalize:
        total = 0.0
        for i in range(n_p):
            om = omega[i] * t_f
            total += weights[i] * om * om * _target_sq(kind, om)
        scale = rho / total
    u[:] = 0.0
    v[:] = 0.0
    for i in range(n_p):
        om = omega[i] * t_f
        if abs(om) < 1e-6:
            return np.inf
        near = False
        for l in range(n_l):
            near |= abs(om - poles[l]) < SINGULAR_RTOL * poles[l]
        if near:
            return np.inf
        sn = np.sin(0.5 * om)
        x = om * om
        if kind == RAMPED_SINUSOID:
            alpha = (2.0 * sn - om * np.cos(0.5 * om)) / x
        else:
            alpha = 2.0 * sn / om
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
    # Cholesky, lower triangle in place
    for j in range(n_l):
        d = a[j, j]
        for k in range(j):
            d -= a[j, k] * a[j, k]
        if not d > 0.0:
            return np.inf
        d = np.sqrt(d)
        a[j, j] = d
        for i in range(j + 1, n_l):
            t = a[i, j]
            for k in range(j):
                t -= a[i, k] * a[j, k]
            a[i, j] = t / d
    for i in range(n_l):
        t = projection[i]
        for k in range(i):
            t -= a[i, k] * b[k]
        b[i] = t / a[i, i]
    for i in range(n_l - 1, -1, -1):
        t = b[i]
        for k in range(i + 1, n_l):
            t -= a[k, i] * b[k]
        b[i] = t / a[i, i]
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
    n_l = poles.size
    n_p = omega.size
    scale = rho
    if normalize:
        total = 0.0
        for i in range(n_p):
            om = omega[i] * t_f
            total += weights[i] * om * om * _target_sq(kind, om)
        scale = rho / total
    u[:] = 0.0
    v[:] = 0.0
    w[:] = 0.0
    for i in range(n_p):
        om = omega[i] * t_f
        if abs(om) < 1e-6:
            return np.inf
        near = False
        for l in range(n_l):
            near |= abs(om - poles[l]) < SINGULAR_RTOL * poles[l]
        if near:
            return np.inf
        sn = np.sin(0.5 * om)
        x = om * om
        if kind == RAMPED_SINUSOID:
            alpha = (2.0 * sn - om * np.cos(0.5 * om)) / x
        else:
            alpha = 2.0 * sn / om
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
    for j in range(n_l):
        d = a[j, j]
        for k in range(j):
            d -= a[j, k] * a[j, k]
        if not d > 0.0:
            return np.inf
        d = np.sqrt(d)
        a[j, j] = d
        for i in range(j + 1, n_l):
            t = a[i, j]
            for k in range(j):
                t -= a[i, k] * a[j, k]
            a[i, j] = t / d
    size = 0.0
    for i in range(n_l):
        t = projection[i]
        for k in range(i):
            t -= a[i, k] * b[k]
        b[i] = t / a[i, i]
    for i in range(n_l - 1, -1, -1):
        t = b[i]
        for k in range(i + 1, n_l):
            t -= a[k, i] * b[k]
        b[i] = t / a[i, i]
        size += b[i] * b[i]
    unit = 1.2e-16  # the unit roundoff, rounded up
    d_a = (n_p + 16) * unit * (np.sqrt(spread) + trace)  # each entry's terms, each with a few roundings
    d_c = (3 * n_l + 1) * unit * trace + 1e-13 * np.sqrt(norm_a)  # Cholesky's backward error, and the reference's
    err = (d_a + d_c) * np.sqrt(size) / lam_min + 1e-12 * np.sqrt(size)
    return err if np.isfinite(err) else np.inf


@njit(cache=True)
def _rows_peak(phi_grid, row_norm, b, err, start, stop, step):
    """``(max over rows of |Phi_j b| - ||Phi_j|| err, its row)`` for rows ``start:stop:step``."""
    best = -np.inf
    where = start
    for j in range(start, stop, step):
        t = 0.0
        for l in range(b.size):
            t += phi_grid[j, l] * b[l]
        lo = abs(t) - row_norm[j] * err
        if lo > best:
            best, where = lo, j
    return best, where


@njit(cache=True)
def _not_positive(kind, gamma, phi_grid, row_norm, moment, m_norm, b, err, hint):
    """``(proven, new hint)``: whether the bounds prove ``h <= 0`` or NaN at ``gamma``."""
    if not np.isfinite(err):
        return False, hint
    travel = 0.0
    for l in range(b.size):
        travel += b[l] * moment[l]
    t_err = m_norm * err
    if travel + t_err < 0.0:
        return True, hint  # the exact travel is negative: g and h are NaN
    if not travel - t_err > 0.0:
        return False, hint
    n = phi_grid.shape[0]
    lo = max(hint - _WINDOW, 0)
    hi = min(hint + _WINDOW + 1, n)
    peak, where = _rows_peak(phi_grid, row_norm, b, err, lo, hi, 1)
    if peak > 0.0 and _gamma_of_fit(kind, peak, travel + t_err) > gamma * (1.0 + _MARGIN):
        return True, where
    peak, where = _rows_peak(phi_grid, row_norm, b, err, 0, n, _STRIDE)
    peak2, where2 = _rows_peak(phi_grid, row_norm, b, err, max(where - _STRIDE, 0), min(where + _STRIDE + 1, n), 1)
    if peak2 > peak:
        peak, where = peak2, where2
    return peak > 0.0 and _gamma_of_fit(kind, peak, travel + t_err) > gamma * (1.0 + _MARGIN), where


@njit(cache=True)
def _solve_into(
    kind, poles, p2, q, dinv, lam_min, m_norm, row_norm, gram, projection, moment, omega, weights, rho, normalize, t_s, scan,
    phi_grid, tau_grid, s, inv, c, a, a2, b, b2, u, v, w, vals, out_b, hint, lean,
):  # fmt: skip
    """One robust solve with the certified scan; ``(status, root, exact evaluations, bounds, SF, exact Gamma, hint)``.

    ``lean`` selects :func:`_lean_bound_fit` over the residual bound :func:`_bound_fit`.
    """
    n = scan.size
    exact = 0
    bounds = 0
    h_prev = np.nan
    prev_exact = False
    found = -1
    h_hi = np.nan
    for k in range(n):
        gamma = scan[k]
        if lean:
            err = _lean_bound_fit(
                kind, poles, p2, q, dinv, gram, projection, omega, weights, rho, normalize, gamma * t_s, lam_min, inv, a2, b2, u, v, w
            )
        else:
            err = _bound_fit(
                kind, poles, p2, q, dinv, gram, projection, omega, weights, rho, normalize, gamma * t_s, lam_min, s, inv, c, a2, b2, u, v
            )
        bounds += 1
        proven, hint = _not_positive(kind, gamma, phi_grid, row_norm, moment, m_norm, b2, err, hint)
        if proven:
            prev_exact = False
            continue
        h = gamma - _g(kind, poles, gram, projection, moment, omega, weights, rho, normalize, t_s, gamma, phi_grid, s, a, b, vals)
        exact += 1
        if k > 0 and np.isfinite(h) and h > 0.0:
            if not prev_exact:
                g_prev = scan[k - 1]
                h_prev = g_prev - _g(
                    kind, poles, gram, projection, moment, omega, weights, rho, normalize, t_s, g_prev, phi_grid, s, a, b, vals
                )
                exact += 1
            if np.isfinite(h_prev) and h_prev <= 0.0:
                found = k - 1
                h_hi = h
                break
        h_prev = h
        prev_exact = True
    if found < 0:
        return 1, np.nan, exact, bounds, np.nan, np.nan, hint
    root, extra = _brent(
        kind, poles, gram, projection, moment, omega, weights, rho, normalize, t_s, phi_grid, s, a, b, vals,
        scan[found], scan[found + 1], h_prev, h_hi, 1e-12, 1e-13,
    )  # fmt: skip
    exact += extra
    _fit(kind, poles, gram, projection, omega, weights, rho, normalize, root * t_s, s, a, out_b)
    _grid_abs(phi_grid, out_b, vals)
    sf, _ = _exact_peak(kind, poles, out_b, vals, tau_grid)
    travel = 0.0
    for l in range(poles.size):
        travel += out_b[l] * moment[l]
    return 0, root, exact, bounds, sf, _gamma_of_fit(kind, sf, travel), hint


@njit(cache=True)
def _work(n_p, n_l, n_grid):
    return (
        np.empty((n_p, n_l)),
        np.empty((n_p, n_l)),
        np.empty(n_p),
        np.empty((n_l, n_l)),
        np.empty((n_l, n_l)),
        np.empty(n_l),
        np.empty(n_l),
        np.empty(n_l),
        np.empty(n_l),
        np.empty(n_l),
        np.empty(n_grid),
    )


@njit(cache=True)
def solve_segment(
    kind, poles, p2, q, dinv, lam_min, m_norm, row_norm, gram, projection, moment, omega, weights, rho, normalize, t_s, scan,
    phi_grid, tau_grid, lean, velocity_grid,
):  # fmt: skip
    """One robust solve: ``(status, root, exact evaluations, bound evaluations, coefficients, SF, exact Gamma, peak velocity)``.

    The peak velocity is :func:`~flexshape.shaping._solve_kernels.grid_peak_abs` of the raw coefficients on ``velocity_grid``.
    """
    s, inv, c, a, a2, b, b2, u, v, w, vals = _work(omega.size, poles.size, phi_grid.shape[0])
    out_b = np.empty(poles.size)
    st, root, exact, bounds, sf, ge, _ = _solve_into(
        kind, poles, p2, q, dinv, lam_min, m_norm, row_norm, gram, projection, moment, omega, weights, rho, normalize, t_s, scan,
        phi_grid, tau_grid, s, inv, c, a, a2, b, b2, u, v, w, vals, out_b, phi_grid.shape[0] // 2, lean,
    )  # fmt: skip
    peak_v = grid_peak_abs(velocity_grid, out_b) if st == 0 else np.nan
    return st, root, exact, bounds, out_b, sf, ge, peak_v


@njit(cache=True)
def solve_many(
    kind, poles, p2, q, dinv, lam_min, m_norm, row_norm, gram, projection, moment, omega, weights, rhos, normalize, t_ss, scan,
    phi_grid, tau_grid, lean,
):  # fmt: skip
    """:func:`solve_segment` for each pair ``(rhos[k], t_ss[k])``; the peak hint carries from one solve to the next."""
    n = rhos.size
    n_l = poles.size
    s, inv, c, a, a2, b, b2, u, v, w, vals = _work(omega.size, n_l, phi_grid.shape[0])
    status = np.empty(n, dtype=np.int64)
    roots = np.empty(n)
    counts = np.empty(n, dtype=np.int64)
    bound_counts = np.empty(n, dtype=np.int64)
    coeffs = np.empty((n, n_l))
    sfs = np.empty(n)
    exact = np.empty(n)
    hint = phi_grid.shape[0] // 2
    for k in range(n):
        st, r, cnt, bc, sf, ge, hint = _solve_into(
            kind, poles, p2, q, dinv, lam_min, m_norm, row_norm, gram, projection, moment, omega, weights, rhos[k], normalize,
            t_ss[k], scan, phi_grid, tau_grid, s, inv, c, a, a2, b, b2, u, v, w, vals, coeffs[k], hint, lean,
        )  # fmt: skip
        status[k], roots[k], counts[k], bound_counts[k], sfs[k], exact[k] = st, r, cnt, bc, sf, ge
    return status, roots, counts, bound_counts, coeffs, sfs, exact
