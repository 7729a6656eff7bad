"""One move of a linear plant in a few compiled calls: the zero-order-hold recurrence over its nonzero entries.

:mod:`flexshape.plants.lti` and :mod:`flexshape.plants.settling` are the
reference: a move is stepped to its first sample at rest, the free response
bounds the hold (:class:`~flexshape.plants.settling.FreeResponse`), the record
is stepped on and scored by :func:`~flexshape.plants.metrics.residual`.  Here
the same stages run compiled (:mod:`flexshape.plants._zoh_kernels`) on a
:class:`Stepper` built once per plant:

* the state matrix ``Ad`` is kept as its nonzero entries row by row, in
  column order.  Leaving an exact zero term out of a sum
  ``a_0 x_0 + a_1 x_1 + ...`` changes no partial sum, so the recurrence gives
  the dense one's samples bit for bit; a modal plant's ``Ad`` is block sparse
  (a mode couples only to itself and the carriage), so a step costs ``O(n)``;
* the settling bound's bisection runs compiled (its sums in sequence: the
  hold may differ from the numpy one in the last bits);
* for the metric alone the record is stepped only as long as it can change
  the metric: once the free-response bound (the one that sets the hold) is
  below both the threshold and the peak so far, no later sample is scored
  differently, and the final state is reached in ``log2`` jumps by the
  powers ``Ad^(2^j)`` (and their input sums), kept per plant.

A long record is stepped in chunks of bounded work, so Ctrl-C stops it
between two of them.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from flexshape import validate as v
from flexshape.plants import _zoh_kernels as kern
from flexshape.plants import lti, settling
from flexshape.plants.base import MoveMetrics, Response
from flexshape.profile import Profile

__all__ = ["Record", "Stepper", "evaluate", "reference_metrics", "reference_responses", "responses"]

_CHUNK_TERMS = 20_000_000  # multiply-adds of one compiled call (tens of ms): Ctrl-C is seen between two


def _nonzero_rows(Ad: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The nonzero entries of a matrix by rows, in column order, padded with zero entries to the widest row."""
    nonzero = Ad != 0.0
    width = max(1, int(nonzero.sum(axis=1).max())) if Ad.size else 1
    cols = np.zeros((Ad.shape[0], width), dtype=np.int64)
    vals = np.zeros((Ad.shape[0], width))
    for i in range(Ad.shape[0]):
        nz = np.nonzero(nonzero[i])[0]
        cols[i, : nz.size], vals[i, : nz.size] = nz, Ad[i, nz]
    return cols, vals


@dataclass(frozen=True, eq=False)
class Record:
    """A simulated move: signed output ``y``, states (``(steps, n + 1)``, the last column ``y``; or None), last state, rest input."""

    y: np.ndarray
    states: np.ndarray | None
    x_end: np.ndarray
    u_rest: np.ndarray


@dataclass(frozen=True, eq=False)
class Stepper:
    """A discretized plant and its settling rule, laid out for the compiled kernels (built once per plant).

    Examples
    --------
    >>> from flexshape.families import bang_bang
    >>> from flexshape.plants.modal import ModalPlant
    >>> plant = ModalPlant.from_hz([40.0], 0.05, distance=100.0, length_unit="mm")
    >>> stepper = Stepper.of(plant._discrete, plant._rule)
    >>> m = stepper.metrics(bang_bang(100.0, 5000.0), None, "modal", lambda x, p: 0.0)
    >>> m.settled, round(m.actuation_time, 4)
    (True, 0.2828)
    """

    dt: float
    acol: np.ndarray
    aval: np.ndarray
    bcol: np.ndarray
    bval: np.ndarray
    bd: np.ndarray
    c: np.ndarray
    d: np.ndarray
    gains: np.ndarray
    forced: np.ndarray
    decay: np.ndarray
    tiny: np.ndarray
    rule: settling.SettleRule
    chunk: int

    @classmethod
    def of(cls, system: lti.DiscreteSystem, rule: settling.SettleRule) -> Stepper:
        """The stepper of ``system`` scored by ``rule``."""
        acol, aval = _nonzero_rows(system.Ad)
        bcol, bval = _nonzero_rows(system.Bd)
        free = rule.free
        decay = np.ascontiguousarray(-free.rates.real, dtype=float)
        scale = max(1.0, float(np.max(np.abs(free.rates)))) if free.rates.size else 1.0
        n = system.Ad.shape[0]
        return cls(
            float(system.dt),
            acol,
            aval,
            bcol,
            bval,
            np.ascontiguousarray(system.Bd, dtype=float),
            np.ascontiguousarray(system.C[0], dtype=float),
            np.ascontiguousarray(system.D[0], dtype=float),
            np.ascontiguousarray(free.gains, dtype=complex),
            np.ascontiguousarray(free.forced, dtype=complex),
            decay,
            decay <= settling._RIGID * scale,
            rule,
            max(1024, _CHUNK_TERMS // (n * (acol.shape[1] + bcol.shape[1] + 3) + 1)),
        )

    @property
    def n(self) -> int:
        """Number of states."""
        return self.acol.shape[0]

    def _run(
        self, p: np.ndarray, vel: np.ndarray, k0: int, k1: int, last: int, x: np.ndarray, u: np.ndarray, y: np.ndarray, X: np.ndarray | None
    ) -> None:
        """Samples ``k0 .. k1 - 1`` of the record ending at ``last``, in chunks of bounded work."""
        keep = X is not None
        states = X if keep else np.empty((0, self.n + 1))
        for a in range(k0, k1, self.chunk):
            kern.steps(
                self.acol,
                self.aval,
                self.bcol,
                self.bval,
                self.c,
                self.d,
                p,
                vel,
                self.dt,
                a,
                min(k1, a + self.chunk),
                last,
                x,
                u,
                y,
                states,
                keep,
            )

    def _start(self, profile: Profile, hold_s: float | None, what: str, keep: bool) -> tuple[Any, ...]:
        """The move stepped to its first sample ``K`` at rest (or to the record's end if sooner), and the record length."""
        dt, n = self.dt, self.n
        duration = float(profile.duration)
        moving = lti.step_count(duration, dt, what)  # K, the first sample at rest
        total = None if hold_s is None else lti.step_count(duration + v.nonnegative("hold_s", hold_s), dt, what)
        first = moving + 1 if total is None else min(total, moving + 1)
        samples = profile.at(np.arange(first + 1) * dt)
        p, vel = np.asarray(samples.position, dtype=float), np.asarray(samples.velocity, dtype=float)
        x, u, y0 = np.zeros(n), np.zeros(3), np.empty(first)
        X0 = np.empty((first, n + 1)) if keep else None
        self._run(p, vel, 0, first, first, x, u, y0, X0)
        g, rule = np.empty(self.decay.size), self.rule
        quiet, base = math.inf, math.inf
        if first == moving + 1:  # the settling rule (SettleRule) at the first sample at rest
            ref = float(profile.distance) if rule.relative else 0.0
            args = (self.gains, self.forced, self.decay, self.tiny, x, u, float(y0[-1]), ref, rule.threshold, rule.free.longest_s, g)
            quiet, offset, still = kern.settle(*args)
            base = abs(offset) + still
        if total is None:
            ok = rule.free.trusted and not math.isinf(quiet)
            hold = (moving * dt - profile.duration) + quiet + rule.quiet_s + rule.dt if ok else rule.never_s
            total = max(lti.step_count(duration + hold, dt, what), first)
        return moving, total, p, vel, x, u, y0, X0, g, base

    def record(self, profile: Profile, hold_s: float | None, what: str) -> Record:
        """Every state and the signed output of the move, as long as the settling rule says (``hold_s`` None) or ``hold_s`` after it."""
        moving, total, p, vel, x, u, y0, X0, _, _ = self._start(profile, hold_s, what, True)
        assert X0 is not None
        first = y0.size
        if total == first:
            return Record(y0, X0, x, u)
        y, X = np.empty(total), np.empty((total, self.n + 1))
        y[:first], X[:first] = y0, X0
        self._run(p, vel, moving, total, total, x, u, y, X)
        return Record(y, X, x, u)

    def metrics(
        self, profile: Profile, hold_s: float | None, what: str, final_error: Callable[[np.ndarray, Profile], float]
    ) -> MoveMetrics:
        """The move's :class:`~flexshape.plants.base.MoveMetrics` (``final_error(x_end, profile)`` its final error)."""
        moving, total, p, vel, x, u, y0, _, g, base = self._start(profile, hold_s, what, False)
        end, dt, rule = float(profile.duration), self.dt, self.rule
        first = y0.size
        if total == first:
            return self._score(y0, first, total, end, float(final_error(x, profile)))
        y = np.empty(total)
        y[:first] = y0
        cut = -1
        if rule.free.trusted:
            stats = np.empty(2)
            kern.tail_stats(y0, moving, dt, end, rule.threshold, stats)
            for a in range(moving, total, self.chunk):
                args = (self.acol, self.aval, self.bcol, self.bval, self.c, self.d, dt, a, min(total, a + self.chunk), total, x, u, y)
                cut = kern.steps_until_quiet(*args, g, self.decay, self.tiny, base, moving * dt, rule.threshold, stats)
                if cut >= 0:
                    break
        else:
            self._run(p, vel, moving, total, total, x, u, y, None)
        if cut >= 0:  # the state at the record's end, in jumps of 2^j samples
            powers, sums = self.powers
            kern.jump(powers, sums, total - 1 - cut, x, u)
        return self._score(y, total if cut < 0 else cut + 1, total, end, float(final_error(x, profile)))

    @cached_property
    def powers(self) -> tuple[np.ndarray, np.ndarray]:
        """``Ad^(2^j)`` and ``sum_{i < 2^j} Ad^i Bd`` for every ``2^j`` up to :data:`~flexshape.plants.lti.MAX_SAMPLES`."""
        n = self.n
        Ad = np.zeros((n, n))
        for i in range(n):
            np.add.at(Ad[i], self.acol[i], self.aval[i])
        levels = max(1, int(lti.MAX_SAMPLES).bit_length())
        powers, sums = np.empty((levels, n, n)), np.empty((levels, n, 3))
        powers[0], sums[0] = Ad, self.bd
        for j in range(1, levels):
            powers[j] = powers[j - 1] @ powers[j - 1]
            sums[j] = powers[j - 1] @ sums[j - 1] + sums[j - 1]
        return powers, sums

    def _score(self, y: np.ndarray, stepped: int, size: int, end: float, final_error: float) -> MoveMetrics:
        """The plant's metric of ``|y|`` on ``t_k = k dt``, as :meth:`ResidualMetric.score` (``y[:stepped]`` read)."""
        rule = self.rule
        peak, settle, settled, ok = kern.residual(y, stepped, size, self.dt, end, rule.threshold, rule.quiet_s)
        if not ok:
            raise v.InputError(f"the record ends at t = {(size - 1) * self.dt:g} s, before the profile end {end:g} s")
        return MoveMetrics(end, float(settle), end + float(settle), float(peak), final_error, False, bool(settled))


def responses(plant: Any, profiles: Iterable[Profile], hold_s: float | None) -> list[Response]:
    """The :class:`~flexshape.plants.base.Response` of each move on a plant with a ``_stepper`` (a modal plant)."""
    stepper, out = plant._stepper, []
    for prof in profiles:
        rec = stepper.record(prof, hold_s, plant.name)
        t, err = np.arange(rec.y.size) * stepper.dt, plant._final_error(rec.x_end, prof)
        out.append(Response(t, np.abs(rec.y), rec.states, float(prof.duration), plant.state_names, False, err, {}, plant._output_name))
    return out


def evaluate(plant: Any, profiles: Iterable[Profile], hold_s: float | None) -> list[MoveMetrics]:
    """The :class:`~flexshape.plants.base.MoveMetrics` of each move on a plant with a ``_stepper`` (a modal plant)."""
    stepper = plant._stepper
    return [stepper.metrics(prof, hold_s, plant.name, plant._final_error) for prof in profiles]


def reference_metrics(plant: Any, profiles: Sequence[Profile], hold_s: float | None = None) -> list[MoveMetrics]:
    """:func:`evaluate` by :func:`flexshape.plants.settling.score_moves` and :meth:`ResidualMetric.score` (the reference)."""
    metric = plant.metric
    profiles = list(profiles)
    runs = settling.score_moves(plant._discrete, profiles, plant._rule, plant.hold_s if hold_s is None else hold_s, plant.name)
    out = []
    for prof, (t, _u, x_end, y) in zip(profiles, runs, strict=True):
        response = Response(t, np.abs(y), np.empty((t.size, 0)), float(prof.duration), final_error=plant._final_error(x_end, prof))
        out.append(metric.score(response))
    return out


def reference_responses(plant: Any, profiles: Sequence[Profile], hold_s: float | None = None) -> list[Response]:
    """:func:`responses` by :func:`flexshape.plants.settling.record_holds` and :func:`flexshape.plants.lti.simulate_batch` (the reference)."""
    profiles = list(profiles)
    holds = settling.record_holds(plant._discrete, profiles, plant._rule, plant.hold_s if hold_s is None else hold_s)
    runs = lti.simulate_batch(plant._discrete, profiles, holds, plant.name)
    out = []
    for prof, (t, _u, x, y) in zip(profiles, runs, strict=True):
        states = np.column_stack([x, y])
        err = plant._final_error(x[-1], prof)
        out.append(Response(t, np.abs(y), states, float(prof.duration), plant.state_names, False, err, {}, plant._output_name))
    return out
