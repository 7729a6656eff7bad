"""The arm calibrated on one experiment: its link dissipation fitted to the bang-bang benchmark.

The identified model (Table 3.1) rings after the bang-bang benchmark of
Sec. 4.2 for about 7.8 s, while the arm settled in 3.2985 s.  The link
dissipation is the least certain part of the model, so it is the only thing
fitted: one scale factor ``s`` multiplies the link viscous damping ``c1, c2``
and the link Coulomb friction ``d1, d2`` together, within ``[1, 5]``, until
the simulated benchmark settles when the arm did.  One measured number fixes
one parameter; the two kinds of dissipation keep their identified ratio.

Nothing else is read: the fit sees only :data:`flexshape.thesis.BANG_BANG`
and its acceleration :data:`flexshape.thesis.BANG_BANG_A_MAX`, never the
shaped optima of Tables 4.1 and 4.2, so a study on the calibrated plant
compares with those tables out of sample.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from flexshape import thesis
from flexshape import validate as v
from flexshape.families.elementary import bang_bang
from flexshape.plants.arm.model import RobotParameters
from flexshape.plants.arm.plant import ArmPlant

__all__ = ["DISSIPATION_BOUNDS", "Calibration", "benchmark_settling", "calibrate_dissipation", "scaled_dissipation"]

#: Physical bounds of the dissipation scale factor (at most 5x the identified damping and friction).
DISSIPATION_BOUNDS = (1.0, 5.0)
#: The link dissipation parameters the scale factor multiplies.
LINK_DISSIPATION = ("c1", "c2", "d1", "d2")


def scaled_dissipation(robot: RobotParameters, scale: float) -> RobotParameters:
    """``robot`` with ``c1, c2, d1, d2`` multiplied by ``scale``.

    Examples
    --------
    >>> from flexshape.plants.arm.model import default_robot
    >>> r = scaled_dissipation(default_robot(), 2.0)
    >>> round(r.c1, 4), round(r.d2, 4), r.c3 == default_robot().c3
    (0.08, 0.0646, True)
    """
    s = v.positive("scale", scale)
    return replace(robot, **{name: s * getattr(robot, name) for name in LINK_DISSIPATION})


def benchmark_settling(plant: ArmPlant, scales: Any, benchmark: thesis.BenchmarkMove = thesis.BANG_BANG) -> np.ndarray:
    """Settling time of the bang-bang benchmark on ``plant`` with its link dissipation scaled by each of ``scales``.

    The benchmark is the thesis's: ``bang_bang`` over the plant's move lasting
    ``benchmark.actuation_time`` (2 s at 6 rad/s^2 on the arm).
    """
    move = bang_bang(plant.distance, 4.0 * plant.distance / benchmark.actuation_time**2)
    out = []
    for s in np.atleast_1d(np.asarray(scales, dtype=float)):
        arm = replace(plant, robot=scaled_dissipation(plant.robot, float(s)))
        out.append(arm.evaluate_many([move])[0].settling_time)
    return np.asarray(out)


@dataclass(frozen=True)
class Calibration:
    """The dissipation fit of :func:`calibrate_dissipation`.

    Attributes
    ----------
    scale : float
        The fitted factor on ``c1, c2, d1, d2``.
    target_settling : float
        The benchmark's measured settling time, s (3.2985 s, Sec. 4.2).
    settling : float
        The calibrated plant's benchmark settling time, s.
    identified_settling : float
        The identified plant's benchmark settling time, s.
    bounds : (float, float)
        The range the scale was searched in.
    evaluations : int
        Benchmark simulations run.
    robot : RobotParameters
        The calibrated robot.
    """

    scale: float
    target_settling: float
    settling: float
    identified_settling: float
    bounds: tuple[float, float]
    evaluations: int
    robot: RobotParameters

    def __repr__(self) -> str:
        return (
            f"Calibration(scale={self.scale:.4g}, settling={self.settling:.4g} s, target={self.target_settling:.4g} s, "
            f"identified={self.identified_settling:.4g} s)"
        )

    @property
    def plant(self) -> ArmPlant:
        """The calibrated arm."""
        return ArmPlant(self.robot)

    @property
    def parameters(self) -> dict[str, float]:
        """The calibrated ``c1, c2, d1, d2``."""
        return {name: float(getattr(self.robot, name)) for name in LINK_DISSIPATION}

    def to_dict(self) -> dict[str, Any]:
        """Scale, settling times, bounds, evaluations and the calibrated parameters."""
        return {
            "scale": self.scale,
            "target_settling": self.target_settling,
            "settling": self.settling,
            "identified_settling": self.identified_settling,
            "bounds": list(self.bounds),
            "evaluations": self.evaluations,
            "parameters": self.parameters,
        }


def calibrate_dissipation(
    plant: ArmPlant | None = None,
    benchmark: thesis.BenchmarkMove = thesis.BANG_BANG,
    *,
    bounds: tuple[float, float] = DISSIPATION_BOUNDS,
    scan: int = 17,
    xtol: float = 1e-4,
) -> Calibration:
    """Fit the link dissipation scale so the bang-bang benchmark settles in ``benchmark.settling_time``.

    Parameters
    ----------
    plant : ArmPlant, optional
        The identified plant (the built-in arm by default).
    benchmark : BenchmarkMove
        The measured benchmark (:data:`flexshape.thesis.BANG_BANG`).
    bounds : (float, float)
        Range of the scale factor.
    scan : int
        Scales sampled evenly (in log) over ``bounds`` to bracket the target.
    xtol : float
        Bisection tolerance on the scale.

    Returns
    -------
    Calibration

    Notes
    -----
    The settling time falls with the dissipation but in steps (a peak of the
    decaying ring dropping under the 0.3 m/s^2 threshold), so the scan
    brackets the first scale at which the benchmark settles by the target
    and bisection narrows that bracket.  The result is the smallest scale in
    the bracket whose benchmark settles no later than the target.

    Examples
    --------
    >>> cal = calibrate_dissipation(scan=5, xtol=0.1)
    >>> round(cal.identified_settling, 2), cal.settling <= 3.2985, 1.0 <= cal.scale <= 5.0
    (7.79, True, True)
    """
    arm = ArmPlant() if plant is None else plant
    lo, hi = (v.positive("bounds", b) for b in bounds)
    if hi <= lo:
        raise v.InputError(f"bounds must be increasing, got {lo:g}, {hi:g}")
    n = v.positive_int("scan", scan)
    if n < 2 or n > 1000:
        raise v.InputError(f"scan must be in [2, 1000], got {n}")
    target = v.positive("settling_time", benchmark.settling_time)
    scales = np.geomspace(lo, hi, n)
    settle = benchmark_settling(arm, scales, benchmark)
    evaluations = n
    below = np.flatnonzero(settle <= target)
    if below.size == 0:
        raise v.InputError(
            f"no dissipation scale in [{lo:g}, {hi:g}] settles the benchmark by {target:g} s (at {hi:g}: {settle[-1]:.4g} s)"
        )
    k = int(below[0])
    if k == 0:
        s_best, t_best = float(scales[0]), float(settle[0])
    else:
        a, b, t_b = float(scales[k - 1]), float(scales[k]), float(settle[k])
        while b - a > xtol:
            mid = 0.5 * (a + b)
            t_mid = float(benchmark_settling(arm, mid, benchmark)[0])
            evaluations += 1
            if t_mid <= target:
                b, t_b = mid, t_mid
            else:
                a = mid
        s_best, t_best = b, t_b
    ident = float(benchmark_settling(arm, 1.0, benchmark)[0])
    return Calibration(s_best, target, t_best, ident, (lo, hi), evaluations + 1, scaled_dissipation(arm.robot, s_best))
