"""``flexshape move`` and ``flexshape profile`` with several axes: JSON, files, and one-line errors."""

import json

import numpy as np
import pytest

from conftest import run_cli


def test_profile_with_a_distance_per_axis_gives_the_synchronized_move(capsys):
    code, out, _ = run_cli(capsys, "profile", "--distance", "6,3", "--a-max", "45,30", "--json")
    assert code == 0
    data = json.loads(out)
    assert len(data["axes"]) == 2 and data["actuation_time"] > 0
    for ax, d, a in zip(data["axes"], (6.0, 3.0), (45.0, 30.0), strict=True):
        assert {"distance", "peak_acceleration", "peak_velocity", "final_position"} <= set(ax)
        assert ax["final_position"] == pytest.approx(d, rel=1e-9)
        assert ax["peak_acceleration"] <= a * (1 + 1e-9)


def test_single_axis_json_keys_are_unchanged(capsys):
    code, out, _ = run_cli(capsys, "profile", "--basis", "bang-bang", "--a-max", "6", "--json")
    assert code == 0 and "axes" not in json.loads(out) and json.loads(out)["actuation_time"] == pytest.approx(2.0)


def test_profile_csv_per_axis_has_the_wide_columns_with_axis_names(capsys, tmp_path):
    out = tmp_path / "m.csv"
    code, _, _ = run_cli(
        capsys,
        "profile",
        "--basis",
        "bang-bang",
        "--distance",
        "6,3",
        "--a-max",
        "45",
        "--axis-names",
        "x,y",
        "--rate",
        "1000",
        "-o",
        str(out),
    )
    assert code == 0
    lines = out.read_text().splitlines()
    assert lines[0] == "t,position_x,velocity_x,acceleration_x,jerk_x,position_y,velocity_y,acceleration_y,jerk_y"
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert data[-1, 1] == 6.0 and data[-1, 5] == 3.0


def test_move_json_is_the_joint_trajectory(capsys):
    code, out, _ = run_cli(capsys, "move", "--waypoints", "0,0;1,1;2,0", "--a-max", "20,10", "--blend", "--rate", "200", "--json")
    assert code == 0
    data = json.loads(out)
    assert data["joint_names"] == ["1", "2"]
    assert set(data["points"][0]) == {"time_from_start", "positions", "velocities", "accelerations"}
    assert data["points"][-1]["positions"] == [2.0, 0.0]
    assert data["path"]["mode"] == "blended" and data["path"]["other_mode"] == "stop-and-go"
    assert len(data["path"]["deviations"]) == 3 and data["path"]["other_mode_time"] > 0


def test_move_reads_a_waypoint_file_and_writes_csv_and_json(capsys, tmp_path):
    wp = tmp_path / "wp.csv"
    wp.write_text("shoulder,elbow,wrist\n0,0,0\n1,0.5,-1\n2,0,0\n")
    csv_out, js = tmp_path / "t.csv", tmp_path / "t.json"
    code, _, _ = run_cli(capsys, "move", "--waypoints", str(wp), "--a-max", "30", "--rate", "500", "-o", str(csv_out))
    assert code == 0
    header = csv_out.read_text().splitlines()[0].split(",")
    assert header[:5] == ["t", "position_shoulder", "velocity_shoulder", "acceleration_shoulder", "jerk_shoulder"] and len(header) == 13
    code, _, _ = run_cli(capsys, "move", "--waypoints", str(wp), "--a-max", "30", "--blend", "--rate", "500", "-o", str(js))
    assert code == 0 and json.loads(js.read_text())["joint_names"] == ["shoulder", "elbow", "wrist"]


def test_move_on_the_arm_plots_the_path_in_the_plane(capsys, tmp_path):
    png = tmp_path / "arm.png"
    code, out, _ = run_cli(capsys, "move", "--arm", "--waypoints", "0.616,0;0.3,0.3;-0.154,0.486", "--a-max", "45", "--plot", str(png))
    assert code == 0 and "stop-and-go" in out and png.stat().st_size > 10_000


@pytest.mark.parametrize(
    "args,needle",
    [
        (["--arm", "--waypoints", "0.616,0;2,2", "--a-max", "45"], "waypoint 2: point (2, 2) m is unreachable"),
        (["--waypoints", "0,0;1,1,1", "--a-max", "45"], "waypoint 2 has 3 axes, the first has 2"),
        (["--waypoints", "0,0;1,1", "--a-max", "45,30,10"], "a_max has 3 values for 2 axes"),
        (["--waypoints", "0,0;1,1", "--a-max", "0"], "a_max[1] must be > 0, got 0"),
        (["--waypoints", "0,0;1,1", "--a-max", "45", "--v-max", "-2"], "v_max[1] must be > 0, got -2"),
        (["--waypoints", "0,0;1,1;1,1", "--a-max", "45"], "waypoints 2 and 3 are the same point"),
        (["--waypoints", "nofile.csv", "--a-max", "45"], "inline waypoints look like"),
    ],
)
def test_move_bad_input_exits_2_with_one_line(capsys, args, needle):
    code, out, err = run_cli(capsys, "move", *args)
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("flexshape: error: ") and needle in lines[0]


def test_profile_with_mismatched_axis_counts_exits_2(capsys):
    code, _, err = run_cli(capsys, "profile", "--distance", "6,3", "--a-max", "45,30,20")
    assert code == 2 and "a_max has 3 values for 2 axes" in err and len(err.strip().splitlines()) == 1
