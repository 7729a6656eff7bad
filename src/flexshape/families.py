"""The table of profile families and the one function that builds any of them.

Adding a family means adding a row to :data:`FAMILIES`.  Every builder has the
signature ``build(distance, a_max, v_max, modes_rad_s, **options) -> Profile``
and rejects options it does not know.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Mapping, Optional, Sequence

from . import profiles, shaping
from .profiles import Profile
from .validate import InputError

__all__ = ["ProfileFamily", "FAMILIES", "get_profile", "family_names"]

Builder = Callable[..., Profile]


@dataclass(frozen=True)
class ProfileFamily:
    """One row of the family table."""

    name: str
    build: Builder
    summary: str
    uses_modes: bool  # the profile is tuned to the machine's modes
    uses_v_max: bool  # the profile honours a velocity limit


def _reject_unknown(name: str, options: Mapping[str, Any], allowed: Sequence[str] = ()) -> None:
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        raise InputError(f"profile family {name!r} does not take option(s) {', '.join(unknown)}")


def _bang_bang(distance, a_max, v_max, modes_rad_s, **options) -> Profile:
    _reject_unknown("bang-bang", options)
    if v_max is not None:
        return profiles.trapezoid(distance, a_max, v_max)
    return profiles.bang_bang(distance, a_max)


def _trapezoid(distance, a_max, v_max, modes_rad_s, **options) -> Profile:
    _reject_unknown("trapezoid", options)
    return profiles.trapezoid(distance, a_max, v_max)


_SHAPING_OPTIONS = ("rho", "band", "points", "harmonics", "solver", "mode_weights", "normalize")


def _ramped_sinusoid(distance, a_max, v_max, modes_rad_s, **options) -> Profile:
    _reject_unknown("ramped-sinusoid", options, _SHAPING_OPTIONS)
    if v_max is not None:
        raise InputError("the ramped sinusoid has no velocity limit; use the versine basis for v_max")
    return shaping.ramped_sinusoid(distance, a_max, modes_rad_s, **options)


def _versine(distance, a_max, v_max, modes_rad_s, **options) -> Profile:
    _reject_unknown("versine", options, _SHAPING_OPTIONS)
    return shaping.versine(distance, a_max, modes_rad_s, v_max, **options)


FAMILIES: dict[str, ProfileFamily] = {
    row.name: row
    for row in [
        ProfileFamily("bang-bang", _bang_bang, "time-optimal +a/-a; trapezoidal when v_max is given (Sec. 4.2)", False, True),
        ProfileFamily("trapezoid", _trapezoid, "trapezoidal velocity at a_max and v_max", False, True),
        # --- command shaping (thesis Chapter 2) ---
        ProfileFamily("ramped-sinusoid", _ramped_sinusoid, "one shaped segment of ramped sinusoids (Sec. 2.3)", True, False),
        ProfileFamily("versine", _versine, "shaped accelerate / coast / decelerate from versines (Sec. 2.4)", True, True),
    ]
}


def family_names() -> list[str]:
    """Names accepted by :func:`get_profile`, in table order."""
    return list(FAMILIES)


def get_profile(
    name: str,
    distance: float,
    a_max: float,
    *,
    v_max: Optional[float] = None,
    modes_rad_s: Optional[Sequence[float]] = None,
    **options: Any,
) -> Profile:
    """Build a profile of family ``name`` for a rest-to-rest move.

    Parameters
    ----------
    name : str
        A key of :data:`FAMILIES`.
    distance : float
        Signed travel in rad (motor side).
    a_max : float
        Peak acceleration in rad/s^2.
    v_max : float, optional
        Velocity limit in rad/s, for the families that honour one.
    modes_rad_s : sequence of float, optional
        The machine's vibration modes in rad/s, for the shaped families.
    **options
        Family-specific options (e.g. ``rho``, ``harmonics``).
    """
    try:
        family = FAMILIES[name]
    except KeyError:
        raise InputError(f"unknown profile family {name!r}; choose from {', '.join(FAMILIES)}") from None
    if family.uses_modes and modes_rad_s is None:
        raise InputError(f"profile family {name!r} needs the machine's modes (modes_rad_s)")
    return family.build(distance, a_max, v_max, modes_rad_s, **options)
