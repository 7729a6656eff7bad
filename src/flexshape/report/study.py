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
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from flexshape import thesis
from flexshape.families.elementary import bang_bang
from flexshape.families.sensitivity import sensitivity_curves
from flexshape.families.table import FAMILIES, get_profile
from flexshape.plants.arm.plant import ArmPlant
from flexshape.plants.base import ConfigurablePlant, DescribedPlant, Plant, PlantDescription, mode_curve
from flexshape.plants.defaults import study_defaults
from flexshape.plants.evaluate import simulate_move
from flexshape.plants.loading import default_plant
from flexshape.plants.path import with_end_modes
from flexshape.report.checks import branch_jumps, trend_checks
from flexshape.report.fidelity import load_fidelity
from flexshape.study.compare import MATCHED_BAND, compare_families
from flexshape.study.paths import PathComparison, compare_arm_paths
from flexshape.study.sweep.grid import THESIS_EVALUATOR, thesis_spec
from flexshape.study.sweep.optima import find_optima, load_results
from flexshape.study.sweep.runner import run_sweep
from flexshape.study.sweep.store import read_info, read_results
from flexshape.thesis import THRESHOLD_M_S2
from flexshape.validate import InputError

__all__ = ["BasisStudy", "Benchmark", "ComparisonStudy", "PlantSummary", "Study", "run_study"]

BASIS_SECTIONS = {"ramped-sinusoid": "Ramped sinusoid (Sec. 4.3)", "versine": "Versine (Sec. 4.4)"}


@dataclass(frozen=True)
class PlantSummary:
    """What the report says about the plant: its name, parameters and modes."""

    title: str
    description: str
    parameters: tuple  # (label, value text) pairs
    modes_rad_s: tuple  # the modes the shaped profiles use (start configuration), rad/s
    magnitudes_rad_s: tuple  # |λ| of each mode, rad/s
    damping_ratios: tuple
    mode_curve: Any = field(repr=False, compare=False)  # ModeCurve over the configuration range (Fig. 3.4), or None
    distance: float  # the default move, in the plant's position unit
    move: str  # the move in words
    threshold: float  # settling threshold of the plant's metric
    threshold_unit: str
    drawer: Any = field(default=None, repr=False, compare=False)  # the plant, when it draws its own responses
    end_modes_rad_s: tuple = ()  # the modes at the end of the move (per-segment versine), rad/s; () without configurations

    @property
    def damping_range(self) -> tuple[float, float]:
        """Smallest and largest damping ratio of the modes."""
        return float(min(self.damping_ratios)), float(max(self.damping_ratios))


@dataclass(frozen=True)
class Benchmark:
    """The bang-bang move on the plant beside the thesis's measurement (Sec. 4.2)."""

    a_max: float
    metrics: Any  # MoveMetrics
    thesis: thesis.BenchmarkMove | None  # the thesis's measurement, when it is this plant's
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
        return (
            float(np.mean([o.total_move_time / t.total_move_time - 1 for o, t in pairs])),
            float(np.median([o.rho / t.rho for o, t in pairs])),
        )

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
    paths: PathComparison | None = field(default=None, repr=False, compare=False)  # the arm's three paths (Sec. 5.3), arm only
    fidelity: Any = None  # FidelitySection: the identified and calibrated plants against the thesis, when given

    def __repr__(self) -> str:
        return (
            f"Study(plant={self.plant.title!r}, points={self.points_done}/{self.points_total}, "
            f"bases={[b.basis for b in self.bases]}, optima={len(self.optima)}, "
            f"checks held={sum(c.holds for c in self.checks)}/{len(self.checks)})"
        )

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
            "bang_bang": {"a_max": bb.a_max, **bb.metrics.to_dict()},
            "verdicts": list(self.comparison.verdicts) if self.comparison else [],
            "arm_paths": self.paths.to_dict() if self.paths is not None else None,
        }


def run_study(
    store: str | Path,
    *,
    plant=None,
    workers: int | None = None,
    progress: bool = False,
    compare_a_max: Sequence[float] | str | None = "plant",
    fidelity_dir: str | Path | None = None,
) -> Study:
    """Run, reuse or finish the default sweep in ``store`` and compute everything the report shows.

    Parameters
    ----------
    store : path
        SQLite sweep store.  An existing store is reused as it is (any grid)
        and an interrupted default study in it is finished; a missing one is
        filled with the default thesis study.
    plant : Plant, optional
        Default: the built-in arm.  A store made for another plant is an
        :class:`~flexshape.validate.InputError`, and the store is not touched.
    workers : int, optional
        Sweep worker processes (default: all cores).
    progress : bool
        Show progress bars.
    compare_a_max : sequence of float, optional
        Peak accelerations of the family comparison; ``"plant"`` (default)
        the plant's (:func:`flexshape.plants.defaults.study_defaults`: 30,
        45, 60, 75 rad/s² on the arm); empty or None leaves the comparison out.
    fidelity_dir : path, optional
        Stored fidelity runs (:func:`flexshape.report.fidelity.load_fidelity`); default: the
        runs shipped with the package when the plant is the built-in arm.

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
    bb = _bang_bang(plant)
    figures = study_defaults(plant).thesis_figures  # the thesis's measurements are this plant's
    if compare_a_max == "plant":
        compare_a_max = study_defaults(plant).a_max_values
    bases = tuple(
        BasisStudy(
            basis,
            BASIS_SECTIONS.get(basis, basis),
            tuple(mine),
            tuple(thesis.thesis_optima(basis)) if basis in thesis.THESIS_TABLES and figures else (),
            tuple(_optimum_moves(mine, plant, summary)),
            tuple(branch_jumps(results, basis)),
            thesis.BAND.get(basis, 0.0),
            _v_max(basis, plant),
        )
        for basis in dict.fromkeys(o.basis for o in optima)
        for mine in [sorted((o for o in optima if o.basis == basis), key=lambda o: o.a_max)]
    )
    checks = tuple(trend_checks(optima, bb.metrics.total_move_time))
    comparison = _compare(plant, summary, store, tuple(compare_a_max), progress) if compare_a_max else None
    settling = [t.settling_time for b in thesis.THESIS_TABLES for t in thesis.thesis_optima(b)]
    versine = [t.actuation_time for t in thesis.thesis_optima("versine")]
    return Study(
        store,
        done,
        total,
        swept,
        time.perf_counter() - t0,
        summary,
        bb,
        bases,
        checks,
        comparison,
        results,
        versine_v_max=study_defaults(plant).v_max,
        thesis_settling_range=(min(settling), max(settling)),
        thesis_versine_actuation_range=(min(versine), max(versine)),
        actuation_match=_actuation_match(summary) if figures else None,
        paths=_paths(plant),
        fidelity=_fidelity(plant, fidelity_dir),
    )


def _fidelity(plant: Plant, directory: str | Path | None):
    """The fidelity section: the given runs, else the stored ones when the plant is the built-in arm."""
    if directory is not None:
        return load_fidelity(directory)
    return load_fidelity() if plant.identity() == default_plant().identity() else None


def _paths(plant: Plant) -> PathComparison | None:
    """The arm's path comparison at the thesis's a_max = 45 rad/s² (about a second); other plants have no plane."""
    return compare_arm_paths(plant, 45.0) if isinstance(plant, ArmPlant) else None


def _v_max(basis: str, plant: Plant | None = None) -> float | None:
    """The velocity limit a basis is designed with: the plant's for one designed with a limit (the versine, Sec. 4.4.1)."""
    limit = FAMILIES[basis].default_v_max if basis in FAMILIES else None
    return study_defaults(plant).v_max if limit is not None and plant is not None else limit


# The calls into the plant, the families and the study layers.


def _default_plant() -> Plant:
    return default_plant()


def _sweep(store: Path, plant, workers, progress: bool) -> tuple[bool, int, int]:
    """Reuse ``store``, finish it if it is an interrupted default study, or run that study into it.

    Returns whether points were computed, and the points done and in the grid.
    A store made for another plant is an error: its results would not
    describe the plant the report is about.
    """
    spec = thesis_spec(plant=plant, evaluator=THESIS_EVALUATOR)
    swept = True
    if store.exists():
        info = read_info(store)
        if info.plant_id != spec.plant_id:
            raise InputError(f"the store {store} was made for another plant than the one reported on; use another --store")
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
    return load_results(store), find_optima(read_results(store))


def _plant_summary(plant: Plant) -> PlantSummary:
    """Name, parameter table and modes of the plant, and its mode chart when it has a configuration."""
    described = isinstance(plant, DescribedPlant)
    about = plant.describe() if isinstance(plant, DescribedPlant) else PlantDescription(plant.name, "")
    start = plant.modes()
    curve = None
    if isinstance(plant, ConfigurablePlant):
        lo, hi = plant.configuration_range
        curve = mode_curve(plant, np.linspace(lo, hi, 61))
    metric = plant.metric
    return PlantSummary(
        title=about.title,
        description=about.summary,
        parameters=about.parameters,
        modes_rad_s=tuple(float(w) for w in start.frequencies_rad_s),
        magnitudes_rad_s=tuple(float(w) for w in start.natural_frequencies_rad_s),
        damping_ratios=tuple(float(z) for z in start.damping_ratios),
        mode_curve=curve,
        distance=float(plant.distance),
        move=about.move or f"{plant.distance:g}",
        threshold=float(metric.threshold),
        threshold_unit=str(metric.unit).replace("^2", "²"),
        drawer=plant if described else None,
        end_modes_rad_s=tuple(with_end_modes(plant, {"segment_tuning": "per-segment"}).get("end_modes_rad_s", ())),
    )


def _bang_bang(plant: Plant) -> Benchmark:
    defaults = study_defaults(plant)
    move = simulate_move(plant, bang_bang(plant.distance, defaults.benchmark_a_max))
    measured = thesis.BANG_BANG if defaults.thesis_figures else None
    return Benchmark(defaults.benchmark_a_max, move.metrics, measured, move, move.threshold)


def _profile(basis: str, a_max: float, rho: float, summary: PlantSummary, plant: Plant | None = None):
    kw: dict = {"v_max": _v_max(basis, plant)} if _v_max(basis, plant) is not None else {}
    if summary.end_modes_rad_s and "segment_tuning" in FAMILIES[basis].options:
        kw.update(segment_tuning="per-segment", end_modes_rad_s=list(summary.end_modes_rad_s))  # as the sweep shapes it
    return get_profile(basis, summary.distance, a_max, modes_rad_s=list(summary.modes_rad_s), rho=rho, **kw)


def _optimum_moves(optima: Sequence, plant: Plant, summary: PlantSummary) -> list:
    return [simulate_move(plant, _profile(o.basis, o.a_max, o.rho, summary, plant)) for o in optima]


def _actuation_match(summary: PlantSummary) -> float | None:
    """Largest relative difference of our actuation time from the thesis's at each (a_max, ρ) of Tables 4.1/4.2."""
    errors = [
        abs(_profile(basis, t.a_max, t.rho, summary).duration / t.actuation_time - 1)
        for basis in thesis.THESIS_TABLES
        for t in thesis.thesis_optima(basis)
    ]
    return max(errors) if errors else None


def _compare(plant: Plant, summary: PlantSummary, store: Path, a_max_values: tuple, progress: bool) -> ComparisonStudy:
    comp = compare_families(plant, a_max_values, store=store, progress=progress)
    a_mid = a_max_values[len(a_max_values) // 2]
    curves = tuple(
        replace(c, label=fam)  # the family, not the profile's kind (a trapezoid without v_max is a bang-bang)
        for (fam, a), prof in comp.profiles.items()
        if a == a_mid
        for c in sensitivity_curves(prof, list(summary.modes_rad_s), a_max=a_mid)
    )
    return ComparisonStudy(comp, tuple(comp.verdicts()), a_max_values, a_mid, curves, MATCHED_BAND, study_defaults(plant).v_max)
