"""The cruise velocity of a versine move: where its two segments travel the distance, or peak at ``v_max``.

A versine segment reaching ``v_c`` lasts ``T_f = Gamma_V v_c / a_max``
(Eq. 2.29), with ``Gamma_V`` from its own Gamma solve at ``T_s = v_c /
a_max``.  When the segments at ``v_max`` would overshoot the distance,
:func:`cruise_velocity` finds the ``v_c`` at which they travel it with no
coast; when a segment's velocity overshoots ``v_c``, :func:`within_v_max`
lowers ``v_c`` until the peak is ``v_max``.  Both take ``segment(v_c)``, the
solved segment (or pair of segments) at ``v_c`` with its ``profile_time``;
the builders cache it, so no ``v_c`` is solved twice.  The thesis is silent
on both cases.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Protocol, TypeVar

from flexshape.shaping._brent import brentq  # scipy's brentq step for step, without scipy.optimize's import
from flexshape.shaping.objective import ShapingError

__all__ = ["CRUISE_FTOL", "CRUISE_STEPS", "cruise_velocity", "within_v_max"]

#: A cruise velocity is found when its segments travel the distance to this relative tolerance (no coast).
CRUISE_FTOL = 1e-13

#: Steps of the cruise-velocity search before its bracket is bisected to 1e-12 (it takes about five).
CRUISE_STEPS = 200


class _Timed(Protocol):
    """A solved segment, or pair of segments: its ``T_f`` in s."""

    @property
    def profile_time(self) -> float: ...


S = TypeVar("S", bound=_Timed)


def within_v_max(segment: Callable[[float], S], overshoot: Callable[[S], float], vm: float, lo: float, hi: float) -> tuple[float, S]:
    """The cruise velocity in ``[lo, hi]`` whose segment peaks at ``v_max``, and its segment.

    Brent's method finds where ``overshoot * v_c`` crosses ``v_max``.  The
    smallest Gamma root can jump with ``v_c``, and the peak with it; at
    such a jump the crossing is not a root, so the bracket is bisected
    keeping its lower end within ``v_max``.

    Examples
    --------
    >>> class Segment:  # its velocity peaks 1.2 times above v_c
    ...     def __init__(self, v_c):
    ...         self.profile_time = v_c / 45.0
    >>> v_c, _ = within_v_max(Segment, lambda seg: 1.2, 6.0, 2.0, 6.0)
    >>> round(v_c, 12)
    5.0
    """
    peak = lambda x: overshoot(segment(x)) * x - vm  # noqa: E731
    v_c = brentq(peak, lo, hi, xtol=1e-14, rtol=1e-14)
    seg = segment(v_c)
    if overshoot(seg) * v_c <= vm * (1 + 1e-12):
        return v_c, seg
    return _last_below(segment, lambda seg, x: overshoot(seg) * x > vm, lo, v_c)


def cruise_velocity(segment: Callable[[float], S], a: float, yf: float, vm: float | None, context: str) -> tuple[float, S]:
    """Find ``v_c`` with ``v_c T_f(v_c) = y_f`` (two segments, no coast).

    The travel ``v_c T_f`` grows about as ``v_c^2`` (``T_f ~ v_c``), so the
    secant method on ``ln travel`` against ``ln v_c`` starts from the slope 2
    and steps inside a bracket, bisecting when a step leaves it.  It stops
    when the travel is ``y_f`` to :data:`CRUISE_FTOL`: the Gamma solves round
    at about 1e-13 of ``T_f``, so a tighter root has no meaning (Brent's
    method to ``xtol = 1e-14`` spent half its solves there).

    Examples
    --------
    >>> class Segment:  # Gamma_V = 3: the two segments travel 3 v_c^2 / a_max
    ...     def __init__(self, v_c):
    ...         self.profile_time = 3.0 * v_c / 45.0
    >>> v_c, seg = cruise_velocity(Segment, 45.0, 6.0, None, "example")
    >>> round(v_c, 10), round(seg.profile_time * v_c, 10)
    (9.4868329805, 6.0)
    """
    travel = lambda x: segment(x).profile_time * x  # noqa: E731
    v_hi = math.sqrt(a * yf) if vm is None else vm  # bang-bang's peak velocity: segments travel more, Gamma_V > 1
    d_hi = travel(v_hi)
    while d_hi < yf:
        v_hi *= 1.5
        if v_hi > 1e6:
            raise ShapingError(f"{context}: no cruise velocity reaches the distance {yf:g} rad")
        d_hi = travel(v_hi)
    v_lo, slope = 0.0, 2.0
    u, g = math.log(v_hi), math.log(d_hi / yf)
    step = v_hi * math.exp(-g / slope)
    for _ in range(CRUISE_STEPS):
        x = step if v_lo < step < v_hi else (0.5 * (v_lo + v_hi) if v_lo > 0.0 else 0.25 * v_hi)
        d = travel(x)
        if abs(d - yf) <= CRUISE_FTOL * yf:
            return x, segment(x)
        if d > yf:
            v_hi = x
        else:
            v_lo = x
        if v_hi - v_lo <= 1e-14 * v_hi:
            break
        ux, gx = math.log(x), math.log(d / yf)
        if ux != u and (gx - g) / (ux - u) > 0.5:  # a falling or flat secant (a Gamma jump) keeps the last slope
            slope = (gx - g) / (ux - u)
        u, g = ux, gx
        step = x * math.exp(-gx / slope)
    if v_lo == 0.0:  # every step overshot: find a lower end
        v_lo = 0.5 * v_hi
        while travel(v_lo) > yf:
            v_lo /= 2
    for x in (v_lo, v_hi):
        if abs(travel(x) - yf) <= 1e-12 * yf:
            return x, segment(x)
    # The smallest Gamma root jumped with v_c: bisect, keeping the lower end
    # short of y_f, where the segments plus a short coast are exact.
    return _last_below(segment, lambda seg, x: seg.profile_time * x > yf, v_lo, v_hi)


def _last_below(segment: Callable[[float], S], over: Callable[[S, float], bool], lo: float, hi: float) -> tuple[float, S]:
    """Bisect ``[lo, hi]`` to 1e-12 of ``hi``, ``lo`` never ``over``: where a Gamma jump crosses the limit, its lower side."""
    seg_lo = segment(lo)
    while hi - lo > 1e-12 * hi:
        mid = 0.5 * (lo + hi)
        seg_mid = segment(mid)
        if over(seg_mid, mid):
            hi = mid
        else:
            lo, seg_lo = mid, seg_mid
    return lo, seg_lo
