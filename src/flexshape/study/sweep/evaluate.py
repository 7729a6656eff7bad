"""The thesis point evaluator: build each profile, score the batch on the plant, keep the metrics.

:func:`evaluate_chunk` is the default ``GridSpec.evaluator``.  It reaches the
machine only through the :class:`~flexshape.plants.base.Plant` protocol: the
plant's modes shape the profiles (``plant.modes()``) and
:func:`flexshape.plants.evaluate.evaluate_profiles` scores them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from flexshape.families.table import family_names, get_profile
from flexshape.plants.base import Plant
from flexshape.plants.evaluate import evaluate_profiles, with_threshold
from flexshape.plants.loading import default_plant
from flexshape.plants.path import with_end_modes
from flexshape.shaping.objective import frequency_points
from flexshape.shaping.spectra import average_magnitude
from flexshape.study.sweep.grid import GridPoint, GridSpec, PointResult
from flexshape.validate import InputError

__all__ = ["evaluate_chunk", "get_profile_for", "preflight", "spec_plant"]


def preflight(spec: GridSpec) -> None:
    """Raise ``InputError`` if the family table lacks a basis of ``spec``."""
    names = family_names()
    missing = [b.name for b in spec.bases if b.name not in names]
    if missing:
        raise InputError(f"profile famil{'ies' if len(missing) > 1 else 'y'} {', '.join(missing)} not available")


def spec_plant(spec: GridSpec) -> Plant:
    """The plant of ``spec`` (the built-in one when the spec carries none), scored at ``spec.threshold``."""
    plant = spec.plant if spec.plant is not None else default_plant()
    if float(plant.metric.threshold) != spec.threshold:
        plant = with_threshold(plant, spec.threshold)
    return plant


def evaluate_chunk(spec: GridSpec, points: Sequence[GridPoint]) -> list[PointResult]:
    """Evaluate ``points`` of ``spec``: profiles one by one, the simulation as one batch.

    A point whose profile cannot be built (``InputError``, e.g. no solution)
    is returned as failed; the others are scored together.
    """
    plant = spec_plant(spec)
    modes = _modes(plant)
    built, failed = _build_profiles(spec, points, modes, _design_options(plant, spec))
    freqs = _frequencies(spec, modes)
    order = list(built)
    metrics = evaluate_profiles(plant, [built[p] for p in order]) if order else []
    done = {}
    for p, m in zip(order, metrics, strict=True):
        f = freqs.get(p.basis)
        done[p] = _result(p, built[p], m, average_magnitude(built[p], f) if f is not None else math.nan)
    return [done[p] if p in done else failed[p] for p in points]


def _modes(plant: Plant) -> np.ndarray:
    """The plant's mode frequencies at its start configuration, rad/s."""
    return np.asarray(plant.modes().frequencies_rad_s, dtype=float)


def _build_profiles(spec: GridSpec, points: Sequence[GridPoint], modes: Any, options: dict[str, dict]) -> tuple[dict, dict]:
    """Profiles of the buildable points, and failed results for the others."""
    built: dict[GridPoint, Any] = {}
    failed: dict[GridPoint, PointResult] = {}
    for p in points:
        grid = spec.basis(p.basis)
        try:
            built[p] = get_profile_for(p, spec.distance, grid.v_max, modes, options[p.basis])
        except InputError as exc:
            failed[p] = PointResult.failed(p, f"{type(exc).__name__}: {exc}")
    return built, failed


def _frequencies(spec: GridSpec, modes: Any) -> dict[str, Any]:
    """Selected frequencies per basis (those whose options give ``band`` and ``points``)."""
    return {
        b.name: frequency_points(modes, b.options_dict["band"], b.options_dict["points"])
        for b in spec.bases
        if "band" in b.options_dict and "points" in b.options_dict
    }


def get_profile_for(point: GridPoint, distance: float, v_max: Any, modes: Any, options: dict) -> Any:
    """The profile of one grid point (``families.get_profile`` with the basis's options)."""
    return get_profile(point.basis, distance, point.a_max, v_max=v_max, modes_rad_s=modes, rho=point.rho, **options)


def _design_options(plant: Plant, spec: GridSpec) -> dict[str, dict]:
    """Each basis's options, with the modes at the end of the move where its segments are tuned per segment."""
    return {b.name: with_end_modes(plant, b.options_dict) for b in spec.bases}


def _result(p: GridPoint, profile: Any, m: Any, magnitude: float) -> PointResult:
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
        gamma=float(getattr(profile.info, "gamma", math.nan)),
        solver_status=str(getattr(profile.info, "solver_status", "")),
        settled=bool(m.settled),
        torque_saturated=bool(m.torque_saturated),
        final_link_error=float(m.final_link_error),
    )
