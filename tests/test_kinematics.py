"""Endpoint acceleration, Eq. 4.1-4.11, exact and from sensor signals."""

import numpy as np

from flexshape.families.elementary import bang_bang
from flexshape.plants.arm.kinematics import (
    accelerometer_signals,
    endpoint_acceleration,
    endpoint_acceleration_eq410,
    endpoint_acceleration_from_sensors,
)
from flexshape.plants.arm.model import default_robot
from flexshape.plants.arm.simulator import reference_from_profiles, simulate

ROBOT = default_robot()
R1, R2 = ROBOT.R1, ROBOT.R2


def test_exact_kinematics_against_differentiated_position():
    """|OB''| equals the second derivative of OB = R1 e(theta1) + R2 e(theta1 + theta2)."""
    t = np.linspace(0, 2, 2001)
    th1, th2 = 0.7 * np.sin(1.3 * t) + 0.2 * t**2, 1.1 * np.cos(2.1 * t) - 0.3 * t
    d1, d2 = 0.7 * 1.3 * np.cos(1.3 * t) + 0.4 * t, -1.1 * 2.1 * np.sin(2.1 * t) - 0.3
    dd1, dd2 = -0.7 * 1.3**2 * np.sin(1.3 * t) + 0.4, -1.1 * 2.1**2 * np.cos(2.1 * t)
    x = R1 * np.cos(th1) + R2 * np.cos(th1 + th2)
    y = R1 * np.sin(th1) + R2 * np.sin(th1 + th2)
    h = t[1] - t[0]
    ax = (x[2:] - 2 * x[1:-1] + x[:-2]) / h**2
    ay = (y[2:] - 2 * y[1:-1] + y[:-2]) / h**2
    exact = endpoint_acceleration(th2, d1, d2, dd1, dd2, R1, R2)[1:-1]
    np.testing.assert_allclose(exact, np.hypot(ax, ay), rtol=1e-5, atol=1e-5)


def _signals():
    p = bang_bang(6.0, 20.0)
    res = simulate(ROBOT, reference_from_profiles(p, p, hold_s=1.0))
    th2 = res.theta[:, 1]
    w1, w2 = res.dtheta[:, 0], res.dtheta[:, 1]
    a1, a2 = res.ddtheta[:, 0], res.ddtheta[:, 1]
    return res, th2, w1, w2, a1, a2


def test_eq_4_10_as_printed_agrees_with_exact_kinematics_on_simulated_signals():
    """Eq. 4.10 holds with its own definitions: omega2 absolute, a2 = R2 domega2/dt."""
    res, th2, w1, w2, a1, a2 = _signals()
    thesis = endpoint_acceleration_eq410(R1 * a1, R2 * (a1 + a2), th2, w1, w1 + w2, R1, R2)
    np.testing.assert_allclose(thesis, res.endpoint_acceleration, rtol=1e-10, atol=1e-10)
    assert np.max(res.endpoint_acceleration) > 1.0  # a real move, not a trivial check


def test_sensor_form_agrees_with_exact_kinematics():
    """With what accelerometers read at A and B, the corrected Eq. 4.10 is exact."""
    res, th2, w1, w2, a1, a2 = _signals()
    s1, s2 = accelerometer_signals(th2, w1, w2, a1, a2, R1, R2)
    np.testing.assert_allclose(s1, R1 * a1, rtol=1e-14)
    corrected = endpoint_acceleration_from_sensors(s1, s2, th2, w1, w2, R1, R2)
    np.testing.assert_allclose(corrected, res.endpoint_acceleration, rtol=1e-10, atol=1e-10)
    # feeding the sensor reading a2 into Eq. 4.10 as printed double counts the acceleration of A
    naive = endpoint_acceleration_eq410(s1, s2, th2, w1, w1 + w2, R1, R2)
    assert np.max(np.abs(naive - res.endpoint_acceleration)) > 0.1 * np.max(res.endpoint_acceleration)
