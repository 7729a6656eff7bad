"""Fixed-step closed-loop simulation of the full model (Eq. 3.1) at 2 kHz.

The computed-torque controller (:mod:`flexshape.plants.arm.control`) samples the state
every ``1/rate_hz`` s and holds its torques (zero-order hold, clipped at the
motor limits); between samples the plant is integrated by classical RK4 with
``substeps`` equal steps.  The kernels are in :mod:`flexshape.plants.arm.lanes`
(checked against the reference kernels of :mod:`flexshape.plants.arm.rk4`),
run in interruptible chunks by :mod:`flexshape.plants.arm.stepping`;
:mod:`flexshape.plants.arm.batch` runs many references in parallel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from flexshape import validate as v
from flexshape.plants.arm.control import controller_constants
from flexshape.plants.arm.model import DEFAULT_HOLD_S, RobotParameters
from flexshape.plants.arm.rk4 import _accel_py, _run_many_reference, plant_constants
from flexshape.plants.arm.stepping import run_lanes
from flexshape.profile import Profile, ProfilePoint

__all__ = [
    "DEFAULT_SUBSTEPS",
    "DEFAULT_HOLD_S",
    "MAX_STEPS",
    "Reference",
    "SimulationResult",
    "reference_from_profiles",
    "reference_from_profiles_reference",
    "reference_from_trajectory",
    "simulate",
    "run_moves",
    "run_moves_reference",
    "plant_derivative",
    "plant_constants",
]

DEFAULT_SUBSTEPS = 1  # RK4 steps per controller period (0.5 ms at 2 kHz); see docs/robot.md
#: Most controller periods one move may simulate (1000 s at 2 kHz): each keeps ~20 floats of trace.
MAX_STEPS = 2_000_000


@dataclass(frozen=True, eq=False)
class Reference:
    """Desired motor trajectories on the controller grid.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Sample times ``k / rate_hz`` in s.
    position, velocity, acceleration : ndarray, shape (n, 2)
        ``theta_M,d`` of motor 1 and 2 (rad) and its derivatives.
    profile_end_s : float
        When the longer of the two profiles ends (actuation time), s.
    rate_hz : float
        Controller rate in Hz.
    rests_from : int, optional
        A sample from which the reference is known to rest at its last sample
        (:func:`reference_from_profiles` writes the rest there), so that the
        simulation looks for where it comes to rest only before it.
    """

    t: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    profile_end_s: float
    rate_hz: float
    rests_from: int | None = field(default=None, repr=False)

    @property
    def n(self) -> int:
        return self.t.size


def _controller_times(end: float, hold_s: float, rate_hz: float) -> tuple[np.ndarray, float]:
    """The controller instants ``k / rate_hz`` from 0 to at least ``end + hold_s``, and the rate."""
    rate = v.positive("rate_hz", rate_hz)
    hold = v.nonnegative("hold_s", hold_s)
    steps = math.ceil((end + hold) * rate - 1e-9) + 1 if math.isfinite((end + hold) * rate) else math.inf
    n = v.bounded_count("controller periods (duration x rate)", steps, MAX_STEPS, "each period keeps the full state in memory")
    return _instants(n, rate), rate


def _instants(n: int, rate: float) -> np.ndarray:
    """``np.arange(n) / rate``, read-only: the first ``n`` of a shared longer grid (the same numbers, ``k / rate``)."""
    return _instants_upto(1 << max(12, (n - 1).bit_length()), rate)[:n]


@lru_cache(maxsize=4)
def _instants_upto(size: int, rate: float) -> np.ndarray:
    t = np.arange(size) / rate
    t.setflags(write=False)
    return t


def reference_from_profiles(
    profile1: Profile,
    profile2: Profile,
    *,
    rate_hz: float = 2000.0,
    hold_s: float = DEFAULT_HOLD_S,
    start: ArrayLike = (0.0, 0.0),
) -> Reference:
    """Sample one profile per motor on the controller grid.

    Parameters
    ----------
    profile1, profile2 : Profile
        Motor 1 and motor 2 moves (rad, from 0 to their distance).
    rate_hz : float
        Controller rate in Hz.
    hold_s : float
        Time simulated after the longer profile ends, s.
    start : pair of float
        Motor angles at rest before the move (rad), added to the positions.
    """
    end = max(profile1.duration, profile2.duration)
    t, rate = _controller_times(end, hold_s, rate_hz)
    n = t.size
    s1, s2 = (float(x) for x in np.broadcast_to(np.asarray(start, dtype=float), (2,)))
    # zeroed rates and accelerations: the hold is never written, so its pages stay the kernel's zero pages
    pos, vel, acc = np.empty((n, 2)), np.zeros((n, 2)), np.zeros((n, 2))
    moving = _sample_into(profile1, t, rate, s1, pos[:, 0], vel[:, 0], acc[:, 0])
    m = moving.position.size
    if profile2 is profile1:  # the same samples, shifted by motor 2's start
        pos[:m, 1], vel[:m, 1], acc[:m, 1] = moving.position + s2, moving.velocity, moving.acceleration
        pos[m:, 1] = profile1.distance + s2
    else:
        m = max(m, _sample_into(profile2, t, rate, s2, pos[:, 1], vel[:, 1], acc[:, 1]).position.size)
    return Reference(t, pos, vel, acc, float(end), rate, rests_from=m)


def reference_from_profiles_reference(
    profile1: Profile,
    profile2: Profile,
    *,
    rate_hz: float = 2000.0,
    hold_s: float = DEFAULT_HOLD_S,
    start: ArrayLike = (0.0, 0.0),
) -> Reference:
    """:func:`reference_from_profiles` as it was first written (whole-array shift by ``start``): the reference it is tested against."""
    end = max(profile1.duration, profile2.duration)
    t, rate = _controller_times(end, hold_s, rate_hz)
    n = t.size
    pos, vel, acc = np.empty((n, 2)), np.empty((n, 2)), np.empty((n, 2))
    for col, profile in enumerate((profile1, profile2) if profile2 is not profile1 else (profile1,)):
        m = int(np.searchsorted(t, profile.duration, side="right"))
        pts = profile.at(t[:m])
        pos[:m, col], vel[:m, col], acc[:m, col] = pts.position, pts.velocity, pts.acceleration
        pos[m:, col], vel[m:, col], acc[m:, col] = profile.distance, 0.0, 0.0
    if profile2 is profile1:
        pos[:, 1], vel[:, 1], acc[:, 1] = pos[:, 0], vel[:, 0], acc[:, 0]
    pos += np.asarray(start, dtype=float)
    return Reference(t, pos, vel, acc, float(end), rate)


def reference_from_trajectory(
    trajectory: Any,
    *,
    rate_hz: float = 2000.0,
    hold_s: float = DEFAULT_HOLD_S,
    start: ArrayLike = (0.0, 0.0),
) -> Reference:
    """Sample a two-axis trajectory (motor 1, motor 2; rad, relative to ``start``) on the controller grid.

    ``trajectory`` has ``duration`` (s) and ``at(t)`` giving position, velocity
    and acceleration of shape ``(n, 2)``: a path in the plane, any
    :mod:`flexshape.motion` trajectory.  The other parameters are as in
    :func:`reference_from_profiles`.
    """
    end = float(trajectory.duration)
    t, rate = _controller_times(end, hold_s, rate_hz)
    n = t.size
    pt = trajectory.at(t)
    pos, vel, acc = (np.array(x, dtype=float) for x in pt[:3])
    if pos.shape != (n, 2):
        raise v.InputError(f"the arm follows two motor axes; the trajectory has shape {pos.shape[1:]} per sample")
    pos += np.asarray(start, dtype=float)
    return Reference(t, pos, vel, acc, end, rate)


def _sample_into(profile: Profile, t: np.ndarray, rate: float, start: float, pos: np.ndarray, vel: np.ndarray, acc: np.ndarray) -> Any:
    """Sample the profile (``Profile.sample``) only while it moves, then it rests at its distance; positions shifted by ``start``.

    ``t`` is ``np.arange(n) / rate``.  ``vel`` and ``acc`` must come zeroed:
    only their samples while it moves are written.  Returns those samples
    (unshifted).  Each column is written once: the shift is the same one
    addition per sample as a whole-array ``+= start``, without numpy's slow
    two-wide broadcast over every row.
    """
    m = int(np.searchsorted(t, profile.duration, side="right"))
    sampled = profile.sample(rate)  # the grid k / rate up to the first sample at or after the end
    pts = ProfilePoint(sampled.position[:m], sampled.velocity[:m], sampled.acceleration[:m])
    pos[:m], vel[:m], acc[:m] = pts.position + start, pts.velocity, pts.acceleration
    pos[m:] = profile.distance + start
    return pts


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """One closed-loop move sampled at the controller instants.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Time in s.
    theta, dtheta, ddtheta : ndarray, shape (n, 4)
        Angles (rad), rates (rad/s) and accelerations (rad/s^2) of link 1,
        link 2 (relative), motor 1, motor 2 (relative); accelerations are the
        model's at the sample with the torque then applied.
    torque : ndarray, shape (n, 2)
        Applied (clipped) motor torques in N m, held until the next sample.
    torque_saturated : bool
        Whether any commanded torque exceeded its limit.
    reference : Reference
    endpoint_acceleration : ndarray, shape (n,)
        ``|d^2 OB/dt^2|`` in m/s^2 from the exact kinematics.
    """

    t: np.ndarray
    theta: np.ndarray
    dtheta: np.ndarray
    ddtheta: np.ndarray
    torque: np.ndarray
    torque_saturated: bool
    reference: Reference = field(repr=False)
    endpoint_acceleration: np.ndarray = field(repr=False)

    @property
    def link_angles(self) -> np.ndarray:
        return self.theta[:, :2]

    @property
    def motor_angles(self) -> np.ndarray:
        return self.theta[:, 2:]

    @property
    def link_acceleration(self) -> np.ndarray:
        return self.ddtheta[:, :2]


# ---------------------------------------------------------------------------
# Python API
# ---------------------------------------------------------------------------


def plant_derivative(robot: RobotParameters, state, motor_torque) -> np.ndarray:
    """The jitted full-model derivative (same as :func:`flexshape.robot.full_dynamics`)."""
    x = np.asarray(state, dtype=float)
    acc = _accel_py(plant_constants(robot), x, float(motor_torque[0]), float(motor_torque[1]))
    return np.concatenate([x[4:], np.array(acc)])


def _check(robot: RobotParameters, reference: Reference, x0, substeps) -> tuple[np.ndarray, int]:
    if abs(reference.rate_hz - robot.gains.rate_hz) > 1e-9 * robot.gains.rate_hz:
        raise v.InputError(f"reference rate {reference.rate_hz:g} Hz differs from the controller rate {robot.gains.rate_hz:g} Hz")
    n_sub = v.positive_int("substeps", DEFAULT_SUBSTEPS if substeps is None else substeps)
    x = robot.start_state if x0 is None else np.asarray(x0, dtype=float).copy()
    if x.shape != (8,) or not np.all(np.isfinite(x)):
        raise v.InputError("x0 must be 8 finite numbers [theta1..4, dtheta1..4]")
    return x, n_sub


def _result(reference, X, A, U, E, sat) -> SimulationResult:
    return SimulationResult(reference.t, X[:, :4], X[:, 4:], A, U, bool(sat), reference, E)


def run_moves(
    robot: RobotParameters, x0: np.ndarray, substeps: int, position: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray, rows: int
) -> tuple[np.ndarray, ...]:
    """Run the lane kernels on references of shape ``(b, n, 2)``; keep ``rows`` state rows per move (``n``, or 1 for the last).

    Returns ``X (b, rows, 8), A (b, rows, 4), U (b, rows, 2), E (b, n), saturated (b,)``.
    Interruptible (see :mod:`flexshape.plants.arm.stepping`).
    """
    b, n = position.shape[:2]
    refs = [(position[i], velocity[i], acceleration[i]) for i in range(b)]
    X, A, U, E, _, sat = run_lanes(robot, x0, substeps, refs, n, True)
    assert X is not None and A is not None and U is not None
    if rows != n:
        X, A, U = X[:, -rows:].copy(), A[:, -rows:].copy(), U[:, -rows:].copy()
    return X, A, U, E, sat


def run_moves_reference(
    robot: RobotParameters, x0: np.ndarray, substeps: int, position: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray, rows: int
) -> tuple[np.ndarray, ...]:
    """:func:`run_moves` through the reference kernel (:func:`flexshape.plants.arm.rk4._run_reference`), in one call."""
    b, n = position.shape[:2]
    X, A, U, E = np.empty((b, rows, 8)), np.empty((b, rows, 4)), np.empty((b, rows, 2)), np.empty((b, n))
    sat = np.zeros(b, dtype=np.bool_)
    _run_many_reference(
        plant_constants(robot), controller_constants(robot), x0, position, velocity, acceleration,
        robot.torque_limit_1, robot.torque_limit_2, robot.gains.period_s, substeps, robot.R1, robot.R2,
        X, A, U, E, sat,
    )  # fmt: skip
    return X, A, U, E, sat


def simulate(robot: RobotParameters, reference: Reference, *, x0=None, substeps: int | None = None) -> SimulationResult:
    """Simulate one closed-loop move of the full model.

    Parameters
    ----------
    robot : RobotParameters
        Plant, controller gains and torque limits.
    reference : Reference
        Motor references at the controller rate (see :func:`reference_from_profiles`).
    x0 : array_like, shape (8,), optional
        Initial state; default the robot's start pose at rest.
    substeps : int, optional
        RK4 steps per controller period; default :data:`DEFAULT_SUBSTEPS`.

    Returns
    -------
    SimulationResult

    Notes
    -----
    Plant Eq. 3.1-3.13 (Coulomb friction smoothed by ``tanh``), control
    Eq. 3.29-3.31 with zero-order hold, endpoint metric Eq. 4.11.
    """
    x, n_sub = _check(robot, reference, x0, substeps)
    track = [(reference.position, reference.velocity, reference.acceleration)]
    X, A, U, E, _, sat = run_lanes(robot, x, n_sub, track, reference.n, True, [reference.rests_from])
    assert X is not None and A is not None and U is not None
    return _result(reference, X[0], A[0], U[0], E[0], bool(sat[0]))
