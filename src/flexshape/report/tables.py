"""The report's tables from a :class:`~flexshape.report.study.Study`: one header and rows each.

The same rows go into the HTML page and into the CSV files beside it.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "Table",
    "arm_path_table",
    "bang_bang_table",
    "comparison_table",
    "mode_table",
    "optimal_table",
    "plant_table",
    "sweep_table",
    "verdict_table",
]

_NAN = float("nan")


@dataclass(frozen=True)
class Table:
    """A header and its rows; the first ``left`` columns are text (left aligned)."""

    header: tuple
    rows: tuple
    left: int = 0
    csv_header: tuple = ()  # the CSV's column names when they differ from the page's

    @property
    def csv_columns(self) -> tuple:
        """Column names for the CSV file."""
        return self.csv_header or self.header

    def __repr__(self) -> str:
        return f"Table({len(self.header)} columns, {len(self.rows)} rows)"


def plant_table(study) -> Table:
    """The plant's parameters."""
    return Table(("parameter", "value"), tuple(study.plant.parameters), left=2)


def mode_table(study) -> Table:
    """The plant's modes at the start configuration (Eq. 3.35-3.41)."""
    p = study.plant
    rows = tuple((k + 1, w, m, z) for k, (w, m, z) in enumerate(zip(p.modes_rad_s, p.magnitudes_rad_s, p.damping_ratios, strict=True)))
    return Table(("mode", "ω (Im λ, rad/s)", "|λ| (rad/s)", "ζ"), rows)


def bang_bang_table(study) -> Table:
    """The simulated bang-bang move beside the thesis's measurement (Sec. 4.2)."""
    m, t = study.bang_bang.metrics, study.bang_bang.thesis
    rows: tuple = (("simulation", m.actuation_time, m.settling_time, m.total_move_time, m.peak_residual_acceleration),)
    if t is not None:  # the thesis measured it on its arm only
        rows += (("thesis experiment (Sec. 4.2)", t.actuation_time, t.settling_time, t.total_move_time, _NAN),)
    header = ("source", "actuation (s)", "settling (s)", "total (s)", "peak residual (m/s²)")
    csv = ("source", "actuation_time_s", "settling_time_s", "total_move_time_s", "peak_residual_m_s2")
    return Table(header, rows, left=1, csv_header=csv)


def optimal_table(basis_study) -> Table:
    """The optimal ρ for each a_max beside Table 4.1 / 4.2."""
    rows = []
    for o in basis_study.optima:
        t = basis_study.thesis_at(o.a_max)
        tr = (t.rho, t.actuation_time, t.settling_time, t.total_move_time) if t else (_NAN,) * 4
        rows.append((o.a_max, o.rho, o.actuation_time, o.settling_time, o.total_move_time, *tr))
    header = ("a_max", "ρ", "actuation (s)", "settling (s)", "total (s)", "thesis ρ", "thesis actuation", "thesis settling", "thesis total")
    return Table(header, tuple(rows))


def comparison_table(comp) -> Table:
    """Every family at every a_max, nominal and worst case."""
    rows = tuple(
        (
            r.family,
            r.a_max,
            r.rho if r.rho is not None else "",
            r.actuation_time,
            r.settling_time,
            r.total_move_time,
            r.worst_case_total_move_time,
            r.worst_case_variation,
            r.peak_residual_acceleration,
        )
        for r in comp.comparison.results
    )
    header = (
        "family",
        "a_max",
        "ρ",
        "actuation (s)",
        "settling (s)",
        "total (s)",
        "worst-case total (s)",
        "worst case",
        "peak residual (m/s²)",
    )
    return Table(header, rows, left=1)


def verdict_table(comp) -> Table:
    """Per a_max: the thesis's best, the best family as robust, and the fastest."""
    rows = tuple(
        (
            d["a_max"],
            d["thesis_family"],
            d["thesis_total_move_time"],
            d["thesis_worst_case_total_move_time"],
            d["best_family"],
            d["best_total_move_time"],
            f"{d['gain']:+.1%}",
            d["fastest_family"],
            d["fastest_total_move_time"],
            d["fastest_worst_case_total_move_time"],
            d["matched_limit_actuation_s"] if d["matched_limit_actuation_s"] is not None else _NAN,
        )
        for d in comp.verdicts
    )
    header = (
        "a_max",
        "thesis best",
        "total",
        "worst case",
        "best as robust",
        "total",
        "gain",
        "fastest",
        "total",
        "its worst case",
        "LP limit (s)",
    )
    return Table(header, rows)


def sweep_table(study) -> Table:
    """Every stored sweep point, one column per stored field."""
    res = study.results
    names = tuple(res.dtype.names)
    rows = tuple(tuple(r[n].item() if hasattr(r[n], "item") else r[n] for n in names) for r in res)
    return Table(names, rows)


def arm_path_table(paths) -> Table:
    """The arm's three paths between the same end points, same shaping and a_max (Sec. 5.3)."""
    rows = tuple(
        (
            r.path,
            r.actuation_time,
            r.settling_time,
            r.total_move_time,
            r.peak_residual_acceleration,
            r.peak_motor_acceleration,
            r.endpoint_path_length,
            r.slow_mode_travel,
        )
        for r in paths.rows
    )
    header = (
        "path",
        "actuation (s)",
        "settling (s)",
        "total (s)",
        "peak residual (m/s²)",
        "peak motor a (rad/s²)",
        "endpoint path (m)",
        "slow-mode travel",
    )
    csv = (
        "path",
        "actuation_time_s",
        "settling_time_s",
        "total_move_time_s",
        "peak_residual_m_s2",
        "peak_motor_acceleration_rad_s2",
        "endpoint_path_m",
        "slow_mode_travel",
    )
    return Table(header, rows, left=1, csv_header=csv)
