"""Computed-torque control, Eq. 3.29-3.34."""

import numpy as np
import pytest

from flexshape.plants.arm.control import ControlGains, computed_torque
from flexshape.plants.arm.model import default_robot, full_dynamics, mass_matrix
from flexshape.validate import InputError

ROBOT = default_robot()


def test_motor_error_dynamics_eq_3_34():
    """With a perfect model, motor 1 obeys e'' + Kv e' + Kp e = 0 exactly; motor 2 up to the m14 coupling."""
    rng = np.random.default_rng(1)
    kp, kv = np.array(ROBOT.gains.kp), np.array(ROBOT.gains.kv)
    for _ in range(30):
        x = rng.normal(size=8)
        pd, vd, ad = rng.normal(size=2), rng.normal(size=2), rng.normal(size=2)
        acc = full_dynamics(ROBOT, x, computed_torque(ROBOT, x, pd, vd, ad))[4:]
        servo = ad + kv * (vd - x[6:]) + kp * (pd - x[2:4])
        m = mass_matrix(ROBOT, x[1])
        assert acc[2] == pytest.approx(servo[0], rel=1e-9, abs=1e-9)
        assert acc[3] + m[3, 0] * acc[0] / m[3, 3] == pytest.approx(servo[1], rel=1e-9, abs=1e-9)


def test_gain_validation():
    with pytest.raises(InputError, match="kp"):
        ControlGains((1.0,), (1.0, 1.0))
    with pytest.raises(InputError, match=r"kv\[1\]"):
        ControlGains((1.0, 1.0), (1.0, -2.0))
    with pytest.raises(InputError, match="rate_hz"):
        ControlGains(rate_hz=0.0)
    assert ControlGains().period_s == 0.0005
