"""Compiled Gamma solve: bracket scan, Brent polish and the exact scale factor in one routine.

The numba twin of the reference path (:func:`flexshape.shaping.gamma.gamma_map`,
the scan of :func:`flexshape.shaping.gamma._bracket`, :func:`scipy.optimize.brentq`,
:func:`flexshape.shaping.objective.fit_coefficients` and the Newton-polished
:func:`flexshape.shaping.peaks.scale_factor`).  The same algorithm, without
Python between the steps:

* the sine and cosine of ``Omega_i / 2`` are taken once per frequency point
  (the kernel's pole dependence is rational), not once per harmonic;
* the matrix is accumulated with loops that vectorise, in the same order
  of summation as :func:`~flexshape.shaping._kernels.gamma_map_many`, so each
  ``g(Gamma)`` is the same number to the last bit and Brent's method takes
  the same steps;
* the scan stops at the first sign change, and needs only the sign of
  ``h = Gamma - g``: the (exact) fit on a quarter of the peak grid bounds
  ``g`` from below, which settles ``h <= 0`` at most scan points with a
  margin of 1e-9; the full grid is evaluated where it does not
  (:func:`_scan_h`).  The bracket is therefore the reference's.

``tests/test_fast_solve.py`` checks Gamma, the coefficients and the profiles
against the reference path.
"""

from __future__ import annotations

import numpy as np

from flexshape._jit import njit
from flexshape.shaping._closed_forms import SINGULAR_RTOL
from flexshape.shaping._kernels import RAMPED_SINUSOID, _grid_peak, _normalising_total

__all__ = ["solve_segment", "solve_many", "fit_at"]

_BRENT_ITER = 100


@njit(cache=True)
def _fill_matrix(kind, poles, gram, omega, weights, rho, normalize, t_f, s, a):
    """``a = G + scale * S^T diag(w Omega^2) S`` at ``T_f``; ``s`` is work space ``(P, L)``."""
    n_l = poles.size
    n_p = omega.size
    scale = rho / _normalising_total(kind, omega, weights, t_f) if normalize else rho
    for i in range(n_p):
        om = omega[i] * t_f
        sn = np.sin(0.5 * om)
        cs = np.cos(0.5 * om)
        om2 = om * om
        regular = abs(om) >= 1e-6
        for l in range(n_l):
            if abs(om - poles[l]) < SINGULAR_RTOL * poles[l]:
                regular = False
        if regular and kind == RAMPED_SINUSOID:  # no branch inside: the divisions vectorise
            num = 2.0 * sn - om * cs
            for l in range(n_l):
                p = poles[l]
                s[i, l] = p * num / (om2 * (p * p - om2))
            continue
        if regular:
            num = 2.0 * sn
            for l in range(n_l):
                p = poles[l]
                s[i, l] = num * p * p / (om * (p * p - om2))
            continue
        small = abs(om) < 1e-6
        if kind == RAMPED_SINUSOID:
            num = 2.0 * sn - om * cs
            for l in range(n_l):
                p = poles[l]
                if small:
                    s[i, l] = om / (12.0 * p)
                elif abs(om - p) < SINGULAR_RTOL * p:
                    s[i, l] = -np.sin(0.5 * p) / (4.0 * p)
                else:
                    s[i, l] = p * num / (om * om * (p * p - om * om))
        else:
            num = 2.0 * sn
            for l in range(n_l):
                p = poles[l]
                if small:
                    s[i, l] = 1.0
                elif abs(om - p) < SINGULAR_RTOL * p:
                    s[i, l] = -0.5 * np.cos(0.5 * p)
                else:
                    s[i, l] = num * p * p / (om * (p * p - om * om))
    # Row by row into a local accumulator: each sum still runs over i in order, as in
    # gamma_map_many (the same bits), and the loop over l vectorises.
    row = np.empty(n_l)
    for r in range(n_l):
        row[:] = 0.0
        for i in range(n_p):
            om = omega[i] * t_f
            cr = weights[i] * om * om * s[i, r]
            for l in range(n_l):
                row[l] += cr * s[i, l]
        for l in range(r, n_l):
            a[r, l] = gram[r, l] + scale * row[l]
            a[l, r] = a[r, l]


@njit(cache=True)
def _fit(kind, poles, gram, projection, omega, weights, rho, normalize, t_f, s, a, b):
    _fill_matrix(kind, poles, gram, omega, weights, rho, normalize, t_f, s, a)
    b[:] = np.linalg.solve(a, projection)


@njit(cache=True)
def _scan_h(kind, poles, gram, projection, moment, omega, weights, rho, normalize, t_s, gamma, phi_grid, coarse_t, s, a, b, vals):
    """``h = Gamma - g(Gamma)`` for the scan, where only its sign and finiteness matter.

    The fit and every fourth grid sample give a lower bound of ``g``
    (the parabolic peak is at least the largest sample); where that bound
    already exceeds ``Gamma`` by 1e-9 (and the travel is clearly positive),
    ``h <= 0`` is certain and the bound's ``h`` is returned.  Otherwise the
    exact :func:`_g` decides.
    """
    _fit(kind, poles, gram, projection, omega, weights, rho, normalize, gamma * t_s, s, a, b)
    travel = 0.0
    size = 0.0
    for l in range(b.size):
        travel += b[l] * moment[l]
        size += abs(b[l] * moment[l])
    if travel > 1e-9 * size:
        n_c = coarse_t.shape[1]
        acc = vals[:n_c]
        acc[:] = 0.0
        for l in range(b.size):
            bl = b[l]
            for k in range(n_c):
                acc[k] += coarse_t[l, k] * bl
        peak = 0.0
        for k in range(n_c):
            peak = max(peak, abs(acc[k]))
        g_lo = _gamma_of_fit(kind, peak, travel)
        if g_lo > gamma * (1.0 + 1e-9):
            return gamma - g_lo
    _grid_abs(phi_grid, b, vals)  # b is the exact fit already: finish g as _g does
    return gamma - _gamma_of_fit(kind, _grid_peak(vals), travel)


@njit(cache=True)
def _gamma_of_fit(kind, sf, travel):
    if not travel > 0.0:
        return np.nan
    if kind == RAMPED_SINUSOID:
        return np.sqrt(sf / (4.0 * travel))
    return sf / travel


@njit(cache=True)
def _grid_abs(phi_grid, b, vals):
    """``vals = |Phi b|`` on the peak grid (``Phi`` is ``(N, L)``; the same product as ``gamma_map_many``)."""
    vals[:] = np.abs(phi_grid @ b)


@njit(cache=True)
def _g(kind, poles, gram, projection, moment, omega, weights, rho, normalize, t_s, gamma, phi_grid, s, a, b, vals):
    """``g(Gamma)`` with the parabolic scale factor (as ``gamma_map_many``)."""
    _fit(kind, poles, gram, projection, omega, weights, rho, normalize, gamma * t_s, s, a, b)
    _grid_abs(phi_grid, b, vals)
    travel = 0.0
    for l in range(b.size):
        travel += b[l] * moment[l]
    return _gamma_of_fit(kind, _grid_peak(vals), travel)


@njit(cache=True)
def _brent(kind, poles, gram, projection, moment, omega, weights, rho, normalize, t_s, phi_grid, s, a, b, vals, xa, xb, fa, fb, xtol, rtol):
    """scipy's ``brentq`` (its C routine, step for step) on ``h = Gamma - g(Gamma)``; ``(root, evaluations)``."""
    xpre, xcur, fpre, fcur = xa, xb, fa, fb
    xblk, fblk, spre, scur = 0.0, 0.0, 0.0, 0.0
    count = 0
    if fpre == 0.0:
        return xpre, count
    if fcur == 0.0:
        return xcur, count
    for _ in range(_BRENT_ITER):
        if fpre != 0.0 and fcur != 0.0 and ((fpre < 0.0) != (fcur < 0.0)):
            xblk, fblk = xpre, fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = 0.5 * (xtol + rtol * abs(xcur))
        sbis = 0.5 * (xblk - xcur)
        if fcur == 0.0 or abs(sbis) < delta:
            return xcur, count
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2.0 * abs(stry) < min(abs(spre), 3.0 * abs(sbis) - delta):
                spre, scur = scur, stry
            else:
                spre, scur = sbis, sbis
        else:
            spre, scur = sbis, sbis
        xpre, fpre = xcur, fcur
        if abs(scur) > delta:
            xcur += scur
        else:
            xcur += delta if sbis > 0.0 else -delta
        count += 1
        fcur = xcur - _g(kind, poles, gram, projection, moment, omega, weights, rho, normalize, t_s, xcur, phi_grid, s, a, b, vals)
    return xcur, count


@njit(cache=True)
def _phi_terms(kind, p, tau):
    """``(Phi, Phi', Phi'')`` of the harmonic with pole ``p`` at ``tau``."""
    sn = np.sin(p * tau)
    cs = np.cos(p * tau)
    if kind == RAMPED_SINUSOID:
        return (1.0 - 2.0 * tau) / (2.0 * p) + sn / (p * p) - cs / (2.0 * p), (cs - 1.0) / p + 0.5 * sn, -sn + 0.5 * p * cs
    return 1.0 - cs, p * sn, p * p * cs


@njit(cache=True)
def _exact_peak(kind, poles, b, vals, tau_grid):
    """``SF = max |f|``: the three largest grid maxima polished by four Newton steps (as ``scale_factor``)."""
    n = vals.size
    h = tau_grid[1]
    best_idx = np.full(3, -1)
    best_val = np.full(3, -np.inf)
    for k in range(n):
        if k == 0:
            local = vals[0] >= vals[1]
        elif k == n - 1:
            local = vals[k] >= vals[k - 1]
        else:
            local = vals[k] >= vals[k - 1] and vals[k] >= vals[k + 1]
        if not local:
            continue
        x = vals[k]
        if x > best_val[2]:
            j = 2
            while j > 0 and x > best_val[j - 1]:
                best_val[j] = best_val[j - 1]
                best_idx[j] = best_idx[j - 1]
                j -= 1
            best_val[j] = x
            best_idx[j] = k
    sf = -np.inf
    where = 0.0
    for c in range(3):
        k = best_idx[c]
        if k < 0:
            k = 0  # fewer than three maxima: argpartition pads with non-maxima, which lose below
        tau = tau_grid[k]
        for _ in range(4):
            d1 = 0.0
            d2 = 0.0
            for l in range(poles.size):
                _, p1, p2 = _phi_terms(kind, poles[l], tau)
                d1 += p1 * b[l]
                d2 += p2 * b[l]
            step = -d1 / d2 if d2 != 0.0 else 0.0
            tau = min(max(tau + min(max(step, -h), h), 0.0), 0.5)
        f = 0.0
        for l in range(poles.size):
            p0, _, _ = _phi_terms(kind, poles[l], tau)
            f += p0 * b[l]
        refined = abs(f)
        cand, at = (refined, tau) if refined >= vals[k] else (vals[k], tau_grid[k])
        if cand > sf:
            sf, where = cand, at
    return sf, where


@njit(cache=True)
def fit_at(kind, poles, gram, projection, omega, weights, rho, normalize, t_f):
    """Coefficients ``B_l`` at ``T_f`` (the compiled :func:`~flexshape.shaping.objective.fit_coefficients`)."""
    n_l = poles.size
    s = np.empty((omega.size, n_l))
    a = np.empty((n_l, n_l))
    b = np.empty(n_l)
    _fit(kind, poles, gram, projection, omega, weights, rho, normalize, t_f, s, a, b)
    return b


@njit(cache=True)
def _solve_into(
    kind, poles, gram, projection, moment, omega, weights, rho, normalize, t_s, scan, phi_grid, coarse_t, tau_grid, s, a, b, vals, out_b
):
    """One robust solve; returns ``(status, Gamma root, evaluations, SF, exact Gamma)`` and fills ``out_b``.

    ``status`` is 0 on success, 1 when the scan finds no sign change.  The
    scan uses :func:`_scan_h`; Brent's method starts from the exact ``h`` at
    the bracket's ends, as scipy's ``brentq`` does.
    """
    n = scan.size
    h_prev = _scan_h(kind, poles, gram, projection, moment, omega, weights, rho, normalize, t_s, scan[0], phi_grid, coarse_t, s, a, b, vals)
    count = 1
    found = -1
    h_next = np.nan
    for k in range(n - 1):
        h_next = _scan_h(
            kind, poles, gram, projection, moment, omega, weights, rho, normalize, t_s, scan[k + 1], phi_grid, coarse_t, s, a, b, vals
        )
        count += 1
        if np.isfinite(h_prev) and np.isfinite(h_next) and h_prev <= 0.0 and h_next > 0.0:
            found = k
            break
        h_prev = h_next
    if found < 0:
        return 1, np.nan, count, np.nan, np.nan
    lo, hi = scan[found], scan[found + 1]
    f_lo = lo - _g(kind, poles, gram, projection, moment, omega, weights, rho, normalize, t_s, lo, phi_grid, s, a, b, vals)
    f_hi = hi - _g(kind, poles, gram, projection, moment, omega, weights, rho, normalize, t_s, hi, phi_grid, s, a, b, vals)
    count += 2
    root, extra = _brent(
        kind,
        poles,
        gram,
        projection,
        moment,
        omega,
        weights,
        rho,
        normalize,
        t_s,
        phi_grid,
        s,
        a,
        b,
        vals,
        lo,
        hi,
        f_lo,
        f_hi,
        1e-12,
        1e-13,
    )
    count += extra
    _fit(kind, poles, gram, projection, omega, weights, rho, normalize, root * t_s, s, a, out_b)
    _grid_abs(phi_grid, out_b, vals)
    n_l = poles.size
    sf, _ = _exact_peak(kind, poles, out_b, vals, tau_grid)
    travel = 0.0
    for l in range(n_l):
        travel += out_b[l] * moment[l]
    return 0, root, count, sf, _gamma_of_fit(kind, sf, travel)


@njit(cache=True)
def solve_segment(kind, poles, gram, projection, moment, omega, weights, rho, normalize, t_s, scan, phi_grid, coarse_t, tau_grid):
    """One robust Gamma solve with the exact scale factor: ``(status, root, evaluations, coefficients, SF, exact Gamma)``."""
    n_l = poles.size
    s = np.empty((omega.size, n_l))
    a = np.empty((n_l, n_l))
    b = np.empty(n_l)
    vals = np.empty(phi_grid.shape[0])
    out_b = np.empty(n_l)
    status, root, count, sf, g_exact = _solve_into(
        kind, poles, gram, projection, moment, omega, weights, rho, normalize, t_s, scan, phi_grid, coarse_t, tau_grid, s, a, b, vals, out_b
    )
    return status, root, count, out_b, sf, g_exact


@njit(cache=True)
def solve_many(kind, poles, gram, projection, moment, omega, weights, rhos, normalize, t_ss, scan, phi_grid, coarse_t, tau_grid):
    """:func:`solve_segment` for each pair ``(rhos[k], t_ss[k])``, sharing the work space.

    Returns ``status, root, evaluations, coefficients (n, L), SF, exact Gamma``.
    """
    n = rhos.size
    n_l = poles.size
    s = np.empty((omega.size, n_l))
    a = np.empty((n_l, n_l))
    b = np.empty(n_l)
    vals = np.empty(phi_grid.shape[0])
    status = np.empty(n, dtype=np.int64)
    roots = np.empty(n)
    counts = np.empty(n, dtype=np.int64)
    coeffs = np.empty((n, n_l))
    sfs = np.empty(n)
    exact = np.empty(n)
    for k in range(n):
        st, r, c, sf, ge = _solve_into(
            kind,
            poles,
            gram,
            projection,
            moment,
            omega,
            weights,
            rhos[k],
            normalize,
            t_ss[k],
            scan,
            phi_grid,
            coarse_t,
            tau_grid,
            s,
            a,
            b,
            vals,
            coeffs[k],
        )
        status[k], roots[k], counts[k], sfs[k], exact[k] = st, r, c, sf, ge
    return status, roots, counts, coeffs, sfs, exact
