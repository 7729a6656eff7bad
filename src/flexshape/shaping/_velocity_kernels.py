"""Compiled :func:`flexshape.shaping.peaks.velocity_peak_bound`: a true bound of one segment's peak velocity.

The same algorithm and the same arithmetic, in one call instead of a dozen
numpy calls on three-element arrays: the coarse grid's largest sample and
its parabola locate the peak, the velocity is evaluated exactly there and
``delta = h / 256`` either side, and the parabola through those three
values plus the quadratic-interpolation margin bounds the peak.  Only the
order of summation over the harmonics differs from numpy's, so the two
bounds agree to rounding (``tests/test_shaping_compiled.py``); the coarse
grid's product is numpy's, through BLAS.
"""

from __future__ import annotations

import numpy as np

from flexshape._jit import njit
from flexshape.shaping._kernels import RAMPED_SINUSOID

__all__ = ["velocity_peak_bound"]


@njit(cache=True)
def _velocity(kind, poles, b, tau):
    """``sum_l B_l int_0^tau Phi_l`` (the basis's ``integral(tau) @ b``)."""
    v = 0.0
    for l in range(poles.size):
        p = poles[l]
        if kind == RAMPED_SINUSOID:
            term = (tau - tau * tau) / (2.0 * p) + (1.0 - np.cos(p * tau)) / (p * p * p) - np.sin(p * tau) / (2.0 * (p * p))
        else:
            term = tau - np.sin(p * tau) / p
        v += term * b[l]
    return v


@njit(cache=True)
def velocity_peak_bound(kind, poles, velocity_grid, d2phi_bound, b):
    """A true upper bound of ``max |sum B_l int Phi_l|`` on ``[0, 1]``; ``velocity_grid`` is uniform on ``[0, 1]``.

    ``d2phi_bound`` is the basis's ``max |Phi_l''|`` per harmonic (``Basis.d2phi_bound``).

    Examples
    --------
    >>> from flexshape.shaping.basis import RampedSinusoidBasis
    >>> from flexshape.shaping.peaks import _velocity_grid, velocity_peak_bound as reference
    >>> basis = RampedSinusoidBasis(4)
    >>> c = np.array([1.0, 0.2, -0.1, 0.05])
    >>> bound = velocity_peak_bound(int(basis.kernel_kind), basis.poles, _velocity_grid(basis), basis.d2phi_bound(), c)
    >>> bool(abs(bound - reference(basis, c)) <= 1e-15 * bound)
    True
    """
    n = velocity_grid.shape[0]
    coarse = np.abs(velocity_grid @ b)
    k = np.argmax(coarse)
    if k == n - 1:
        return coarse[k]
    h = 1.0 / (n - 1)
    centre = k * h
    if k > 0:  # the coarse parabola's vertex
        c0, c1, c2 = coarse[k - 1], coarse[k], coarse[k + 1]
        if c0 - 2.0 * c1 + c2 < 0.0:
            centre += 0.5 * (c0 - c2) / (c0 - 2.0 * c1 + c2) * h
    else:
        centre = 0.5 * h
    delta = h / 256.0
    y0 = abs(_velocity(kind, poles, b, centre - delta))
    y1 = abs(_velocity(kind, poles, b, centre))
    y2 = abs(_velocity(kind, poles, b, centre + delta))
    vertex = y1
    curvature = y0 - 2.0 * y1 + y2
    if curvature < 0.0:
        vertex = y1 - 0.125 * (y0 - y2) ** 2 / curvature
    margin = delta**3 / (9.0 * np.sqrt(3.0)) * (np.abs(b) @ d2phi_bound)  # bounds the velocity's third derivative
    return max(vertex, y0, y2, coarse[k]) + margin
