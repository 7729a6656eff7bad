"""The modal plant: exact against scipy and python-control, shaped moves, defaults and refusals."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal

import flexshape as fs
from flexshape.families import bang_bang, get_profile
from flexshape.families.table import FAMILIES
from flexshape.plants import lti
from flexshape.plants.base import BatchPlant, DescribedPlant, Plant
from flexshape.plants.evaluate import evaluate_profile, simulate_move, with_threshold
from flexshape.plants.modal import RELATIVE_THRESHOLD, ModalOutput, ModalPlant, Resonance
from flexshape.plants.servo import IdealServo, PDServo
from flexshape.validate import InputError

PRINTER = ModalPlant.from_hz([40.0, 95.0], [0.05, 0.02], participation=[0.7, 0.3], distance=100.0, length_unit="mm")
MOVE = bang_bang(100.0, 5000.0)

PLANTS = {
    "ideal-acceleration": PRINTER,
    "pd-acceleration": dataclasses.replace(PRINTER, servo=PDServo(2 * math.pi * 150.0, 0.8)),
    "ideal-deflection": ModalPlant(PRINTER.resonances, 100.0, output=ModalOutput.DEFLECTION, length_unit="mm"),
}


def _held(plant, response):
    return lti.held_inputs([MOVE], 1.0 / plant.rate_hz, response.t.size)[0]


@pytest.mark.parametrize("key", sorted(PLANTS))
def test_the_simulation_is_scipy_lsim_on_the_held_input(key):
    plant = PLANTS[key]
    response = plant.simulate(MOVE)
    A, B, C, D = plant.state_space()
    _, y, x = signal.lsim((A, B, C, D), _held(plant, response), response.t, interp=False)
    signed = response.states[:, -1]
    scale = float(np.max(np.abs(y)))
    assert np.max(np.abs(signed - y)) <= 1e-9 * scale
    assert np.max(np.abs(response.states[:, :-1] - x)) <= 1e-9 * max(1.0, float(np.max(np.abs(x))))
    assert np.array_equal(response.output, np.abs(signed))


def test_the_simulation_is_control_forced_response_of_the_zoh_system():
    control = pytest.importorskip("control")
    plant = PLANTS["pd-acceleration"]
    response = plant.simulate(MOVE)
    sys_d = control.sample_system(control.ss(*plant.state_space()), 1.0 / plant.rate_hz, method="zoh")
    out = control.forced_response(sys_d, response.t, _held(plant, response).T)
    y = np.asarray(out.outputs).ravel()
    assert np.max(np.abs(response.states[:, -1] - y)) <= 1e-9 * float(np.max(np.abs(y)))


def test_the_metric_path_equals_the_full_simulation():
    many = PRINTER.evaluate_many([MOVE, bang_bang(100.0, 3000.0), bang_bang(-40.0, 5000.0)])
    for prof, m in zip([MOVE, bang_bang(100.0, 3000.0), bang_bang(-40.0, 5000.0)], many, strict=True):
        full = PRINTER.metric.score(PRINTER.simulate(prof))
        assert m.settled == full.settled
        assert m.total_move_time == pytest.approx(full.total_move_time, abs=1e-9)
        assert m.peak_residual_acceleration == pytest.approx(full.peak_residual_acceleration, rel=1e-9)
        assert m.final_link_error == pytest.approx(full.final_link_error, abs=1e-6)


@pytest.mark.parametrize("family", ["zv", "ramped-sinusoid"])
def test_a_move_shaped_for_the_mode_leaves_under_5_percent_of_bang_bang(family):
    plant = ModalPlant.from_hz([40.0], 0.05, distance=100.0, length_unit="mm")
    modes = plant.modes()
    options = {"zeta": [0.05]} if family == "zv" else {"rho": 0.435}
    shaped = fs.get_profile(family, 100.0, 5000.0, modes_rad_s=modes.frequencies_rad_s.tolist(), **options)
    base = evaluate_profile(plant, MOVE).peak_residual_acceleration
    left = evaluate_profile(plant, shaped).peak_residual_acceleration
    assert left <= 0.05 * base


def test_an_ideal_servo_ends_the_move_at_the_target_at_rest():
    response = PRINTER.simulate(MOVE)
    names = PRINTER.state_names
    assert names[:2] == ("x_carriage", "v_carriage") and names[-1] == "tool_acceleration"
    assert response.states[-1, 0] == pytest.approx(100.0, abs=1e-6)
    assert response.states[-1, 1] == pytest.approx(0.0, abs=1e-9)
    assert response.final_error < 1e-6


def test_the_default_threshold_is_a_ring_of_a_hundredth_of_a_percent_of_the_move():
    w1 = PRINTER.resonances[0].natural_frequency_rad_s
    assert PRINTER.metric.threshold == pytest.approx(RELATIVE_THRESHOLD * 100.0 * w1**2, rel=1e-12)
    assert PRINTER.metric.unit == "mm/s^2"
    deflection = PLANTS["ideal-deflection"]
    assert deflection.metric.threshold == pytest.approx(0.01) and deflection.metric.unit == "mm"
    assert with_threshold(PRINTER, 500.0).metric.threshold == 500.0
    # the default is fixed when the plant is made: a replace keeps it
    assert dataclasses.replace(PRINTER, distance=1.0).metric == PRINTER.metric


def test_the_bang_bang_rings_past_the_default_threshold_and_a_zv_move_does_not():
    base = evaluate_profile(PRINTER, MOVE)
    modes = PRINTER.modes()
    zv = fs.get_profile("zv", 100.0, 5000.0, modes_rad_s=modes.frequencies_rad_s.tolist(), zeta=modes.damping_ratios.tolist())
    shaped = evaluate_profile(PRINTER, zv)
    assert base.settled and base.settling_time > 0.05
    assert shaped.settled and shaped.settling_time == 0.0
    assert shaped.peak_residual_acceleration <= 0.05 * base.peak_residual_acceleration


def test_the_modes_are_the_resonances_sorted():
    plant = ModalPlant((Resonance.from_hz(95.0, 0.02), Resonance(2 * math.pi * 40.0, 0.05)))
    modes = plant.modes()
    assert modes.frequencies_hz.tolist() == pytest.approx([40.0, 95.0], rel=1e-12)
    assert modes.damping_ratios.tolist() == [0.05, 0.02]


def test_it_is_a_batch_plant_that_describes_itself():
    assert isinstance(PRINTER, Plant) and isinstance(PRINTER, BatchPlant) and isinstance(PRINTER, DescribedPlant)
    assert "2 lightly damped mode(s)" in PRINTER.describe().summary
    assert [v.name for v in PRINTER.variations()] == ["nominal", "frequency -10%", "frequency +10%", "damping x0.5"]
    assert (
        PRINTER.identity()
        == ModalPlant.from_hz([40, 95], [0.05, 0.02], participation=[0.7, 0.3], distance=100.0, length_unit="mm").identity()
    )
    assert PRINTER.identity() != PLANTS["pd-acceleration"].identity()
    assert isinstance(ModalPlant.from_hz([40.0], 0.05).servo, IdealServo)


def test_a_pd_servo_lags_and_still_settles():
    run = simulate_move(PLANTS["pd-acceleration"], MOVE)
    assert run.metrics.settled and run.metrics.total_move_time > MOVE.duration
    assert run.response.final_error < 1e-3


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: Resonance(-1.0, 0.05), r"frequency_rad_s must be > 0"),
        (lambda: Resonance(10.0, 1.0), r"zeta must lie in \[0, 1\)"),
        (lambda: Resonance(10.0, float("nan")), r"zeta must be finite"),
        (lambda: Resonance(10.0, 0.1, float("inf")), r"participation must be finite"),
        (lambda: ModalPlant(()), r"at least one resonance"),
        (lambda: ModalPlant.from_hz([1.0] * 51, 0.1), r"at most 50 resonances"),
        (lambda: ModalPlant.from_hz([40.0, 50.0], [0.1, 0.1, 0.1]), r"zeta needs one value per mode"),
        (lambda: ModalPlant.from_hz([40.0], 0.1, participation=[0.5, 0.5]), r"participation needs one value per mode"),
        (lambda: ModalPlant.from_hz([40.0], 0.1, distance=0.0), r"distance must be nonzero"),
        (lambda: ModalPlant.from_hz([40.0], 0.1, output="jerk"), r"unknown output 'jerk'"),
        (lambda: PDServo(-5.0), r"servo bandwidth_rad_s must be > 0"),
        (lambda: ModalPlant.from_hz(["forty"], 0.1), r"frequencies_hz and participation must be numbers"),
        (lambda: ModalPlant.from_hz([40.0], 0.1, servo="pd"), r"servo must be an IdealServo or a PDServo"),
    ],
)
def test_bad_inputs_are_refused_in_one_line(build, message):
    with pytest.raises(InputError, match=message) as info:
        build()
    assert "\n" not in str(info.value)


def test_a_record_too_long_is_refused_before_allocating():
    plant = ModalPlant.from_hz([2000.0], 0.0, hold_s=1e4)
    with pytest.raises(InputError, match=r"more than 2000000"):
        plant.simulate(MOVE)


@settings(max_examples=15, deadline=None)
@given(
    freqs=st.lists(st.floats(5.0, 120.0), min_size=1, max_size=3, unique=True),
    zeta=st.floats(0.0, 0.3),
    pd=st.booleans(),
    deflection=st.booleans(),
    a_max=st.floats(500.0, 20000.0),
)
def test_any_modal_plant_is_lsim_on_its_held_input(freqs, zeta, pd, deflection, a_max):
    n = len(freqs)
    plant = ModalPlant.from_hz(
        freqs, zeta, participation=np.linspace(1.0, 0.5, n) / n, distance=50.0,
        servo=PDServo(2 * math.pi * 200.0, 0.7) if pd else IdealServo(),
        output=ModalOutput.DEFLECTION if deflection else ModalOutput.ACCELERATION, hold_s=0.2,
    )  # fmt: skip
    move = bang_bang(50.0, a_max)
    response = plant.simulate(move)
    held = lti.held_inputs([move], 1.0 / plant.rate_hz, response.t.size)[0]
    _, y, _ = signal.lsim(plant.state_space(), held, response.t, interp=False)
    assert np.max(np.abs(response.states[:, -1] - y)) <= 1e-9 * max(float(np.max(np.abs(y))), 1e-300)
    metric = plant.evaluate_many([move])[0]
    assert metric.peak_residual_acceleration == pytest.approx(plant.metric.score(response).peak_residual_acceleration, rel=1e-9)


def test_a_zv_shaper_designed_for_the_plants_mode_leaves_the_numerical_floor():
    """Modes hold the damped frequency; the shaper is designed at the natural one (families.table.design_frequencies).

    At a rate putting the ZV delay (half a damped period) on the sample grid,
    the two shifted copies of the sampled bang-bang cancel to rounding.
    """
    plant = ModalPlant.from_hz([40.0], 0.05, distance=1.0, rate_hz=2560.0)
    modes = plant.modes()

    def residual(prof):
        r = plant.simulate(prof, hold_s=0.5)
        return float(np.max(np.abs(r.output[r.t > r.profile_end_s + 1e-12])))

    zetas = list(modes.damping_ratios)
    design = FAMILIES["zv"].design_frequencies(modes.frequencies_rad_s, zetas)
    assert design[0] == pytest.approx(plant.resonances[0].natural_frequency_rad_s, rel=1e-15)
    reference = residual(bang_bang(1.0, 5000.0))
    assert residual(get_profile("zv", 1.0, 5000.0, modes_rad_s=design, zeta=zetas)) <= 1e-12 * reference
    # the damped frequency taken for the natural one mistunes it by zeta^2 / 2 and leaves 0.2 %
    mistuned = get_profile("zv", 1.0, 5000.0, modes_rad_s=list(modes.frequencies_rad_s), zeta=zetas)
    assert residual(mistuned) > 1e-3 * reference
