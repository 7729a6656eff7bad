"""Synchronized rest-to-rest moves of several axes, each within its own limits.

:func:`get_multiaxis_profile` builds one move of ``k`` axes that start and end
together, from any family of :func:`flexshape.families.get_profile`:

* **Shared modes** (one list of modes for the machine): every axis follows
  the same normalized shape ``f(t)``, scaled by its distance.  The shape is
  the family's profile for the effective limits
  ``a = |d_ref| min_i a_i / |d_i|`` (and likewise ``v_max`` and the jerk),
  so the binding axis runs at its limit and every other axis stays within
  its own.  Scaling a time function leaves its spectrum's shape alone, so
  every axis keeps the family's spectral shaping exactly.
* **Modes per axis** (each axis has its own structure): each axis is shaped
  for its own modes and limits, and the shorter ones are brought to the
  longest actuation time ``T``.  Stretching time by ``s`` scales the
  spectrum's frequencies by ``1/s``: a notch placed at ``omega`` would move
  to ``omega / s``.  So each shorter axis is *re-solved* at the common time:
  its ``a_max`` is lowered (bisection on the family's actuation time, which
  falls as ``a_max`` grows) until its own shaped profile lasts ``T``; the
  notches stay on its modes and only a stretch of ``|s - 1| < 1e-9`` is left.
  Where a family cannot be re-solved cheaply (the LP time-optimal profile)
  the axis is stretched, and the shift ``frequency_scale = 1/s`` of its
  notches is reported.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from flexshape import validate as v
from flexshape.families.table import FAMILIES, get_profile
from flexshape.motion.jerk import profile_jerk
from flexshape.motion.trajectory import AxisPoint, TrajectoryBase, axis_names
from flexshape.profile import Profile
from flexshape.validate import InputError

__all__ = ["MultiAxisProfile", "AxisMove", "get_multiaxis_profile", "per_axis", "MAX_AXES", "STRETCH_ONLY"]

#: The most axes one move may have.
MAX_AXES = 64
#: Families whose actuation time is too costly to re-solve; their axes are stretched instead.
STRETCH_ONLY = frozenset({"time-optimal"})
_RESOLVE_TOL_S = 1e-10


def per_axis(name: str, values: float | Sequence[float] | None, count: int, *, positive: bool = True) -> np.ndarray | None:
    """One value per axis from a scalar (shared) or a sequence of ``count``.

    Examples
    --------
    >>> per_axis("a_max", 45.0, 2).tolist()
    [45.0, 45.0]
    """
    if values is None:
        return None
    v.instance("name", name, str, "text")
    count = v.bounded_int("count", count, MAX_AXES, "the most axes one move may have")
    v.flag("positive", positive)
    arr = v.as_float_array(name, values)
    if arr.size == 1:
        arr = np.full(count, arr[0])
    if arr.size != count:
        raise InputError(f"{name} has {arr.size} values for {count} axes; give one value or one per axis")
    for i, x in enumerate(arr):
        (v.positive if positive else v.finite)(f"{name}[{i + 1}]", x)
    return arr


@dataclass(frozen=True, eq=False)
class AxisMove:
    """How one axis follows its profile: ``x(t) = gain * profile(t / time_scale)``.

    Attributes
    ----------
    profile : Profile or None
        The shape the axis follows (None: the axis does not move).
    gain : float
        Scale of the shape's travel (``d_i / d_ref`` for shared modes, 1 otherwise).
    time_scale : float
        ``s``: the axis's own profile stretched by ``s`` to the common time.
    resolved : bool
        Whether the axis was re-solved for the common time (its notches stay on its modes).
    """

    profile: Profile | None
    gain: float
    time_scale: float = 1.0
    resolved: bool = False

    @property
    def frequency_scale(self) -> float:
        """``1 / s``: where the shape's spectral notches moved relative to the modes."""
        return 1.0 / self.time_scale


@dataclass(frozen=True, eq=False)
class MultiAxisProfile(TrajectoryBase):
    """A synchronized rest-to-rest move of several axes.

    Attributes
    ----------
    kind : str
        The family every axis was built from.
    distances : ndarray, shape (k,)
        Signed travel of each axis.
    a_max, v_max, j_max : ndarray, shape (k,), or None
        Each axis's limits.
    duration : float
        The shared actuation time in s.
    axes : tuple of AxisMove
    names : tuple of str
    shared_modes : bool
        True when every axis follows one normalized shape.
    """

    kind: str
    distances: np.ndarray
    a_max: np.ndarray
    v_max: np.ndarray | None
    j_max: np.ndarray | None
    duration: float
    axes: tuple[AxisMove, ...]
    names: tuple[str, ...]
    shared_modes: bool

    def __repr__(self) -> str:
        return f"MultiAxisProfile({self.kind!r}, {len(self.axes)} axes, actuation_time={self.duration:.6g} s)"

    def at(self, t: np.ndarray | float) -> AxisPoint:
        """Position, velocity, acceleration and jerk of every axis at ``t`` (s): ``(k,)`` or ``(n, k)``.

        From ``t = duration`` on every axis rests at its distance (zero velocity, acceleration and jerk).
        """
        tt = np.asarray(t, dtype=float)
        shape = (*tt.shape, len(self.axes))
        out = [np.zeros(shape) for _ in range(4)]
        for i, ax in enumerate(self.axes):
            if ax.profile is None:
                continue
            s, g = ax.time_scale, ax.gain
            local = tt / s
            pt = ax.profile.at(local)
            jerk = profile_jerk(ax.profile, local)
            for q, (x, power) in enumerate(zip((pt.position, pt.velocity, pt.acceleration, jerk), range(4), strict=True)):
                out[q][..., i] = g * np.asarray(x) / s**power
        done = tt >= self.duration  # from the shared end on, every axis rests at its travel
        if np.any(done):
            out[0][done] = self.distances  # the travel asked for (the profiles end there to rounding)
            for q in (1, 2, 3):
                out[q][done] = 0.0
        return AxisPoint(*out)

    def peak_acceleration(self) -> np.ndarray:
        """``max |a_i(t)|`` of each axis."""
        return np.array([0.0 if ax.profile is None else abs(ax.gain) * ax.profile.peak_acceleration / ax.time_scale**2 for ax in self.axes])

    def peak_velocity(self) -> np.ndarray:
        """``max |v_i(t)|`` of each axis."""
        return np.array([0.0 if ax.profile is None else abs(ax.gain) * ax.profile.peak_velocity / ax.time_scale for ax in self.axes])

    def final_position(self) -> np.ndarray:
        """Each axis's exact position at the end of its profile."""
        return np.array([0.0 if ax.profile is None else ax.gain * float(ax.profile.final.position) for ax in self.axes])

    def to_dict(self) -> dict[str, Any]:
        """The JSON record (``flexshape profile --json`` with a distance per axis)."""
        peaks_a, peaks_v, final = self.peak_acceleration(), self.peak_velocity(), self.final_position()
        axes = []
        for i, ax in enumerate(self.axes):
            axes.append(
                {
                    "name": self.names[i],
                    "distance": float(self.distances[i]),
                    "a_max": float(self.a_max[i]),
                    "v_max": None if self.v_max is None else float(self.v_max[i]),
                    "j_max": None if self.j_max is None else float(self.j_max[i]),
                    "peak_acceleration": float(peaks_a[i]),
                    "peak_velocity": float(peaks_v[i]),
                    "final_position": float(final[i]),
                    "own_actuation_time": None if ax.profile is None else ax.profile.duration,
                    "time_scale": ax.time_scale,
                    "frequency_scale": ax.frequency_scale,
                    "resolved": ax.resolved,
                }
            )
        return {"basis": self.kind, "actuation_time": self.duration, "shared_modes": self.shared_modes, "axes": axes}

    def plot(self, path: Any = None, **kwargs: Any) -> Any:
        """Each axis's position, velocity and acceleration (:func:`flexshape.plots.plot_trajectory`)."""
        from flexshape.plots.motion import plot_trajectory  # lazy: matplotlib

        return plot_trajectory(self, path=path, **kwargs)


def _modes_per_axis(modes_rad_s: Any, count: int) -> tuple[list[list[float] | None], bool]:
    """The modes each axis is shaped for, and whether they are shared.

    A flat list of numbers is the machine's modes, shared; a list of ``count``
    lists gives each axis its own.
    """
    if modes_rad_s is None:
        return [None] * count, True
    if isinstance(modes_rad_s, (str, bytes)) or not isinstance(modes_rad_s, Iterable):
        return [v.as_float_array("modes_rad_s", modes_rad_s).tolist()] * count, True
    items = list(modes_rad_s)
    nested = [isinstance(x, (list, tuple, np.ndarray)) for x in items]
    if not any(nested):
        return [v.as_float_array("modes_rad_s", items).tolist()] * count, True
    if not all(nested) or len(items) != count:
        raise InputError(f"modes_rad_s per axis needs {count} lists of modes, got {len(items)} entries")
    return [v.as_float_array(f"modes_rad_s[{i + 1}]", row).tolist() for i, row in enumerate(items)], False


def get_multiaxis_profile(
    name: str,
    distances: Sequence[float],
    a_max: float | Sequence[float],
    *,
    v_max: float | Sequence[float] | None = None,
    j_max: float | Sequence[float] | None = None,
    modes_rad_s: Sequence[float] | Sequence[Sequence[float]] | None = None,
    names: Sequence[str] | None = None,
    **options: Any,
) -> MultiAxisProfile:
    """Build a synchronized rest-to-rest move of every axis from family ``name``.

    Parameters
    ----------
    name : str
        A family of :func:`flexshape.families.get_profile`.
    distances : sequence of float
        Signed travel of each axis (an axis with 0 rests).
    a_max, v_max, j_max : float or sequence of float
        Limits, one shared value or one per axis; ``j_max`` is the family's
        ``jerk`` option (S-curve, time-optimal).
    modes_rad_s : list of float, or list of lists
        The machine's modes (shared by every axis) or each axis's own.
    names : sequence of str, optional
        Axis names (default ``1 ... k``).
    **options
        The family's other options, the same for every axis.

    Returns
    -------
    MultiAxisProfile
        Every axis within its own limits, all ending at the shared actuation time.

    Examples
    --------
    >>> m = get_multiaxis_profile("bang-bang", [6.0, 3.0], [45.0, 30.0])
    >>> round(m.duration, 4), [round(float(a), 3) for a in m.peak_acceleration()]
    (0.7303, [45.0, 22.5])
    >>> m = get_multiaxis_profile("zvd", [6.0, -3.0], 45.0, modes_rad_s=[[3.63], [10.0]])
    >>> [round(a["frequency_scale"], 9) for a in m.to_dict()["axes"]]
    [1.0, 1.0]
    """
    d = v.as_float_array("distances", distances)
    if not 1 <= d.size <= MAX_AXES:
        raise InputError(f"a move needs 1 to {MAX_AXES} axes, got {d.size}")
    for i, x in enumerate(d):
        v.finite(f"distance[{i + 1}]", x)
    if not np.any(d != 0.0):
        raise InputError("every distance is 0: nothing moves")
    k = d.size
    a, vm, jm = per_axis("a_max", a_max, k), per_axis("v_max", v_max, k), per_axis("j_max", j_max, k)
    if a is None:
        raise InputError("a_max is needed: one value for every axis or one per axis")
    labels = axis_names(names, k)
    modes, shared = _modes_per_axis(modes_rad_s, k)
    v.table_row("profile family", name, FAMILIES, [*options, *(["jerk"] if jm is not None else [])])
    if shared:
        axes = _shared(name, d, a, vm, jm, modes[0], options)
    else:
        axes = _own(name, d, a, vm, jm, modes, options)
    duration = max(ax.profile.duration * ax.time_scale for ax in axes if ax.profile is not None)
    return MultiAxisProfile(name, d, a, vm, jm, float(duration), tuple(axes), labels, shared)


def _build(name, distance, a, vm, jm, modes, options) -> Profile:
    opts = dict(options)
    if jm is not None:
        opts["jerk"] = jm
    return get_profile(name, distance, a, v_max=vm, modes_rad_s=modes, **opts)


def _shared(name, d, a, vm, jm, modes, options) -> list[AxisMove]:
    """One normalized shape for the effective limits, scaled to every axis."""
    moving = d != 0.0
    ref = int(np.argmax(np.abs(d)))
    scale = abs(d[ref])
    eff = lambda lim: None if lim is None else float(scale * np.min(lim[moving] / np.abs(d[moving])))  # noqa: E731
    prof = _build(name, float(d[ref]), eff(a), eff(vm), eff(jm), modes, options)
    return [AxisMove(prof if x != 0.0 else None, float(x / d[ref])) for x in d]


def _own(name, d, a, vm, jm, modes, options) -> list[AxisMove]:
    """Each axis shaped for its own modes, then brought to the longest actuation time."""
    pick = lambda lim, i: None if lim is None else float(lim[i])  # noqa: E731
    profs = [
        None if d[i] == 0.0 else _build(name, float(d[i]), float(a[i]), pick(vm, i), pick(jm, i), modes[i], options) for i in range(d.size)
    ]
    T = max(p.duration for p in profs if p is not None)
    axes = []
    for i, p in enumerate(profs):
        if p is None:
            axes.append(AxisMove(None, 1.0))
            continue
        resolved = False
        if p.duration < T - _RESOLVE_TOL_S and name not in STRETCH_ONLY:
            q = _resolve(lambda aa, i=i: _build(name, float(d[i]), aa, pick(vm, i), pick(jm, i), modes[i], options), float(a[i]), T)
            if q is not None:
                p, resolved = q, True
        axes.append(AxisMove(p, 1.0, T / p.duration, resolved))
    return axes


def _resolve(build, a_max: float, T: float, iterations: int = 60) -> Profile | None:
    """The profile of ``build(a)`` with ``a <= a_max`` lasting ``T`` (bisection), or None if none is found."""
    hi, lo = a_max, a_max
    best = None
    for _ in range(12):  # bracket: lower a until the move lasts at least T
        lo *= 0.25
        p = build(lo)
        if p.duration >= T:
            break
    else:
        return None
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        p = build(mid)
        if p.duration >= T:
            lo, best = mid, p
        else:
            hi = mid
        if best is not None and best.duration - T < _RESOLVE_TOL_S:
            break
    if best is None or abs(best.duration - T) > 1e-6 * T:
        return None
    return best
