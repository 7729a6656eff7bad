"""The thesis point evaluator: build each profile, simulate the batch on the robot, keep the metrics.

Imports of the profile, spectrum and robot modules are lazy so that the
sweep engine (and its tests, which inject a fake evaluator) does not depend
on them.  :func:`evaluate_chunk` is the default ``GridSpec.evaluator``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional, Sequence

from flexshape.study.sweep.grid import GridPoint, GridSpec, PointResult, robot_hash

__all__ = ["RobotChoice", "evaluate_chunk", "get_profile_for", "load_robot_choice", "preflight"]

_MODES: dict[str, Any] = {}  # per process: robot hash -> modes, computed once per worker


@dataclass(frozen=True)
class RobotChoice:
    """Loaded robot parameters and their identity hash for the store."""

    robot: Any
    robot_hash: str


def load_robot_choice(path: Optional[str | Path] = None) -> RobotChoice:
    """Load the robot (the built-in default when ``path`` is None) and hash it."""
    from flexshape.validate import InputError

    try:
        from flexshape.plants.arm.model import load_robot
    except ImportError as exc:
        raise InputError(f"the thesis sweep needs flexshape.plants.arm.model, which cannot be imported ({exc})") from None

    robot = load_robot(path) if path is not None else load_robot()
    return RobotChoice(robot, robot_hash(robot))


_NEEDED = ("families.table", "plants.arm.metrics", "plants.arm.modes", "plants.arm.model", "shaping.objective", "shaping.spectra")


def preflight(spec: GridSpec) -> None:
    """Raise ``InputError`` if a module the evaluator needs is missing or lacks a basis of ``spec``."""
    import importlib

    from flexshape.validate import InputError

    for name in _NEEDED:
        try:
            importlib.import_module(f"flexshape.{name}")
        except ImportError as exc:
            raise InputError(f"the thesis sweep needs flexshape.{name}, which cannot be imported ({exc})") from None
    from flexshape.families.table import family_names

    missing = [b.name for b in spec.bases if b.name not in family_names()]
    if missing:
        raise InputError(f"profile famil{'ies' if len(missing) > 1 else 'y'} {', '.join(missing)} not available")


def evaluate_chunk(spec: GridSpec, points: Sequence[GridPoint]) -> list[PointResult]:
    """Evaluate ``points`` of ``spec``: profiles one by one, the simulation as one batch.

    A point whose profile cannot be built (``InputError``, e.g. no solution)
    is returned as failed; the others are simulated together.
    """
    from flexshape.plants.arm.metrics import evaluate_profiles
    from flexshape.shaping.spectra import average_magnitude

    robot, modes = _machine(spec)
    built, failed = _build_profiles(spec, points, modes)
    freqs = _frequencies(spec, modes)
    order = list(built)
    metrics = evaluate_profiles([built[p] for p in order], robot, threshold=spec.threshold) if order else []
    done = {}
    for p, m in zip(order, metrics):
        f = freqs.get(p.basis)
        done[p] = _result(p, built[p], m, average_magnitude(built[p], f) if f is not None else math.nan)
    return [done[p] if p in done else failed[p] for p in points]


def _machine(spec: GridSpec) -> tuple[Any, Any]:
    """The robot of ``spec`` and its modes (cached per process by robot hash)."""
    from flexshape.plants.arm.modes import default_modes_rad_s
    from flexshape.plants.arm.model import load_robot

    robot = spec.robot if spec.robot is not None else load_robot()
    modes = _MODES.get(spec.robot_hash) if spec.robot_hash else None
    if modes is None:
        modes = _MODES[spec.robot_hash] = default_modes_rad_s(robot)
    return robot, modes


def _build_profiles(spec: GridSpec, points: Sequence[GridPoint], modes: Any) -> tuple[dict, dict]:
    """Profiles of the buildable points, and failed results for the others."""
    from flexshape.validate import InputError

    built: dict[GridPoint, Any] = {}
    failed: dict[GridPoint, PointResult] = {}
    for p in points:
        grid = spec.basis(p.basis)
        try:
            built[p] = get_profile_for(p, spec.distance, grid.v_max, modes, grid.options_dict)
        except InputError as exc:
            failed[p] = PointResult.failed(p, f"{type(exc).__name__}: {exc}")
    return built, failed


def _frequencies(spec: GridSpec, modes: Any) -> dict[str, Any]:
    """Selected frequencies per basis (those whose options give ``band`` and ``points``)."""
    from flexshape.shaping.objective import frequency_points

    return {
        b.name: frequency_points(modes, b.options_dict["band"], b.options_dict["points"])
        for b in spec.bases
        if "band" in b.options_dict and "points" in b.options_dict
    }


def get_profile_for(point: GridPoint, distance: float, v_max: Optional[float], modes: Any, options: dict) -> Any:
    """The profile of one grid point (``families.get_profile`` with the basis's options)."""
    from flexshape.families.table import get_profile

    return get_profile(point.basis, distance, point.a_max, v_max=v_max, modes_rad_s=modes, rho=point.rho, **options)


def _result(p: GridPoint, profile: Any, m: Any, magnitude: float) -> PointResult:
    info = profile.info
    return PointResult(
        p.basis,
        p.a_max,
        p.rho,
        "ok",
        actuation_time=float(m.actuation_time),
        settling_time=float(m.settling_time),
        total_move_time=float(m.total_move_time),
        peak_residual_acceleration=float(m.peak_residual_acceleration),
        average_magnitude=float(magnitude),
        gamma=float(getattr(info, "gamma", math.nan)),
        solver_status=str(getattr(info, "solver_status", "")),
        settled=bool(m.settled),
        torque_saturated=bool(m.torque_saturated),
        final_link_error=float(m.final_link_error),
    )
