"""The robot commands: modes, simulate, analyze."""

import json

import numpy as np
import pytest

from conftest import run_cli
from flexshape.plants.arm.kinematics import accelerometer_signals
from flexshape.plants.arm.model import default_robot


def test_modes_json(capsys):
    code, out, _ = run_cli(capsys, "modes", "--theta2-range", "0:3.14159:1.0471966667", "--json")
    assert code == 0
    data = json.loads(out)
    assert len(data["theta2"]) == 4 and np.shape(data["modes_rad_s"]) == (4, 2)
    assert data["modes_rad_s"][0][0] == pytest.approx(3.6298, rel=1e-4)
    assert np.shape(data["damping_ratios"]) == (4, 2)


def test_modes_plot(tmp_path, capsys):
    code, _out, _ = run_cli(capsys, "modes", "--theta2-range", "-3:3:0.2", "--plot", str(tmp_path / "m.png"))
    assert code == 0 and (tmp_path / "m.png").stat().st_size > 1000


def test_simulate_json_trace_and_plots(tmp_path, capsys):
    trace, fig = tmp_path / "trace.csv", tmp_path / "resp.png"
    code, out, _ = run_cli(
        capsys,
        "simulate",
        "--basis",
        "trapezoid",
        "--a-max",
        "30",
        "--v-max",
        "5",
        "--duration",
        "3",
        "--json",
        "-o",
        str(trace),
        "--plot",
        str(fig),
    )
    assert code == 0
    data = json.loads(out)
    for key in ("actuation_time", "settling_time", "total_move_time", "peak_residual_acceleration", "final_link_error", "torque_saturated"):
        assert key in data
    assert data["distance"] == 6.0
    cols = np.genfromtxt(trace, delimiter=",", names=True)
    assert cols["t"][-1] == pytest.approx(3.0, abs=5e-4)
    assert fig.exists() and (tmp_path / "resp-settling.png").exists()


def test_simulate_from_profile_csv(tmp_path, capsys):
    t = np.linspace(0, 2, 401)
    a = np.where(t < 1, 6.0, -6.0)
    v = np.where(t < 1, 6 * t, 12 - 6 * t)
    p = np.where(t < 1, 3 * t**2, 6 - 3 * (2 - t) ** 2)
    path = tmp_path / "p.csv"
    np.savetxt(path, np.column_stack([t, p, v, a]), delimiter=",", header="t,position,velocity,acceleration", comments="")
    code, out, _ = run_cli(capsys, "simulate", "--profile", str(path), "--duration", "3", "--json")
    assert code == 0 and json.loads(out)["actuation_time"] == pytest.approx(2.0)


def test_analyze_json(tmp_path, capsys):
    from flexshape.families.elementary import trapezoid
    from flexshape.plants.arm import ArmPlant
    from flexshape.plants.evaluate import simulate_move

    robot = default_robot()
    run = simulate_move(ArmPlant(robot), trapezoid(6.0, 20.0, 3.0), hold_s=6.0)
    assert run.metrics.settled
    sim = run.response.extra["simulation"]
    a1, a2 = accelerometer_signals(
        sim.theta[:, 1], sim.dtheta[:, 0], sim.dtheta[:, 1], sim.ddtheta[:, 0], sim.ddtheta[:, 1], robot.R1, robot.R2
    )
    path = tmp_path / "log.csv"
    cols = np.column_stack([sim.t, a1, a2, sim.theta[:, 1], sim.dtheta[:, 0], sim.dtheta[:, 1]])
    np.savetxt(path, cols, delimiter=",", header="t,a1,a2,theta2,omega1,omega2", comments="")
    code, out, _ = run_cli(
        capsys, "analyze", str(path), "--profile-end", str(sim.reference.profile_end_s), "--json", "--plot", str(tmp_path / "s.png")
    )
    assert code == 0
    data = json.loads(out)
    assert data["settling_time"] == pytest.approx(run.metrics.settling_time, abs=1e-9)
    assert (tmp_path / "s.png").exists()


@pytest.mark.parametrize(
    "args, needle",
    [
        (("simulate", "--basis", "bang-bang"), "--a-max"),
        (("simulate", "--a-max", "3"), "--basis"),
        (("simulate", "--basis", "nope", "--a-max", "3"), "nope"),
        (("simulate", "--basis", "bang-bang", "--a-max", "-1"), "a_max"),
        (("simulate", "--basis", "bang-bang", "--a-max", "6", "--duration", "1"), "--duration"),
        (("simulate", "--basis", "bang-bang", "--a-max", "6", "--modes", "3,x"), "--modes"),
        (("modes", "--theta2", "1", "--theta2-range", "0:1:3"), "--theta2"),
        (("modes", "--theta2-range", "0:1:0"), "STEP"),
        (("modes", "--robot", "/nonexistent.toml"), "plant file"),
        (("analyze", "/nonexistent.csv"), "log"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, args, needle):
    code, _out, err = run_cli(capsys, *args)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in err


@pytest.mark.parametrize("text", ["0,0.75,1.5", "0:1.5:0.75"])
def test_modes_theta2_range_takes_a_list_or_a_range(capsys, text):
    code, out, _ = run_cli(capsys, "modes", "--theta2-range", text, "--json")
    assert code == 0
    assert json.loads(out)["theta2"] == pytest.approx([0.0, 0.75, 1.5])


@pytest.mark.parametrize("text, needle", [("1.5:0:0.75", "--theta2-range range is reversed"), ("0:1.5:4:2", "A:B:STEP")])
def test_modes_bad_range_exits_2_with_one_line(capsys, text, needle):
    code, _, err = run_cli(capsys, "modes", "--theta2-range", text)
    assert code == 2 and len(err.strip().splitlines()) == 1 and needle in err
