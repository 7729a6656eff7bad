"""The modes a move passes through: at its start, at its end and along its path.

A machine whose modes depend on its configuration (the arm's link-2 angle,
Sec. 3.5) sees different modes at the start and the end of a move.  These
helpers read them through the plant protocol: ``plant.modes(configuration)``
and, when the plant has them, ``start_configuration`` and
``end_configuration``.  A plant without configurations has one set of modes
everywhere.
"""

from __future__ import annotations

import enum
from collections.abc import Mapping
from typing import Any

import numpy as np

from flexshape import validate as v
from flexshape.plants.base import Plant
from flexshape.shaping.info import SegmentTuning
from flexshape.shaping.segments import segment_tuning

__all__ = ["PathDesign", "end_configuration", "path_configurations", "path_modes", "with_end_modes", "path_design_modes"]

#: Most configurations :func:`path_configurations` samples.
MAX_PATH_POINTS = 1000


class PathDesign(enum.Enum):
    """Which modes a profile is shaped against.

    ``START``: the modes at the start configuration (the thesis's design).
    ``ENDS``: the modes at the start and at the end, each with its own band.
    ``SPAN``: one band per mode spanning its range from start to end (plus the
    basis's band beyond each end).
    """

    START = "start"
    ENDS = "ends"
    SPAN = "span"


def end_configuration(plant: Plant) -> float | None:
    """The configuration at the end of the plant's move, None for a plant without configurations.

    Examples
    --------
    >>> from flexshape.plants.arm.plant import ArmPlant
    >>> end_configuration(ArmPlant())
    1.2
    """
    end = getattr(plant, "end_configuration", None)
    return None if end is None else float(end)


def path_configurations(plant: Plant, count: int = 2) -> np.ndarray:
    """``count`` configurations from the start of the move to its end (empty without configurations)."""
    n = v.positive_int("count", count)
    if n > MAX_PATH_POINTS:
        raise v.InputError(f"count must be <= {MAX_PATH_POINTS}, got {n}")
    end = end_configuration(plant)
    start = getattr(plant, "start_configuration", None)
    if end is None or start is None:
        return np.empty(0)
    return np.linspace(float(start), end, n) if n > 1 else np.array([float(start)])


def path_modes(plant: Plant, count: int = 2) -> np.ndarray:
    """Mode frequencies at ``count`` configurations along the move, shape ``(count, modes)``, rad/s.

    A plant without configurations gives its one set of modes as one row.

    Examples
    --------
    >>> from flexshape.plants.arm.plant import ArmPlant
    >>> np.round(path_modes(ArmPlant(), 2), 2).tolist()
    [[3.63, 16.72], [3.96, 13.91]]
    """
    v.instance("plant", plant, Plant, "a Plant")
    configs = path_configurations(plant, count)
    if configs.size == 0:
        return np.atleast_2d(np.asarray(plant.modes().frequencies_rad_s, dtype=float))
    return np.array([np.asarray(plant.modes(float(c)).frequencies_rad_s, dtype=float) for c in configs])


def with_end_modes(plant: Plant, options: Mapping[str, Any]) -> dict[str, Any]:
    """``options`` with ``end_modes_rad_s`` filled in from the plant when they ask for per-segment tuning.

    Examples
    --------
    >>> from flexshape.plants.arm.plant import ArmPlant
    >>> opts = with_end_modes(ArmPlant(), {"segment_tuning": "per-segment"})
    >>> [round(w, 2) for w in opts["end_modes_rad_s"]]
    [3.96, 13.91]
    """
    out = dict(v.instance("options", options, Mapping, "a mapping of profile options"))
    tuning = out.get("segment_tuning")
    if tuning is None or segment_tuning(tuning) is not SegmentTuning.PER_SEGMENT or "end_modes_rad_s" in out:
        return out
    end = end_configuration(plant)
    if end is not None:
        out["end_modes_rad_s"] = [float(w) for w in plant.modes(end).frequencies_rad_s]
    return out


def path_design_modes(plant: Plant, design: PathDesign, band: float, count: int = 11) -> tuple[list[float], float]:
    """The modes and relative band a shaped profile uses for a path design.

    Parameters
    ----------
    plant : Plant
        The machine.
    design : PathDesign
        Start only, both ends, or bands spanning each mode's range.
    band : float
        The basis's relative half-width around each mode (0.10 or 0.05).
    count : int
        Configurations sampled along the path to find each mode's range (SPAN).

    Returns
    -------
    modes : list of float
        The modes to pass as ``modes_rad_s``.
    band : float
        The relative half-width to pass as ``band``.

    Notes
    -----
    SPAN covers each mode's range ``[w_lo (1 - band), w_hi (1 + band)]``: the
    band is centred on its middle with the relative half-width of the widest
    range (the band is one number for all modes).

    Examples
    --------
    >>> from flexshape.plants.arm.plant import ArmPlant
    >>> modes, b = path_design_modes(ArmPlant(), PathDesign.SPAN, 0.10)
    >>> [round(w, 2) for w in modes], round(b, 3)
    ([3.81, 15.45], 0.19)
    """
    v.instance("plant", plant, Plant, "a Plant")
    design = design if isinstance(design, PathDesign) else v.table_row("path design", design, {d.value: d for d in PathDesign})
    band = v.nonnegative("band", band)
    if band >= 1.0:
        raise v.InputError(f"band must be in [0, 1), got {band:g}")
    table = path_modes(plant, count if design is PathDesign.SPAN else 2)
    if design is PathDesign.START or table.shape[0] == 1:
        return [float(w) for w in table[0]], float(band)
    if design is PathDesign.ENDS:
        return [float(w) for w in np.concatenate([table[0], table[-1]])], float(band)
    lo, hi = table.min(axis=0) * (1 - float(band)), table.max(axis=0) * (1 + float(band))
    return [float(w) for w in 0.5 * (lo + hi)], float(np.max((hi - lo) / (hi + lo)))
