"""The optimal rho of a sweep, and its stored results as numpy arrays for figures.

For each basis and a_max the optimum is the rho with the least total move
time among points that computed and settled; ties go to the smaller rho.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, fields
from itertools import groupby
from pathlib import Path

import numpy as np

from flexshape.study.sweep.grid import PointResult
from flexshape.study.sweep.store import read_results
from flexshape.thesis import THESIS_TABLES, ThesisOptimum, thesis_optima
from flexshape.validate import instances, nonnegative

__all__ = ["Optimum", "OptimumComparison", "compare_with_thesis", "find_optima", "load_results", "results_array"]


@dataclass(frozen=True)
class Optimum:
    """The best rho for one basis and a_max.

    ``at_edge`` is True when that rho is the smallest or largest rho swept
    for this basis and a_max, i.e. the true optimum may lie outside the range.
    ``candidates`` is how many usable points were compared.
    """

    basis: str
    a_max: float
    rho: float
    actuation_time: float
    settling_time: float
    total_move_time: float
    at_edge: bool
    candidates: int

    def record(self) -> dict:
        """The optimum as a plain dict (JSON-ready)."""
        return asdict(self)


def _usable(r: PointResult) -> bool:
    return r.status == "ok" and r.settled is not False and math.isfinite(r.total_move_time)


def find_optima(results: Iterable[PointResult], *, tie_tolerance: float = 0.0) -> list[Optimum]:
    """The optimal rho for each (basis, a_max) that has a usable point.

    Parameters
    ----------
    results : iterable of PointResult
        Sweep results, in any order.
    tie_tolerance : float
        Totals within this many seconds of the least are ties; the smallest
        such rho wins.  0 means exact ties only.

    Returns
    -------
    list of Optimum
        Ordered by basis, then a_max.
    """
    tol = nonnegative("tie_tolerance", tie_tolerance)
    results = instances("results", results, PointResult, "PointResult")
    ordered = sorted(results, key=lambda r: (r.basis, r.a_max, r.rho))
    out = []
    for (basis, a_max), group in groupby(ordered, key=lambda r: (r.basis, r.a_max)):
        rows = list(group)
        usable = [r for r in rows if _usable(r)]
        if not usable:
            continue
        least = min(r.total_move_time for r in usable)
        best = next(r for r in usable if r.total_move_time <= least + tol)
        edge = best.rho in (rows[0].rho, rows[-1].rho)
        out.append(Optimum(basis, a_max, best.rho, best.actuation_time, best.settling_time, best.total_move_time, edge, len(usable)))
    return out


def results_array(results: Sequence[PointResult]) -> np.ndarray:
    """Results as a numpy structured array, one field per :class:`PointResult` field.

    Text fields are unicode strings, ``settled`` and ``torque_saturated`` are
    int8 (1, 0, or -1 for unknown), every other field is float64.
    """
    results = instances("results", results, PointResult, "PointResult")
    names = [f.name for f in fields(PointResult)]
    dtype = [(n, _field_dtype(n, results)) for n in names]
    rows = [tuple(_field_value(n, getattr(r, n)) for n in names) for r in results]
    return np.array(rows, dtype=dtype)


def load_results(path: str | Path, basis: str | None = None) -> np.ndarray:
    """Every stored point of ``path`` (optionally one basis) as a structured array.

    Rows are ordered by basis, a_max, rho; select e.g. one curve with
    ``a[(a["basis"] == "versine") & (a["a_max"] == 50.0)]``.
    """
    return results_array(read_results(path, basis))


_TEXT = ("basis", "status", "solver_status", "error")
_FLAGS = ("settled", "torque_saturated")


def _field_dtype(name: str, results: Sequence[PointResult]) -> str:
    if name in _TEXT:
        width = max((len(getattr(r, name)) for r in results), default=1)
        return f"U{max(width, 1)}"
    return "i1" if name in _FLAGS else "f8"


def _field_value(name: str, value):
    if name in _FLAGS:
        return -1 if value is None else int(bool(value))
    return value


@dataclass(frozen=True)
class OptimumComparison:
    """Our optimum for one basis and a_max beside the thesis's (None if it has no row)."""

    ours: Optimum
    thesis: ThesisOptimum | None


def compare_with_thesis(optima: Sequence[Optimum]) -> list[OptimumComparison]:
    """Pair each optimum with the thesis row of the same basis and a_max."""
    optima = instances("optima", optima, Optimum, "Optimum")
    tables: dict[str, dict[float, ThesisOptimum]] = {}
    out = []
    for o in optima:
        if o.basis not in tables:
            tables[o.basis] = {t.a_max: t for t in thesis_optima(o.basis)} if o.basis in THESIS_TABLES else {}
        out.append(OptimumComparison(o, tables[o.basis].get(o.a_max)))
    return out
