"""What a study uses on a plant when the user gives nothing: :class:`~flexshape.plants.base.StudyDefaults`.

The thesis's arm has the thesis's grid, velocity limit and benchmark
(:data:`THESIS_STUDY_DEFAULTS`).  A linear plant scales them to its own modes
and move (:func:`scaled_study_defaults`): the thesis's grid spans a factor
2.5 in a_max from 30 to 75 rad/s^2 in steps of a sixth of its start, and so
does a linear plant's, from the a_max whose bang-bang move lasts
:data:`BENCHMARK_PERIODS` periods of the slowest mode, halved.  The velocity
limit is half the bang-bang's peak velocity at the benchmark a_max, ``0.5
sqrt(d a)``, and a comparison searches rho coarsely first (:data:`RHO_STRIDE`).  :func:`study_defaults` asks a plant for its own and falls back
on the thesis's.
"""

from __future__ import annotations

import math
from typing import Any

from flexshape import thesis
from flexshape import validate as v
from flexshape.plants.base import Modes, StudyDefaults, StudyDefaultsPlant

__all__ = ["BENCHMARK_PERIODS", "RHO_STRIDE", "THESIS_STUDY_DEFAULTS", "scaled_study_defaults", "study_defaults"]

#: The bang-bang benchmark of a linear plant lasts this many periods of its slowest mode.
BENCHMARK_PERIODS = 8.0
#: A linear plant's rho search tries every fifth rho, then those around the best (its total varies smoothly).
RHO_STRIDE = 5


def _thesis() -> StudyDefaults:
    start, stop, step = thesis.A_MAX_GRID
    grid = tuple(round(start + k * step, 10) for k in range(round((stop - start) / step) + 1))
    return StudyDefaults(grid, (30.0, 45.0, 60.0, 75.0), thesis.VERSINE_V_MAX, thesis.BANG_BANG_A_MAX, thesis_figures=True)


#: The thesis's study on its arm: a_max 30:75:5 rad/s^2, the comparison at 30, 45, 60, 75, v_max 6 rad/s, the bang-bang at 6 rad/s^2.
THESIS_STUDY_DEFAULTS = _thesis()


def _round(x: float, digits: int = 2) -> float:
    """``x`` to ``digits`` significant digits."""
    return float(f"{x:.{digits - 1}e}")


def scaled_study_defaults(modes: Modes, distance: float) -> StudyDefaults:
    """Study defaults for a plant with these modes and move, scaled as the module notes say.

    Examples
    --------
    >>> import numpy as np
    >>> d = scaled_study_defaults(Modes(np.array([2 * np.pi * 40.0]), np.array([0.05])), 100.0)
    >>> d.a_max_grid[0], d.a_max_grid[-1], len(d.a_max_grid), d.a_max_values
    (5000.0, 12200.0, 10, (5000.0, 7400.0, 9800.0, 12200.0))
    >>> d.benchmark_a_max, round(d.v_max, 1), d.thesis_figures
    (10000.0, 500.0, False)
    """
    v.instance("modes", modes, Modes, "a Modes")
    moving = [float(w) for w in modes.frequencies_rad_s if w > 0]
    if not moving:
        raise v.InputError("study defaults need at least one vibration mode")
    d = abs(v.nonzero("distance", distance))
    period = 2 * math.pi / min(moving)
    benchmark = _round(4.0 * d / (BENCHMARK_PERIODS * period) ** 2)  # bang-bang duration 2 sqrt(d / a)
    start = _round(benchmark / 2.0)
    step = _round(start / 6.0, 1)
    grid = tuple(round(start + k * step, 10) for k in range(10))
    return StudyDefaults(grid, grid[::3], 0.5 * math.sqrt(d * benchmark), benchmark, rho_stride=RHO_STRIDE)


def study_defaults(plant: Any) -> StudyDefaults:
    """The plant's own :class:`~flexshape.plants.base.StudyDefaults`, else the thesis's.

    Examples
    --------
    >>> from flexshape.plants.modal import ModalPlant
    >>> study_defaults(ModalPlant.from_hz([40.0], 0.05, distance=100.0)).benchmark_a_max
    10000.0
    >>> study_defaults(object()) is THESIS_STUDY_DEFAULTS
    True
    """
    if isinstance(plant, StudyDefaultsPlant):
        return plant.study_defaults()
    return THESIS_STUDY_DEFAULTS
