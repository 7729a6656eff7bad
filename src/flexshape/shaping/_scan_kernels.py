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
* the fit's error is bounded, because ``A = G + (positive semidefinite)``,
  by ``(||dA|| + ||dC||) ||b|| / lambda_min(G)`` from the rounding of the
  assembly and Cholesky's backward error (default), or by the residual
  against the exact matrix, ``||y - A b|| / lambda_min(G)`` (``lean=False``;
  both in :mod:`flexshape.shaping._fit_bounds`).  The first one's sums do not
  depend on ``rho``: a grid's solves at one ``T_s`` share them;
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
from flexshape.shaping._fit_bounds import _bound_fit, _lean_solve, _lean_terms
from flexshape.shaping._solve_kernels import _brent, _exact_peak, _fit, _g, _gamma_of_fit, _grid_abs
from flexshape.shaping._velocity_kernels import velocity_peak_bound

__all__ = ["solve_segment", "solve_many"]

_MARGIN = 1e-9  # relative margin of the proven bound over Gamma
_WINDOW = 3  # peak-grid rows on each side of the last peak tried first
_STRIDE = 4  # stride of the wider fallback over the peak grid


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
    phi_grid, tau_grid, s, inv, c, a, a2, b, b2, u, v, vals, out_b, hint, lean, sums, totals, state,
):  # fmt: skip
    """One robust solve with the certified scan; ``(status, root, exact evaluations, bounds, SF, exact Gamma, hint)``.

    ``lean`` selects :func:`_lean_bound_fit` over the residual bound
    :func:`_bound_fit`.  Its ``rho``-free sums at scan point ``k`` are kept in
    ``sums[k]`` and ``totals[k]`` (``state[k]``: 0 not yet, 1 kept, 2 singular), so
    that solves at the same ``T_s`` share them.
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
            if state[k] == 0:
                ok, totals[k] = _lean_terms(
                    kind, poles, p2, omega, weights, normalize, gamma * t_s, inv, sums[k, 0], sums[k, 1], sums[k, 2]
                )
                state[k] = 1 if ok else 2
            err = np.inf
            if state[k] == 1:
                scale = rho / totals[k] if normalize else rho
                err = _lean_solve(q, dinv, gram, projection, scale, lam_min, omega.size, sums[k, 0], sums[k, 1], sums[k, 2], a2, b2)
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
def _shared(n_scan, n_l):
    """The scan's ``rho``-free sums, their totals and their state (all "not yet")."""
    return np.empty((n_scan, 3, n_l)), np.empty(n_scan), np.zeros(n_scan, dtype=np.int64)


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
        np.empty(n_grid),
    )


@njit(cache=True)
def solve_segment(
    kind, poles, p2, q, dinv, lam_min, m_norm, row_norm, gram, projection, moment, omega, weights, rho, normalize, t_s, scan,
    phi_grid, tau_grid, lean, velocity_grid, d2phi_bound,
):  # fmt: skip
    """One robust solve: ``(status, root, exact evaluations, bound evaluations, coefficients, SF, exact Gamma, peak velocity)``.

    The peak velocity is :func:`~flexshape.shaping._velocity_kernels.velocity_peak_bound` of the raw coefficients.
    """
    s, inv, c, a, a2, b, b2, u, v, vals = _work(omega.size, poles.size, phi_grid.shape[0])
    sums, totals, state = _shared(scan.size, poles.size)
    out_b = np.empty(poles.size)
    st, root, exact, bounds, sf, ge, _ = _solve_into(
        kind, poles, p2, q, dinv, lam_min, m_norm, row_norm, gram, projection, moment, omega, weights, rho, normalize, t_s, scan,
        phi_grid, tau_grid, s, inv, c, a, a2, b, b2, u, v, vals, out_b, phi_grid.shape[0] // 2, lean, sums, totals, state,
    )  # fmt: skip
    peak_v = velocity_peak_bound(kind, poles, velocity_grid, d2phi_bound, out_b) if st == 0 else np.nan
    return st, root, exact, bounds, out_b, sf, ge, peak_v


@njit(cache=True)
def solve_many(
    kind, poles, p2, q, dinv, lam_min, m_norm, row_norm, gram, projection, moment, omega, weights, rhos, normalize, t_ss, scan,
    phi_grid, tau_grid, lean,
):  # fmt: skip
    """:func:`solve_segment` for each pair ``(rhos[k], t_ss[k])``.

    The peak hint carries from one solve to the next, and so do the scan's
    ``rho``-free sums while ``T_s`` stays the same (order the pairs by ``T_s``).
    """
    n = rhos.size
    n_l = poles.size
    s, inv, c, a, a2, b, b2, u, v, vals = _work(omega.size, n_l, phi_grid.shape[0])
    sums, totals, state = _shared(scan.size, n_l)
    status = np.empty(n, dtype=np.int64)
    roots = np.empty(n)
    counts = np.empty(n, dtype=np.int64)
    bound_counts = np.empty(n, dtype=np.int64)
    coeffs = np.empty((n, n_l))
    sfs = np.empty(n)
    exact = np.empty(n)
    hint = phi_grid.shape[0] // 2
    for k in range(n):
        if k > 0 and t_ss[k] != t_ss[k - 1]:
            state[:] = 0  # the kept sums belong to the previous T_s
        st, r, cnt, bc, sf, ge, hint = _solve_into(
            kind, poles, p2, q, dinv, lam_min, m_norm, row_norm, gram, projection, moment, omega, weights, rhos[k], normalize,
            t_ss[k], scan, phi_grid, tau_grid, s, inv, c, a, a2, b, b2, u, v, vals, coeffs[k], hint, lean, sums, totals, state,
        )  # fmt: skip
        status[k], roots[k], counts[k], bound_counts[k], sfs[k], exact[k] = st, r, cnt, bc, sf, ge
    return status, roots, counts, bound_counts, coeffs, sfs, exact
