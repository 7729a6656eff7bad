"""Every profile family on the same robot and move, nominal and under plant variations.

:func:`compare_families` builds each family at each a_max, simulates it on the
nominal robot and on a set of perturbed plants (:func:`plant_variations`), and
reports actuation, settling and total move time, the peak residual, and the
worst-case total move time over the variations.  The thesis's bases run at
their optimal rho: from a stored sweep when one covers the a_max, otherwise
from a rho search run here on the nominal robot.

The perturbed plants are simulated with the *nominal* design: the profile's
modes and the controller's model are those of the default robot, while the
plant differs -- exactly the modelling error a real machine presents.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from flexshape import validate as v
from flexshape.validate import InputError

__all__ = [
    "DEFAULT_FAMILIES",
    "PlantVariation",
    "FamilyResult",
    "Comparison",
    "plant_variations",
    "compare_families",
    "optimal_rho",
    "stored_optima",
    "matched_time_optimal",
    "MATCHED",
]

#: The robust time-optimal profile exactly as robust, in its bands, as the thesis's best profile.
MATCHED = "time-optimal-matched"
DEFAULT_FAMILIES = ("bang-bang", "trapezoid", "s-curve", "zv", "zvd", "ei", "ramped-sinusoid", "versine", "time-optimal", MATCHED)
MATCHED_BAND = 0.15  # covers stiffness +-10 % (modes +-5 %) and most of the drift along the move
THESIS_BASES = ("ramped-sinusoid", "versine")
DEFAULT_V_MAX = 6.0  # rad/s, the thesis's velocity limit (Sec. 4.4.1)
_RHO_SEARCH = {"ramped-sinusoid": np.round(np.arange(0.01, 1.505, 0.01), 3), "versine": np.round(np.arange(0.1, 10.05, 0.1), 2)}


@dataclass(frozen=True)
class PlantVariation:
    """A plant that differs from the design model."""

    name: str
    robot: object  # RobotParameters; the controller still uses its own (perturbed) model


@dataclass(frozen=True)
class FamilyResult:
    """One family at one a_max."""

    family: str
    a_max: float
    rho: Optional[float]
    actuation_time: float
    settling_time: float
    total_move_time: float
    peak_residual_acceleration: float
    peak_acceleration: float
    peak_velocity: float
    worst_case_total_move_time: float
    worst_case_variation: str
    totals_by_variation: dict = field(default_factory=dict)

    def record(self) -> dict:
        return {
            "family": self.family,
            "a_max": self.a_max,
            "rho": self.rho,
            "actuation_time": self.actuation_time,
            "settling_time": self.settling_time,
            "total_move_time": self.total_move_time,
            "peak_residual_acceleration": self.peak_residual_acceleration,
            "peak_acceleration": self.peak_acceleration,
            "peak_velocity": self.peak_velocity,
            "worst_case_total_move_time": self.worst_case_total_move_time,
            "worst_case_variation": self.worst_case_variation,
            "totals_by_variation": dict(self.totals_by_variation),
        }


@dataclass(frozen=True)
class Comparison:
    """All results, with the per-a_max verdict against the thesis's method."""

    results: list
    variations: list
    v_max: Optional[float]
    profiles: dict = field(default_factory=dict, repr=False)  # (family, a_max) -> Profile

    def at(self, a_max: float) -> list:
        return [r for r in self.results if r.a_max == a_max]

    def verdicts(self) -> list[dict]:
        """Per a_max: the thesis method's best, flexshape's best robust family, and the margin.

        The thesis method is the better of the two bases at its optimal rho.
        A candidate must have a worst-case total no worse than the thesis's.
        """
        out = []
        for a in sorted({r.a_max for r in self.results}):
            rows = self.at(a)
            thesis = [r for r in rows if r.family in THESIS_BASES]
            if not thesis:
                continue
            ref = min(thesis, key=lambda r: r.total_move_time)
            robust = [r for r in rows if r.worst_case_total_move_time <= ref.worst_case_total_move_time]
            best = min(robust, key=lambda r: r.total_move_time)
            fastest = min(rows, key=lambda r: r.total_move_time)
            prof = self.profiles.get((MATCHED, a))
            gain = 1.0 - best.total_move_time / ref.total_move_time
            out.append(
                {
                    "a_max": a,
                    "thesis_family": ref.family,
                    "thesis_total_move_time": ref.total_move_time,
                    "thesis_worst_case_total_move_time": ref.worst_case_total_move_time,
                    "best_family": best.family,
                    "best_total_move_time": best.total_move_time,
                    "best_worst_case_total_move_time": best.worst_case_total_move_time,
                    "gain": gain,
                    "meets_10_percent": gain >= 0.10,
                    "fastest_family": fastest.family,
                    "fastest_total_move_time": fastest.total_move_time,
                    "fastest_worst_case_total_move_time": fastest.worst_case_total_move_time,
                    "matched_limit_actuation_s": None if prof is None else float(prof.info.lower_bound_s),
                }
            )
        return out


def plant_variations(robot=None) -> list[PlantVariation]:
    """The default set: nominal, stiffness -10 % and +10 %, a payload (+20 % link-2 inertia), another configuration.

    * stiffness: ``k5`` and ``k6`` scaled together;
    * payload: ``p2`` and ``p3`` scaled by 1.2 (a mass at the end of link 2
      raises both its inertia and its coupling to link 1);
    * configuration: the same move started at ``theta2 = 0.6`` rad, so the
      modes drift from their design values along a different path (the
      nominal move already drifts from ``theta2 = 0`` to 1.2 rad).
    """
    from flexshape.plants.arm.model import load_robot

    nominal = load_robot() if robot is None else robot
    return [
        PlantVariation("nominal", nominal),
        PlantVariation("stiffness -10%", replace(nominal, k5=0.9 * nominal.k5, k6=0.9 * nominal.k6)),
        PlantVariation("stiffness +10%", replace(nominal, k5=1.1 * nominal.k5, k6=1.1 * nominal.k6)),
        PlantVariation("payload +20% link-2 inertia", replace(nominal, p2=1.2 * nominal.p2, p3=1.2 * nominal.p3)),
        PlantVariation("start at theta2 = 0.6 rad", replace(nominal, start_theta2=nominal.start_theta2 + 0.6)),
    ]


def stored_optima(store: Optional[str | Path]) -> dict:
    """``{(basis, a_max): rho}`` of the optima in a sweep store (empty without one)."""
    if store is None or not Path(store).exists():
        return {}
    from flexshape.study.sweep.optima import find_optima
    from flexshape.study.sweep.store import read_results

    return {(o.basis, o.a_max): float(o.rho) for o in find_optima(read_results(store))}


def optimal_rho(basis: str, a_max: float, robot, modes, *, known: Optional[dict] = None, v_max: Optional[float] = None) -> float:
    """The rho of least total move time: from ``known`` (see :func:`stored_optima`), else searched here."""
    if known and (basis, a_max) in known:
        return known[(basis, a_max)]
    from flexshape.families.table import get_profile
    from flexshape.plants.arm.metrics import evaluate_profiles

    grid = _RHO_SEARCH[basis]
    kw = {"v_max": v_max or DEFAULT_V_MAX} if basis == "versine" else {}
    profiles = [get_profile(basis, robot.motor_move, a_max, modes_rad_s=modes, rho=float(r), **kw) for r in grid]
    totals = np.array([m.total_move_time for m in evaluate_profiles(profiles, robot)])
    return float(grid[int(np.argmin(totals))])


def matched_time_optimal(reference, a_max: float, modes, zetas, band: float = MATCHED_BAND):
    """The shortest LP profile whose residual in every band is no larger than ``reference``'s.

    Its duration is the limit for that robustness (in the linear two-mode
    model): no profile as robust in those bands can be shorter than the LP's
    proven lower bound (``info.lower_bound_s``).
    """
    from flexshape.families.timeoptimal import band_peaks, robust_time_optimal

    tol = band_peaks(reference, a_max, modes, zetas, band, 11)
    res = robust_time_optimal(abs(reference.distance), a_max, modes, zeta=list(zetas), band=band, residual_tol=[float(x) for x in tol])
    prof = res.profile
    info = replace(prof.info, lower_bound_s=res.lower_bound_s, matched_to=reference.kind)
    return replace(prof, kind=MATCHED, info=info)


def _family_profile(name: str, a_max: float, robot, modes, zetas, v_max: float, rho: Optional[float]):
    from flexshape.families.table import FAMILIES, ModeUse, get_profile

    fam = FAMILIES[name]
    options = {}
    if name in THESIS_BASES:
        options["rho"] = rho
    elif fam.takes_damping:
        options["zeta"] = list(zetas)
    limit = v_max if fam.uses_v_max else None
    if limit is None:
        limit = fam.default_v_max  # the versine is the velocity-limited basis (Sec. 2.4)
    uses_modes = fam.modes is not ModeUse.UNUSED
    return get_profile(name, robot.motor_move, a_max, v_max=limit, modes_rad_s=modes if uses_modes else None, **options)


def compare_families(
    robot=None,
    a_max_values: Sequence[float] = (30.0, 45.0, 60.0, 75.0),
    families: Sequence[str] = DEFAULT_FAMILIES,
    *,
    store: Optional[str | Path] = None,
    v_max: Optional[float] = None,
    threshold: float = 0.3,
    variations: Optional[Sequence[PlantVariation]] = None,
    progress: bool = False,
) -> Comparison:
    """Run every family at each a_max on the same robot and move (issue 5).

    Parameters
    ----------
    robot : RobotParameters, optional
        Default: the built-in robot.
    a_max_values : sequence of float
        Peak accelerations in rad/s^2.
    families : sequence of str
        Family names (see :func:`flexshape.families.family_names`).
    store : path, optional
        A sweep store to take the thesis bases' optimal rho from.
    v_max : float, optional
        Velocity limit (rad/s) for every family that honours one.  Default:
        none, like the ramped sinusoid; the versine always has one (6 rad/s,
        the thesis's) since it is the velocity-limited basis.
    threshold : float
        Settling threshold on |OB''| in m/s^2.
    variations : sequence of PlantVariation, optional
        Default :func:`plant_variations`.
    """
    from flexshape.families.table import FAMILIES
    from flexshape.plants.arm.metrics import evaluate_profiles
    from flexshape.plants.arm.modes import robot_modes
    from flexshape.plants.arm.model import load_robot

    robot = load_robot() if robot is None else robot
    if not families:
        raise InputError("--families must name at least one family")
    a_values = [v.positive("a_max", a) for a in a_max_values]
    if not a_values:
        raise InputError("--a-max must give at least one value")
    v_max = None if v_max is None else v.positive("v_max", v_max)
    mode_result = robot_modes(robot, robot.start_theta2)
    modes = [float(w) for w in mode_result.modes_rad_s[0]]
    zetas = [float(z) for z in mode_result.damping_ratios[0]]
    plants = list(variations) if variations is not None else plant_variations(robot)

    unknown = [f for f in families if f not in FAMILIES and f != MATCHED]
    if unknown:
        raise InputError(f"unknown profile family {unknown[0]!r}; choose from {', '.join([*FAMILIES, MATCHED])}")
    keys, profiles = [], {}
    known = stored_optima(store)
    steps = [(a, f) for a in a_values for f in families if f != MATCHED]
    for a, name in _progress(steps, progress, "building profiles"):
        rho = optimal_rho(name, a, robot, modes, known=known, v_max=v_max) if name in THESIS_BASES else None
        profiles[(name, a)] = (_family_profile(name, a, robot, modes, zetas, v_max, rho), rho)
        keys.append((name, a))
    if MATCHED in families:
        for a in a_values:
            ref = _thesis_best(a, robot, modes, known, v_max, profiles, threshold)
            profiles[(MATCHED, a)] = (matched_time_optimal(ref, a, modes, zetas), None)
            keys.append((MATCHED, a))
    metrics = {p.name: evaluate_profiles([profiles[k][0] for k in keys], p.robot, threshold=threshold) for p in plants}
    results = []
    for i, (name, a) in enumerate(keys):
        prof, rho = profiles[(name, a)]
        nominal = metrics[plants[0].name][i]
        totals = {p.name: metrics[p.name][i].total_move_time for p in plants}
        worst = max(totals, key=totals.get)
        results.append(
            FamilyResult(name, a, rho, nominal.actuation_time, nominal.settling_time, nominal.total_move_time,
                         nominal.peak_residual_acceleration, prof.peak_acceleration, prof.peak_velocity, totals[worst], worst, totals)
        )
    return Comparison(results, [p.name for p in plants], v_max, {k: profiles[k][0] for k in keys})


def _thesis_best(a_max, robot, modes, known, v_max, profiles, threshold):
    """The better of the two thesis bases at a_max (nominal total move time)."""
    from flexshape.plants.arm.metrics import evaluate_profiles

    cands = []
    for basis in THESIS_BASES:
        if (basis, a_max) in profiles:
            cands.append(profiles[(basis, a_max)][0])
        else:
            rho = optimal_rho(basis, a_max, robot, modes, known=known, v_max=v_max)
            cands.append(_family_profile(basis, a_max, robot, modes, [0.0, 0.0], v_max, rho))
    totals = [m.total_move_time for m in evaluate_profiles(cands, robot, threshold=threshold)]
    return cands[int(np.argmin(totals))]


def _progress(items, enabled: bool, desc: str):
    if not enabled:
        return items
    from tqdm import tqdm

    return tqdm(items, desc=desc, unit="profile")
