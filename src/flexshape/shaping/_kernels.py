"""Compiled inner loop of the Gamma solve: ``g(Gamma)`` for many Gammas.

This is the numba twin of :func:`flexshape.shaping.gamma_map` (numpy), which
stays the readable reference; ``tests/test_shaping.py`` checks that the two
agree and ``benchmarks/bench_shaping.py`` reports the speed ratio.  The basis
is chosen by its :class:`~flexshape.shaping.basis.KernelKind`; the parabolic
peak refinement is the compiled twin of :func:`flexshape.shaping.peaks.parabolic_peak`.
"""

from __future__ import annotations

import numpy as np

from flexshape._jit import njit
from flexshape.shaping._closed_forms import SINGULAR_RTOL
from flexshape.shaping.basis import KernelKind

__all__ = ["gamma_map_many"]

RAMPED_SINUSOID = int(KernelKind.RAMPED_SINUSOID)
VERSINE = int(KernelKind.VERSINE)


@njit(cache=True, inline="always")
def _raw_kernel(kind: int, om: float, pole: float) -> float:
    if kind == RAMPED_SINUSOID:
        return pole * (2.0 * np.sin(0.5 * om) - om * np.cos(0.5 * om)) / (om * om * (pole * pole - om * om))
    return 2.0 * np.sin(0.5 * om) * pole * pole / (om * (pole * pole - om * om))


@njit(cache=True)
def _kernel(kind: int, om: float, pole: float) -> float:
    """Spectral kernel with its removable singularities (as ``basis._removable``)."""
    if abs(om) < 1e-6:
        return om / (12.0 * pole) if kind == RAMPED_SINUSOID else 1.0
    if abs(om - pole) < SINGULAR_RTOL * pole:
        return -np.sin(0.5 * pole) / (4.0 * pole) if kind == RAMPED_SINUSOID else -0.5 * np.cos(0.5 * pole)
    return _raw_kernel(kind, om, pole)


@njit(cache=True)
def _target_sq(kind: int, om: float) -> float:
    o = max(abs(om), 1e-12)
    if kind == RAMPED_SINUSOID:
        x = 4.0 * np.sin(0.25 * o) ** 2 / o
    else:
        x = 2.0 * abs(np.sin(0.5 * o)) / o
    return x * x


@njit(cache=True)
def _normalising_total(kind: int, omega: np.ndarray, weights: np.ndarray, t_f: float) -> float:
    """``sum_i w_i Omega_i^2 |F_target(Omega_i)|^2`` at ``T_f``: the ``normalize`` scale's denominator."""
    total = 0.0
    for i in range(omega.size):
        om = omega[i] * t_f
        total += weights[i] * om * om * _target_sq(kind, om)
    return total


@njit(cache=True)
def _grid_peak(vals: np.ndarray) -> float:
    """Largest local maximum of ``vals`` refined by a parabola (grid of [0, 1/2])."""
    k = 0
    for i in range(1, vals.size):
        if vals[i] > vals[k]:
            k = i
    if 0 < k < vals.size - 1:
        y0, y1, y2 = vals[k - 1], vals[k], vals[k + 1]
        curv = y0 - 2.0 * y1 + y2
        if curv < 0.0:
            shift = 0.5 * (y0 - y2) / curv
            return y1 - 0.25 * (y0 - y2) * shift
    return vals[k]


@njit(cache=True)
def gamma_map_many(
    kind: int,
    poles: np.ndarray,
    gram: np.ndarray,
    projection: np.ndarray,
    moment: np.ndarray,
    omega: np.ndarray,
    weights: np.ndarray,
    rho: float,
    normalize: bool,
    t_s: float,
    gammas: np.ndarray,
    phi_grid: np.ndarray,
) -> np.ndarray:
    """``g(Gamma)`` for each entry of ``gammas``; NaN where the fit moves backwards."""
    n_l = poles.size
    n_p = omega.size
    out = np.empty(gammas.size)
    s = np.empty((n_p, n_l))
    a = np.empty((n_l, n_l))
    for g_i in range(gammas.size):
        t_f = gammas[g_i] * t_s
        scale = rho / _normalising_total(kind, omega, weights, t_f) if normalize else rho
        for i in range(n_p):
            om = omega[i] * t_f
            for l in range(n_l):
                s[i, l] = _kernel(kind, om, poles[l])
        for r in range(n_l):
            for l in range(r, n_l):
                acc = 0.0
                for i in range(n_p):
                    om = omega[i] * t_f
                    acc += weights[i] * om * om * s[i, r] * s[i, l]
                a[r, l] = gram[r, l] + scale * acc
                a[l, r] = a[r, l]
        b = np.linalg.solve(a, projection)
        vals = np.abs(phi_grid @ b)
        sf = _grid_peak(vals)
        travel = 0.0
        for l in range(n_l):
            travel += b[l] * moment[l]
        if travel <= 0.0:
            out[g_i] = np.nan
        elif kind == RAMPED_SINUSOID:
            out[g_i] = np.sqrt(sf / (4.0 * travel))
        else:
            out[g_i] = sf / travel
    return out
