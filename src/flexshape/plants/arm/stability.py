"""A-priori checks that the arm's fixed-step simulation can hold at all, and the finite check after it.

The simulator integrates the plant by classical RK4 with a step ``h`` of one
controller period (over ``substeps``) and holds the computed torques between
samples.  Two things make it blow up silently into inf or NaN:

* a plant mode too fast for the step: RK4 is stable for ``|lambda h| <=
  2 sqrt 2`` on the imaginary axis (about 2.79 on the negative real axis);
  we require :data:`RK4_BOUND` with a margin, with ``lambda`` the
  eigenvalues of the linearized plant at the start configuration;
* a controller too slow for its gains: the sampled computed-torque loop on
  a double integrator is stable only when the spectral radius of
  ``Phi - Gamma [kp, kv]`` (zero-order hold) is below 1.

Both are cheap (a 4 x 4 and a 2 x 2 eigenvalue problem) and run when an
:class:`~flexshape.plants.arm.plant.ArmPlant` is made, so a stiff robot file
or a 1 Hz controller is refused with the cause named before any move.
"""

from __future__ import annotations

import math
from dataclasses import fields

import numpy as np

from flexshape import validate as v
from flexshape.plants.arm.model import RobotParameters, damping_matrix, mass_matrix, stiffness_matrix

__all__ = ["ANGLE_BOUND_RAD", "PARAMETER_RANGE", "RK4_BOUND", "check_finite", "check_simulable"]

#: Largest ``|lambda h|`` accepted (RK4's stability bound on the imaginary axis is 2 sqrt 2 = 2.83).
RK4_BOUND = 2.5
#: Magnitudes accepted for the physical parameters (SI units): beyond them products of parameters overflow.
PARAMETER_RANGE = (1e-12, 1e9)
#: Largest start angle and link move magnitude, rad: one turn either way (2 pi); the arm's links do not wrap.
ANGLE_BOUND_RAD = 2.0 * math.pi


def check_simulable(robot: RobotParameters, substeps: int = 1) -> None:
    """Raise :class:`~flexshape.validate.InputError` naming the cause when the simulation of ``robot`` cannot be stable.

    Examples
    --------
    >>> from dataclasses import replace
    >>> from flexshape.plants.arm.model import default_robot
    >>> check_simulable(default_robot())
    >>> check_simulable(replace(default_robot(), k5=1e9))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    flexshape.validate.InputError: RK4 unstable: stiffness x step too large (fastest plant mode ... lower k5/k6
    """
    _check_ranges(robot)
    h = robot.gains.period_s / substeps
    m = mass_matrix(robot, robot.start_theta2)
    k, c = stiffness_matrix(robot), damping_matrix(robot)
    try:
        a = np.block([[np.zeros((4, 4)), np.eye(4)], [-np.linalg.solve(m, k), -np.linalg.solve(m, c)]])
        lam = float(np.max(np.abs(np.linalg.eigvals(a))))
    except np.linalg.LinAlgError:
        raise v.InputError("the robot's mass matrix is singular at the start configuration") from None
    if not math.isfinite(lam) or lam * h > RK4_BOUND:
        raise v.InputError(
            f"RK4 unstable: stiffness x step too large (fastest plant mode {lam:.3g} rad/s x step {h:.3g} s = {lam * h:.3g} "
            f"> {RK4_BOUND}); raise the controller rate (rate_hz {robot.gains.rate_hz:g}) or lower k5/k6"
        )
    for axis, (kp, kv) in enumerate(zip(robot.gains.kp, robot.gains.kv, strict=True), start=1):
        t = robot.gains.period_s
        loop = np.array([[1.0, t], [0.0, 1.0]]) - np.outer([t * t / 2, t], [kp, kv])
        radius = float(np.max(np.abs(np.linalg.eigvals(loop))))
        if not radius < 1.0:
            raise v.InputError(
                f"controller unstable: gains kp {kp:g}, kv {kv:g} of motor {axis} at {robot.gains.rate_hz:g} Hz "
                f"(sampled loop radius {radius:.3g} >= 1); raise rate_hz or lower the gains"
            )


def _check_ranges(robot: RobotParameters) -> None:
    lo, hi = PARAMETER_RANGE
    for f in fields(robot):
        x = getattr(robot, f.name)
        if not isinstance(x, float) or f.name.startswith("torque_limit"):
            continue
        if f.name in ("start_theta1", "start_theta2", "link_move"):
            if abs(x) > ANGLE_BOUND_RAD:
                raise v.InputError(f"{f.name} must lie within +-2 pi = +-{ANGLE_BOUND_RAD:.4g} rad (one turn), got {x:g}")
        elif x != 0.0 and not lo <= abs(x) <= hi:
            raise v.InputError(f"{f.name} must lie in [{lo:g}, {hi:g}] (SI units) where the simulation's numerics hold, got {x:g}")
    for name in ("kp", "kv"):
        for x in getattr(robot.gains, name):
            if not x <= hi:
                raise v.InputError(f"gain {name} must be at most {hi:g}, got {x:g}")
    if not robot.gains.rate_hz <= 1e7:
        raise v.InputError(f"rate_hz must be at most 1e7 Hz (the simulation steps once per period), got {robot.gains.rate_hz:g}")


def check_finite(what: str, t: np.ndarray, *arrays: np.ndarray) -> None:
    """Raise naming the first time at which any of ``arrays`` (rows over time ``t``) is not finite."""
    for arr in arrays:
        bad = ~np.isfinite(np.asarray(arr))
        if bad.any():
            rows = bad.reshape(bad.shape[0], -1).any(axis=1) if bad.ndim > 1 else bad
            k = int(np.argmax(rows))
            when = f" at t = {float(t[k]):.4g} s" if k < len(t) else ""
            raise v.InputError(
                f"{what} diverged{when} (the state became infinite or NaN): the move or the plant is outside the simulation's numerics"
            )
