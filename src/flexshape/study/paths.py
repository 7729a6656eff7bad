"""The arm's path between two end points (thesis Sec. 5.3): joint line, Cartesian line, or away from the slow mode.

The thesis fixed only the start and the end of the move and suggested, as
future work, a path that avoids exciting the flexible direction.  Here three
paths between the same two link poses run on the simulated arm, each with the
same time law and shaping, so only the geometry differs:

* **joint** -- both motors move in proportion (the thesis move);
* **cartesian** -- the endpoint B runs on the straight line between the two
  points of the plane (inverse kinematics, :func:`inverse_kinematics`);
* **slow-mode** -- a joint-space arc (a quadratic Bezier curve, its control
  point moved off the joint line by ``beta``) chosen to move little along the
  slow mode: ``beta`` minimizes ``int |phi_1(theta2)^T M(theta2) dq|``, the
  travel along the slow mode's (mass-normalized, locked-motor) shape, which
  depends on the configuration.

Each geometric path ``q(s)`` gets the bang-bang time law ``s(t)``, stretched
so that the largest motor acceleration is exactly ``a_max``
(``q'' = q_s s'' + q_ss s'^2`` scales as ``1/T^2``), and is then convolved
with the same impulse shaper for the plant's modes, which never raises a peak.
The metric is the arm's: residual ``|OB''|`` after the command ends, settling
to 0.3 m/s^2 and the total move time.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from flexshape import validate as v
from flexshape.families.shapers import Shaper, multi_mode_shaper
from flexshape.motion.trajectory import AxisPoint, TrajectoryBase
from flexshape.plants.arm.kinematics import forward_kinematics, inverse_kinematics
from flexshape.plants.arm.model import RobotParameters, mass_matrix
from flexshape.plants.arm.plant import ArmPlant

__all__ = ["ArmPath", "PathRow", "PathComparison", "compare_arm_paths", "slow_mode_travel", "PATH_START", "PATH_END"]

#: Link angles (theta1, theta2) of the comparison's start, rad: the thesis move started off the straight arm,
#: where a straight line in the plane is defined (at theta2 = 0 the arm is singular).
PATH_START = (0.0, 0.3)
#: Link angles at the end: 1.2 rad on each link, as the thesis move.
PATH_END = (1.2, 1.5)
_GRID = 2001  # points of the path parameter on which geometry is tabulated
_BETAS = np.linspace(-2.0, 2.0, 81)  # control-point offsets tried, in units of half the joint move


@dataclass(frozen=True, eq=False)
class ArmPath(TrajectoryBase):
    """A geometric motor path ``q(s)`` run with a time law and shaped by impulses, relative to the start.

    Attributes
    ----------
    name : str
    s_grid, q, dq, ddq : ndarray
        The path parameter on ``[0, 1]``, motor angles relative to the start
        and their derivatives in ``s``, ``(n, 2)``.
    time : float
        Duration ``T`` of the unshaped time law, s.
    shaper : Shaper
    names : tuple of str
    """

    name: str
    s_grid: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    time: float
    shaper: Shaper
    names: tuple[str, ...] = ("motor_1", "motor_2")

    @property
    def duration(self) -> float:  # type: ignore[override]
        return self.time + self.shaper.duration

    def _unshaped(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s, sd, sdd = _bang_bang_law(t, self.time)
        interp = lambda arr: np.column_stack([np.interp(s, self.s_grid, arr[:, j]) for j in range(2)])  # noqa: E731
        q, dq, ddq = interp(self.q), interp(self.dq), interp(self.ddq)
        return q, dq * sd[:, None], dq * sdd[:, None] + ddq * (sd * sd)[:, None]

    def at(self, t: np.ndarray | float) -> AxisPoint:
        """Motor positions, velocities, accelerations relative to the start (jerk left at zero: a bang-bang law)."""
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        pos, vel, acc = np.zeros((tt.size, 2)), np.zeros((tt.size, 2)), np.zeros((tt.size, 2))
        for amp, delay in zip(self.shaper.amplitudes, self.shaper.times, strict=True):
            p, vv, a = self._unshaped(tt - delay)
            pos += amp * p
            vel += amp * vv
            acc += amp * a
        shape = (*np.shape(t), 2)
        return AxisPoint(pos.reshape(shape), vel.reshape(shape), acc.reshape(shape), np.zeros(shape))


def _bang_bang_law(t: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``s, s', s''`` of the rest-to-rest bang-bang from 0 to 1 over ``T``."""
    x = np.clip(t / T, 0.0, 1.0)
    first = x <= 0.5
    s = np.where(first, 2 * x * x, 1 - 2 * (1 - x) ** 2)
    sd = np.where(first, 4 * x, 4 * (1 - x)) / T
    sdd = np.where(first, 4.0, -4.0) / T**2
    inside = (t > 0) & (t < T)
    return s, np.where(inside, sd, 0.0), np.where(inside, sdd, 0.0)


def _scaled_time(dq: np.ndarray, ddq: np.ndarray, a_max: float) -> float:
    """``T`` such that the largest motor acceleration of the bang-bang law on this path is ``a_max``."""
    x = np.linspace(0.0, 1.0, 4001)
    s = np.where(x <= 0.5, 2 * x * x, 1 - 2 * (1 - x) ** 2)
    sd, sdd_pos = np.where(x <= 0.5, 4 * x, 4 * (1 - x)), np.where(x <= 0.5, 4.0, -4.0)
    grid = np.linspace(0.0, 1.0, dq.shape[0])
    c = 0.0
    for j in range(2):
        d1, d2 = np.interp(s, grid, dq[:, j]), np.interp(s, grid, ddq[:, j])
        c = max(c, float(np.max(np.abs(d1 * sdd_pos + d2 * sd * sd))))
    return float(np.sqrt(c / a_max))


def _derivatives(q: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return np.gradient(q, s, axis=0, edge_order=2), np.gradient(np.gradient(q, s, axis=0, edge_order=2), s, axis=0, edge_order=2)


def _slow_shape(robot, theta2: float) -> np.ndarray:
    """The mass-normalized locked-motor slow mode shape of the links at ``theta2``."""
    m = mass_matrix(robot, theta2)[:2, :2]
    k = np.diag([robot.k5, robot.k6])
    lam, vec = np.linalg.eig(np.linalg.solve(m, k))
    phi = np.real(vec[:, int(np.argmin(lam.real))])
    return phi / np.sqrt(phi @ m @ phi)


def _slow_rows(robot, theta2: np.ndarray) -> np.ndarray:
    """``phi_1(theta2)^T M(theta2)`` at each ``theta2``, ``(n, 2)``, the sign fixed by continuity."""
    rows = np.array([_slow_shape(robot, float(x)) @ mass_matrix(robot, float(x))[:2, :2] for x in theta2])
    flip = np.cumprod(np.concatenate([[1.0], np.sign(np.sum(rows[1:] * rows[:-1], axis=1))]))
    return rows * flip[:, None]


def slow_mode_travel(robot, links: np.ndarray) -> float:
    """``int |phi_1^T M dq|`` along a link path ``(n, 2)`` (rad, link side): its travel along the slow mode.

    The row ``phi_1^T M`` is tabulated over the path's range of ``theta2`` and interpolated.
    """
    v.instance("robot", robot, RobotParameters, "a RobotParameters")
    links = _pose_array("links", links, (-1, 2))
    if not 2 <= links.shape[0] <= 10**6:
        raise v.InputError(f"links needs 2 to 1000000 poses, got {links.shape[0]}")
    lo, hi = float(np.min(links[:, 1])), float(np.max(links[:, 1]))
    table = np.linspace(lo, hi, 65) if hi > lo else np.array([lo, lo + 1e-9])
    rows = _slow_rows(robot, table)
    mid = 0.5 * (links[1:, 1] + links[:-1, 1])
    w = np.column_stack([np.interp(mid, table, rows[:, j]) for j in range(2)])
    return float(np.sum(np.abs(np.sum(w * np.diff(links, axis=0), axis=1))))


def _pose_array(name: str, value: Any, shape: tuple[int, ...]) -> np.ndarray:
    """``value`` as a finite float array of ``shape`` (``-1``: any length), refusing text, bools and ragged rows."""
    if isinstance(value, (str, bytes, bool, np.bool_)) or value is None:
        raise v.InputTypeError(f"{name} must be an array of numbers of shape {shape}, got {type(value).__name__}")
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise v.InputTypeError(f"{name} must be an array of numbers of shape {shape}") from None
    if arr.ndim != len(shape) or any(want not in (-1, got) for want, got in zip(shape, arr.shape, strict=True)):
        raise v.InputError(f"{name} must have shape {shape} (-1: any length), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise v.InputError(f"{name} must be finite")
    return arr


def _bezier(q0: np.ndarray, q1: np.ndarray, qm: np.ndarray, s: np.ndarray) -> np.ndarray:
    return ((1 - s) ** 2)[:, None] * q0 + (2 * s * (1 - s))[:, None] * qm + (s * s)[:, None] * q1


@dataclass(frozen=True)
class PathRow:
    """One path's figures: times in s, residual in m/s^2, lengths in m, travel in the mode's unit."""

    path: str
    actuation_time: float
    settling_time: float
    total_move_time: float
    peak_residual_acceleration: float
    endpoint_path_length: float
    slow_mode_travel: float
    peak_motor_acceleration: float
    torque_saturated: bool


@dataclass(frozen=True, eq=False)
class PathComparison:
    """Three paths between the same end points on the arm, same shaping and ``a_max``."""

    rows: tuple[PathRow, ...]
    a_max: float
    shaper: str
    start: tuple[float, float]
    end: tuple[float, float]
    beta: float

    def __repr__(self) -> str:
        best = min(self.rows, key=lambda r: r.total_move_time)
        return f"PathComparison({len(self.rows)} paths, a_max={self.a_max:g} rad/s^2, shaper={self.shaper}, fastest={best.path})"

    def to_dict(self) -> dict[str, Any]:
        return {
            "a_max": self.a_max,
            "shaper": self.shaper,
            "start_links_rad": list(self.start),
            "end_links_rad": list(self.end),
            "slow_mode_beta": self.beta,
            "paths": [dict(vars(r)) for r in self.rows],
        }


def _path(name: str, q: np.ndarray, s: np.ndarray, a_max: float, shaper: Shaper) -> ArmPath:
    dq, ddq = _derivatives(q, s)
    return ArmPath(name, s, q, dq, ddq, _scaled_time(dq, ddq, a_max), shaper)


def arm_paths(plant: ArmPlant, a_max: float, shaper: Shaper, start=PATH_START, end=PATH_END) -> tuple[list[ArmPath], float]:
    """The three paths (motor angles relative to the start), and the slow-mode path's ``beta``."""
    rb = plant.robot
    s = np.linspace(0.0, 1.0, _GRID)
    l0, l1 = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    joint = l0 + s[:, None] * (l1 - l0)
    b0, b1 = (np.array(forward_kinematics(q[0], q[1], rb.R1, rb.R2)) for q in (l0, l1))
    line = b0 + s[:, None] * (b1 - b0)
    elbow = 1 if l0[1] >= 0 else -1
    t1, t2 = inverse_kinematics(line[:, 0], line[:, 1], rb.R1, rb.R2, elbow)
    cart = np.column_stack([np.unwrap(t1), t2])
    normal = np.array([-(l1 - l0)[1], (l1 - l0)[0]]) / 2.0
    costs = [slow_mode_travel(rb, _bezier(l0, l1, 0.5 * (l0 + l1) + b * normal, s[::10])) for b in _BETAS]
    beta = float(_BETAS[int(np.argmin(costs))])
    arc = _bezier(l0, l1, 0.5 * (l0 + l1) + beta * normal, s)
    paths = [_path(n, rb.r * (links - l0), s, a_max, shaper) for n, links in (("joint", joint), ("cartesian", cart), ("slow-mode", arc))]
    return paths, beta


def compare_arm_paths(
    plant: ArmPlant | None = None,
    a_max: float = 45.0,
    *,
    shaper: str = "zvd",
    start: tuple[float, float] = PATH_START,
    end: tuple[float, float] = PATH_END,
    hold_s: float | None = None,
) -> PathComparison:
    """Simulate the joint, Cartesian and slow-mode paths between two link poses.

    Parameters
    ----------
    plant : ArmPlant, optional
        The arm (default the thesis arm); its start pose is set to ``start``.
    a_max : float
        The largest motor acceleration of every path, rad/s^2.
    shaper : str
        The impulse shaper, designed for the plant's modes at ``start``.
    start, end : pair of float
        Link angles ``(theta1, theta2)`` in rad.
    hold_s : float, optional
        Time simulated after each command ends (default the plant's).

    Returns
    -------
    PathComparison

    Examples
    --------
    >>> res = compare_arm_paths(a_max=45.0)
    >>> [r.path for r in res.rows]
    ['joint', 'cartesian', 'slow-mode']
    """
    a = v.positive("a_max", a_max)
    arm = ArmPlant() if plant is None else v.instance("plant", plant, ArmPlant, "an ArmPlant or None")
    v.instance("shaper", shaper, str, "a shaper name")
    start = tuple(_pose_array("start", start, (2,)).tolist())
    end = tuple(_pose_array("end", end, (2,)).tolist())
    if hold_s is not None:
        v.nonnegative("hold_s", hold_s)
    arm = replace(arm, robot=replace(arm.robot, start_theta1=float(start[0]), start_theta2=float(start[1])))
    modes = arm.modes()
    shp = multi_mode_shaper(shaper, modes.frequencies_rad_s.tolist(), modes.damping_ratios.tolist())
    paths, beta = arm_paths(arm, a, shp, start, end)
    rb = arm.robot
    rows = []
    for path in paths:
        resp = arm.simulate_trajectory(path, hold_s=hold_s)
        met = arm.metric.score(resp)
        links = path.q / rb.r + np.asarray(start)
        xy = np.column_stack(forward_kinematics(links[:, 0], links[:, 1], rb.R1, rb.R2))
        peak = float(np.max(np.abs(path.at(np.linspace(0.0, path.duration, 8001)).acceleration)))
        rows.append(
            PathRow(
                path.name,
                met.actuation_time,
                met.settling_time,
                met.total_move_time,
                met.peak_residual_acceleration,
                float(np.sum(np.linalg.norm(np.diff(xy, axis=0), axis=1))),
                slow_mode_travel(rb, links[::10]),
                peak,
                met.torque_saturated,
            )
        )
    return PathComparison(tuple(rows), a, shp.name, tuple(start), tuple(end), beta)  # type: ignore[arg-type]
