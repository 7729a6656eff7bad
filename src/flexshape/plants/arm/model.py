"""The two-link flexible-joint robot: parameters and the Lagrangian model.

Coordinates (thesis Sec. 3.2.1): ``theta = [theta1, theta2, theta3, theta4]``
with links 1, 2 and motors 1, 2.  ``theta1`` and ``theta3`` are inertial;
``theta2`` and ``theta4`` are measured relative to link 1.  The state is
``x = [theta, dtheta]`` (8 entries).

This module is the readable numpy reference of Eq. 3.1-3.25; the simulator
uses a scalar numba kernel that the tests check against it.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from flexshape import validate as v
from flexshape.plants.arm.gains import ControlGains
from flexshape.tables import read_text

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = [
    "RobotParameters",
    "load_robot",
    "default_robot",
    "robot_from_mapping",
    "mass_matrix",
    "coriolis",
    "damping_matrix",
    "stiffness_matrix",
    "coulomb",
    "full_dynamics",
    "spong_dynamics",
    "energy",
]

# Order of the packed parameter vector used by the numba kernels.
PARAM_NAMES = (
    "c1",
    "c2",
    "c3",
    "c4",
    "c5",
    "c6",
    "d1",
    "d2",
    "d3",
    "d4",
    "k5",
    "k6",
    "J3",
    "J4",
    "J5",
    "J6",
    "p1",
    "p2",
    "p3",
    "r",
    "R1",
    "R2",
    "friction_velocity_scale",
)

DEFAULT_HOLD_S = 10.0  # s simulated after the profile ends (bang-bang benchmark settles in ~7.8 s)


@dataclass(frozen=True)
class RobotParameters:
    """Physical parameters, geometry, limits, start pose and controller gains.

    Defaults are Table 3.1 with gear ratio ``r = 5`` (Sec. 4.3); the fields the
    thesis does not give are documented in ``data/robot_default.toml`` and
    ``docs/robot.md``.  Use :func:`dataclasses.replace` for variations.
    """

    c1: float = 0.04  # N m s/rad, link 1 viscous damping
    c2: float = 0.0214  # N m s/rad, link 2 viscous damping
    c3: float = 1.894e-4  # N m s/rad, motor 1 viscous damping
    c4: float = 1.497e-4  # N m s/rad, motor 2 viscous damping
    c5: float = 0.005  # N m s/rad, joint 1 spring damping
    c6: float = 8.128e-5  # N m s/rad, joint 2 spring damping
    d1: float = 0.0199  # N m, link 1 Coulomb friction
    d2: float = 0.0323  # N m, link 2 Coulomb friction
    d3: float = 0.005  # N m, motor 1 Coulomb friction
    d4: float = 0.0271  # N m, motor 2 Coulomb friction
    k5: float = 2.848  # N m/rad, joint 1 stiffness
    k6: float = 2.848  # N m/rad, joint 2 stiffness
    J3: float = 4.157e-5  # kg m^2
    J4: float = 7.543e-4  # kg m^2
    J5: float = 0.025  # kg m^2
    J6: float = 0.025  # kg m^2
    p1: float = 0.140  # kg m^2, Eq. 3.26
    p2: float = 0.0196  # kg m^2, Eq. 3.27
    p3: float = 0.0234  # kg m^2, Eq. 3.28
    r: float = 5.0  # -, gear ratio
    R1: float = 0.273  # m, link 1 length (joint 1 to accelerometer A)
    R2: float = 0.343  # m, link 2 length (joint 2 to accelerometer B)
    torque_limit_1: float = 2.47  # N m, motor 1 (Sec. 3.1.1)
    torque_limit_2: float = 1.35  # N m, motor 2 (Sec. 3.1.1)
    start_theta1: float = 0.0  # rad, link 1 start (inertial)
    start_theta2: float = 0.0  # rad, link 2 start (relative)
    link_move: float = 1.2  # rad, travel of each link
    friction_velocity_scale: float = 0.01  # rad/s, tanh smoothing of sign()
    gains: ControlGains = field(default_factory=ControlGains)

    def __post_init__(self) -> None:
        for name in ("c1", "c2", "c3", "c4", "c5", "c6", "d1", "d2", "d3", "d4"):
            object.__setattr__(self, name, v.nonnegative(name, getattr(self, name)))
        for name in ("k5", "k6", "J3", "J4", "J5", "J6", "p1", "p2", "p3", "r", "R1", "R2", "friction_velocity_scale"):
            object.__setattr__(self, name, v.positive(name, getattr(self, name)))
        for name in ("torque_limit_1", "torque_limit_2"):
            x = float(getattr(self, name))
            if not x > 0.0:  # inf is allowed: no limit
                raise v.InputError(f"{name} must be > 0, got {x:g}")
            object.__setattr__(self, name, x)
        for name in ("start_theta1", "start_theta2", "link_move"):
            object.__setattr__(self, name, v.finite(name, getattr(self, name)))
        if not isinstance(self.gains, ControlGains):
            raise v.InputError("gains must be a ControlGains")
        _check_positive_definite(self)

    # derived quantities ---------------------------------------------------
    @property
    def motor_move(self) -> float:
        """Travel of each motor in rad: ``r * link_move`` (6 rad by default)."""
        return self.r * self.link_move

    @property
    def start_state(self) -> np.ndarray:
        """Rest state at the start pose with relaxed springs, shape (8,)."""
        th = np.array([self.start_theta1, self.start_theta2, self.r * self.start_theta1, self.r * self.start_theta2])
        return np.concatenate([th, np.zeros(4)])

    @property
    def torque_limits(self) -> np.ndarray:
        """``[torque_limit_1, torque_limit_2]`` in N m."""
        return np.array([self.torque_limit_1, self.torque_limit_2])

    def as_array(self) -> np.ndarray:
        """The model parameters packed in :data:`PARAM_NAMES` order (numba kernels)."""
        return np.array([getattr(self, n) for n in PARAM_NAMES], dtype=float)


def _check_positive_definite(robot: RobotParameters) -> None:
    """M(theta2) is affine in cos(theta2), so SPD at cos = +-1 means SPD for all theta2."""
    for c in (-1.0, 1.0):
        m = _mass_matrix_cos(robot, c)
        if np.linalg.eigvalsh(m)[0] <= 0.0:
            raise v.InputError(
                "p1, p2, p3, J3..J6 and r give an inertia matrix that is not positive definite "
                f"(need p1*p2 > p3^2 and J5 >= J6 among others; cos(theta2) = {c:+g})"
            )


# ---------------------------------------------------------------------------
# TOML
# ---------------------------------------------------------------------------

_SECTIONS: dict[str, tuple[str, ...]] = {
    "model": ("c1", "c2", "c3", "c4", "c5", "c6", "d1", "d2", "d3", "d4", "k5", "k6", "J3", "J4", "J5", "J6", "p1", "p2", "p3", "r"),
    "geometry": ("R1", "R2"),
    "limits": ("torque_limit_1", "torque_limit_2"),
    "move": ("start_theta1", "start_theta2", "link_move"),
    "friction": ("velocity_scale",),
    "controller": ("kp", "kv", "rate_hz"),
}


def default_robot() -> RobotParameters:
    """The robot of ``data/robot_default.toml`` (Table 3.1 and documented choices)."""
    return load_robot(None)


def load_robot(path: str | Path | None = None) -> RobotParameters:
    """Read robot parameters from a TOML file.

    Parameters
    ----------
    path : str or Path, optional
        A file with the layout of the shipped ``data/robot_default.toml``
        (sections ``model``, ``geometry``, ``limits``, ``move``, ``friction``,
        ``controller``).  Every key is required.  ``None`` loads the default.

    Returns
    -------
    RobotParameters

    Raises
    ------
    InputError
        Unreadable file, unknown or missing section/key, or a bad value; the
        message names the field.
    """
    if path is None:
        text = resources.files("flexshape").joinpath("data/robot_default.toml").read_text(encoding="utf-8")
        source = "robot_default.toml"
    else:
        p = Path(path)
        text = read_text(p, "robot file", max_bytes=2**20)
        source = str(p)
    try:
        data = tomllib.loads(text)
    except (tomllib.TOMLDecodeError, RecursionError, OverflowError) as exc:
        raise v.InputError(f"robot file {source!r} is not valid TOML: {' '.join(str(exc).split())}") from None
    return robot_from_mapping(data)


def robot_from_mapping(data: Mapping[str, Any]) -> RobotParameters:
    """Robot parameters from a parsed TOML document in the layout of ``data/robot_default.toml``.

    Raises
    ------
    InputError
        Unknown or missing section/key or a bad value; the message names the field.
    """
    unknown = sorted(set(data) - set(_SECTIONS))
    if unknown:
        raise v.InputError(f"unknown section [{unknown[0]}] in robot file; expected {', '.join(_SECTIONS)}")
    flat: dict[str, Any] = {}
    for section, keys in _SECTIONS.items():
        table = data.get(section)
        if not isinstance(table, Mapping):
            raise v.InputError(f"robot file is missing section [{section}]")
        extra = sorted(set(table) - set(keys))
        if extra:
            raise v.InputError(f"unknown field {section}.{extra[0]} in robot file")
        for key in keys:
            if key not in table:
                raise v.InputError(f"robot file is missing field {section}.{key}")
            value = table[key]
            if key in ("kp", "kv"):
                if not isinstance(value, list) or any(isinstance(x, (bool, str)) for x in value):
                    raise v.InputError(f"{section}.{key} must be a list of two numbers, got {value!r}")
            elif isinstance(value, (bool, str, list, dict)):
                raise v.InputError(f"{section}.{key} must be a number, got {value!r}")
            flat[f"{section}.{key}"] = value
    try:
        gains = ControlGains(tuple(flat["controller.kp"]), tuple(flat["controller.kv"]), flat["controller.rate_hz"])
    except v.InputError as exc:
        raise v.InputError(f"controller.{exc}") from None
    kwargs = {k.split(".", 1)[1]: x for k, x in flat.items() if not k.startswith("controller.")}
    kwargs["friction_velocity_scale"] = kwargs.pop("velocity_scale")
    try:
        return RobotParameters(**kwargs, gains=gains)
    except v.InputError as exc:
        field_name, _, rest = str(exc).partition(" ")
        where = {"friction_velocity_scale": "friction.velocity_scale"}.get(field_name)
        where = where or next((f"{s}.{field_name}" for s, keys in _SECTIONS.items() if field_name in keys), None)
        raise v.InputError(f"{where} {rest}" if where else str(exc)) from None


# ---------------------------------------------------------------------------
# the full model, Eq. 3.1-3.13
# ---------------------------------------------------------------------------


def _mass_matrix_cos(robot: RobotParameters, c: float) -> np.ndarray:
    p1, p2, p3, r = robot.p1, robot.p2, robot.p3, robot.r
    m11 = p1 + p2 + 2.0 * p3 * c
    m12 = p2 + p3 * c
    m14 = robot.J4 + robot.J6 / r
    m33 = robot.J3 + robot.J5 / r**2
    m44 = robot.J4 + robot.J5 / r**2
    return np.array([[m11, m12, 0.0, m14], [m12, p2, 0.0, 0.0], [0.0, 0.0, m33, 0.0], [m14, 0.0, 0.0, m44]])


def mass_matrix(robot: RobotParameters, theta2: float) -> np.ndarray:
    """Inertia matrix ``M(theta)`` of Eq. 3.2, shape (4, 4).

    Notes
    -----
    Eq. 3.3-3.8 written with Eq. 3.26-3.28: ``m11 = p1 + p2 + 2 p3 cos theta2``,
    ``m12 = p2 + p3 cos theta2``, ``m22 = p2``, ``m14 = J4 + J6/r``,
    ``m33 = J3 + J5/r^2``, ``m44 = J4 + J5/r^2``.
    """
    return _mass_matrix_cos(robot, math.cos(float(theta2)))


def coriolis(robot: RobotParameters, theta2: float, dtheta: np.ndarray) -> np.ndarray:
    """Coriolis and centrifugal vector ``V`` of Eq. 3.9, shape (4,).

    Notes
    -----
    ``V = dM/dt dtheta - 1/2 d(dtheta^T M dtheta)/dtheta`` for the M of Eq. 3.2,
    which reproduces Eq. 3.9 with ``m2 l1 a2 = p3``.
    """
    w1, w2 = float(dtheta[0]), float(dtheta[1])
    s = math.sin(float(theta2))
    return np.array([-robot.p3 * (2.0 * w1 * w2 + w2 * w2) * s, robot.p3 * w1 * w1 * s, 0.0, 0.0])


def damping_matrix(robot: RobotParameters) -> np.ndarray:
    """Viscous damping matrix ``C`` of Eq. 3.10 (with spring dampers c5, c6)."""
    c1, c2, c3, c4, c5, c6, r = robot.c1, robot.c2, robot.c3, robot.c4, robot.c5, robot.c6, robot.r
    return np.array(
        [
            [c1 + c5, 0.0, -c5 / r, 0.0],
            [0.0, c2 + c6, 0.0, -c6 / r],
            [-c5 / r, 0.0, c3 + c5 / r**2, 0.0],
            [0.0, -c6 / r, 0.0, c4 + c6 / r**2],
        ]
    )


def stiffness_matrix(robot: RobotParameters) -> np.ndarray:
    """Spring matrix ``K`` of Eq. 3.11."""
    k5, k6, r = robot.k5, robot.k6, robot.r
    return np.array(
        [
            [k5, 0.0, -k5 / r, 0.0],
            [0.0, k6, 0.0, -k6 / r],
            [-k5 / r, 0.0, k5 / r**2, 0.0],
            [0.0, -k6 / r, 0.0, k6 / r**2],
        ]
    )


def coulomb(robot: RobotParameters, dtheta: np.ndarray) -> np.ndarray:
    """Coulomb friction ``D`` of Eq. 3.12 with ``sign(w)`` smoothed to ``tanh(w / w_s)``.

    ``w_s = robot.friction_velocity_scale``; see docs/robot.md for the choice.
    """
    d = np.array([robot.d1, robot.d2, robot.d3, robot.d4])
    return d * np.tanh(np.asarray(dtheta, dtype=float) / robot.friction_velocity_scale)


def full_dynamics(robot: RobotParameters, state: np.ndarray, motor_torque: np.ndarray) -> np.ndarray:
    """Time derivative of the state under the full model, Eq. 3.1.

    Parameters
    ----------
    robot : RobotParameters
    state : array_like, shape (8,)
        ``[theta1..theta4, dtheta1..dtheta4]``.
    motor_torque : array_like, shape (2,)
        ``T_motor = [T1, T2]`` in N m (Eq. 3.13).

    Returns
    -------
    ndarray, shape (8,)
        ``[dtheta, ddtheta]`` with ``M ddtheta = T - V - C dtheta - K theta - D``.
    """
    x = np.asarray(state, dtype=float)
    th, w = x[:4], x[4:]
    torque = np.array([0.0, 0.0, motor_torque[0], motor_torque[1]])
    rhs = torque - coriolis(robot, th[1], w) - damping_matrix(robot) @ w - stiffness_matrix(robot) @ th - coulomb(robot, w)
    return np.concatenate([w, np.linalg.solve(mass_matrix(robot, th[1]), rhs)])


def energy(robot: RobotParameters, state: np.ndarray) -> float:
    """Kinetic plus spring energy ``1/2 w^T M w + 1/2 theta^T K theta`` in J.

    Conserved by Eq. 3.1 when damping, friction and torques are zero.
    """
    x = np.asarray(state, dtype=float)
    th, w = x[:4], x[4:]
    return float(0.5 * w @ mass_matrix(robot, th[1]) @ w + 0.5 * th @ stiffness_matrix(robot) @ th)


# ---------------------------------------------------------------------------
# the Spong reduced model, Eq. 3.14-3.25
# ---------------------------------------------------------------------------


def _spong_mass_matrix(robot: RobotParameters, theta2: float) -> np.ndarray:
    """``M_reduced = diag(M_1(theta), M_3)`` of Eq. 3.17-3.19 (no m14 coupling)."""
    m = mass_matrix(robot, theta2)
    m[0, 3] = m[3, 0] = 0.0
    return m


def _spong_damping_matrix(robot: RobotParameters) -> np.ndarray:
    """``C_reduced = diag(c1, c2, c3, c4)`` of Eq. 3.14 (spring damping dropped)."""
    return np.diag([robot.c1, robot.c2, robot.c3, robot.c4])


def spong_dynamics(robot: RobotParameters, state: np.ndarray, motor_torque: np.ndarray) -> np.ndarray:
    """Time derivative of the state under the Spong model, Eq. 3.20-3.25.

    Notes
    -----
    Link part (3.20): ``M_1 ddtheta_l + V_l + C_l dtheta_l + K_s (theta_l - theta_m/r) = 0``.
    Motor part (3.21): ``M_3 ddtheta_m + C_m dtheta_m + K_s (theta_m/r^2 - theta_l/r) = T``.
    Eq. 3.24 as printed has ``-M_3^{-1}[T - C_m dtheta_m - K_s(...)]``; solving
    3.21 gives ``+M_3^{-1}[...]``, which is used here.  Coulomb friction (smoothed)
    is kept in both parts, as in Eq. 3.1.
    """
    x = np.asarray(state, dtype=float)
    th, w = x[:4], x[4:]
    ks = np.diag([robot.k5, robot.k6])
    r = robot.r
    m = _spong_mass_matrix(robot, th[1])
    dfric = coulomb(robot, w)
    stretch = th[:2] - th[2:] / r
    link = -np.linalg.solve(m[:2, :2], coriolis(robot, th[1], w)[:2] + np.diag([robot.c1, robot.c2]) @ w[:2] + ks @ stretch + dfric[:2])
    motor = (np.asarray(motor_torque, dtype=float) - np.diag([robot.c3, robot.c4]) @ w[2:] + ks @ stretch / r - dfric[2:]) / np.diag(m)[2:]
    return np.concatenate([w, link, motor])
