"""Peaks of a fitted waveform: the scale factor ``SF`` and the peak velocity.

``SF = max |f(tau)|`` (Eq. 2.7) normalises the fit so the profile attains
``a_max`` exactly.  Both bases are symmetric or antisymmetric about
``tau = 1/2``, so ``|f|`` is sampled on a grid of ``[0, 1/2]``; the largest
sample is refined either by a parabola through its neighbours
(:func:`parabolic_peak`, relative error ~1e-6, what the Gamma iteration uses)
or by Newton steps on ``f' = 0`` (exact to rounding).
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np

from flexshape.shaping.basis import Basis

__all__ = ["scale_factor", "parabolic_peak", "peak_velocity", "velocity_peak_bound", "TAU_GRID"]

_GRID_HALF = 512  # samples of tau in [0, 1/2]
#: The grid of ``[0, 1/2]`` on which ``|f|`` is sampled.
TAU_GRID = np.linspace(0.0, 0.5, _GRID_HALF + 1)
_TAU_FULL = np.linspace(0.0, 1.0, 2049)


@lru_cache(maxsize=64)
def basis_grid(basis: Basis) -> np.ndarray:
    """``Phi_l`` on :data:`TAU_GRID`; shape ``(N, L)`` (cached per basis)."""
    return basis.phi(TAU_GRID)


@lru_cache(maxsize=64)
def _velocity_grid(basis: Basis) -> np.ndarray:
    return basis.integral(_TAU_FULL)


def parabolic_peak(vals: np.ndarray, candidates: np.ndarray | None = None) -> tuple[Any, Any, Any]:
    """Largest sample of each row of ``vals`` refined by the parabola through it and its neighbours.

    Parameters
    ----------
    vals : ndarray, shape (n, N) or (N,)
        Samples on a uniform grid.
    candidates : ndarray, optional
        ``vals`` with the samples that may not be the peak set to ``-inf``.

    Returns
    -------
    peak : ndarray
        The vertex value (the sample itself at an end of the grid or where the
        parabola does not open downwards).
    shift : ndarray
        The vertex's offset from the best sample in grid steps, in ``[-1/2, 1/2]``.
    index : ndarray of int
        The best sample's index.

    Scalars instead of arrays when ``vals`` is 1-D.

    Notes
    -----
    Through ``y0, y1, y2`` at ``-1, 0, 1`` the vertex is at
    ``s = (y0 - y2) / (2 (y0 - 2 y1 + y2))`` with value ``y1 - (y0 - y2) s / 4``.

    Examples
    --------
    >>> x = np.linspace(0.0, 1.0, 11)
    >>> peak, shift, k = parabolic_peak(1 - (x - 0.33) ** 2)
    >>> round(float(peak), 6), round(float(x[k] + shift * 0.1), 6)
    (1.0, 0.33)
    """
    v2 = np.atleast_2d(vals)
    masked = v2 if candidates is None else np.atleast_2d(candidates)
    rows = np.arange(v2.shape[0])
    k = np.argmax(masked, axis=1)
    inner = (k > 0) & (k < v2.shape[1] - 1)
    km, kp = np.clip(k - 1, 0, None), np.clip(k + 1, None, v2.shape[1] - 1)
    y0, y1, y2 = v2[rows, km], v2[rows, k], v2[rows, kp]
    curv = y0 - 2 * y1 + y2
    ok = inner & (curv < 0)
    den = np.where(ok, curv, -1.0)
    shift = np.where(ok, 0.5 * (y0 - y2) / den, 0.0)
    peak = np.where(ok, y1 - 0.25 * (y0 - y2) * shift, y1)
    if np.ndim(vals) == 1:
        return peak[0], shift[0], k[0]
    return peak, shift, k


def scale_factor(basis: Basis, coefficients: np.ndarray, exact: bool = True) -> tuple[Any, Any]:
    """``SF = max |f(tau)|`` and where it is attained (Eq. 2.7).

    Vectorised over rows of ``coefficients``.  With ``exact`` the three largest
    local maxima of the grid are polished by Newton steps on ``f' = 0`` (exact
    to rounding); otherwise the largest is refined by :func:`parabolic_peak`.
    """
    c = np.atleast_2d(coefficients)
    vals = np.abs(c @ basis_grid(basis).T)  # (n, N)
    local = np.zeros_like(vals, dtype=bool)
    local[:, 1:-1] = (vals[:, 1:-1] >= vals[:, :-2]) & (vals[:, 1:-1] >= vals[:, 2:])
    local[:, 0] = vals[:, 0] >= vals[:, 1]
    local[:, -1] = vals[:, -1] >= vals[:, -2]
    masked = np.where(local, vals, -np.inf)
    if exact:
        sf, where = _newton_peaks(basis, c, vals, masked)
    else:
        sf, shift, k = parabolic_peak(vals, masked)
        where = TAU_GRID[k] + shift * TAU_GRID[1]
    return (sf[0], where[0]) if np.ndim(coefficients) == 1 else (sf, where)


def _newton_peaks(basis: Basis, c: np.ndarray, vals: np.ndarray, masked: np.ndarray, steps: int = 4):
    k = min(3, masked.shape[1])
    idx = np.argpartition(-masked, k - 1, axis=1)[:, :k]  # (n, k)
    tau = TAU_GRID[idx]
    h = TAU_GRID[1]
    for _ in range(steps):
        d1 = np.einsum("nkl,nl->nk", basis.dphi(tau), c)
        d2 = np.einsum("nkl,nl->nk", basis.d2phi(tau), c)
        step = np.where(d2 != 0, -d1 / np.where(d2 != 0, d2, 1.0), 0.0)
        tau = np.clip(tau + np.clip(step, -h, h), 0.0, 0.5)
    refined = np.abs(np.einsum("nkl,nl->nk", basis.phi(tau), c))
    grid_best = np.take_along_axis(vals, idx, axis=1)
    use_refined = refined >= grid_best
    best = np.where(use_refined, refined, grid_best)
    where = np.where(use_refined, tau, TAU_GRID[idx])
    j = np.argmax(best, axis=1)
    rows = np.arange(c.shape[0])
    return best[rows, j], where[rows, j]


def peak_velocity(basis: Basis, coefficients: np.ndarray) -> float:
    """``max |sum B_l int Phi_l|`` over ``[0, 1]`` (dimensionless): grid plus :func:`parabolic_peak`."""
    vals = np.abs(_velocity_grid(basis) @ coefficients)
    if vals.ndim != 1:
        peak, _, _ = parabolic_peak(vals)
        return float(peak)
    # parabolic_peak's arithmetic on one row, in plain floats (the same IEEE operations, the same bits)
    k = int(np.argmax(vals))
    y1 = float(vals[k])
    if 0 < k < vals.size - 1:
        y0, y2 = float(vals[k - 1]), float(vals[k + 1])
        curv = y0 - 2 * y1 + y2
        if curv < 0:
            return y1 - 0.25 * (y0 - y2) * (0.5 * (y0 - y2) / curv)
    return y1


def velocity_peak_bound(basis: Basis, coefficients: np.ndarray) -> float:
    """A true upper bound of ``max |sum B_l int Phi_l|`` over ``[0, 1]``, within ~1e-13 of the peak.

    The coarse grid's parabola locates the peak to a small fraction of a
    grid step ``h``; the velocity is then evaluated exactly at that point and
    ``delta = h / 256`` either side, and the parabola through those three
    values differs from the velocity by at most ``M delta^3 / (9 sqrt 3)``
    on their span, where ``M = sum |B_l| max |Phi_l''|`` bounds the
    velocity's third derivative (the error of quadratic interpolation).
    The bound is that parabola's vertex plus the margin.
    :func:`peak_velocity`'s coarse parabola alone can fall short of the peak
    by ~1e-8 of it, which neither a limit that must hold (``v_max``) nor a
    reported peak can afford.  A peak at the segment's end (``tau = 1``,
    the versine's cruise) is its exact sample.

    Examples
    --------
    >>> from flexshape.shaping.basis import RampedSinusoidBasis
    >>> basis = RampedSinusoidBasis(4)
    >>> c = np.array([1.0, 0.2, -0.1, 0.05])
    >>> est = peak_velocity(basis, c)
    >>> bool(est <= velocity_peak_bound(basis, c) <= est * (1 + 1e-8))
    True
    """
    c = np.asarray(coefficients, dtype=float)
    coarse = np.abs(_velocity_grid(basis) @ c)
    k = int(np.argmax(coarse))
    if k == coarse.size - 1:
        return float(coarse[k])
    h = float(_TAU_FULL[1])
    centre = float(_TAU_FULL[k])
    if k > 0:  # the coarse parabola's vertex, in plain floats
        c0, c1, c2 = float(coarse[k - 1]), float(coarse[k]), float(coarse[k + 1])
        if c0 - 2.0 * c1 + c2 < 0.0:
            centre += 0.5 * (c0 - c2) / (c0 - 2.0 * c1 + c2) * h
    else:
        centre = 0.5 * h
    delta = h / 256.0
    y0, y1, y2 = np.abs(basis.integral(np.array([centre - delta, centre, centre + delta])) @ c)
    vertex = y1
    curvature = y0 - 2.0 * y1 + y2
    if curvature < 0.0:
        vertex = y1 - 0.125 * (y0 - y2) ** 2 / curvature
    margin = delta**3 / (9.0 * np.sqrt(3.0)) * float(np.abs(c) @ basis.d2phi_bound())
    return float(max(vertex, y0, y2, coarse[k]) + margin)
