"""The report's fidelity section: the identified and the calibrated arm side by side against the thesis.

The numbers come from the long runs of ``benchmarks/fidelity_study.py`` and
``benchmarks/fidelity_robust.py``, stored as CSV (and a JSON calibration, a
PNG Pareto figure) in one directory, by default the package's ``data/fidelity``.
:func:`load_fidelity` reads them; :func:`side_by_side_table`,
:func:`goal_table` and :func:`robust_table` lay them out for the page.
"""

from __future__ import annotations

import base64
import csv
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from flexshape.report.tables import Table
from flexshape.validate import InputError

__all__ = ["STORED_RUNS", "FidelitySection", "load_fidelity", "side_by_side_table", "goal_table", "robust_table"]

#: The figure of nominal against worst-case totals beside the CSVs (``docs/figures`` in the docs).
PARETO_FIGURE = "pareto.png"
#: The fidelity runs shipped with the package (written by ``benchmarks/fidelity_study.py`` and ``fidelity_robust.py``).
STORED_RUNS = Path(__file__).resolve().parents[1] / "data" / "fidelity"


def _read_csv(path: Path) -> tuple[dict[str, Any], ...]:
    if not path.exists():
        return ()
    with path.open(newline="") as fh:
        return tuple({k: _number(x) for k, x in row.items()} for row in csv.DictReader(fh))


def _number(x: str) -> Any:
    try:
        return float(x)
    except ValueError:
        return {"True": True, "False": False}.get(x, x)


@dataclass(frozen=True)
class FidelitySection:
    """What the fidelity runs stored: optima per case, goal counts, the robust designs and the calibration."""

    optima: tuple
    goal: tuple
    robust: tuple
    calibration: dict
    pareto_png_base64: str = field(default="", repr=False)

    def __repr__(self) -> str:
        return f"FidelitySection({len(self.optima)} optima, {len(self.goal)} goal rows, {len(self.robust)} robust rows)"

    def case(self, name: str, basis: str) -> list[dict]:
        """The optima of one case and basis, by a_max."""
        return sorted((r for r in self.optima if r["case"] == name and r["basis"] == basis), key=lambda r: r["a_max"])

    @property
    def best_speedup(self) -> float:
        """The largest speed-up of a path-robust LP with a worst case no worse (NaN without one)."""
        gains = [float(r["speedup"]) for r in self.robust if r["speedup"] == r["speedup"]]
        return max(gains) if gains else float("nan")

    @property
    def robust_holds(self) -> int:
        """a_max x basis at which the path-robust LP is >= 10 % faster with a worst case no worse."""
        return sum(bool(r["holds"]) for r in self.robust)


def load_fidelity(directory: str | Path | None = None, figure: str | Path | None = None) -> FidelitySection:
    """Read ``optima.csv``, ``goal.csv``, ``robust_goal.csv`` and ``calibration.json`` from ``directory``.

    ``directory`` defaults to the runs shipped with the package
    (:data:`STORED_RUNS`); ``figure`` is the Pareto PNG (default
    ``directory/pareto.png``).

    >>> load_fidelity().calibration["scale"] > 1.0
    True
    """
    d = STORED_RUNS if directory is None else Path(directory)
    if not (d / "optima.csv").exists():
        raise InputError(f"no fidelity results in {d} (optima.csv missing); run benchmarks/fidelity_study.py")
    cal = json.loads((d / "calibration.json").read_text()) if (d / "calibration.json").exists() else {}
    png = Path(figure) if figure is not None else d / PARETO_FIGURE
    encoded = base64.b64encode(png.read_bytes()).decode("ascii") if png.exists() else ""
    return FidelitySection(_read_csv(d / "optima.csv"), _read_csv(d / "goal.csv"), _read_csv(d / "robust_goal.csv"), cal, encoded)


def side_by_side_table(section: FidelitySection, basis: str) -> Table:
    """Per a_max: the thesis's optimum, the identified plant's and the calibrated plant's (rho, actuation, settling, total)."""
    ident = {r["a_max"]: r for r in section.case("identified", basis)}
    cal = {r["a_max"]: r for r in section.case("calibrated", basis)}
    rows = []
    for a in sorted(set(ident) | set(cal)):
        t = ident.get(a) or cal[a]
        row: list[Any] = [a, t["thesis_rho"], t["thesis_actuation_time"], t["thesis_settling_time"], t["thesis_total_move_time"]]
        for src in (ident, cal):
            r = src.get(a)
            row += [r["rho"], r["actuation_time"], r["settling_time"], r["total_move_time"]] if r else [float("nan")] * 4
        rows.append(tuple(row))
    parts = ("ρ", "actuation (s)", "settling (s)", "total (s)")
    header = ("a_max", *(f"thesis {p}" for p in parts), *(f"identified {p}" for p in parts), *(f"calibrated {p}" for p in parts))
    return Table(header, tuple(rows))


def goal_table(section: FidelitySection) -> Table:
    """Per case and basis: a_max with rho within x1.3 and total within 3 % of the thesis's, and the median distances."""
    rows = tuple(
        (
            g["case"],
            g["basis"],
            int(g["a_max_compared"]),
            int(g["rho_within"]),
            int(g["total_within"]),
            g["median_rho_ratio"],
            g["median_total_error"],
        )
        for g in section.goal
    )
    header = ("case", "basis", "a_max", "ρ within ×1.3", "total within 3 %", "median ρ ratio", "median total error")
    return Table(header, rows, left=2)


def robust_table(section: FidelitySection) -> Table:
    """Per a_max and basis: the thesis method's optimum and the fastest path-robust LP no worse in the worst case."""
    rows = tuple(
        (
            r["basis"],
            r["a_max"],
            r["thesis_rho"],
            r["thesis_nominal"],
            r["thesis_worst"],
            r["lp_scale"],
            r["lp_nominal"],
            r["lp_worst"],
            r["speedup"],
            "yes" if r["holds"] else "no",
        )
        for r in section.robust
    )
    header = (
        "basis",
        "a_max",
        "thesis ρ",
        "thesis nominal (s)",
        "thesis worst (s)",
        "LP scale",
        "LP nominal (s)",
        "LP worst (s)",
        "faster by",
        "≥ 10 %",
    )
    return Table(header, rows, left=1)
