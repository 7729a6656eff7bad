"""The arm's three paths between the same end points: same a_max and shaping, simulated, in the report's table."""

import numpy as np
import pytest

from flexshape.families.shapers import multi_mode_shaper
from flexshape.plants.arm.kinematics import forward_kinematics
from flexshape.plants.arm.plant import ArmPlant
from flexshape.report.tables import arm_path_table
from flexshape.study.paths import PATH_END, PATH_START, arm_paths, compare_arm_paths
from flexshape.validate import InputError


@pytest.fixture(scope="module")
def comparison():
    return compare_arm_paths(a_max=45.0)


def test_three_paths_with_the_same_end_points_and_a_max():
    arm = ArmPlant()
    shp = multi_mode_shaper("zvd", [3.6, 16.7], [0.03, 0.06])
    paths, beta = arm_paths(arm, 45.0, shp)
    want = arm.robot.r * (np.array(PATH_END) - np.array(PATH_START))
    assert [p.name for p in paths] == ["joint", "cartesian", "slow-mode"] and -2.0 <= beta <= 2.0
    for p in paths:
        np.testing.assert_allclose(p.at(0.0).position, 0.0, atol=1e-12)
        np.testing.assert_allclose(p.at(p.duration).position, want, rtol=1e-9)
        np.testing.assert_allclose(p.at(p.duration).velocity, 0.0, atol=1e-12)
        t = np.linspace(0.0, p.duration, 20001)
        assert np.max(np.abs(p.at(t).acceleration)) <= 45.0 * (1 + 1e-3)


def test_the_cartesian_path_keeps_the_endpoint_on_the_line():
    arm = ArmPlant()
    shp = multi_mode_shaper("zvd", [3.6], [0.03])
    cart = arm_paths(arm, 45.0, shp)[0][1]
    rb = arm.robot
    links = cart.q / rb.r + np.array(PATH_START)  # the geometric path, before the shaper averages it in joint space
    x, y = forward_kinematics(links[:, 0], links[:, 1], rb.R1, rb.R2)
    a, b = np.array(forward_kinematics(*PATH_START, rb.R1, rb.R2)), np.array(forward_kinematics(*PATH_END, rb.R1, rb.R2))
    d = (b - a) / np.linalg.norm(b - a)
    off = np.abs((x - a[0]) * d[1] - (y - a[1]) * d[0])
    assert np.max(off) < 1e-12


def test_comparison_reports_residual_and_total_time_for_each_path(comparison):
    rows = {r.path: r for r in comparison.rows}
    assert set(rows) == {"joint", "cartesian", "slow-mode"}
    for r in rows.values():
        assert r.total_move_time >= r.actuation_time > 0 and np.isfinite(r.peak_residual_acceleration)
        assert not r.torque_saturated
    assert rows["slow-mode"].slow_mode_travel <= rows["joint"].slow_mode_travel
    assert rows["cartesian"].endpoint_path_length < rows["joint"].endpoint_path_length
    rec = comparison.to_dict()
    assert rec["a_max"] == 45.0 and len(rec["paths"]) == 3 and "zvd" in rec["shaper"]
    table = arm_path_table(comparison)
    assert len(table.rows) == 3 and table.header[0] == "path"


def test_bad_a_max_is_refused():
    with pytest.raises(InputError, match="a_max must be > 0"):
        compare_arm_paths(a_max=0.0)
