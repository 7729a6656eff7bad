"""Discrete computed-torque control of the two motors (thesis Sec. 3.4).

The controller samples the full state at ``rate_hz`` and holds the motor
torques constant until the next sample (zero-order hold).  The law is written
once, as a scalar numba kernel, so the simulator and Python callers use the
same code.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from flexshape._jit import njit
from flexshape.plants.arm.friction import smooth_sign
from flexshape.plants.arm.gains import ControlGains  # re-exported beside the control law (defined apart: the model loads without numba)

if TYPE_CHECKING:  # pragma: no cover
    from flexshape.plants.arm.model import RobotParameters

__all__ = ["ControlGains", "computed_torque", "computed_torque_kernel", "controller_constants"]


def controller_constants(robot: RobotParameters) -> tuple:
    """Constants of the control law, packed for :func:`computed_torque_kernel`."""
    r = robot.r
    m33 = robot.J3 + robot.J5 / r**2
    m44 = robot.J4 + robot.J5 / r**2
    g = robot.gains
    return (
        robot.c5 / r,
        robot.c6 / r,
        robot.c3 + robot.c5 / r**2,
        robot.c4 + robot.c6 / r**2,
        robot.d3,
        robot.d4,
        robot.k5 / r,
        robot.k6 / r,
        1.0 / r,
        1.0 / robot.friction_velocity_scale,
        m33,
        m44,
        g.kp[0],
        g.kp[1],
        g.kv[0],
        g.kv[1],
    )


@njit(cache=True, inline="always", fastmath={"contract", "arcp", "nsz", "reassoc"})
def computed_torque_kernel(C, q1, q2, q3, q4, w1, w2, w3, w4, pd1, pd2, vd1, vd2, ad1, ad2):
    """Motor torques ``(T1, T2)`` of Eq. 3.29-3.31, unclipped.

    ``C`` is :func:`controller_constants`; ``q, w`` the measured angles and
    rates; ``pd, vd, ad`` the motor references.
    """
    c5r, c6r, c35, c46, d3, d4, k5r, k6r, ir, iws, m33, m44, kp1, kp2, kv1, kv2 = C
    # Eq. 3.29: C_H thetadot + D_M + K_s (theta_motor / r^2 - theta_link / r)
    mb1 = -c5r * w1 + c35 * w3 + d3 * smooth_sign(w3 * iws) + k5r * (q3 * ir - q1)
    mb2 = -c6r * w2 + c46 * w4 + d4 * smooth_sign(w4 * iws) + k6r * (q4 * ir - q2)
    # Eq. 3.30 with M_3 = diag(m33, m44); Eq. 3.31 adds the parts
    sb1 = m33 * (ad1 + kv1 * (vd1 - w3) + kp1 * (pd1 - q3))
    sb2 = m44 * (ad2 + kv2 * (vd2 - w4) + kp2 * (pd2 - q4))
    return mb1 + sb1, mb2 + sb2


def computed_torque(robot: RobotParameters, state, desired_position, desired_velocity, desired_acceleration) -> np.ndarray:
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
    x = [float(a) for a in np.asarray(state, dtype=float)]
    refs = [float(a) for a in np.concatenate([np.ravel(desired_position), np.ravel(desired_velocity), np.ravel(desired_acceleration)])]
    return np.array(_torque_py(controller_constants(robot), *x, *refs))


@njit(cache=True)
def _torque_py(C, q1, q2, q3, q4, w1, w2, w3, w4, pd1, pd2, vd1, vd2, ad1, ad2):
    return computed_torque_kernel(C, q1, q2, q3, q4, w1, w2, w3, w4, pd1, pd2, vd1, vd2, ad1, ad2)
