"""The Sec. 4.1 metric from a log measured on the arm (Eq. 4.10-4.11)."""

import numpy as np
import pytest

from flexshape.families.elementary import bang_bang, trapezoid
from flexshape.plants.arm import ArmPlant
from flexshape.plants.arm.kinematics import accelerometer_signals
from flexshape.plants.arm.log import analyze_log
from flexshape.plants.arm.model import default_robot
from flexshape.plants.evaluate import simulate_move
from flexshape.validate import InputError

ROBOT = default_robot()
ARM = ArmPlant(ROBOT)


def _write_log(path, run, columns=None, end=True):
    sim = run.response.extra["simulation"]
    th2, w1, w2 = sim.theta[:, 1], sim.dtheta[:, 0], sim.dtheta[:, 1]
    a1, a2 = accelerometer_signals(th2, w1, w2, sim.ddtheta[:, 0], sim.ddtheta[:, 1], ROBOT.R1, ROBOT.R2)
    data = {"t": sim.t, "a1": a1, "a2": a2, "theta2": th2, "omega1": w1, "omega2": w2}
    if end:
        data["profile_end"] = np.full(sim.t.size, sim.reference.profile_end_s)
    names = columns or list(data)
    with open(path, "w") as fh:
        fh.write("# simulated log\n" + ",".join(names) + "\n")
        for row in zip(*(data[n] for n in names), strict=True):
            fh.write(",".join(f"{x:.17g}" for x in row) + "\n")


def test_analyze_log_reproduces_the_simulated_metric(tmp_path):
    run = simulate_move(ARM, trapezoid(6.0, 20.0, 3.0), hold_s=6.0)
    assert run.metrics.settled and run.metrics.settling_time > 1.0
    path = tmp_path / "log.csv"
    _write_log(path, run)
    res = analyze_log(path)
    np.testing.assert_allclose(res.endpoint_acceleration, run.response.output, rtol=1e-9, atol=1e-9)
    assert res.settling_time == pytest.approx(run.metrics.settling_time, abs=1e-9)
    assert res.peak_residual_acceleration == pytest.approx(run.metrics.peak_residual_acceleration, rel=1e-9)


def test_analyze_log_errors_name_the_problem(tmp_path):
    run = simulate_move(ARM, bang_bang(6.0, 40.0), hold_s=0.5)
    path = tmp_path / "log.csv"
    _write_log(path, run, columns=["t", "a1", "a2", "theta2", "omega1"])
    with pytest.raises(InputError, match="omega2"):
        analyze_log(path)
    _write_log(path, run, end=False)
    with pytest.raises(InputError, match="profile end"):
        analyze_log(path)
    assert analyze_log(path, profile_end_s=run.response.profile_end_s).settled in (True, False)
    text = path.read_text().splitlines()
    text[5] = text[5].replace(text[5].split(",")[2], "abc", 1)
    path.write_text("\n".join(text) + "\n")
    with pytest.raises(InputError, match=r"'a2'.*line 6"):
        analyze_log(path, profile_end_s=0.5)
    _write_log(path, run)
    text = path.read_text().splitlines()
    text[4], text[5] = text[5], text[4]
    path.write_text("\n".join(text) + "\n")
    with pytest.raises(InputError, match="strictly increasing"):
        analyze_log(path)


def test_log_analysis_to_dict_has_the_scalar_keys(tmp_path):
    run = simulate_move(ARM, trapezoid(6.0, 20.0, 3.0), hold_s=3.0)
    path = tmp_path / "log.csv"
    _write_log(path, run)
    res = analyze_log(path)
    assert set(res.to_dict()) == {
        "profile_end_s",
        "actuation_time",
        "settling_time",
        "total_move_time",
        "peak_residual_acceleration",
        "settled",
        "threshold",
    }
    assert "LogAnalysis(" in repr(res) and len(repr(res)) < 200
