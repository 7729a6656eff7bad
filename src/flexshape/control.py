"""Discrete computed-torque control of the two motors (thesis Sec. 3.4).

The controller samples the full state at ``rate_hz`` and holds the motor
torques constant until the next sample (zero-order hold).  The law is written
once, as a scalar numba kernel, so the simulator and Python callers use the
same code.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from . import validate as v

if TYPE_CHECKING:  # pragma: no cover
    from .robot import RobotParameters

__all__ = ["ControlGains", "computed_torque", "computed_torque_kernel"]


@dataclass(frozen=True)
class ControlGains:
    """Servo gains of the computed-torque controller.

    Attributes
    ----------
    kp : tuple of float
        Position gains ``K_p`` in 1/s^2, motor 1 then motor 2.
    kv : tuple of float
        Velocity gains ``K_v`` in 1/s.
    rate_hz : float
        Controller sample rate in Hz (2 kHz on the lab arm, Sec. 3.1.1).
    """

    kp: tuple[float, float] = (3600.0, 3600.0)
    kv: tuple[float, float] = (120.0, 120.0)
    rate_hz: float = 2000.0

    def __post_init__(self) -> None:
        for name in ("kp", "kv"):
            vals = tuple(getattr(self, name))
            if len(vals) != 2:
                raise v.InputError(f"{name} must have two entries (motor 1, motor 2), got {len(vals)}")
            object.__setattr__(self, name, tuple(v.positive(f"{name}[{i}]", x) for i, x in enumerate(vals)))
        object.__setattr__(self, "rate_hz", v.positive("rate_hz", self.rate_hz))

    @property
    def period_s(self) -> float:
        """Sample period in s."""
        return 1.0 / self.rate_hz


@njit(cache=True)
def computed_torque_kernel(prm, x, pd, vd, ad, kp, kv, out):
    """Write the motor torques of Eq. 3.29-3.31 into ``out`` (length 2).

    ``prm`` is :meth:`RobotParameters.as_array`; ``x`` the state
    ``[theta1..4, dtheta1..4]``; ``pd, vd, ad`` the desired motor position,
    velocity and acceleration (length 2).  Torques are not clipped here.
    """
    c3, c4, c5, c6 = prm[2], prm[3], prm[4], prm[5]
    d3, d4 = prm[8], prm[9]
    k5, k6 = prm[10], prm[11]
    J3, J4, J5 = prm[12], prm[13], prm[14]
    r, ws = prm[19], prm[22]
    m33 = J3 + J5 / (r * r)
    m44 = J4 + J5 / (r * r)
    # Eq. 3.29: C_H thetadot + D_M + K_s (theta_motor / r^2 - theta_link / r)
    mb1 = -c5 / r * x[4] + (c3 + c5 / (r * r)) * x[6] + d3 * np.tanh(x[6] / ws) + k5 * (x[2] / (r * r) - x[0] / r)
    mb2 = -c6 / r * x[5] + (c4 + c6 / (r * r)) * x[7] + d4 * np.tanh(x[7] / ws) + k6 * (x[3] / (r * r) - x[1] / r)
    # Eq. 3.30 with M_3 = diag(m33, m44)
    sb1 = m33 * (ad[0] + kv[0] * (vd[0] - x[6]) + kp[0] * (pd[0] - x[2]))
    sb2 = m44 * (ad[1] + kv[1] * (vd[1] - x[7]) + kp[1] * (pd[1] - x[3]))
    out[0] = mb1 + sb1  # Eq. 3.31
    out[1] = mb2 + sb2


def computed_torque(robot: "RobotParameters", state, desired_position, desired_velocity, desired_acceleration) -> np.ndarray:
    """Motor torques (N m) of the computed-torque law for one state.

    Parameters
    ----------
    robot : RobotParameters
        Plant model (the controller assumes a perfect model) and gains.
    state : array_like, shape (8,)
        ``[theta1, theta2, theta3, theta4, dtheta1, ..., dtheta4]`` in rad, rad/s.
    desired_position, desired_velocity, desired_acceleration : array_like, shape (2,)
        Motor references theta_M,d and their derivatives.

    Returns
    -------
    ndarray, shape (2,)
        ``T_motor = T_mb + T_sb``, unclipped.

    Notes
    -----
    Eq. 3.29 (model part, with ``C_H`` the last two rows of Eq. 3.10 and the
    Coulomb term smoothed like the plant's), Eq. 3.30 (servo part, ``M_3 =
    diag(m33, m44)`` of Eq. 3.19) and Eq. 3.31.
    """
    out = np.zeros(2)
    g = robot.gains
    computed_torque_kernel(
        robot.as_array(),
        np.asarray(state, dtype=float),
        np.asarray(desired_position, dtype=float),
        np.asarray(desired_velocity, dtype=float),
        np.asarray(desired_acceleration, dtype=float),
        np.asarray(g.kp, dtype=float),
        np.asarray(g.kv, dtype=float),
        out,
    )
    return out
