"""Configuration-dependent natural frequencies of the closed loop (Sec. 3.5).

Linearize plant + computed torque about a rest pose with link 2 at ``theta2``
and read the vibration modes off the eigenvalues of the system matrix A.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexshape import validate as v
from flexshape.plants.arm.model import RobotParameters, damping_matrix, default_robot, mass_matrix, stiffness_matrix

__all__ = ["ModeResult", "linearized_closed_loop", "system_matrix", "robot_modes", "default_modes_rad_s", "locked_motor_modes"]


@dataclass(frozen=True)
class ModeResult:
    """The two vibration modes of the linearized closed loop over ``theta2``.

    Attributes
    ----------
    theta2 : ndarray, shape (n,)
        Link 2 angle in rad.
    modes_rad_s : ndarray, shape (n, 2)
        Damped natural frequencies ``Im(lambda)`` in rad/s, ascending (the
        thesis's definition, Sec. 3.5).
    magnitudes_rad_s : ndarray, shape (n, 2)
        Undamped natural frequencies ``|lambda|`` in rad/s.
    damping_ratios : ndarray, shape (n, 2)
        ``zeta = -Re(lambda) / |lambda|``.
    eigenvalues : ndarray, shape (n, 8), complex
        All eigenvalues of A.
    """

    theta2: np.ndarray
    modes_rad_s: np.ndarray
    magnitudes_rad_s: np.ndarray
    damping_ratios: np.ndarray
    eigenvalues: np.ndarray


def linearized_closed_loop(
    robot: RobotParameters, theta2: float, *, thesis_eq339: bool = False
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``M_lin, C_lin, K_lin`` of Eq. 3.35-3.40 at link 2 angle ``theta2``.

    Parameters
    ----------
    robot : RobotParameters
    theta2 : float
        Equilibrium angle of link 2 (rad).
    thesis_eq339 : bool
        Keep ``-c5/r`` and ``-c6/r`` in the motor rows of ``C_lin`` as printed
        in Eq. 3.39.  The default (False) is the derived closed loop.

    Notes
    -----
    Substituting Eq. 3.29-3.31 into the motor rows of Eq. 3.1 cancels the whole
    motor row of ``C dtheta`` (``C_H`` is exactly that row), of ``K theta`` and
    of ``D``, leaving ``M_row ddtheta + M_3 (K_v dtheta_m + K_p theta_m) = ref``.
    So the motor rows of ``C_lin`` are ``[0, 0, m33 Kv3, 0]`` and
    ``[0, 0, 0, m44 Kv4]``; Eq. 3.40 cancels the spring terms the same way, but
    Eq. 3.39 keeps the ``-c5/r, -c6/r`` terms, inconsistently.  ``V`` is
    quadratic in the velocities and drops out; ``m14`` stays in ``M_lin``
    because the controller uses ``M_3`` only (Eq. 3.30).
    """
    th2 = v.finite("theta2", theta2)
    kp, kv = robot.gains.kp, robot.gains.kv
    m = mass_matrix(robot, th2)
    c = damping_matrix(robot)
    k = stiffness_matrix(robot)
    m33, m44 = m[2, 2], m[3, 3]
    c_motor = np.zeros((2, 4))
    if thesis_eq339:
        c_motor[:, :2] = c[2:, :2]
    c_motor[0, 2], c_motor[1, 3] = m33 * kv[0], m44 * kv[1]
    k_motor = np.zeros((2, 4))
    k_motor[0, 2], k_motor[1, 3] = m33 * kp[0], m44 * kp[1]
    return m, np.vstack([c[:2], c_motor]), np.vstack([k[:2], k_motor])


def system_matrix(robot: RobotParameters, theta2: float, *, thesis_eq339: bool = False) -> np.ndarray:
    """The 8x8 state matrix ``A`` of Eq. 3.41."""
    m, c, k = linearized_closed_loop(robot, theta2, thesis_eq339=thesis_eq339)
    mk, mc = np.linalg.solve(m, k), np.linalg.solve(m, c)
    return np.block([[np.zeros((4, 4)), np.eye(4)], [-mk, -mc]])


def _two_modes(eig: np.ndarray) -> np.ndarray:
    """The two oscillatory eigenvalues (Im > 0) with the least damping, by frequency."""
    upper = eig[eig.imag > 1e-9]
    if upper.size < 2:
        raise v.InputError("the linearized closed loop has fewer than two oscillatory modes")
    zeta = -upper.real / np.abs(upper)
    pick = upper[np.argsort(zeta)[:2]]
    return pick[np.argsort(pick.imag)]


def robot_modes(robot: RobotParameters | None = None, theta2=None, *, thesis_eq339: bool = False) -> ModeResult:
    """Natural frequencies and damping ratios of the closed loop vs ``theta2``.

    Parameters
    ----------
    robot : RobotParameters, optional
        Default: the shipped robot.
    theta2 : float or array_like, optional
        Link 2 angles in rad; default the start configuration.
    thesis_eq339 : bool
        Use ``C_lin`` exactly as printed (see :func:`linearized_closed_loop`).

    Returns
    -------
    ModeResult

    Notes
    -----
    Eq. 3.35-3.41; the thesis reads the frequencies off ``Im(lambda)`` of A.
    """
    robot = robot if robot is not None else default_robot()
    th = np.atleast_1d(np.asarray(robot.start_theta2 if theta2 is None else theta2, dtype=float)).ravel()
    for x in th:
        v.finite("theta2", x)
    eigs = np.array([np.linalg.eigvals(system_matrix(robot, x, thesis_eq339=thesis_eq339)) for x in th])
    picked = np.array([_two_modes(e) for e in eigs])
    mag = np.abs(picked)
    return ModeResult(th, picked.imag, mag, -picked.real / mag, eigs)


def default_modes_rad_s(robot: RobotParameters | None = None) -> np.ndarray:
    """The two closed-loop modes ``Im(lambda)`` (rad/s) at the start configuration.

    These are the profiles' default modes (about 3.63 and 16.7 rad/s for the
    default robot).
    """
    return robot_modes(robot).modes_rad_s[0].copy()


def locked_motor_modes(robot: RobotParameters | None = None, theta2: float = 0.0) -> np.ndarray:
    """Undamped link modes with both motors clamped: ``sqrt(eig(M_1^{-1} K_s))`` in rad/s.

    The limit ``K_p -> inf`` of the closed loop; a check on :func:`robot_modes`.
    """
    robot = robot if robot is not None else default_robot()
    m = mass_matrix(robot, v.finite("theta2", theta2))[:2, :2]
    lam = np.linalg.eigvals(np.linalg.solve(m, np.diag([robot.k5, robot.k6])))
    return np.sort(np.sqrt(lam.real))
