"""Closed-loop natural frequencies vs theta2 (Sec. 3.5, Eq. 3.35-3.41)."""

import dataclasses

import numpy as np

from flexshape.plants.arm.control import ControlGains
from flexshape.plants.arm.model import default_robot
from flexshape.plants.arm.modes import default_modes_rad_s, linearized_closed_loop, locked_motor_modes, robot_modes

ROBOT = default_robot()


def test_default_modes_at_start_configuration():
    """Kp = 3600 1/s^2, Kv = 120 1/s: about 3.63 and 16.7 rad/s, lightly damped."""
    res = robot_modes(ROBOT, 0.0)
    np.testing.assert_allclose(res.modes_rad_s[0], [3.6298, 16.7187], rtol=1e-4)
    np.testing.assert_allclose(res.damping_ratios[0], [0.0280, 0.0650], rtol=1e-2)
    assert np.all(res.damping_ratios < 0.3)  # Meckl's light-damping condition, Sec. 3.5
    np.testing.assert_allclose(default_modes_rad_s(), res.modes_rad_s[0], rtol=0, atol=0)


def test_magnitude_and_damping_are_consistent():
    res = robot_modes(ROBOT, np.linspace(0, np.pi, 7))
    np.testing.assert_allclose(res.magnitudes_rad_s * np.sqrt(1 - res.damping_ratios**2), res.modes_rad_s, rtol=1e-12)


def test_stiff_servo_tends_to_locked_motors():
    """Kp -> inf clamps the motors: the modes tend to sqrt(eig(M1^-1 Ks))."""
    stiff = dataclasses.replace(ROBOT, c1=0.0, c2=0.0, c5=0.0, c6=0.0, gains=ControlGains((1e8, 1e8), (2e4, 2e4)))
    for th in (0.0, 1.0, 2.5):
        np.testing.assert_allclose(robot_modes(stiff, th).magnitudes_rad_s[0], locked_motor_modes(ROBOT, th), rtol=1e-3)


def test_motor_rows_of_c_lin_cancel():
    """The computed torque cancels the motor rows of C (Eq. 3.39 keeps -c5/r, -c6/r as printed)."""
    _, c, _ = linearized_closed_loop(ROBOT, 0.4)
    assert c[2, 0] == 0.0 and c[3, 1] == 0.0
    _, c_printed, _ = linearized_closed_loop(ROBOT, 0.4, thesis_eq339=True)
    assert c_printed[2, 0] == -ROBOT.c5 / ROBOT.r
    ours, printed = robot_modes(ROBOT, 0.4), robot_modes(ROBOT, 0.4, thesis_eq339=True)
    np.testing.assert_allclose(printed.modes_rad_s, ours.modes_rad_s, rtol=1e-4)


def test_modes_vary_with_theta2_like_fig_3_4():
    """As link 2 folds (theta2: 0 -> pi) the slow mode rises; the fast one falls to a minimum near 2.6 rad."""
    th = np.linspace(0, np.pi, 50)
    res = robot_modes(ROBOT, th)
    assert np.all(np.diff(res.modes_rad_s[:, 0]) > 0)
    assert np.all(np.diff(res.modes_rad_s[th < 2.4, 1]) < 0)
    assert 2.4 < th[np.argmin(res.modes_rad_s[:, 1])] < 2.8
    sym = robot_modes(ROBOT, -np.linspace(0, np.pi, 50))
    np.testing.assert_allclose(sym.modes_rad_s, res.modes_rad_s, rtol=1e-12)
