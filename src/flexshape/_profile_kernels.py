"""Piecewise evaluation of profiles: local power series (Horner) or Chebyshev series (Clenshaw).

:class:`PiecewiseKernel` holds the pieces (re-exported by :mod:`flexshape.profile`)
and evaluates position, velocity and acceleration at one time or many, with
the rest states outside ``[0, duration]``, on one of two engines
(:data:`PROFILE_ENGINES`): ``"compiled"``, the numba loops of
:mod:`flexshape._profile_jit` (imported on first use), and ``"numpy"``, the
same arithmetic in the same order across samples, for a one-shot command that
would spend more on numba's start-up (~0.6 s) than on its work.  Chebyshev pieces
stand in for closed forms (sums of sines and cosines): a piece of half-width
``h`` where the fastest component has rate ``omega`` needs about
``e omega h / 2``-th order for a series error of ``(omega h / 2)^n / n!``;
with ``omega h <= 0.75`` and 12 terms that is below 2e-14 of the component.  ``tests/test_profile_kernels.py``
checks them against the exact evaluators they stand in for, and the two engines against each other.
"""

from __future__ import annotations

import enum
import itertools
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cache, lru_cache, partial
from typing import TYPE_CHECKING, Literal, NamedTuple

import numpy as np

from flexshape import validate as v

if TYPE_CHECKING:
    from scipy.interpolate import PPoly

__all__ = [
    "SeriesKind",
    "ProfileEngine",
    "PROFILE_ENGINES",
    "PiecewiseKernel",
    "LazyKernel",
    "PieceEvaluator",
    "GridEvaluator",
    "chebyshev_kernel",
    "power_kernel",
    "end_states",
    "EngineRoutines",
    "check_engine",
    "engine_routines",
    "evaluate_scalar_numpy",
    "evaluate_many_numpy",
    "piecewise_peak_abs",
]

#: How a profile's pieces are evaluated: numba's compiled loops or numpy's array operations.
ProfileEngine = Literal["compiled", "numpy"]


class SeriesKind(enum.IntEnum):
    """How a :class:`PiecewiseKernel` piece is written."""

    POWER = 0  #: local power series in ``t - breaks[j]``, highest power first (scipy's PPoly layout)
    CHEBYSHEV = 1  #: Chebyshev series on the piece mapped to ``[-1, 1]``, lowest order first


POWER = int(SeriesKind.POWER)
CHEBYSHEV = int(SeriesKind.CHEBYSHEV)
#: Most Chebyshev terms per piece (families use 12) and most pieces of one kernel (a minute-long move at 1 kHz needs ~10^5).
_MAX_TERMS, _MAX_PIECES = 64, 200_000


#: ``(mid, half, x) -> (position, velocity, acceleration)`` at the nodes of equal pieces (see :func:`chebyshev_kernel`).
PieceEvaluator = Callable[[np.ndarray, float, np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]

#: ``(rate, count) -> (position, velocity, acceleration)`` at ``k / rate``, ``k < count``: fresh writable arrays, the
#: closed form's (continued past the end; :attr:`flexshape.profile.Profile.grid`).
GridEvaluator = Callable[[float, int], tuple[np.ndarray, np.ndarray, np.ndarray]]

#: Samples the numpy engine evaluates at once (bounds its temporaries to about 2 MB).
_CHUNK = 1 << 13


def _series_numpy(kind: int, coeffs: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Position, velocity and acceleration series (``coeffs`` of shape ``(3, n, N)``, one piece per sample) at ``x``."""
    n = coeffs.shape[1]
    if kind == POWER:
        out = coeffs[:, 0]
        for k in range(1, n):
            out = out * x + coeffs[:, k]
        return out
    b1, b2 = np.zeros_like(coeffs[:, 0]), np.zeros_like(coeffs[:, 0])
    x2 = 2.0 * x
    for k in range(n - 1, 0, -1):
        b1, b2 = x2 * b1 - b2 + coeffs[:, k], b1
    return x * b1 - b2 + coeffs[:, 0]


def evaluate_many_numpy(kind, breaks, coeffs, ends, duration, distance, t, pos, vel, acc) -> None:
    """Fill ``pos, vel, acc`` (flat, like ``t``) at the times ``t``: the compiled ``evaluate_many`` in numpy.

    The same pieces, the same operations in the same order, so the same
    numbers (``tests/test_profile_engines.py`` compares them).
    """
    pos[:] = np.where(t > duration, distance, 0.0)
    vel[:] = 0.0
    acc[:] = 0.0
    inside = np.flatnonzero((t > 0.0) & (t < duration))
    last = breaks.size - 2
    for start in range(0, inside.size, _CHUNK):
        idx = inside[start : start + _CHUNK]
        ti = t[idx]
        j = np.minimum(np.searchsorted(breaks, ti, side="right") - 1, last)
        lo = breaks[j]
        x = ti - lo if kind == POWER else (2.0 * ti - (lo + breaks[j + 1])) / (breaks[j + 1] - lo)
        pos[idx], vel[idx], acc[idx] = _series_numpy(kind, coeffs[:, :, j], x)
    for e, at in enumerate((t == 0.0, t == duration)):
        pos[at], vel[at], acc[at] = ends[e]


def evaluate_scalar_numpy(kind, breaks, coeffs, ends, duration, distance, t) -> tuple[float, float, float]:
    """``(position, velocity, acceleration)`` at one time: the compiled ``evaluate_scalar`` in numpy."""
    out = np.empty((3, 1))
    evaluate_many_numpy(kind, breaks, coeffs, ends, duration, distance, np.array([float(t)]), out[0], out[1], out[2])
    return float(out[0, 0]), float(out[1, 0]), float(out[2, 0])


class EngineRoutines(NamedTuple):
    """An engine's ``scalar(*kernel.args, t)`` and ``many(*kernel.args, t, pos, vel, acc)``."""

    scalar: Callable[..., tuple[float, float, float]]
    many: Callable[..., None]


@cache
def _compiled_routines() -> EngineRoutines:
    from flexshape import _profile_jit  # numba: its import and first call cost ~0.6 s, paid by the compiled engine only

    return EngineRoutines(_profile_jit.evaluate_scalar, _profile_jit.evaluate_many)


_ENGINES: dict[str, Callable[[], EngineRoutines]] = {
    "compiled": _compiled_routines,
    "numpy": lambda: EngineRoutines(evaluate_scalar_numpy, evaluate_many_numpy),
}
#: The names of the profile evaluation engines, the default first.
PROFILE_ENGINES: tuple[str, ...] = tuple(_ENGINES)


def check_engine(engine: str) -> str:
    """``engine`` when it names a profile engine (:data:`PROFILE_ENGINES`), else an :class:`~flexshape.validate.InputError`.

    >>> check_engine("numpy")
    'numpy'
    """
    if not isinstance(engine, str) or engine not in _ENGINES:
        raise v.InputError(f"engine must be one of {', '.join(map(repr, PROFILE_ENGINES))}, got {engine!r}")
    return engine


def engine_routines(engine: str) -> EngineRoutines:
    """The evaluation routines of ``engine`` (one of :data:`PROFILE_ENGINES`).

    Examples
    --------
    >>> engine_routines("numpy").scalar.__name__
    'evaluate_scalar_numpy'
    """
    return _ENGINES[check_engine(engine)]()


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

    def scalar(self, t: float, engine: str = "compiled") -> tuple[float, float, float]:
        """``(position, velocity, acceleration)`` at one time, on ``engine`` (:data:`PROFILE_ENGINES`)."""
        return engine_routines(engine).scalar(*self.args, t)

    def many(self, t: np.ndarray, engine: str = "compiled") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity and acceleration at the times ``t`` (any shape), on ``engine``."""
        flat = np.ascontiguousarray(t, dtype=float).reshape(-1)
        pos, vel, acc = np.empty(flat.size), np.empty(flat.size), np.empty(flat.size)
        engine_routines(engine).many(*self.args, flat, pos, vel, acc)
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
    evaluate_pieces: PieceEvaluator | None = None,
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
    evaluate_pieces : callable, optional
        ``(mid, half, x) -> (position, velocity, acceleration)``, each of shape
        ``(len(x), len(mid))``, at the times ``mid[j] + half * x[k]``: the
        Chebyshev nodes ``x`` on the equal pieces of one smooth interval, of
        centres ``mid`` and half-width ``half``.  A faster evaluator there
        (the shaped families add the node angles to the centre angles instead
        of taking 20 sines and cosines at every node); by default ``evaluate``
        at each piece's own nodes.  The end states always come from ``evaluate``.
    """
    if not callable(evaluate):
        raise v.InputTypeError(f"evaluate must be a function t -> (position, velocity, acceleration), got {type(evaluate).__name__}")
    if evaluate_pieces is not None and not callable(evaluate_pieces):
        raise v.InputTypeError(
            f"evaluate_pieces must be a function (mid, half, x) -> (position, velocity, acceleration), got {type(evaluate_pieces).__name__}"
        )
    sb = v.as_float_array("smooth_breaks", smooth_breaks)
    if sb.size < 2 or not np.all(np.isfinite(sb)) or np.any(np.diff(sb) < 0):
        raise v.InputError(f"smooth_breaks must be at least 2 finite, non-decreasing times, got {sb.size} values")
    rate = v.positive("rate", rate)
    distance = v.finite("distance", distance)
    terms = v.bounded_int("terms", terms, _MAX_TERMS, "each piece is a dense Chebyshev fit")
    v.bounded_count(
        "Chebyshev pieces (rate times duration)", rate * float(sb[-1] - sb[0]) / 1.5 + sb.size, _MAX_PIECES, "the kernel is held in memory"
    )
    edges, counts = [sb[:1]], []
    for lo, hi in itertools.pairwise(sb):
        if hi > lo:
            counts.append(max(1, int(np.ceil(rate * (hi - lo) / 1.5))))
            edges.append(np.linspace(lo, hi, counts[-1] + 1)[1:])
    breaks = np.concatenate(edges)
    nodes, transform = _chebyshev_transform(terms)
    mid, half = 0.5 * (breaks[1:] + breaks[:-1]), 0.5 * (breaks[1:] - breaks[:-1])
    if evaluate_pieces is None:
        times = mid[None, :] + half[None, :] * nodes[:, None]  # (terms, pieces)
        values = np.stack([np.asarray(x, dtype=float).reshape(times.shape) for x in evaluate(times.ravel())])
    else:  # interval by interval, its pieces sharing one half-width
        values, first = np.empty((3, terms, mid.size)), 0
        for (lo, hi), count in zip(((a, b) for a, b in itertools.pairwise(sb) if b > a), counts, strict=True):
            part = slice(first, first + count)
            got = np.asarray(evaluate_pieces(mid[part], 0.5 * (hi - lo) / count, nodes), dtype=float)
            if got.shape != (3, terms, count):
                raise v.InputError(
                    f"evaluate_pieces must give 3 arrays of shape ({terms}, {count}) here, got an array of shape {got.shape}"
                )
            values[:, :, part] = got
            first += count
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

    __slots__ = ("_factory", "_points", "_value")

    def __init__(self, factory: Callable[[], PiecewiseKernel]) -> None:
        self._factory: Callable[[], PiecewiseKernel] | None = factory
        self._value: PiecewiseKernel | None = None
        self._points: dict[str, Callable[[float], tuple[float, float, float]]] = {}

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

    def point(self, engine: str) -> Callable[[float], tuple[float, float, float]]:
        """``t -> (position, velocity, acceleration)`` on ``engine``, bound to the kernel once and kept.

        A scalar ``Profile.at`` then costs one call of the engine's routine and
        no lookups (binding the kernel's arrays per call was half its time).
        """
        routine = self._points.get(engine)
        if routine is None:
            routine = self._points[engine] = partial(engine_routines(engine).scalar, *self.args())
        return routine


def piecewise_peak_abs(poly: PPoly, breaks: np.ndarray) -> float:
    """Max of ``|poly|`` over the breaks: at break limits or interior stationary points."""
    candidates = [breaks]
    if poly.c.shape[0] > 1:
        roots = poly.derivative().roots(discontinuity=False, extrapolate=False)
        candidates.append(roots[np.isfinite(roots)])
    t = np.concatenate(candidates)
    eps = 1e-12 * max(1.0, breaks[-1])
    samples = np.concatenate([t, np.clip(t - eps, breaks[0], breaks[-1]), np.clip(t + eps, breaks[0], breaks[-1])])
    return float(np.nanmax(np.abs(poly(samples))))
