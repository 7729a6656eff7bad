"""Fixed-step closed-loop simulation of the full model (Eq. 3.1) at 2 kHz.

The computed-torque controller (:mod:`flexshape.plants.arm.control`) samples the state
every ``1/rate_hz`` s and holds its torques (zero-order hold, clipped at the
motor limits); between samples the plant is integrated by classical RK4 with
``substeps`` equal steps.  Kernels are numba-jitted with ``cache=True``;
:mod:`flexshape.plants.arm.batch` runs many references in parallel (``prange``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from flexshape import validate as v
from flexshape._jit import njit, prange
from flexshape.plants.arm.control import computed_torque_kernel, controller_constants
from flexshape.plants.arm.friction import smooth_sign
from flexshape.plants.arm.model import DEFAULT_HOLD_S, RobotParameters
from flexshape.profile import Profile

__all__ = [
    "DEFAULT_SUBSTEPS",
    "DEFAULT_HOLD_S",
    "MAX_STEPS",
    "Reference",
    "SimulationResult",
    "reference_from_profiles",
    "reference_from_trajectory",
    "simulate",
    "run_moves",
    "plant_derivative",
    "plant_constants",
]

DEFAULT_SUBSTEPS = 1  # RK4 steps per controller period (0.5 ms at 2 kHz); see docs/robot.md
_FAST = {"contract", "arcp", "nsz", "reassoc"}  # no nnan/ninf: limits may be inf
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
    """

    t: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    profile_end_s: float
    rate_hz: float

    @property
    def n(self) -> int:
        return self.t.size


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
    rate = v.positive("rate_hz", rate_hz)
    hold = v.nonnegative("hold_s", hold_s)
    end = max(profile1.duration, profile2.duration)
    steps = math.ceil((end + hold) * rate - 1e-9) + 1 if math.isfinite((end + hold) * rate) else math.inf
    n = v.bounded_count("controller periods (duration x rate)", steps, MAX_STEPS, "each period keeps the full state in memory")
    t = np.arange(n) / rate
    pos, vel, acc = np.empty((n, 2)), np.empty((n, 2)), np.empty((n, 2))
    _sample_into(profile1, t, pos[:, 0], vel[:, 0], acc[:, 0])
    if profile2 is profile1:
        pos[:, 1], vel[:, 1], acc[:, 1] = pos[:, 0], vel[:, 0], acc[:, 0]
    else:
        _sample_into(profile2, t, pos[:, 1], vel[:, 1], acc[:, 1])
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
    rate = v.positive("rate_hz", rate_hz)
    hold = v.nonnegative("hold_s", hold_s)
    end = float(trajectory.duration)
    steps = math.ceil((end + hold) * rate - 1e-9) + 1 if math.isfinite((end + hold) * rate) else math.inf
    n = v.bounded_count("controller periods (duration x rate)", steps, MAX_STEPS, "each period keeps the full state in memory")
    t = np.arange(n) / rate
    pt = trajectory.at(t)
    pos, vel, acc = (np.array(x, dtype=float) for x in pt[:3])
    if pos.shape != (n, 2):
        raise v.InputError(f"the arm follows two motor axes; the trajectory has shape {pos.shape[1:]} per sample")
    pos += np.asarray(start, dtype=float)
    return Reference(t, pos, vel, acc, end, rate)


def _sample_into(profile: Profile, t: np.ndarray, pos: np.ndarray, vel: np.ndarray, acc: np.ndarray) -> None:
    """Evaluate the profile only while it moves; afterwards it rests at its distance."""
    m = int(np.searchsorted(t, profile.duration, side="right"))
    pts = profile.at(t[:m])
    pos[:m], vel[:m], acc[:m] = pts.position, pts.velocity, pts.acceleration
    pos[m:], vel[m:], acc[m:] = profile.distance, 0.0, 0.0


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
# numba kernels
# ---------------------------------------------------------------------------


def plant_constants(robot: RobotParameters) -> tuple:
    """Constants of the full model, packed for :func:`_accel`."""
    r = robot.r
    ir = 1.0 / r
    m44 = robot.J4 + robot.J5 * ir * ir
    return (
        robot.c1 + robot.c5,
        robot.c2 + robot.c6,
        robot.c5 * ir,
        robot.c6 * ir,
        robot.c3 + robot.c5 * ir * ir,
        robot.c4 + robot.c6 * ir * ir,
        robot.d1,
        robot.d2,
        robot.d3,
        robot.d4,
        robot.k5,
        robot.k6,
        robot.k5 * ir,
        robot.k6 * ir,
        1.0 / robot.friction_velocity_scale,
        ir,
        robot.p1 - (robot.J4 + robot.J6 * ir) ** 2 / m44,
        robot.p2,
        robot.p3,
        1.0 / robot.p2,
        robot.J4 + robot.J6 * ir,
        1.0 / (robot.J3 + robot.J5 * ir * ir),
        1.0 / m44,
    )


@njit(cache=True, inline="always", fastmath=_FAST)
def _accel(P, cs, sn, q1, q2, q3, q4, w1, w2, w3, w4, u1, u2):
    """Accelerations of Eq. 3.1, ``M^{-1} (T - V - C w - K q - D)``; ``cs, sn`` = cos, sin(q2).

    M (Eq. 3.2) couples rows 2 and 4 only to row 1, so the solve is explicit.
    """
    c15, c26, c5r, c6r, c35, c46, d1, d2, d3, d4, k5, k6, k5r, k6r, iws, ir, schur, p2, p3, ip2, m14, im33, im44 = P
    e1 = q1 - q3 * ir  # spring 1 stretch (link side)
    e2 = q2 - q4 * ir
    f1 = p3 * (2.0 * w1 * w2 + w2 * w2) * sn - c15 * w1 + c5r * w3 - k5 * e1 - d1 * smooth_sign(w1 * iws)
    f2 = -p3 * w1 * w1 * sn - c26 * w2 + c6r * w4 - k6 * e2 - d2 * smooth_sign(w2 * iws)
    f3 = u1 + c5r * w1 - c35 * w3 + k5r * e1 - d3 * smooth_sign(w3 * iws)
    f4 = u2 + c6r * w2 - c46 * w4 + k6r * e2 - d4 * smooth_sign(w4 * iws)
    m12 = p2 + p3 * cs
    # Schur complement m11 - m12^2/m22 - m14^2/m44 = p1 - m14^2/m44 - p3^2 cos^2/p2
    a1 = (f1 - m12 * f2 * ip2 - m14 * f4 * im44) / (schur - p3 * p3 * ip2 * cs * cs)
    return a1, (f2 - m12 * a1) * ip2, f3 * im33, (f4 - m14 * a1) * im44


@njit(cache=True, inline="always", fastmath=_FAST)
def _endpoint(R1, R2, cs, sn, w1, w2, a1, a2):
    """|d^2 OB/dt^2| (Eq. 4.11); same formula as :func:`flexshape.kinematics.endpoint_acceleration_vector`."""
    w12, a12 = w1 + w2, a1 + a2
    ai = -R1 * w1 * w1 * cs + R1 * a1 * sn - R2 * w12 * w12
    aj = R1 * w1 * w1 * sn + R1 * a1 * cs + R2 * a12
    return np.sqrt(ai * ai + aj * aj)


@njit(cache=True, inline="always", fastmath=_FAST)
def _rotate(cs, sn, d):
    """cos and sin of ``q2 + d`` from those of ``q2`` (series in ``d`` when it is small)."""
    if abs(d) > 0.05:
        return np.cos(np.arctan2(sn, cs) + d), np.sin(np.arctan2(sn, cs) + d)
    d2 = d * d
    cd = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0 - d2 / 40320.0)))
    sd = d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0 - d2 * (1.0 / 5040.0 - d2 / 362880.0))))
    return cs * cd - sn * sd, sn * cd + cs * sd


@njit(cache=True, inline="always", fastmath=_FAST)
def _rk4(P, h, q1, q2, q3, q4, w1, w2, w3, w4, u1, u2, a11, a12, a13, a14, cs, sn):
    """One classical RK4 step with the torque held; ``a1*`` = f at the start."""
    hh = 0.5 * h
    v21, v22, v23, v24 = w1 + hh * a11, w2 + hh * a12, w3 + hh * a13, w4 + hh * a14
    c2, s2 = _rotate(cs, sn, hh * w2)
    a21, a22, a23, a24 = _accel(P, c2, s2, q1 + hh * w1, q2 + hh * w2, q3 + hh * w3, q4 + hh * w4, v21, v22, v23, v24, u1, u2)
    v31, v32, v33, v34 = w1 + hh * a21, w2 + hh * a22, w3 + hh * a23, w4 + hh * a24
    c3, s3 = _rotate(cs, sn, hh * v22)
    a31, a32, a33, a34 = _accel(P, c3, s3, q1 + hh * v21, q2 + hh * v22, q3 + hh * v23, q4 + hh * v24, v31, v32, v33, v34, u1, u2)
    v41, v42, v43, v44 = w1 + h * a31, w2 + h * a32, w3 + h * a33, w4 + h * a34
    c4, s4 = _rotate(cs, sn, h * v32)
    a41, a42, a43, a44 = _accel(P, c4, s4, q1 + h * v31, q2 + h * v32, q3 + h * v33, q4 + h * v34, v41, v42, v43, v44, u1, u2)
    s = h / 6.0
    return (
        q1 + s * (w1 + 2.0 * (v21 + v31) + v41),
        q2 + s * (w2 + 2.0 * (v22 + v32) + v42),
        q3 + s * (w3 + 2.0 * (v23 + v33) + v43),
        q4 + s * (w4 + 2.0 * (v24 + v34) + v44),
        w1 + s * (a11 + 2.0 * (a21 + a31) + a41),
        w2 + s * (a12 + 2.0 * (a22 + a32) + a42),
        w3 + s * (a13 + 2.0 * (a23 + a33) + a43),
        w4 + s * (a14 + 2.0 * (a24 + a34) + a44),
    )


@njit(cache=True, fastmath=_FAST)
def _run(P, C, x0, refp, refv, refa, tl1, tl2, period, substeps, R1, R2, X, A, U, E):
    """Simulate one move; fill E (n,) and X (n,8), A (n,4), U (n,2); return the saturation flag.

    If X, A, U have a single row they receive only the latest sample (the final state at the end).
    """
    q1, q2, q3, q4, w1, w2, w3, w4 = x0[0], x0[1], x0[2], x0[3], x0[4], x0[5], x0[6], x0[7]
    n = refp.shape[0]
    full = X.shape[0] == n
    h = period / substeps
    saturated = False
    cs, sn, q2_cs = np.cos(q2), np.sin(q2), q2
    for k in range(n):
        if k % 1024 == 0:  # exact now and then; rotated forward in between
            cs, sn = np.cos(q2), np.sin(q2)
        else:
            cs, sn = _rotate(cs, sn, q2 - q2_cs)
        q2_cs = q2
        u1, u2 = computed_torque_kernel(
            C, q1, q2, q3, q4, w1, w2, w3, w4, refp[k, 0], refp[k, 1], refv[k, 0], refv[k, 1], refa[k, 0], refa[k, 1]
        )
        if abs(u1) > tl1:
            u1 = tl1 if u1 > 0.0 else -tl1
            saturated = True
        if abs(u2) > tl2:
            u2 = tl2 if u2 > 0.0 else -tl2
            saturated = True
        a1, a2, a3, a4 = _accel(P, cs, sn, q1, q2, q3, q4, w1, w2, w3, w4, u1, u2)
        j = k if full else 0
        X[j, 0], X[j, 1], X[j, 2], X[j, 3] = q1, q2, q3, q4
        X[j, 4], X[j, 5], X[j, 6], X[j, 7] = w1, w2, w3, w4
        A[j, 0], A[j, 1], A[j, 2], A[j, 3] = a1, a2, a3, a4
        U[j, 0], U[j, 1] = u1, u2
        E[k] = _endpoint(R1, R2, cs, sn, w1, w2, a1, a2)
        if k + 1 == n:
            break
        for j in range(substeps):
            if j > 0:
                cs, sn = _rotate(cs, sn, q2 - q2_cs)
                q2_cs = q2
                a1, a2, a3, a4 = _accel(P, cs, sn, q1, q2, q3, q4, w1, w2, w3, w4, u1, u2)
            q1, q2, q3, q4, w1, w2, w3, w4 = _rk4(P, h, q1, q2, q3, q4, w1, w2, w3, w4, u1, u2, a1, a2, a3, a4, cs, sn)
    return saturated


@njit(cache=True, parallel=True)
def _run_many(P, C, x0, refp, refv, refa, tl1, tl2, period, substeps, R1, R2, X, A, U, E, sat):
    for b in prange(refp.shape[0]):
        sat[b] = _run(P, C, x0, refp[b], refv[b], refa[b], tl1, tl2, period, substeps, R1, R2, X[b], A[b], U[b], E[b])


@njit(cache=True)
def _accel_py(P, x, u1, u2):
    return _accel(P, np.cos(x[1]), np.sin(x[1]), x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], u1, u2)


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
    """Run the batch kernel on references of shape ``(b, n, 2)``; keep ``rows`` state rows per move (``n``, or 1 for the last).

    Returns ``X (b, rows, 8), A (b, rows, 4), U (b, rows, 2), E (b, n), saturated (b,)``.
    """
    b, n = position.shape[:2]
    X, A, U, E = np.empty((b, rows, 8)), np.empty((b, rows, 4)), np.empty((b, rows, 2)), np.empty((b, n))
    sat = np.zeros(b, dtype=np.bool_)
    _run_many(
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
    n = reference.n
    # One move through the batch kernel: the same machine code as a batch, so a move scores the same either way.
    X, A, U, E, sat = run_moves(robot, x, n_sub, reference.position[None], reference.velocity[None], reference.acceleration[None], n)
    return _result(reference, X[0], A[0], U[0], E[0], bool(sat[0]))
