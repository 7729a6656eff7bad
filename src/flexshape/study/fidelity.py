"""How close the simulated study comes to the arm: optima on a plant against Tables 4.1 and 4.2.

:func:`study_optima` runs the thesis's sweep (Secs. 4.3-4.4) on one plant
in-process and returns the optimal rho per basis and a_max;
:func:`fidelity_rows` pairs them with the thesis's measured optima and
:func:`goal_summary` counts the a_max at which the optimal rho lies within a
factor 1.3 of the thesis's and the optimal total move time within 3 %.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

from flexshape.plants.base import Plant
from flexshape.shaping.info import SegmentTuning
from flexshape.study.sweep.evaluate import evaluate_chunk
from flexshape.study.sweep.grid import BASES, PointResult, thesis_spec
from flexshape.study.sweep.optima import Optimum, compare_with_thesis, find_optima
from flexshape.validate import instance, instances, positive_int

__all__ = ["RHO_FACTOR", "TOTAL_TOLERANCE", "FidelityRow", "study_optima", "fidelity_rows", "goal_summary"]

#: The optimal rho counts as matching within this factor of the thesis's.
RHO_FACTOR = 1.3
#: The optimal total move time counts as matching within this relative distance.
TOTAL_TOLERANCE = 0.03


@dataclass(frozen=True)
class FidelityRow:
    """One optimum on a plant beside the thesis's measured optimum (s, rho dimensionless)."""

    case: str
    basis: str
    a_max: float
    rho: float
    actuation_time: float
    settling_time: float
    total_move_time: float
    thesis_rho: float
    thesis_actuation_time: float
    thesis_settling_time: float
    thesis_total_move_time: float

    @property
    def rho_ratio(self) -> float:
        """Our optimal rho over the thesis's."""
        return self.rho / self.thesis_rho

    @property
    def total_error(self) -> float:
        """Relative distance of the optimal total move time from the thesis's."""
        return self.total_move_time / self.thesis_total_move_time - 1.0

    @property
    def actuation_error(self) -> float:
        """Relative distance of the actuation time from the thesis's."""
        return self.actuation_time / self.thesis_actuation_time - 1.0

    def to_dict(self) -> dict[str, Any]:
        """The fields plus ``rho_ratio``, ``total_error`` and ``actuation_error``."""
        out = asdict(self)
        out.update(rho_ratio=self.rho_ratio, total_error=self.total_error, actuation_error=self.actuation_error)
        return out


def study_optima(
    plant: Plant,
    bases: Sequence[str] = BASES,
    *,
    versine_tuning: SegmentTuning | str = SegmentTuning.PER_SEGMENT,
    a_max: Sequence[float] | None = None,
    rho: Sequence[float] | None = None,
    chunk: int = 64,
) -> tuple[list[Optimum], list[PointResult]]:
    """The optimal rho per basis and a_max of the thesis sweep on ``plant`` (run here, one process).

    Examples
    --------
    >>> from flexshape.plants.arm.plant import ArmPlant
    >>> opt, _ = study_optima(ArmPlant(), ("versine",), a_max=(45.0,), rho=(2.5, 5.0))
    >>> opt[0].rho, round(opt[0].actuation_time, 3)
    (5.0, 1.944)
    """
    instance("plant", plant, Plant, "a Plant")
    spec = thesis_spec(bases, a_max, rho, plant=plant, versine_tuning=versine_tuning)
    size = positive_int("chunk", chunk)
    points = list(spec.points())
    results: list[PointResult] = []
    for i in range(0, len(points), size):
        results.extend(evaluate_chunk(spec, points[i : i + size]))
    return find_optima(results), results


def fidelity_rows(case: str, optima: Sequence[Optimum]) -> list[FidelityRow]:
    """Each optimum that has a thesis row, paired with it."""
    instance("case", case, str, "text")
    optima = instances("optima", optima, Optimum)
    out = []
    for c in compare_with_thesis(optima):
        if c.thesis is None:
            continue
        o, t = c.ours, c.thesis
        out.append(FidelityRow(case, o.basis, o.a_max, o.rho, o.actuation_time, o.settling_time, o.total_move_time, *_thesis_fields(t)))
    return out


def _thesis_fields(t) -> tuple[float, float, float, float]:
    return t.rho, t.actuation_time, t.settling_time, t.total_move_time


def goal_summary(rows: Sequence[FidelityRow]) -> list[dict[str, Any]]:
    """Per case and basis: a_max compared, how many match in rho (x1.3) and in total (3 %), median distances.

    Examples
    --------
    >>> row = FidelityRow("c", "versine", 45.0, 2.0, 1.9, 0.1, 2.0, 2.5, 1.93, 0.1, 2.03)
    >>> s = goal_summary([row])[0]
    >>> s["rho_within"], s["total_within"], round(s["median_rho_ratio"], 2)
    (1, 1, 0.8)
    """
    rows = instances("rows", rows, FidelityRow)
    groups: dict[tuple[str, str], list[FidelityRow]] = {}
    for r in rows:
        groups.setdefault((r.case, r.basis), []).append(r)
    out = []
    for (case, basis), rs in groups.items():
        ratios = sorted(r.rho_ratio for r in rs)
        errors = sorted(r.total_error for r in rs)
        out.append(
            {
                "case": case,
                "basis": basis,
                "a_max_compared": len(rs),
                "rho_within": sum(1 / RHO_FACTOR <= r.rho_ratio <= RHO_FACTOR for r in rs),
                "total_within": sum(abs(r.total_error) <= TOTAL_TOLERANCE for r in rs),
                "median_rho_ratio": _median(ratios),
                "median_total_error": _median(errors),
                "max_abs_total_error": max(abs(e) for e in errors),
            }
        )
    return out


def _median(xs: Sequence[float]) -> float:
    if not xs:
        return math.nan
    n = len(xs)
    return float(xs[n // 2]) if n % 2 else 0.5 * float(xs[n // 2 - 1] + xs[n // 2])
