"""Motion profiles: the :class:`Profile` object, its sampling, and bang-bang.

A profile is a rest-to-rest move of one axis (here: one motor) over
``[0, duration]``.  It is defined analytically, so :meth:`Profile.at` is exact
at any time, and :meth:`Profile.sample` turns it into the arrays a controller
consumes at its rate.  Before ``t = 0`` the axis rests at 0; after
``duration`` it rests at ``distance``.

Profiles whose acceleration is a piecewise polynomial (bang-bang, trapezoid,
impulse-shaped commands, S-curves, LP time-optimal profiles) are built with
:func:`from_piecewise_acceleration`; their velocity and position are exact
antiderivatives.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, NamedTuple

import numpy as np
from scipy.interpolate import PPoly

from flexshape import validate as v

__all__ = [
    "ProfilePoint",
    "Profile",
    "SampledProfile",
    "from_piecewise_acceleration",
    "from_table",
]


class ProfilePoint(NamedTuple):
    """Position (rad), velocity (rad/s) and acceleration (rad/s^2) at some times."""

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


Evaluator = Callable[[np.ndarray], ProfilePoint]


@dataclass(frozen=True, eq=False)
class Profile:
    """An exact rest-to-rest motion profile.

    Attributes
    ----------
    kind : str
        Family name, e.g. ``"ramped-sinusoid"`` or ``"bang-bang"``.
    duration : float
        Actuation time in s: the acceleration is zero outside ``[0, duration]``.
    distance : float
        Signed travel in rad.
    peak_acceleration : float
        ``max |a(t)|`` over the profile, rad/s^2.
    peak_velocity : float
        ``max |v(t)|`` over the profile, rad/s.
    info : mapping
        Family-specific results (e.g. ``gamma``, ``coefficients``).
    """

    kind: str
    duration: float
    distance: float
    peak_acceleration: float
    peak_velocity: float
    evaluate: Evaluator = field(repr=False)
    info: Mapping[str, Any] = field(default_factory=dict, repr=False)

    def at(self, t: np.ndarray | float) -> ProfilePoint:
        """Evaluate the profile at times ``t`` (s); rest outside ``[0, duration]``."""
        t = np.asarray(t, dtype=float)
        inside = (t >= 0.0) & (t <= self.duration)
        p = np.where(t > self.duration, self.distance, 0.0)
        vel, acc = np.zeros_like(p), np.zeros_like(p)
        if np.any(inside):  # evaluate only where the profile moves
            pi, vi, ai = self.evaluate(t[inside])
            p[inside], vel[inside], acc[inside] = pi, vi, ai
        return ProfilePoint(p, vel, acc)

    def sample(self, rate_hz: float = 2000.0, hold_s: float = 0.0) -> "SampledProfile":
        """Sample at ``rate_hz`` from 0 until at least ``duration + hold_s``.

        The samples lie on the controller grid ``k / rate_hz``; the last one is
        at or after the end of the move, so it carries the final rest state.
        """
        rate = v.positive("rate_hz", rate_hz)
        hold = v.nonnegative("hold_s", hold_s)
        n = int(np.ceil((self.duration + hold) * rate - 1e-9))
        t = np.arange(n + 1) / rate
        p, vel, acc = self.at(t)
        return SampledProfile(t, p, vel, acc, self)

    @property
    def final(self) -> ProfilePoint:
        """The exact state at ``t = duration``."""
        return ProfilePoint(*(np.asarray(x, dtype=float)[0] for x in self.evaluate(np.array([self.duration]))))

    def scaled(self, sign: float) -> "Profile":
        """The mirrored (``sign = -1``) or unchanged (``+1``) profile."""
        if sign == 1:
            return self
        ev = self.evaluate
        return Profile(
            self.kind,
            self.duration,
            sign * self.distance,
            self.peak_acceleration,
            self.peak_velocity,
            lambda t: ProfilePoint(*(sign * np.asarray(x) for x in ev(t))),
            self.info,
        )


@dataclass(frozen=True, eq=False)
class SampledProfile:
    """A profile on a uniform time grid, as sent to a controller.

    ``at(t)`` evaluates the underlying exact profile, not an interpolation.
    """

    t: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    profile: Profile = field(repr=False)

    def at(self, t: np.ndarray | float) -> ProfilePoint:
        return self.profile.at(t)

    @property
    def rate_hz(self) -> float:
        return 1.0 / (self.t[1] - self.t[0]) if self.t.size > 1 else float("inf")

    def columns(self) -> np.ndarray:
        """An ``(N, 4)`` array of ``t, position, velocity, acceleration``."""
        return np.column_stack([self.t, self.position, self.velocity, self.acceleration])


def from_piecewise_acceleration(
    kind: str,
    breaks: np.ndarray,
    coefficients: np.ndarray,
    info: Mapping[str, Any] | None = None,
) -> Profile:
    """Build a profile whose acceleration is a piecewise polynomial.

    Parameters
    ----------
    kind : str
        Family name.
    breaks : array, shape (m + 1,)
        Increasing break times in s, starting at 0.
    coefficients : array, shape (k, m)
        Local polynomial coefficients of the acceleration, highest power first,
        in the layout of :class:`scipy.interpolate.PPoly`.
    info : mapping, optional
        Family-specific results to carry.

    Notes
    -----
    Velocity and position are the exact antiderivatives with zero initial
    value; the caller is responsible for a zero final velocity.
    """
    breaks = np.asarray(breaks, dtype=float)
    coefficients = np.atleast_2d(np.asarray(coefficients, dtype=float))
    if breaks[0] != 0.0:
        raise v.InputError(f"breaks must start at 0, got {breaks[0]:g}")
    acc = PPoly(coefficients, breaks, extrapolate=False)
    vel = acc.antiderivative()
    pos = vel.antiderivative()
    duration = float(breaks[-1])

    def evaluate(t: np.ndarray) -> ProfilePoint:
        t = np.asarray(t, dtype=float)
        return ProfilePoint(np.nan_to_num(pos(t)), np.nan_to_num(vel(t)), np.nan_to_num(acc(t)))

    peak_a = _peak_abs(acc, breaks)
    peak_v = _peak_abs(vel, breaks)
    distance = float(pos(duration))
    return Profile(kind, duration, distance, peak_a, peak_v, evaluate, dict(info or {}))


def _peak_abs(poly: PPoly, breaks: np.ndarray) -> float:
    """Max of ``|poly|`` over the breaks: at break limits or interior stationary points."""
    candidates = [breaks]
    if poly.c.shape[0] > 1:
        roots = poly.derivative().roots(discontinuity=False, extrapolate=False)
        candidates.append(roots[np.isfinite(roots)])
    t = np.concatenate(candidates)
    eps = 1e-12 * max(1.0, breaks[-1])
    samples = np.concatenate([t, np.clip(t - eps, breaks[0], breaks[-1]), np.clip(t + eps, breaks[0], breaks[-1])])
    return float(np.nanmax(np.abs(poly(samples))))


def from_table(t: np.ndarray, position: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray, kind: str = "table") -> Profile:
    """Wrap measured or externally generated samples as a profile.

    Values between samples are linearly interpolated.  The table must start at
    t = 0 at rest at position 0 and have strictly increasing times.
    """
    t = np.asarray(t, dtype=float)
    cols = [np.asarray(c, dtype=float) for c in (position, velocity, acceleration)]
    if t.ndim != 1 or t.size < 2:
        raise v.InputError("a profile table needs at least two rows")
    if not np.all(np.isfinite(t)) or any(not np.all(np.isfinite(c)) for c in cols):
        raise v.InputError("the profile table contains NaN or inf")
    if np.any(np.diff(t) <= 0):
        k = int(np.argmax(np.diff(t) <= 0))
        raise v.InputError(f"time must be strictly increasing, but t[{k + 1}] = {t[k + 1]:g} <= t[{k}] = {t[k]:g}")
    t0 = t - t[0]

    def evaluate(tt: np.ndarray) -> ProfilePoint:
        return ProfilePoint(*(np.interp(tt, t0, c) for c in cols))

    return Profile(
        kind,
        float(t0[-1]),
        float(cols[0][-1]),
        float(np.max(np.abs(cols[2]))),
        float(np.max(np.abs(cols[1]))),
        evaluate,
        {},
    )
