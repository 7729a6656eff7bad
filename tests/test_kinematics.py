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


def test_inverse_kinematics_round_trip_over_the_workspace():
    """Angles -> endpoint -> angles, and endpoint -> angles -> endpoint, to 1e-9 over the whole workspace."""
    from flexshape.plants.arm.kinematics import forward_kinematics, inverse_kinematics

    rng = np.random.default_rng(7)
    t1 = rng.uniform(-np.pi, np.pi, 20000)
    t2 = np.concatenate([rng.uniform(1e-6, np.pi - 1e-6, 10000), -rng.uniform(1e-6, np.pi - 1e-6, 10000)])
    x, y = forward_kinematics(t1, t2, R1, R2)
    for elbow in (1, -1):
        pick = np.sign(t2) == elbow
        b1, b2 = inverse_kinematics(x[pick], y[pick], R1, R2, elbow)
        assert np.max(np.abs(np.angle(np.exp(1j * (b1 - t1[pick]))))) < 1e-9
        assert np.max(np.abs(b2 - t2[pick])) < 1e-9
        bx, by = forward_kinematics(b1, b2, R1, R2)
        assert np.max(np.hypot(bx - x[pick], by - y[pick])) < 1e-12
    s1, s2 = inverse_kinematics(R1 + R2, 0.0, R1, R2)  # the straight arm, on the outer boundary
    assert abs(float(s1)) < 1e-12 and abs(float(s2)) < 1e-12


def test_unreachable_points_are_refused():
    import pytest

    from flexshape.plants.arm.kinematics import inverse_kinematics
    from flexshape.validate import InputError

    for x, y in ((1.0, 0.0), (0.01, 0.0), (np.nan, 0.0)):
        with pytest.raises(InputError, match="unreachable"):
            inverse_kinematics(x, y, R1, R2)
    with pytest.raises(InputError, match="elbow"):
        inverse_kinematics(0.3, 0.3, R1, R2, elbow=0)


def test_jacobian_is_the_derivative_of_the_endpoint():
    from flexshape.plants.arm.kinematics import forward_kinematics, jacobian

    q, h = np.array([0.4, 0.9]), 1e-6
    J = jacobian(q[0], q[1], R1, R2)
    for j in range(2):
        dq = np.zeros(2)
        dq[j] = h
        fd = (np.array(forward_kinematics(*(q + dq), R1, R2)) - np.array(forward_kinematics(*(q - dq), R1, R2))) / (2 * h)
        np.testing.assert_allclose(J[:, j], fd, rtol=1e-8, atol=1e-10)
