"""The arm as a Plant: its modes, simulated moves and their Sec. 4.1 metric, batch and single."""

import math
import pickle
from dataclasses import replace

import numpy as np
import pytest

from flexshape.families.elementary import bang_bang, trapezoid
from flexshape.families.table import family_names, get_profile
from flexshape.plants.arm import ArmPlant
from flexshape.plants.arm.model import default_robot
from flexshape.plants.arm.modes import default_modes_rad_s, robot_modes
from flexshape.plants.base import BatchPlant, Plant
from flexshape.plants.evaluate import evaluate_profile, evaluate_profiles, simulate_move, with_threshold
from flexshape.study.sweep.grid import thesis_spec
from flexshape.validate import InputError

ROBOT = default_robot()
ARM = ArmPlant(ROBOT)


def test_bang_bang_benchmark_leaves_large_residual_vibration():
    """Sec. 4.2: a_max = 6 rad/s^2, 6 rad at the motors, 2 s; thesis 3.2985 s settling on the arm."""
    m = evaluate_profile(ARM, bang_bang(6.0, 6.0), hold_s=10.0)
    assert m.actuation_time == pytest.approx(2.0, rel=1e-12)
    assert m.settled and not m.torque_saturated
    assert m.peak_residual_acceleration > 1.0  # m/s^2, >3x the threshold
    assert m.settling_time > 1.5  # s: more than 75 % of the actuation time
    assert m.total_move_time == pytest.approx(m.actuation_time + m.settling_time, rel=1e-15)
    assert m.final_link_error < ROBOT.d2 / ROBOT.k6


@pytest.mark.skipif("ramped-sinusoid" not in family_names(), reason="ramped-sinusoid family not merged yet")
def test_ramped_sinusoid_settles_ten_times_faster_than_bang_bang():
    """Table 4.1 row a_max = 45, rho = 0.435 vs the bang-bang benchmark."""
    shaped = get_profile("ramped-sinusoid", 6.0, 45.0, rho=0.435, modes_rad_s=ARM.modes().frequencies_rad_s)
    bb, rs = evaluate_profiles(ARM, [bang_bang(6.0, 6.0), shaped], hold_s=10.0)
    assert bb.settled and rs.settled
    assert rs.settling_time * 10 <= bb.settling_time


def test_batch_evaluation_equals_single():
    profiles = [bang_bang(6.0, 30.0), trapezoid(6.0, 20.0, 4.0)]
    batch = evaluate_profiles(replace(ARM, batch_size=1), profiles, hold_s=3.0)
    for p, m in zip(profiles, batch, strict=True):
        single = evaluate_profile(ARM, p, hold_s=3.0)
        assert m == single


def test_a_diverging_loop_is_reported_not_settled():
    """A servo far too stiff for 2 kHz (Kp = 1e9) blows up: inf, not a fake 'settled'."""
    import dataclasses

    from flexshape.plants.arm.control import ControlGains
    from flexshape.plants.arm.simulator import simulate

    wild = dataclasses.replace(ROBOT, gains=ControlGains((1e9, 1e9), (1e5, 1e5)), torque_limit_1=math.inf, torque_limit_2=math.inf)
    arm = ArmPlant(wild)
    sim = simulate(wild, arm.reference(bang_bang(6.0, 6.0), hold_s=0.5))  # the raw kernel: it blows up, it never fakes a settle
    m = arm.metric.residual(sim.t, np.nan_to_num(sim.endpoint_acceleration, nan=np.inf), sim.reference.profile_end_s)
    assert not m.settled and math.isinf(m.settling_time) and math.isinf(m.peak_acceleration)
    with pytest.raises(InputError, match=r"controller unstable: gains kp 1e[+]09"):  # the plant refuses it before simulating
        evaluate_profile(arm, bang_bang(6.0, 6.0), hold_s=0.5)


def test_a_joint_too_stiff_for_the_step_is_refused_naming_the_cause():
    import dataclasses

    with pytest.raises(InputError, match=r"RK4 unstable: stiffness x step too large.*lower k5"):
        ArmPlant(dataclasses.replace(ROBOT, k5=1e9)).simulate(bang_bang(6.0, 6.0), hold_s=0.1)
    with pytest.raises(InputError, match="must lie in"):
        ArmPlant(dataclasses.replace(ROBOT, R1=1e300)).simulate(bang_bang(6.0, 6.0), hold_s=0.1)


def test_the_arm_is_a_batch_plant_with_the_thesis_move_and_metric():
    assert isinstance(ARM, Plant) and isinstance(ARM, BatchPlant)
    assert ARM.distance == 6.0 and ARM.metric.threshold == 0.3 and ARM.metric.unit == "m/s^2"
    assert pickle.loads(pickle.dumps(ARM)) == ARM
    assert "ArmPlant(" in repr(ARM) and len(repr(ARM)) < 100


def test_modes_are_the_linearized_closed_loop_at_a_configuration():
    np.testing.assert_array_equal(ARM.modes().frequencies_rad_s, default_modes_rad_s(ROBOT))
    res = robot_modes(ROBOT, 0.7)
    m = ARM.modes(0.7)
    np.testing.assert_array_equal(m.frequencies_rad_s, res.modes_rad_s[0])
    np.testing.assert_array_equal(m.damping_ratios, res.damping_ratios[0])


def test_identity_is_the_robot_hash_and_follows_what_changes_a_result():
    ident = ARM.identity()
    assert len(ident) == 64 and ident == ArmPlant(default_robot()).identity()
    assert replace(ARM, robot=replace(ROBOT, k5=3.0)).identity() != ident
    assert replace(ARM, hold_s=5.0).identity() != ident
    assert with_threshold(ARM, 0.5).identity() != ident
    assert thesis_spec(plant=ARM).plant_id == ident


def test_response_carries_the_output_states_and_the_simulation():
    run = simulate_move(ARM, trapezoid(6.0, 20.0, 4.0), hold_s=1.0)
    r = run.response
    sim = r.extra["simulation"]
    np.testing.assert_array_equal(r.output, sim.endpoint_acceleration)
    assert r.states.shape == (r.t.size, len(r.state_names)) and r.state_names[:2] == ("theta1", "theta2")
    np.testing.assert_array_equal(r.states[:, 12:14], sim.torque)
    assert r.columns()[0][-1] == "endpoint_acceleration"
    assert r.final_error == run.metrics.final_link_error and r.saturated == run.metrics.torque_saturated
    assert run.to_dict()["threshold"] == 0.3 and set(run.metrics.to_dict()) <= set(run.to_dict())
    assert "MoveResult(" in repr(run) and len(repr(run)) < 200


def test_variations_are_the_documented_five_and_change_only_what_they_name():
    v = {p.name: p.plant for p in ARM.variations()}
    assert list(v) == ["nominal", "stiffness -10%", "stiffness +10%", "payload +20% link-2 inertia", "start at theta2 = 0.6 rad"]
    assert v["nominal"] is ARM
    assert all(p.metric == ARM.metric and p.hold_s == ARM.hold_s for p in v.values())
    assert v["stiffness -10%"].robot.p1 == ROBOT.p1


def test_a_threshold_override_rescores_the_same_move():
    run = simulate_move(ARM, bang_bang(6.0, 6.0))
    loose = simulate_move(with_threshold(ARM, 1.0), bang_bang(6.0, 6.0))
    assert loose.threshold == 1.0 and loose.metrics.settling_time < run.metrics.settling_time
    (batch,) = evaluate_profiles(with_threshold(ARM, 1.0), [bang_bang(6.0, 6.0)])
    assert batch == loose.metrics


def test_a_move_plots_its_settling(tmp_path):
    run = simulate_move(ARM, trapezoid(6.0, 20.0, 4.0), hold_s=1.0)
    path = tmp_path / "settling.png"
    run.plot(path)
    assert path.stat().st_size > 1000
