"""The jerk of a single-axis :class:`~flexshape.profile.Profile`, from its pieces.

A profile's compiled kernel holds its acceleration as a series on each piece
(a local power series or a Chebyshev series), so the jerk is that series'
derivative, exact inside each piece.  At a break the right limit is taken
(the jerk of the piece that starts there); the Dirac impulses of an
acceleration step (bang-bang, impulse-shaped commands) are not samples and
are left out, as every controller that reads a jerk column expects.  A
profile without a kernel (a measured table) gets the slope of its linearly
interpolated acceleration.
"""

from __future__ import annotations

import numpy as np
from numpy.polynomial import chebyshev

from flexshape import validate as v
from flexshape._profile_kernels import SeriesKind
from flexshape.profile import Profile

__all__ = ["profile_jerk"]


def profile_jerk(profile: Profile, t: np.ndarray | float) -> np.ndarray:
    """Jerk of ``profile`` at times ``t`` (s), in its unit per s^3; zero outside ``[0, duration)``.

    Examples
    --------
    >>> from flexshape.families import get_profile
    >>> p = get_profile("s-curve", 6.0, 30.0, v_max=6.0, jerk=200.0)
    >>> [round(float(j), 4) for j in profile_jerk(p, [0.05, 0.18, 0.3, 2.0])]
    [200.0, 0.0, -200.0, 0.0]
    """
    v.instance("profile", profile, Profile, "a Profile")
    tt = np.asarray(v.finite_times(t), dtype=float)
    flat = tt.reshape(-1)
    out = np.zeros(flat.size)
    inside = (flat >= 0.0) & (flat < profile.duration)
    if np.any(inside):
        out[inside] = _jerk_inside(profile, flat[inside])
    return out.reshape(tt.shape)


def _jerk_inside(profile: Profile, t: np.ndarray) -> np.ndarray:
    if profile.kernel is None or not profile.kernel.available():  # type: ignore[attr-defined]  # none: exact slopes
        return _table_jerk(profile, t)
    kern = profile.kernel()
    breaks = kern.breaks
    j = np.clip(np.searchsorted(breaks, t, side="right") - 1, 0, breaks.size - 2)
    acc = kern.coefficients[2]  # (terms, pieces)
    if kern.kind is SeriesKind.POWER:
        n = acc.shape[0]
        powers = np.arange(n - 1, 0, -1, dtype=float)  # exponents of the terms that survive, highest first
        deriv = acc[:-1] * powers[:, None]
        x = t - breaks[j]
        result = np.zeros(t.size)
        for row in deriv:  # Horner, highest power first
            result = result * x + row[j]
        return result
    lo, hi = breaks[j], breaks[j + 1]
    x = (2.0 * t - (lo + hi)) / (hi - lo)
    deriv = chebyshev.chebder(acc, axis=0)
    return chebyshev.chebval(x, deriv[:, j], tensor=False) * 2.0 / (hi - lo)


def _table_jerk(profile: Profile, t: np.ndarray) -> np.ndarray:
    """Right-limit slope of the acceleration between probe points a microsecond apart."""
    h = 1e-6 * max(profile.duration, 1e-9)
    a0 = profile.exact_at(t).acceleration
    a1 = profile.exact_at(np.minimum(t + h, profile.duration)).acceleration
    span = np.minimum(t + h, profile.duration) - t
    return np.where(span > 0, (a1 - a0) / np.where(span > 0, span, 1.0), 0.0)
