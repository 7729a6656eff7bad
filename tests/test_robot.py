"""The full and Spong models of Sec. 3.2 (Eq. 3.1-3.25) and the TOML loader."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from flexshape.plants.arm.model import (
    RobotParameters,
    coriolis,
    default_robot,
    energy,
    full_dynamics,
    load_robot,
    mass_matrix,
    spong_dynamics,
)
from flexshape.validate import InputError

ROBOT = default_robot()


def test_default_toml_is_table_3_1():
    """The shipped TOML equals Table 3.1 with r = 5 and the dataclass defaults."""
    assert load_robot() == RobotParameters()
    assert ROBOT.p1 == 0.140 and ROBOT.k5 == 2.848 and ROBOT.r == 5.0
    assert ROBOT.motor_move == pytest.approx(6.0, rel=0, abs=1e-12)


def test_mass_matrix_entries_eq_3_3_to_3_8():
    m = mass_matrix(ROBOT, 0.3)
    c = math.cos(0.3)
    assert m[0, 0] == pytest.approx(0.140 + 0.0196 + 2 * 0.0234 * c, rel=1e-15)
    assert m[0, 1] == pytest.approx(0.0196 + 0.0234 * c, rel=1e-15)
    assert m[0, 3] == pytest.approx(7.543e-4 + 0.025 / 5, rel=1e-15)
    assert m[2, 2] == pytest.approx(4.157e-5 + 0.025 / 25, rel=1e-15)
    assert m[3, 3] == pytest.approx(7.543e-4 + 0.025 / 25, rel=1e-15)


def test_mass_matrix_spd_over_theta2():
    """M(theta2) of Eq. 3.2 is symmetric positive definite for every theta2."""
    for th in np.linspace(-np.pi, np.pi, 721):
        m = mass_matrix(ROBOT, th)
        np.testing.assert_array_equal(m, m.T)
        assert np.linalg.eigvalsh(m)[0] > 1e-4


pos = st.floats(0.05, 5.0)
length = st.floats(0.05, 1.0)


@settings(max_examples=60, deadline=None)
@given(
    m1=pos,
    m2=pos,
    m4=pos,
    m6=pos,
    l1=length,
    frac1=st.floats(0.1, 1.0),
    frac2=st.floats(0.1, 1.0),
    l2=length,
    j=st.lists(st.floats(1e-5, 0.1), min_size=4, max_size=4),
    r=st.floats(1.0, 50.0),
    th2=st.floats(-10, 10),
)
def test_mass_matrix_spd_random_physical_parameters(m1, m2, m4, m6, l1, frac1, frac2, l2, j, r, th2):
    """p1..p3 built from masses and lengths (Eq. 3.26-3.28) always give an SPD M."""
    a1, a2, b1 = frac1 * l1, frac2 * l2, frac1 * l1
    J1, J2 = m1 * l1**2 / 12, m2 * l2**2 / 12
    J3, J4, J6 = j[0], j[1], j[2]
    J5 = J6 + j[3]  # J5 >= J6, see docs/robot.md
    p1 = m1 * a1**2 + m2 * l1**2 + m4 * b1**2 + m6 * l1**2 + J1 + J4 + J6
    p2 = m2 * a2**2 + J2
    p3 = l1 * m2 * a2
    robot = dataclasses.replace(ROBOT, p1=p1, p2=p2, p3=p3, J3=J3, J4=J4, J5=J5, J6=J6, r=r)
    m = mass_matrix(robot, th2)
    np.testing.assert_array_equal(m, m.T)
    assert np.linalg.eigvalsh(m)[0] > 0


def test_non_spd_parameters_are_rejected():
    with pytest.raises(InputError, match="positive definite"):
        dataclasses.replace(ROBOT, p3=0.1)  # p1 p2 < p3^2


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-3, 3), min_size=8, max_size=8))
def test_coriolis_is_lagrangian(x):
    """V of Eq. 3.9 equals dM/dt w - 1/2 d(w^T M w)/dtheta (central differences)."""
    x = np.array(x)
    th2, w = x[1], x[4:]
    h = 1e-6
    dm = (mass_matrix(ROBOT, th2 + h) - mass_matrix(ROBOT, th2 - h)) / (2 * h)
    expected = dm * w[1] @ w
    expected[1] -= 0.5 * w @ dm @ w
    np.testing.assert_allclose(coriolis(ROBOT, th2, w), expected, rtol=1e-6, atol=1e-8)


def _conservative(robot):
    zero = {n: 0.0 for n in ("c1", "c2", "c3", "c4", "c5", "c6", "d1", "d2", "d3", "d4")}
    return dataclasses.replace(robot, **zero)


def test_energy_conserved_without_damping_friction_torque():
    """With C = D = T = 0, Eq. 3.1 conserves 1/2 w'Mw + 1/2 q'Kq to 1e-6 over 10 s."""
    robot = _conservative(ROBOT)
    x0 = np.array([0.1, -0.2, 0.0, 1.0, 1.5, -2.0, 5.0, -4.0])
    sol = solve_ivp(
        lambda t, x: full_dynamics(robot, x, (0.0, 0.0)), (0.0, 10.0), x0, method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True
    )
    e0 = energy(robot, x0)
    e = np.array([energy(robot, sol.sol(t)) for t in np.linspace(0, 10, 201)])
    assert np.max(np.abs(e - e0)) / e0 < 1e-6


def test_spong_equals_full_when_its_assumptions_hold():
    """Assumption 1 (c5 = c6 = 0) and 2 (no motor-link inertia coupling, m14 -> 0) make Eq. 3.1 = Eq. 3.24."""
    robot = dataclasses.replace(ROBOT, c5=0.0, c6=0.0, J4=1e-12, J6=1e-12)
    rng = np.random.default_rng(3)
    for _ in range(20):
        x, u = rng.normal(size=8), rng.normal(size=2)
        np.testing.assert_allclose(spong_dynamics(robot, x, u), full_dynamics(robot, x, u), rtol=1e-8, atol=1e-8)


def test_spong_differs_from_full_on_the_real_arm():
    """On Table 3.1 (m14 = 5.75e-3 kg m^2 > m44) the dropped coupling matters for motor 2."""
    x, u = np.array([0, 0.5, 0, 2.5, 0.2, -0.3, 1.0, -1.5]), np.array([0.2, 0.1])
    d = np.abs(spong_dynamics(ROBOT, x, u) - full_dynamics(ROBOT, x, u))
    assert d[7] > 1.0  # rad/s^2, motor 2


def test_load_robot_errors_name_the_field(tmp_path):
    text = (load_robot.__globals__["resources"].files("flexshape") / "data/robot_default.toml").read_text()
    cases = {
        "k5 = 2.848 ": ("k5 = -1.0 ", "model.k5"),
        "R1 = 0.273": ("R1 = 0.273\nR3 = 1.0", "geometry.R3"),
        "kp = [3600.0, 3600.0]": ("kp = [3600.0]", "kp"),
        "velocity_scale = 0.01": ('velocity_scale = "fast"', "friction.velocity_scale"),
        "torque_limit_2 = 1.35": ("", "limits.torque_limit_2"),
        "velocity_scale = 0.01   #": ("velocity_scale = 0.0   #", "friction.velocity_scale must be > 0"),
        "[move]": ("[moves]", "moves"),
    }
    for old, (new, name) in cases.items():
        assert old in text
        p = tmp_path / "bad.toml"
        p.write_text(text.replace(old, new, 1))
        with pytest.raises(InputError, match=name.replace(".", r"\.")):
            load_robot(p)
    with pytest.raises(InputError, match="cannot read"):
        load_robot(tmp_path / "missing.toml")
    p = tmp_path / "ok.toml"
    p.write_text(text.replace("R1 = 0.273", "R1 = 0.5"))
    assert load_robot(p) == dataclasses.replace(ROBOT, R1=0.5)


@settings(max_examples=60, deadline=None)
@given(
    p=st.lists(st.floats(1e-4, 1.0), min_size=3, max_size=3),
    j=st.lists(st.floats(1e-6, 0.1), min_size=4, max_size=4),
    th2=st.floats(-10, 10),
)
def test_random_positive_parameters_are_spd_or_rejected(p, j, th2):
    """Arbitrary positive p1..p3, J3..J6 either build an SPD M for every theta2 or raise InputError."""
    try:
        robot = dataclasses.replace(ROBOT, p1=p[0], p2=p[1], p3=p[2], J3=j[0], J4=j[1], J5=j[2], J6=j[3])
    except InputError:
        return
    assert np.linalg.eigvalsh(mass_matrix(robot, th2))[0] > 0


def test_default_robot_matches_the_table_3_1_data_file():
    """Every Table 3.1 entry shipped as package data equals the robot's field of that name."""
    import csv
    from importlib import resources

    path = resources.files("flexshape") / "data/table_3_1_parameters.csv"
    if not path.is_file():
        pytest.skip("table_3_1_parameters.csv is not in this tree")
    rows = list(csv.DictReader(path.read_text().splitlines()))
    assert len(rows) == 20
    for row in rows:
        assert getattr(ROBOT, row["name"]) == pytest.approx(float(row["value"]), rel=1e-15), row["name"]
