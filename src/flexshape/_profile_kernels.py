"""Compiled evaluation of piecewise profiles: local power series (Horner) or Chebyshev series (Clenshaw).

:class:`PiecewiseKernel` holds the pieces (re-exported by :mod:`flexshape.profile`);
the compiled loops evaluate position, velocity and acceleration at one time
or many, with the rest states outside ``[0, duration]``.  Chebyshev pieces
stand in for closed forms (sums of sines and cosines): a piece of half-width
``h`` where the fastest component has rate ``omega`` needs about
``e omega h / 2``-th order for a series error of ``(omega h / 2)^n / n!``;
with ``omega h <= 0.75`` and 12 terms that is below 2e-14 of the component.  ``tests/test_profile_kernels.py``
checks them against the exact evaluators they stand in for.
"""

from __future__ import annotations

import enum
import itertools
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from flexshape import validate as v
from flexshape._jit import njit

__all__ = [
    "SeriesKind",
    "PiecewiseKernel",
    "LazyKernel",
    "chebyshev_kernel",
    "power_kernel",
    "end_states",
    "evaluate_scalar",
    "evaluate_many",
]


class SeriesKind(enum.IntEnum):
    """How a :class:`PiecewiseKernel` piece is written."""

    POWER = 0  #: local power series in ``t - breaks[j]``, highest power first (scipy's PPoly layout)
    CHEBYSHEV = 1  #: Chebyshev series on the piece mapped to ``[-1, 1]``, lowest order first


POWER = int(SeriesKind.POWER)
CHEBYSHEV = int(SeriesKind.CHEBYSHEV)
#: Most Chebyshev terms per piece (families use 12) and most pieces of one kernel (a minute-long move at 1 kHz needs ~10^5).
_MAX_TERMS, _MAX_PIECES = 64, 200_000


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
    for i in range(m):
        out[i] = 0.0
        tmp[i] = 0.0
    for k in range(n - 1, 0, -1):
        c = coeffs[row, k, j]
        for i in range(m):
            b0 = 2.0 * x[i] * out[i] - tmp[i] + c
            tmp[i] = out[i]
            out[i] = b0
    c = coeffs[row, 0, j]
    for i in range(m):
        out[i] = x[i] * out[i] - tmp[i] + c


@njit(cache=True)
def evaluate_many(kind, breaks, coeffs, ends, duration, distance, t, pos, vel, acc):
    """Fill ``pos, vel, acc`` (flat, like ``t``) at the times ``t``.

    Increasing times (a sampling grid) are evaluated piece by piece with the
    loops across samples; others one by one.  Both give the same numbers.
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
        _series_block(kind, coeffs, 0, j, xs, pos[i:stop], tmp[i:stop])
        _series_block(kind, coeffs, 1, j, xs, vel[i:stop], tmp[i:stop])
        _series_block(kind, coeffs, 2, j, xs, acc[i:stop], tmp[i:stop])
        for k in range(i, stop):
            if t[k] == 0.0 or t[k] == duration:
                e = 0 if t[k] == 0.0 else 1
                pos[k], vel[k], acc[k] = ends[e, 0], ends[e, 1], ends[e, 2]
        i = stop
    while i < n:
        pos[i], vel[i], acc[i] = distance, 0.0, 0.0
        i += 1


@dataclass(frozen=True, eq=False)
class PiecewiseKernel:
    """Position, velocity and acceleration of a profile as series on pieces.

    Attributes
    ----------
    kind : SeriesKind
    breaks : ndarray, shape (m + 1,)
        Piece boundaries in s, from 0 to ``duration``.
    coefficients : ndarray, shape (3, n, m)
        Series coefficients of position, velocity and acceleration per piece.
    distance : float
        The rest position after the move.
    ends : ndarray, shape (2, 3)
        The exact states (position, velocity, acceleration) at ``t = 0`` and
        ``t = duration``, returned there.
    """

    kind: SeriesKind
    breaks: np.ndarray
    coefficients: np.ndarray
    distance: float
    ends: np.ndarray
    args: tuple = field(init=False, repr=False)  # the compiled routines' leading arguments

    def __post_init__(self) -> None:
        # the compiled routines' leading arguments, bound once
        args = (int(self.kind), self.breaks, self.coefficients, self.ends, float(self.breaks[-1]), float(self.distance))
        object.__setattr__(self, "args", args)

    def __repr__(self) -> str:
        return f"PiecewiseKernel({self.kind.name.lower()}, {self.breaks.size - 1} pieces, {self.coefficients.shape[1]} terms)"

    @property
    def duration(self) -> float:
        return float(self.breaks[-1])

    def scalar(self, t: float) -> tuple[float, float, float]:
        """``(position, velocity, acceleration)`` at one time."""
        return evaluate_scalar(*self.args, t)

    def many(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity and acceleration at the times ``t`` (any shape)."""
        flat = np.ascontiguousarray(t, dtype=float).reshape(-1)
        pos, vel, acc = np.empty(flat.size), np.empty(flat.size), np.empty(flat.size)
        evaluate_many(*self.args, flat, pos, vel, acc)
        shape = np.shape(t)
        return pos.reshape(shape), vel.reshape(shape), acc.reshape(shape)

    def scaled(self, sign: float) -> PiecewiseKernel:
        """The mirrored kernel (``sign = -1``)."""
        return PiecewiseKernel(self.kind, self.breaks, sign * self.coefficients, sign * self.distance, sign * self.ends)


def end_states(evaluate: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]], duration: float) -> np.ndarray:
    """``[[p, v, a] at 0, [p, v, a] at duration]``, each evaluated alone as ``Profile.final`` does."""
    return np.array([[float(np.asarray(x).reshape(-1)[0]) for x in evaluate(np.array([t]))] for t in (0.0, duration)])


@lru_cache(maxsize=8)
def _chebyshev_transform(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Chebyshev nodes of the first kind on ``[-1, 1]`` and the matrix from values there to coefficients."""
    theta = np.pi * (np.arange(n) + 0.5) / n
    m = (2.0 / n) * np.cos(np.outer(np.arange(n), theta))
    m[0] *= 0.5
    return np.cos(theta), m


def chebyshev_kernel(
    evaluate: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]],
    smooth_breaks: np.ndarray,
    rate: float,
    distance: float,
    terms: int = 12,
) -> PiecewiseKernel:
    """Chebyshev pieces of a profile that is smooth between ``smooth_breaks``.

    Parameters
    ----------
    evaluate : callable
        The exact evaluator ``t -> (position, velocity, acceleration)`` inside the move.
    smooth_breaks : ndarray
        Times in s between which the profile is analytic (``[0, ..., duration]``).
    rate : float
        The fastest angular rate of its components in rad/s: each smooth
        interval is cut into pieces of half-width at most ``0.75 / rate``.
    distance : float
        The rest position after the move.
    terms : int
        Chebyshev terms per piece.
    """
    if not callable(evaluate):
        raise v.InputTypeError(f"evaluate must be a function t -> (position, velocity, acceleration), got {type(evaluate).__name__}")
    sb = v.as_float_array("smooth_breaks", smooth_breaks)
    if sb.size < 2 or not np.all(np.isfinite(sb)) or np.any(np.diff(sb) < 0):
        raise v.InputError(f"smooth_breaks must be at least 2 finite, non-decreasing times, got {sb.size} values")
    rate = v.positive("rate", rate)
    distance = v.finite("distance", distance)
    terms = v.bounded_int("terms", terms, _MAX_TERMS, "each piece is a dense Chebyshev fit")
    v.bounded_count(
        "Chebyshev pieces (rate times duration)", rate * float(sb[-1] - sb[0]) / 1.5 + sb.size, _MAX_PIECES, "the kernel is held in memory"
    )
    edges = [sb[:1]]
    for lo, hi in itertools.pairwise(sb):
        if hi > lo:
            count = max(1, int(np.ceil(rate * (hi - lo) / 1.5)))
            edges.append(np.linspace(lo, hi, count + 1)[1:])
    breaks = np.concatenate(edges)
    nodes, transform = _chebyshev_transform(terms)
    mid, half = 0.5 * (breaks[1:] + breaks[:-1]), 0.5 * (breaks[1:] - breaks[:-1])
    times = mid[None, :] + half[None, :] * nodes[:, None]  # (terms, pieces)
    values = np.stack([np.asarray(x, dtype=float).reshape(times.shape) for x in evaluate(times.ravel())])
    coeffs = np.einsum("kn,cnm->ckm", transform, values)
    ends = end_states(evaluate, float(breaks[-1]))
    return PiecewiseKernel(SeriesKind.CHEBYSHEV, breaks, np.ascontiguousarray(coeffs), float(distance), np.ascontiguousarray(ends))


def power_kernel(breaks: np.ndarray, series: tuple[np.ndarray, ...], distance: float, ends: np.ndarray) -> PiecewiseKernel:
    """The PPoly coefficients of position, velocity and acceleration as one power-series kernel.

    ``ends`` holds the exact states at the first and last break.
    """
    order = max(c.shape[0] for c in series)
    coeffs = np.zeros((3, order, breaks.size - 1))
    for row, c in zip(coeffs, series, strict=True):
        row[order - c.shape[0] :] = c
    return PiecewiseKernel(SeriesKind.POWER, breaks, coeffs, distance, ends)


class LazyKernel:
    """Builds a :class:`PiecewiseKernel` on first use and keeps it (a profile's private cache)."""

    __slots__ = ("_factory", "_value")

    def __init__(self, factory: Callable[[], PiecewiseKernel]) -> None:
        self._factory: Callable[[], PiecewiseKernel] | None = factory
        self._value: PiecewiseKernel | None = None

    def __call__(self) -> PiecewiseKernel:
        if self._value is None:
            assert self._factory is not None
            self._value, self._factory = self._factory(), None
        return self._value

    def available(self) -> bool:
        """False when the profile needs more pieces than a kernel may hold: it is then evaluated exactly."""
        if self._value is None and self._factory is not None:
            try:
                self()
            except v.InputError:  # above the piece bound: no kernel, the exact evaluator serves
                self._factory = None
        return self._value is not None

    def args(self) -> tuple:
        """The kernel's bound arguments for the compiled evaluators."""
        value = self._value
        return (self() if value is None else value).args
