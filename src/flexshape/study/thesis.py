"""The thesis's experimental optima (Tables 4.1 and 4.2), shipped as package data."""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from importlib import resources
from typing import Optional, Sequence, TYPE_CHECKING

from flexshape.validate import InputError

if TYPE_CHECKING:  # pragma: no cover
    from flexshape.study.sweep.optima import Optimum

__all__ = ["OptimumComparison", "ThesisOptimum", "compare_with_thesis", "thesis_optima"]

_FILES = {
    "ramped-sinusoid": "table_4_1_ramped_sinusoid.csv",
    "versine": "table_4_2_versine.csv",
}


@dataclass(frozen=True)
class ThesisOptimum:
    """One row of Table 4.1 or 4.2 (measured on the physical arm)."""

    basis: str
    a_max: float
    rho: float
    actuation_time: float
    settling_time: float
    total_move_time: float


def thesis_optima(basis: str) -> list[ThesisOptimum]:
    """The thesis table for ``basis`` ("ramped-sinusoid" is 4.1, "versine" is 4.2)."""
    if basis not in _FILES:
        raise InputError(f"no thesis table for basis {basis!r}; expected one of {', '.join(_FILES)}")
    text = resources.files("flexshape").joinpath("data", _FILES[basis]).read_text()
    rows = csv.DictReader(io.StringIO(text))
    return [
        ThesisOptimum(
            basis,
            float(r["a_max_rad_s2"]),
            float(r["rho"]),
            float(r["actuation_time_s"]),
            float(r["settling_time_s"]),
            float(r["total_move_time_s"]),
        )
        for r in rows
    ]


@dataclass(frozen=True)
class OptimumComparison:
    """Our optimum for one basis and a_max beside the thesis's (None if it has no row)."""

    ours: "Optimum"
    thesis: Optional[ThesisOptimum]


def compare_with_thesis(optima: Sequence["Optimum"]) -> list[OptimumComparison]:
    """Pair each optimum with the thesis row of the same basis and a_max."""
    tables: dict[str, dict[float, ThesisOptimum]] = {}
    out = []
    for o in optima:
        if o.basis not in tables:
            tables[o.basis] = {t.a_max: t for t in thesis_optima(o.basis)} if o.basis in _FILES else {}
        out.append(OptimumComparison(o, tables[o.basis].get(o.a_max)))
    return out
