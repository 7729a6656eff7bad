"""The table of profile families and the one function that builds any of them.

Adding a family means adding a row to :data:`FAMILIES`.  Every builder has the
signature ``build(distance, a_max, v_max, modes_rad_s, **options) -> Profile``
and rejects options it does not know.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Optional, Sequence

from flexshape import thesis
from flexshape.families import elementary as profiles
from flexshape.shaping import solve as shaping
from flexshape.profile import Profile
from flexshape.validate import InputError

__all__ = ["ModeUse", "ProfileFamily", "FAMILIES", "get_profile", "family_names"]

Builder = Callable[..., Profile]


class ModeUse(enum.Enum):
    """How a family uses the machine's modes."""

    REQUIRED = "required"  # shaped for the modes; building fails without them
    OPTIONAL = "optional"  # uses them for a default (the S-curve's jerk) when given
    UNUSED = "unused"  # knows nothing of the machine


@dataclass(frozen=True)
class ProfileFamily:
    """One row of the family table.

    Attributes
    ----------
    name : str
        The family's name, also every built profile's ``kind``.
    build : callable
        ``build(distance, a_max, v_max, modes_rad_s, **options) -> Profile``.
    summary : str
        One line for listings.
    modes : ModeUse
        Whether the family needs, may use, or ignores the machine's modes.
    uses_v_max : bool
        The family honours a velocity limit.
    takes_damping : bool
        The family takes the modes' damping ratios (option ``zeta``).
    takes_jerk : bool
        The family takes a jerk limit (option ``jerk``).
    default_v_max : float, optional
        The velocity limit used when none is given (the versine is the
        velocity-limited basis, Sec. 2.4), in the move's velocity unit.
    """

    name: str
    build: Builder
    summary: str
    modes: ModeUse
    uses_v_max: bool
    takes_damping: bool = False
    takes_jerk: bool = False
    default_v_max: Optional[float] = None

    @property
    def uses_modes(self) -> bool:
        """True when the family cannot be built without the machine's modes."""
        return self.modes is ModeUse.REQUIRED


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


def _reference(distance, a_max, v_max):
    """The bang-bang (or trapezoid when ``v_max`` is given) reference and its break times."""
    import numpy as np

    from flexshape import validate as v

    ref = profiles.trapezoid(distance, a_max, v_max) if v_max is not None else profiles.bang_bang(distance, a_max)
    T = ref.duration
    t_acc = min(v.positive("v_max", v_max) / abs(a_max), T / 2) if v_max is not None else T / 2
    return ref, np.unique([0.0, t_acc, T / 2, T - t_acc, T])


def _shaped(shaper_name: str, options_allowed: Sequence[str]) -> Builder:
    """A builder: the reference convolved with ``shaper_name`` designed for every mode."""

    def build(distance, a_max, v_max, modes_rad_s, **options) -> Profile:
        from flexshape.families import shapers

        _reject_unknown(shaper_name, options, ("zeta",) + tuple(options_allowed))
        zeta = options.pop("zeta", 0.0)
        ref, breaks = _reference(distance, a_max, v_max)
        shaper = shapers.multi_mode_shaper(shaper_name, modes_rad_s, zeta, **options)
        return shapers.shape_profile(ref, shaper, breaks, kind=shaper_name)

    return build


def _s_curve(distance, a_max, v_max, modes_rad_s, **options) -> Profile:
    """Ruckig S-curve; ``jerk`` defaults to ``a_max omega_1 / (2 pi)`` when modes are known."""
    from flexshape.families import scurve

    _reject_unknown("s-curve", options, ("jerk",))
    jerk = options.get("jerk")
    if jerk is None:
        if modes_rad_s is None:
            raise InputError("profile family 's-curve' needs a jerk option or the machine's modes (modes_rad_s)")
        jerk = scurve.default_jerk(a_max, modes_rad_s)
    return scurve.s_curve(distance, a_max, jerk, v_max)


_TIME_OPTIMAL_OPTIONS = ("zeta", "jerk", "band", "points", "residual_tol", "mode_weights", "rate_hz", "knot_dt", "sides", "search", "monotonic")


def _time_optimal(distance, a_max, v_max, modes_rad_s, **options) -> Profile:
    """Robust time-optimal LP profile; its ``info`` carries the solver's figures."""
    from flexshape.families import timeoptimal

    _reject_unknown("time-optimal", options, _TIME_OPTIMAL_OPTIONS)
    result = timeoptimal.robust_time_optimal(distance, a_max, modes_rad_s, v_max=v_max, **options)
    return result.profile


FAMILIES: dict[str, ProfileFamily] = {
    row.name: row
    for row in [
        ProfileFamily("bang-bang", _bang_bang, "time-optimal +a/-a; trapezoidal when v_max is given (Sec. 4.2)", ModeUse.UNUSED, True),
        ProfileFamily("trapezoid", _trapezoid, "trapezoidal velocity at a_max and v_max", ModeUse.UNUSED, True),
        ProfileFamily("ramped-sinusoid", _ramped_sinusoid, "one shaped segment of ramped sinusoids (Sec. 2.3)", ModeUse.REQUIRED, False),
        ProfileFamily("versine", _versine, "shaped accelerate / coast / decelerate from versines (Sec. 2.4)", ModeUse.REQUIRED, True,
                      default_v_max=thesis.VERSINE_V_MAX),
        ProfileFamily("zv", _shaped("zv", ()), "reference convolved with a ZV shaper per mode (Singer & Seering 1990)", ModeUse.REQUIRED, True, takes_damping=True),
        ProfileFamily("zvd", _shaped("zvd", ()), "reference convolved with a ZVD shaper per mode (Singer & Seering 1990)", ModeUse.REQUIRED, True, takes_damping=True),
        ProfileFamily("zvdd", _shaped("zvdd", ()), "reference convolved with a ZVDD shaper per mode", ModeUse.REQUIRED, True, takes_damping=True),
        ProfileFamily("ei", _shaped("ei", ("v_tol",)), "reference convolved with an EI shaper per mode (Singhose et al. 1994)", ModeUse.REQUIRED, True,
                      takes_damping=True),
        ProfileFamily("2hump-ei", _shaped("2hump-ei", ("v_tol",)), "reference convolved with a two-hump EI shaper per mode (Singhose et al. 1996)",
                      ModeUse.REQUIRED, True, takes_damping=True),
        ProfileFamily("s-curve", _s_curve, "time-optimal jerk-limited S-curve (Ruckig); jerk default tuned to the first mode", ModeUse.OPTIONAL, True,
                      takes_jerk=True),
        ProfileFamily("time-optimal", _time_optimal, "shortest profile with residual <= residual_tol of bang-bang in every mode band (LP)",
                      ModeUse.REQUIRED, True, takes_damping=True, takes_jerk=True),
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
