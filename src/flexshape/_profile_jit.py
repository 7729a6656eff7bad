"""The compiled engine of :class:`~flexshape._profile_kernels.PiecewiseKernel`: numba loops (Horner, Clenshaw).

Imported on first use of the ``"compiled"`` engine only (numba's import and
its first call of a cached kernel cost about 0.6 s, more than a one-shot
command's whole work); :mod:`flexshape._profile_kernels` holds the pieces
and the numpy engine, which does the same arithmetic in the same order.
"""

from __future__ import annotations

import numpy as np

from flexshape._jit import njit
from flexshape._profile_kernels import POWER

__all__ = ["evaluate_scalar", "evaluate_many", "SHORT_PIECE"]

#: Samples of a sorted grid in one Chebyshev piece below which they are evaluated two at a time, not in passes across them.
SHORT_PIECE = 32


@njit(cache=True, inline="always")
def _piece(breaks, t):
    """Index ``j`` of the piece holding ``t``: ``breaks[j] <= t < breaks[j + 1]``; the last piece holds its end."""
    lo = 0
    hi = breaks.size - 2
    while lo < hi:
        mid = (lo + hi + 1) >> 1
        if breaks[mid] <= t:
            lo = mid
        else:
            hi = mid - 1
    return lo


@njit(cache=True, inline="always")
def _point(kind, breaks, coeffs, t):
    j = _piece(breaks, t)
    n = coeffs.shape[1]
    if kind == POWER:
        x = t - breaks[j]
        p = coeffs[0, 0, j]
        v = coeffs[1, 0, j]
        a = coeffs[2, 0, j]
        for k in range(1, n):
            p = p * x + coeffs[0, k, j]
            v = v * x + coeffs[1, k, j]
            a = a * x + coeffs[2, k, j]
        return p, v, a
    lo = breaks[j]
    hi = breaks[j + 1]
    x = (2.0 * t - (lo + hi)) / (hi - lo)
    x2 = 2.0 * x
    p1 = 0.0
    p2 = 0.0
    v1 = 0.0
    v2 = 0.0
    a1 = 0.0
    a2 = 0.0
    for k in range(n - 1, 0, -1):
        p1, p2 = x2 * p1 - p2 + coeffs[0, k, j], p1
        v1, v2 = x2 * v1 - v2 + coeffs[1, k, j], v1
        a1, a2 = x2 * a1 - a2 + coeffs[2, k, j], a1
    return x * p1 - p2 + coeffs[0, 0, j], x * v1 - v2 + coeffs[1, 0, j], x * a1 - a2 + coeffs[2, 0, j]


@njit(cache=True)
def evaluate_scalar(kind, breaks, coeffs, ends, duration, distance, t):
    """``(position, velocity, acceleration)`` at one time ``t`` (rest outside, 0 at NaN as the reference).

    At ``t = 0`` and ``t = duration`` the exact end states ``ends`` are returned.
    """
    if t > duration:
        return distance, 0.0, 0.0
    if t == 0.0:
        return ends[0, 0], ends[0, 1], ends[0, 2]
    if t == duration:
        return ends[1, 0], ends[1, 1], ends[1, 2]
    if t > 0.0:
        return _point(kind, breaks, coeffs, t)
    return 0.0, 0.0, 0.0


@njit(cache=True)
def _series_block(kind, coeffs, row, j, x, out, tmp):
    """Series ``row`` of piece ``j`` at the local variables ``x`` into ``out``; the inner loops run across samples."""
    n = coeffs.shape[1]
    m = x.size
    if kind == POWER:
        c0 = coeffs[row, 0, j]
        for i in range(m):
            out[i] = c0
        for k in range(1, n):
            c = coeffs[row, k, j]
            for i in range(m):
                out[i] = out[i] * x[i] + c
        return
    top = coeffs[row, n - 1, j]
    if n >= 3 and top != 0.0:
        # Clenshaw's first two steps from b = 0 give exactly top and 2 x top + c: the same bits in two fewer passes
        c = coeffs[row, n - 2, j]
        for i in range(m):
            tmp[i] = top
            out[i] = 2.0 * x[i] * top + c
        first = n - 3
    else:
        for i in range(m):
            out[i] = 0.0
            tmp[i] = 0.0
        first = n - 1
    for k in range(first, 0, -1):
        c = coeffs[row, k, j]
        for i in range(m):
            b0 = 2.0 * x[i] * out[i] - tmp[i] + c
            tmp[i] = out[i]
            out[i] = b0
    c = coeffs[row, 0, j]
    for i in range(m):
        out[i] = x[i] * out[i] - tmp[i] + c


@njit(cache=True, inline="always")
def _chebyshev_pair(coeffs, j, xa, xb):
    """Position, velocity and acceleration of piece ``j`` at two local variables: :func:`_point`'s Clenshaw, interleaved."""
    x2a, x2b = 2.0 * xa, 2.0 * xb
    n = coeffs.shape[1]
    tp, tv, ta = coeffs[0, n - 1, j], coeffs[1, n - 1, j], coeffs[2, n - 1, j]
    if n >= 3 and tp != 0.0 and tv != 0.0 and ta != 0.0:  # two steps in, as _series_block: the same bits
        cp, cv, ca = coeffs[0, n - 2, j], coeffs[1, n - 2, j], coeffs[2, n - 2, j]
        pa1, va1, aa1 = x2a * tp + cp, x2a * tv + cv, x2a * ta + ca
        pb1, vb1, ab1 = x2b * tp + cp, x2b * tv + cv, x2b * ta + ca
        pa2 = pb2 = tp
        va2 = vb2 = tv
        aa2 = ab2 = ta
        first = n - 3
    else:
        pa1 = pa2 = va1 = va2 = aa1 = aa2 = 0.0
        pb1 = pb2 = vb1 = vb2 = ab1 = ab2 = 0.0
        first = n - 1
    for k in range(first, 0, -1):
        cp, cv, ca = coeffs[0, k, j], coeffs[1, k, j], coeffs[2, k, j]
        pa1, pa2 = x2a * pa1 - pa2 + cp, pa1
        va1, va2 = x2a * va1 - va2 + cv, va1
        aa1, aa2 = x2a * aa1 - aa2 + ca, aa1
        pb1, pb2 = x2b * pb1 - pb2 + cp, pb1
        vb1, vb2 = x2b * vb1 - vb2 + cv, vb1
        ab1, ab2 = x2b * ab1 - ab2 + ca, ab1
    cp, cv, ca = coeffs[0, 0, j], coeffs[1, 0, j], coeffs[2, 0, j]
    return (
        xa * pa1 - pa2 + cp, xa * va1 - va2 + cv, xa * aa1 - aa2 + ca,
        xb * pb1 - pb2 + cp, xb * vb1 - vb2 + cv, xb * ab1 - ab2 + ca,
    )  # fmt: skip


@njit(cache=True)
def evaluate_many(kind, breaks, coeffs, ends, duration, distance, t, pos, vel, acc):
    """Fill ``pos, vel, acc`` (flat, like ``t``) at the times ``t``.

    Increasing times (a sampling grid) are evaluated piece by piece with the
    loops across samples (two samples at a time in a Chebyshev piece holding
    fewer than :data:`SHORT_PIECE`); others one by one.  All give the same numbers.
    """
    n = t.size
    ordered = True
    for i in range(1, n):
        if not t[i] >= t[i - 1]:
            ordered = False
            break
    if not ordered:
        for i in range(n):
            pos[i], vel[i], acc[i] = evaluate_scalar(kind, breaks, coeffs, ends, duration, distance, t[i])
        return
    x = np.empty(n)
    tmp = np.empty(n)
    i = 0
    while i < n and not t[i] >= 0.0:  # before the move (NaN only sorts first if all are NaN)
        pos[i], vel[i], acc[i] = 0.0, 0.0, 0.0
        i += 1
    last = breaks.size - 2
    while i < n and t[i] <= duration:
        j = _piece(breaks, t[i])
        stop = i + 1
        while stop < n and t[stop] <= duration and (t[stop] < breaks[j + 1] or j == last):
            stop += 1
        lo, hi = breaks[j], breaks[j + 1]
        xs = x[i:stop]
        if kind == POWER:
            for k in range(i, stop):
                x[k] = t[k] - lo
        else:
            for k in range(i, stop):
                x[k] = (2.0 * t[k] - (lo + hi)) / (hi - lo)
        if kind == POWER or stop - i >= SHORT_PIECE:
            _series_block(kind, coeffs, 0, j, xs, pos[i:stop], tmp[i:stop])
            _series_block(kind, coeffs, 1, j, xs, vel[i:stop], tmp[i:stop])
            _series_block(kind, coeffs, 2, j, xs, acc[i:stop], tmp[i:stop])
        else:  # too few samples for passes across them to pay: two at a time, the same operations
            k = i
            while k + 1 < stop:
                pos[k], vel[k], acc[k], pos[k + 1], vel[k + 1], acc[k + 1] = _chebyshev_pair(coeffs, j, x[k], x[k + 1])
                k += 2
            if k < stop:
                pos[k], vel[k], acc[k], _, _, _ = _chebyshev_pair(coeffs, j, x[k], x[k])
        if j == 0 or j == last:  # only the first and last pieces hold an end
            for k in range(i, stop):
                if t[k] == 0.0 or t[k] == duration:
                    e = 0 if t[k] == 0.0 else 1
                    pos[k], vel[k], acc[k] = ends[e, 0], ends[e, 1], ends[e, 2]
        i = stop
    while i < n:
        pos[i], vel[i], acc[i] = distance, 0.0, 0.0
        i += 1
