"""Paths through waypoints: stop-and-go passes exactly, blended passes within its reported deviation, both keep the limits."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flexshape.families.shapers import get_shaper, multi_mode_shaper
from flexshape.motion.blend import ruckig_path
from flexshape.motion.trajectory import PiecewiseTrajectory, SampledTrajectory, shape_trajectory
from flexshape.motion.waypoints import PathMode, blended, check_waypoints, stop_and_go
from flexshape.validate import InputError

MODES = [3.63, 16.72]


@st.composite
def paths(draw):
    k = draw(st.integers(1, 4))
    K = draw(st.integers(2, 6))
    steps = draw(
        st.lists(st.lists(st.floats(-3.0, 3.0).filter(lambda x: abs(x) > 0.05), min_size=k, max_size=k), min_size=K - 1, max_size=K - 1)
    )
    pts = np.vstack([np.zeros(k), np.cumsum(np.array(steps), axis=0)])
    a = draw(st.lists(st.floats(5.0, 60.0), min_size=k, max_size=k))
    vm = draw(st.lists(st.floats(1.0, 10.0), min_size=k, max_size=k))
    return pts, np.array(a), np.array(vm)


@settings(max_examples=20)
@given(paths())
def test_blended_path_passes_within_its_deviation_and_keeps_every_limit(case):
    pts, a, vm = case
    path = blended(pts, a, v_max=vm, modes_rad_s=MODES, zeta=[0.02, 0.05])
    jm = np.array([a_i * MODES[0] / (2 * np.pi) for a_i in a])
    for i, (t, dev) in enumerate(zip(path.pass_times, path.deviations, strict=True)):
        assert np.linalg.norm(path.at(t).position - pts[i]) <= dev + 1e-12
    grid = np.linspace(0.0, path.total_time, 40001)
    dist = np.linalg.norm(path.at(grid).position[:, None, :] - pts[None, :, :], axis=2).min(axis=0)
    assert np.all(dist >= path.deviations - 1e-9 * (1 + np.abs(pts).max()))  # the reported deviation is the closest approach
    grid = np.linspace(0.0, path.total_time, 20001)
    pt = path.at(grid)
    assert np.all(np.abs(pt.acceleration) <= a * (1 + 1e-9))
    assert np.all(np.abs(pt.velocity) <= vm * (1 + 1e-9))
    assert np.all(np.abs(pt.jerk) <= jm * (1 + 1e-9))
    assert path.deviations[0] == 0.0 and path.deviations[-1] == 0.0
    end = path.at(path.total_time)
    assert np.array_equal(end.position, pts[-1]) and np.all(end.velocity == 0.0)


@settings(max_examples=15)
@given(paths())
def test_stop_and_go_passes_exactly_through_every_waypoint_at_rest(case):
    pts, a, vm = case
    path = stop_and_go(pts, "zvd", a, v_max=vm, modes_rad_s=MODES, zeta=[0.02, 0.05])
    pt = path.at(path.pass_times)
    np.testing.assert_allclose(pt.position, pts, rtol=0, atol=1e-12)
    assert np.all(pt.velocity == 0.0)
    assert path.mode is PathMode.STOP_AND_GO and np.all(path.deviations == 0.0)
    grid = np.linspace(0.0, path.total_time, 8001)
    assert np.all(np.abs(path.at(grid).acceleration) <= a * (1 + 1e-9))


def test_the_unshaped_blend_passes_exactly_through_the_waypoints_with_continuous_state():
    pts = np.array([[0.0, 0.0, 0.0], [1.0, 0.5, -1.0], [2.0, 0.2, -1.5], [1.0, 1.0, 0.0]])
    a, vm, jm = np.full(3, 20.0), np.full(3, 3.0), np.full(3, 200.0)
    ref, passes = ruckig_path(pts, a, vm, jm, ("x", "y", "z"))
    np.testing.assert_allclose(ref.at(passes).position, pts, rtol=0, atol=1e-9)
    t = np.linspace(0.0, ref.duration, 400001)
    pt = ref.at(t)
    dt = t[1] - t[0]
    assert np.max(np.abs(np.diff(pt.position, axis=0))) <= vm.max() * dt * 1.001
    assert np.max(np.abs(np.diff(pt.acceleration, axis=0))) <= jm.max() * dt * 1.001
    assert np.any(np.abs(ref.at(passes[1:-1]).velocity) > 0.1)  # it does not stop at the inner waypoints


def test_shaping_a_path_is_the_exact_convolution():
    pts = np.array([[0.0, 0.0], [1.0, 1.0], [2.5, 0.0]])
    ref, _ = ruckig_path(pts, np.full(2, 10.0), np.full(2, 2.0), np.full(2, 60.0), ("a", "b"))
    shp = multi_mode_shaper("zvd", MODES, [0.02, 0.05])
    shaped = shape_trajectory(ref, shp)
    t = np.random.default_rng(3).uniform(-0.5, shaped.duration + 0.5, 2001)
    want = [sum(A * ref.at(t - tau)[q] for A, tau in zip(shp.amplitudes, shp.times, strict=True)) for q in range(4)]
    got = shaped.at(t)
    for q in range(3):
        np.testing.assert_allclose(got[q], want[q], rtol=0, atol=1e-11)
    assert shaped.duration == pytest.approx(ref.duration + shp.duration, rel=1e-12)


def test_piecewise_trajectory_rests_before_and_after():
    tr = PiecewiseTrajectory(np.array([0.0, 1.0]), np.array([[[2.0]], [[0.0]], [[0.0]], [[6.0]]]), np.array([3.0]), ("x",))
    pt = tr.at(np.array([-1.0, 1.0, 2.0]))
    assert pt.position[:, 0].tolist() == [2.0, 3.0, 3.0] and np.all(pt.velocity == 0.0)
    shaped = shape_trajectory(tr, get_shaper("zv", 3.0))
    assert shaped.at(-0.1).position[0] == 2.0


def test_blended_and_stop_and_go_totals_are_reported():
    pts = [[0.0, 0.0], [1.0, 1.0], [2.0, 0.0], [3.0, 1.0]]
    smooth = blended(pts, 30.0, modes_rad_s=MODES, j_max=300.0)
    legs = stop_and_go(pts, "zvd", 30.0, modes_rad_s=MODES)
    assert smooth.total_time < legs.total_time  # no stops at the inner waypoints
    rec = smooth.to_dict()
    assert rec["mode"] == "blended" and rec["max_deviation"] == pytest.approx(max(rec["deviations"]))
    assert rec["unshaped_time"] < rec["total_time"]


def test_sampled_path_gives_the_wide_columns_and_the_joint_trajectory():
    path = stop_and_go([[0.0, 0.0], [1.0, 2.0]], "bang-bang", 10.0, names=["x", "y"])
    s = path.sample(100.0)
    assert s.header() == [
        "t",
        "position_x",
        "velocity_x",
        "acceleration_x",
        "jerk_x",
        "position_y",
        "velocity_y",
        "acceleration_y",
        "jerk_y",
    ]
    cols = s.columns()
    assert cols.shape == (s.t.size, 9)
    np.testing.assert_array_equal(cols[:, 5], s.position[:, 1])
    jt = s.joint_trajectory()
    assert jt["joint_names"] == ["x", "y"] and set(jt["points"][0]) == {"time_from_start", "positions", "velocities", "accelerations"}
    assert jt["points"][-1]["positions"] == [1.0, 2.0]
    assert isinstance(s, SampledTrajectory)


@pytest.mark.parametrize(
    "points,needle",
    [
        ([[0.0, 0.0]], "2 to 10000 waypoints"),
        ([[0.0, 0.0], [1.0]], "waypoint 2 has 1 axes, the first has 2"),
        ([[0.0, 0.0], [1.0, 1.0], [1.0, 1.0]], "waypoints 2 and 3 are the same point"),
        ([[0.0, 0.0], [np.nan, 1.0]], "NaN or inf"),
        ([["a", 1.0], [0.0, 1.0]], "rows of numbers"),
    ],
)
def test_bad_waypoints_are_refused_with_one_line(points, needle):
    with pytest.raises(InputError) as err:
        check_waypoints(points)
    assert needle in str(err.value)


def test_blended_needs_modes_and_positive_limits():
    with pytest.raises(InputError, match="modes_rad_s"):
        blended([[0.0], [1.0]], 10.0)
    with pytest.raises(InputError, match=r"a_max\[1\] must be > 0"):
        blended([[0.0], [1.0]], 0.0, modes_rad_s=MODES)
