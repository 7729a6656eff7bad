"""The study behind the report, computed once: thesis Chapter 4 in simulation.

:func:`run_study` runs (or reuses, or finishes) the default sweep on the
plant, simulates the bang-bang benchmark and every optimum, compares every
profile family, checks the thesis's trends, and returns a :class:`Study`
holding every table, curve and number the report shows.  The renderer
(:mod:`flexshape.report.render`) computes nothing.

Every call into the plant, the families and the study layers goes through
the small functions at the bottom of this module.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from flexshape import thesis
from flexshape.report.checks import branch_jumps, trend_checks
from flexshape.thesis import THRESHOLD_M_S2
from flexshape.validate import InputError

__all__ = ["BasisStudy", "Benchmark", "ComparisonStudy", "PlantSummary", "Study", "run_study"]

BASIS_SECTIONS = {"ramped-sinusoid": "Ramped sinusoid (Sec. 4.3)", "versine": "Versine (Sec. 4.4)"}
DEFAULT_PLANT_TITLE = "the two-link flexible-joint robot"
DEFAULT_PLANT_DESCRIPTION = (
    "The arm of the thesis (Table 3.1 parameters); the choices the thesis leaves open (link lengths, gains, "
    "start configuration, friction smoothing) are documented in docs/robot.md and the robot TOML."
)


@dataclass(frozen=True)
class PlantSummary:
    """What the report says about the plant: its name, parameters and modes."""

    title: str
    description: str
    parameters: tuple  # (label, value text) pairs
    modes_rad_s: tuple  # the modes the shaped profiles use (start configuration), rad/s
    magnitudes_rad_s: tuple  # |λ| of each mode, rad/s
    damping_ratios: tuple
    mode_curve: Any = field(repr=False, compare=False)  # ModeResult over the configuration range (Fig. 3.4)
    distance: float = thesis.MOTOR_MOVE  # motor move, rad
    link_move: float = thesis.LINK_MOVE  # rad
    control_rate_hz: float = thesis.CONTROL_RATE_HZ
    threshold: float = thesis.THRESHOLD_M_S2  # settling threshold of the plant's metric
    threshold_unit: str = "m/s²"

    @property
    def damping_range(self) -> tuple[float, float]:
        """Smallest and largest damping ratio of the modes."""
        return float(min(self.damping_ratios)), float(max(self.damping_ratios))


@dataclass(frozen=True)
class Benchmark:
    """The bang-bang move on the plant beside the thesis's measurement (Sec. 4.2)."""

    a_max: float
    metrics: Any  # MoveMetrics
    thesis: thesis.BenchmarkMove
    move: Any = field(repr=False, compare=False)  # the simulated move, for its figures
    threshold: float = THRESHOLD_M_S2


@dataclass(frozen=True)
class BasisStudy:
    """One basis: its optima beside the thesis table, the moves there, branch jumps."""

    basis: str
    title: str
    optima: tuple  # Optimum, sorted by a_max
    thesis_rows: tuple  # ThesisOptimum of Table 4.1 / 4.2
    moves: tuple = field(repr=False, compare=False)  # simulated move at each optimum, aligned with optima
    jumps: tuple = ()  # BranchJump
    band: float = 0.0
    v_max: float | None = None

    @property
    def total_range(self) -> tuple[float, float]:
        """Shortest and longest optimal total move time, s."""
        totals = [o.total_move_time for o in self.optima]
        return float(min(totals)), float(max(totals))

    def thesis_at(self, a_max: float):
        """The thesis row at ``a_max``, or None."""
        return next((t for t in self.thesis_rows if t.a_max == a_max), None)

    @property
    def vs_thesis(self) -> tuple[float, float] | None:
        """Mean relative difference of the optimal totals and median ratio of ρ, over the shared a_max."""
        pairs = [(o, self.thesis_at(o.a_max)) for o in self.optima]
        pairs = [(o, t) for o, t in pairs if t is not None]
        if not pairs:
            return None
        return (float(np.mean([o.total_move_time / t.total_move_time - 1 for o, t in pairs])),
                float(np.median([o.rho / t.rho for o, t in pairs])))

    @property
    def optima_at_jump(self) -> int:
        """How many optima sit at the first ρ after a branch jump."""
        return sum(1 for o in self.optima if any(j.a_max == o.a_max and abs(j.rho - o.rho) < 1e-9 for j in self.jumps))


@dataclass(frozen=True)
class ComparisonStudy:
    """Every family on the same plant and move, the verdicts, and the sensitivity curves."""

    comparison: Any = field(repr=False, compare=False)  # flexshape.study.compare.Comparison
    verdicts: tuple = ()
    a_max_values: tuple = ()
    sensitivity_a_max: float = 0.0
    sensitivity: tuple = field(default=(), repr=False, compare=False)  # SensitivityCurve, labelled by family
    matched_band: float = 0.15
    versine_v_max: float = thesis.VERSINE_V_MAX

    @property
    def met(self) -> list:
        """The verdicts that meet the 10 % target."""
        return [d for d in self.verdicts if d["meets_10_percent"]]


@dataclass(frozen=True)
class Study:
    """Everything the report shows, computed by :func:`run_study`."""

    store: Path
    points_done: int
    points_total: int
    swept: bool  # True when this study computed sweep points
    elapsed_s: float
    plant: PlantSummary
    bang_bang: Benchmark
    bases: tuple  # BasisStudy per basis
    checks: tuple  # TrendCheck
    comparison: ComparisonStudy | None
    results: np.ndarray = field(repr=False, compare=False)  # every stored sweep point
    harmonics: int = 20
    versine_v_max: float = thesis.VERSINE_V_MAX  # rad/s, Sec. 4.4.1
    bands: dict = field(default_factory=lambda: dict(thesis.BAND))  # relative half-width per basis
    points_per_mode: int = thesis.POINTS_PER_MODE
    thesis_settling_range: tuple = (0.0, 0.0)  # s, over Tables 4.1 and 4.2
    thesis_versine_actuation_range: tuple = (0.0, 0.0)  # s, Table 4.2
    actuation_match: float | None = None  # largest |ours / thesis - 1| of the actuation at the thesis's (a_max, ρ)

    def __repr__(self) -> str:
        return (f"Study(plant={self.plant.title!r}, points={self.points_done}/{self.points_total}, "
                f"bases={[b.basis for b in self.bases]}, optima={len(self.optima)}, "
                f"checks held={sum(c.holds for c in self.checks)}/{len(self.checks)})")

    @property
    def optima(self) -> list:
        """Every optimum, basis by basis."""
        return [o for b in self.bases for o in b.optima]

    def to_dict(self) -> dict:
        """The study as JSON-ready data (what ``flexshape report --json`` prints, beside html and tables)."""
        bb = self.bang_bang
        return {
            "store": str(self.store),
            "plant": self.plant.title,
            "points_done": self.points_done,
            "points_total": self.points_total,
            "swept": self.swept,
            "elapsed_s": self.elapsed_s,
            "optimal": [o.record() for o in self.optima],
            "checks": [c.to_dict() for c in self.checks],
            "bang_bang": {"a_max": bb.a_max, **bb.metrics.as_dict()},
            "verdicts": list(self.comparison.verdicts) if self.comparison else [],
        }


def run_study(
    store: str | Path,
    *,
    plant=None,
    workers: int | None = None,
    progress: bool = False,
    compare_a_max: Sequence[float] | None = (30.0, 45.0, 60.0, 75.0),
) -> Study:
    """Run, reuse or finish the default sweep in ``store`` and compute everything the report shows.

    Parameters
    ----------
    store : path
        SQLite sweep store.  An existing store is reused as it is (any grid)
        and an interrupted default study in it is finished; a missing one is
        filled with the default thesis study.
    plant : RobotParameters, optional
        Default: the built-in robot.  A store made for another plant is an
        :class:`~flexshape.validate.InputError`, and the store is not touched.
    workers : int, optional
        Sweep worker processes (default: all cores).
    progress : bool
        Show progress bars.
    compare_a_max : sequence of float, optional
        Peak accelerations (rad/s²) of the family comparison; empty or None
        leaves the comparison out.

    Returns
    -------
    Study

    Notes
    -----
    The optimum for each a_max is the ρ with the least total move time
    (actuation plus settling below the threshold of Sec. 4.1).
    """
    t0 = time.perf_counter()
    store = Path(store)
    plant = _default_plant() if plant is None else plant
    swept, done, total = _sweep(store, plant, workers, progress)
    results, optima = _load(store)
    if not optima:
        raise InputError(f"the store {store} holds no usable (settled) point to report on")
    summary = _plant_summary(plant)
    bb = _bang_bang(plant, summary.threshold)
    bases = tuple(
        BasisStudy(
            basis,
            BASIS_SECTIONS.get(basis, basis),
            tuple(mine),
            tuple(thesis.thesis_optima(basis)) if basis in thesis.THESIS_TABLES else (),
            tuple(_optimum_moves(mine, plant, summary)),
            tuple(branch_jumps(results, basis)),
            thesis.BAND.get(basis, 0.0),
            _v_max(basis),
        )
        for basis in dict.fromkeys(o.basis for o in optima)
        for mine in [sorted((o for o in optima if o.basis == basis), key=lambda o: o.a_max)]
    )
    checks = tuple(trend_checks(optima, bb.metrics.total_move_time))
    comparison = _compare(plant, summary, store, tuple(compare_a_max), progress) if compare_a_max else None
    settling = [t.settling_time for b in thesis.THESIS_TABLES for t in thesis.thesis_optima(b)]
    versine = [t.actuation_time for t in thesis.thesis_optima("versine")]
    return Study(
        store, done, total, swept, time.perf_counter() - t0, summary, bb, bases, checks, comparison, results,
        thesis_settling_range=(min(settling), max(settling)),
        thesis_versine_actuation_range=(min(versine), max(versine)),
        actuation_match=_actuation_match(summary),
    )


def _v_max(basis: str) -> float | None:
    """The velocity limit a basis is designed with (the versine's, Sec. 4.4.1)."""
    return thesis.VERSINE_V_MAX if basis == "versine" else None


# The calls into the plant, the families and the study layers.


def _default_plant():
    from flexshape.plants.arm.model import load_robot

    return load_robot()


def _sweep(store: Path, plant, workers, progress: bool) -> tuple[bool, int, int]:
    """Reuse ``store``, finish it if it is an interrupted default study, or run that study into it.

    Returns whether points were computed, and the points done and in the grid.
    A store made for another plant is an error: its results would not
    describe the plant the report is about.
    """
    from flexshape.study.sweep.grid import THESIS_EVALUATOR, thesis_spec
    from flexshape.study.sweep.runner import run_sweep
    from flexshape.study.sweep.store import read_info

    spec = thesis_spec(robot=plant, evaluator=THESIS_EVALUATOR)
    swept = True
    if store.exists():
        info = read_info(store)
        if info.robot_hash != spec.robot_hash:
            raise InputError(f"the store {store} was made for another robot than the one reported on; use another --store")
        if info.spec_hash != spec.identity_hash() or info.points_done >= spec.size:
            swept = False
        else:
            run_sweep(spec, store, resume=True, workers=workers, progress=progress)
    else:
        run_sweep(spec, store, workers=workers, progress=progress)
    info = read_info(store)
    return swept, info.points_done, _spec_size(info.spec, info.points_done)


def _spec_size(spec: dict, default: int) -> int:
    """Number of grid points of a stored spec (its canonical JSON form)."""
    try:
        return sum(len(b["rho"]) for b in spec["bases"]) * len(spec["a_max"])
    except (KeyError, TypeError):
        return default


def _load(store: Path):
    """Every stored point as a structured array, and the optimum per basis and a_max."""
    from flexshape.study.sweep.optima import find_optima, load_results
    from flexshape.study.sweep.store import read_results

    return load_results(store), find_optima(read_results(store))


def _plant_summary(robot) -> PlantSummary:
    """Name, parameter table and modes of the plant (the arm: Eq. 3.35-3.41 and Fig. 3.4)."""
    from flexshape.plants.arm.modes import default_modes_rad_s, robot_modes
    from flexshape.plants.metrics import ResidualMetric

    start = robot_modes(robot, robot.start_theta2)
    params = (
        ("link lengths R1, R2 (m)", f"{robot.R1:g}, {robot.R2:g}"),
        ("gear ratio r", f"{robot.r:g}"),
        ("stiffness k5, k6 (N m/rad)", f"{robot.k5:g}, {robot.k6:g}"),
        ("p1, p2, p3 (kg m²)", f"{robot.p1:g}, {robot.p2:g}, {robot.p3:g}"),
        ("gains Kp (1/s²), Kv (1/s)", f"{_pair(robot.gains.kp)}; {_pair(robot.gains.kv)}"),
        ("controller rate (Hz)", f"{robot.gains.rate_hz:g}"),
        ("torque limits (N m)", f"{robot.torque_limit_1:g}, {robot.torque_limit_2:g}"),
    )
    metric = getattr(robot, "metric", None) or ResidualMetric(threshold=thesis.THRESHOLD_M_S2)
    return PlantSummary(
        title=getattr(robot, "name", None) or DEFAULT_PLANT_TITLE,
        description=getattr(robot, "description", None) or DEFAULT_PLANT_DESCRIPTION,
        parameters=params,
        modes_rad_s=tuple(float(w) for w in default_modes_rad_s(robot)),
        magnitudes_rad_s=tuple(float(w) for w in start.magnitudes_rad_s[0]),
        damping_ratios=tuple(float(z) for z in start.damping_ratios[0]),
        mode_curve=robot_modes(robot, np.linspace(-np.pi / 2, np.pi / 2, 61)),
        distance=float(robot.motor_move),
        link_move=float(robot.link_move),
        control_rate_hz=float(robot.gains.rate_hz),
        threshold=float(metric.threshold),
    )


def _pair(values) -> str:
    return ", ".join(f"{float(x):g}" for x in values)


def _bang_bang(robot, threshold: float) -> Benchmark:
    from flexshape.families.elementary import bang_bang
    from flexshape.plants.arm.metrics import simulate_move

    move = simulate_move(bang_bang(robot.motor_move, thesis.BANG_BANG_A_MAX), robot, threshold=threshold)
    return Benchmark(thesis.BANG_BANG_A_MAX, move.metrics, thesis.BANG_BANG, move, move.threshold)


def _profile(basis: str, a_max: float, rho: float, summary: PlantSummary):
    from flexshape.families.table import get_profile

    kw = {"v_max": _v_max(basis)} if _v_max(basis) is not None else {}
    return get_profile(basis, summary.distance, a_max, modes_rad_s=list(summary.modes_rad_s), rho=rho, **kw)


def _optimum_moves(optima: Sequence, robot, summary: PlantSummary) -> list:
    from flexshape.plants.arm.metrics import simulate_move

    return [simulate_move(_profile(o.basis, o.a_max, o.rho, summary), robot, threshold=summary.threshold) for o in optima]


def _actuation_match(summary: PlantSummary) -> float | None:
    """Largest relative difference of our actuation time from the thesis's at each (a_max, ρ) of Tables 4.1/4.2."""
    errors = [
        abs(_profile(basis, t.a_max, t.rho, summary).duration / t.actuation_time - 1)
        for basis in thesis.THESIS_TABLES
        for t in thesis.thesis_optima(basis)
    ]
    return max(errors) if errors else None


def _compare(robot, summary: PlantSummary, store: Path, a_max_values: tuple, progress: bool) -> ComparisonStudy:
    from dataclasses import replace

    from flexshape.families.sensitivity import sensitivity_curves
    from flexshape.study.compare import MATCHED_BAND, compare_families

    comp = compare_families(robot, a_max_values, store=store, threshold=summary.threshold, progress=progress)
    a_mid = a_max_values[len(a_max_values) // 2]
    curves = tuple(
        replace(c, label=fam)  # the family, not the profile's kind (a trapezoid without v_max is a bang-bang)
        for (fam, a), prof in comp.profiles.items()
        if a == a_mid
        for c in sensitivity_curves(prof, list(summary.modes_rad_s), a_max=a_mid)
    )
    return ComparisonStudy(comp, tuple(comp.verdicts()), a_max_values, a_mid, curves, MATCHED_BAND, thesis.VERSINE_V_MAX)
