"""Residual acceleration, settling and total move time (Sec. 4.1) and log analysis."""

import math

import numpy as np
import pytest

from flexshape.validate import InputError
from flexshape.families.table import family_names, get_profile
from flexshape.plants.arm.kinematics import accelerometer_signals
from flexshape.plants.arm.metrics import analyze_log, evaluate_profile, evaluate_profiles, residual, simulate_move
from flexshape.plants.arm.modes import default_modes_rad_s
from flexshape.families.elementary import bang_bang, trapezoid
from flexshape.plants.arm.model import default_robot

ROBOT = default_robot()


def test_residual_on_a_known_signal():
    """|OB''| = 2 exp(-t) after T_f = 1 s crosses 0.3 at 1 + ln(2/0.3)."""
    t = np.arange(0, 20001) / 2000.0
    a = np.where(t < 1.0, 5.0, 2.0 * np.exp(-(t - 1.0)))
    res = residual(t, a, 1.0, threshold=0.3)
    assert res.settled and res.peak_acceleration == pytest.approx(2.0, rel=1e-12)
    assert res.settling_time == pytest.approx(math.log(2 / 0.3), abs=1e-6)
    assert residual(t, a, 1.0, threshold=3.0).settling_time == 0.0


def test_residual_not_settled_is_inf_and_flagged():
    t = np.arange(0, 4001) / 2000.0
    a = 1.0 + 0.0 * t
    res = residual(t, a, 0.5)
    assert not res.settled and math.isinf(res.settling_time)
    a = np.where(t < 1.6, 1.0, 0.0)  # drops 0.4 s before the record ends: too late to tell
    res = residual(t, a, 0.5, quiet_s=1.0)
    assert not res.settled and math.isinf(res.settling_time)


def test_bang_bang_benchmark_leaves_large_residual_vibration():
    """Sec. 4.2: a_max = 6 rad/s^2, 6 rad at the motors, 2 s; thesis 3.2985 s settling on the arm."""
    m = evaluate_profile(bang_bang(6.0, 6.0), ROBOT, hold_s=10.0)
    assert m.actuation_time == pytest.approx(2.0, rel=1e-12)
    assert m.settled and not m.torque_saturated
    assert m.peak_residual_acceleration > 1.0  # m/s^2, >3x the threshold
    assert m.settling_time > 1.5  # s: more than 75 % of the actuation time
    assert m.total_move_time == pytest.approx(m.actuation_time + m.settling_time, rel=1e-15)
    assert m.final_link_error < ROBOT.d2 / ROBOT.k6


@pytest.mark.skipif("ramped-sinusoid" not in family_names(), reason="ramped-sinusoid family not merged yet")
def test_ramped_sinusoid_settles_ten_times_faster_than_bang_bang():
    """Table 4.1 row a_max = 45, rho = 0.435 vs the bang-bang benchmark."""
    shaped = get_profile("ramped-sinusoid", 6.0, 45.0, rho=0.435, modes_rad_s=default_modes_rad_s(ROBOT))
    bb, rs = evaluate_profiles([bang_bang(6.0, 6.0), shaped], ROBOT, hold_s=10.0)
    assert bb.settled and rs.settled
    assert rs.settling_time * 10 <= bb.settling_time


def test_batch_evaluation_equals_single():
    profiles = [bang_bang(6.0, 30.0), trapezoid(6.0, 20.0, 4.0)]
    batch = evaluate_profiles(profiles, ROBOT, hold_s=3.0, chunk=1)
    for p, m in zip(profiles, batch):
        single = evaluate_profile(p, ROBOT, hold_s=3.0)
        assert m == single


def _write_log(path, run, columns=None, end=True):
    sim = run.simulation
    th2, w1, w2 = sim.theta[:, 1], sim.dtheta[:, 0], sim.dtheta[:, 1]
    a1, a2 = accelerometer_signals(th2, w1, w2, sim.ddtheta[:, 0], sim.ddtheta[:, 1], ROBOT.R1, ROBOT.R2)
    data = {"t": sim.t, "a1": a1, "a2": a2, "theta2": th2, "omega1": w1, "omega2": w2}
    if end:
        data["profile_end"] = np.full(sim.t.size, sim.reference.profile_end_s)
    names = columns or list(data)
    with open(path, "w") as fh:
        fh.write("# simulated log\n" + ",".join(names) + "\n")
        for row in zip(*(data[n] for n in names)):
            fh.write(",".join(f"{x:.17g}" for x in row) + "\n")


def test_analyze_log_reproduces_the_simulated_metric(tmp_path):
    run = simulate_move(trapezoid(6.0, 20.0, 3.0), ROBOT, hold_s=6.0)
    assert run.metrics.settled and run.metrics.settling_time > 1.0
    path = tmp_path / "log.csv"
    _write_log(path, run)
    res = analyze_log(path)
    np.testing.assert_allclose(res.endpoint_acceleration, run.simulation.endpoint_acceleration, rtol=1e-9, atol=1e-9)
    assert res.settling_time == pytest.approx(run.metrics.settling_time, abs=1e-9)
    assert res.peak_residual_acceleration == pytest.approx(run.metrics.peak_residual_acceleration, rel=1e-9)


def test_analyze_log_errors_name_the_problem(tmp_path):
    run = simulate_move(bang_bang(6.0, 40.0), ROBOT, hold_s=0.5)
    path = tmp_path / "log.csv"
    _write_log(path, run, columns=["t", "a1", "a2", "theta2", "omega1"])
    with pytest.raises(InputError, match="omega2"):
        analyze_log(path)
    _write_log(path, run, end=False)
    with pytest.raises(InputError, match="profile end"):
        analyze_log(path)
    assert analyze_log(path, profile_end_s=run.simulation.reference.profile_end_s).settled in (True, False)
    text = path.read_text().splitlines()
    text[5] = text[5].replace(text[5].split(",")[2], "abc", 1)
    path.write_text("\n".join(text) + "\n")
    with pytest.raises(InputError, match="'a2'.*line 6"):
        analyze_log(path, profile_end_s=0.5)
    _write_log(path, run)
    text = path.read_text().splitlines()
    text[4], text[5] = text[5], text[4]
    path.write_text("\n".join(text) + "\n")
    with pytest.raises(InputError, match="strictly increasing"):
        analyze_log(path)


def test_a_diverging_loop_is_reported_not_settled():
    """A servo far too stiff for 2 kHz (Kp = 1e9) blows up: inf, not a fake 'settled'."""
    import dataclasses

    from flexshape.plants.arm.control import ControlGains

    wild = dataclasses.replace(ROBOT, gains=ControlGains((1e9, 1e9), (1e5, 1e5)), torque_limit_1=math.inf, torque_limit_2=math.inf)
    m = evaluate_profile(bang_bang(6.0, 6.0), wild, hold_s=0.5)
    assert not m.settled and math.isinf(m.settling_time) and math.isinf(m.peak_residual_acceleration)


def test_too_short_a_record_cannot_be_called_settled():
    t = np.arange(0, 1201) / 2000.0  # 0.1 s after a 0.5 s profile
    res = residual(t, np.zeros_like(t), 0.5, quiet_s=1.0)
    assert not res.settled and math.isinf(res.settling_time)
    assert residual(t, np.zeros_like(t), 0.5, quiet_s=0.05).settling_time == 0.0
