"""The bases' ``shapes`` (position, velocity and acceleration shapes) in one compiled pass, bit for bit.

:meth:`RampedSinusoidBasis.shapes <flexshape.shaping.basis.RampedSinusoidBasis.shapes>`
and :meth:`VersineBasis.shapes <flexshape.shaping.basis.VersineBasis.shapes>`
evaluate the closed forms with numpy, one ``(n, L)`` temporary per operation;
a shaped profile's ``evaluate`` (and so its Chebyshev kernel) spends most of
its time there.  :func:`compiled_shapes` gives the same function computed
sample by sample: every operation is the numpy one on the same operands in
the same order (no contraction into fused multiply-adds, which numba does
not do without ``fastmath``), ``sin`` and ``cos`` are the same libm calls,
and the powers numpy computes with ``pow`` (``a**3``, ``t**3``) are computed
by numpy beforehand, so the three arrays are bitwise the numpy ones
(``tests/test_shape_kernels.py``).  The numpy methods stay the reference and
the numba-free path.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import lru_cache

import numpy as np

from flexshape._jit import njit
from flexshape.shaping.basis import Basis, KernelKind

__all__ = ["compiled_shapes"]

Shapes = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


@njit(cache=True)
def _ramped_sinusoid(t, t2, t3, a, a_2, a_sq, a_cube, a_sq_2, a_cube_2, second, first, phi):  # pragma: no cover - compiled
    for i in range(t.size):
        ti = t[i]
        ramp = 1 - 2 * ti
        lin = ti - t2[i]
        cub = t2[i] / 2 - t3[i] / 3
        for k in range(a.size):
            x = a[k] * ti
            s = math.sin(x)
            c = math.cos(x)
            phi[i, k] = ramp / a_2[k] + s / a_sq[k] - c / a_2[k]
            first[i, k] = lin / a_2[k] + (1 - c) / a_cube[k] - s / a_sq_2[k]
            second[i, k] = cub / a_2[k] + (ti - s / a[k]) / a_cube[k] - (1 - c) / a_cube_2[k]


@njit(cache=True)
def _versine(t, t2, w, w_sq, second, first, phi):  # pragma: no cover - compiled
    for i in range(t.size):
        ti = t[i]
        half = t2[i] / 2
        for k in range(w.size):
            x = w[k] * ti
            s = math.sin(x)
            c = math.cos(x)
            second[i, k] = half - (1 - c) / w_sq[k]
            first[i, k] = ti - s / w[k]
            phi[i, k] = 1 - c


def _outputs(tau: np.ndarray, harmonics: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return np.empty((tau.size, harmonics)), np.empty((tau.size, harmonics)), np.empty((tau.size, harmonics))


def _shaped(out: tuple[np.ndarray, ...], shape: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    second, first, phi = (x.reshape((*shape, x.shape[1])) for x in out)
    return second, first, phi


def _ramped_shapes(basis: Basis) -> Shapes:
    a = np.ascontiguousarray(basis.poles, dtype=float)
    consts = (a, 2 * a, a**2, a**3, 2 * a**2, 2 * a**3)  # as numpy computes them in the reference

    def shapes(tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t = np.asarray(tau, dtype=float)[..., None]
        flat = np.ascontiguousarray(t).reshape(-1)
        out = _outputs(flat, a.size)
        _ramped_sinusoid(flat, np.ascontiguousarray(t**2).reshape(-1), np.ascontiguousarray(t**3).reshape(-1), *consts, *out)
        return _shaped(out, t.shape[:-1])

    return shapes


def _versine_shapes(basis: Basis) -> Shapes:
    w = np.ascontiguousarray(basis.poles, dtype=float)
    w_sq = w**2

    def shapes(tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t = np.asarray(tau, dtype=float)[..., None]
        flat = np.ascontiguousarray(t).reshape(-1)
        out = _outputs(flat, w.size)
        _versine(flat, np.ascontiguousarray(t**2).reshape(-1), w, w_sq, *out)
        return _shaped(out, t.shape[:-1])

    return shapes


_BUILDERS: dict[KernelKind, Callable[[Basis], Shapes]] = {
    KernelKind.RAMPED_SINUSOID: _ramped_shapes,
    KernelKind.VERSINE: _versine_shapes,
}


@lru_cache(maxsize=16)  # bases are immutable and shared (get_basis)
def compiled_shapes(basis: Basis) -> Shapes:
    """``basis.shapes`` as one compiled pass, bitwise equal; ``basis.shapes`` itself for a basis it does not know.

    Examples
    --------
    >>> import numpy as np
    >>> from flexshape.shaping.basis import get_basis
    >>> b = get_basis("versine", 4)
    >>> tau = np.linspace(0.0, 1.0, 7)
    >>> all(np.array_equal(x, y) for x, y in zip(compiled_shapes(b)(tau), b.shapes(tau)))
    True
    """
    build = _BUILDERS.get(getattr(basis, "kernel_kind", None))  # type: ignore[arg-type]
    return basis.shapes if build is None else build(basis)
