"""The state-space plant: modes from eigenvalues, exact simulation, python-control systems, refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from flexshape.families import bang_bang
from flexshape.plants import lti
from flexshape.plants.base import BatchPlant, Plant
from flexshape.plants.evaluate import evaluate_profile
from flexshape.plants.modal import ModalOutput, ModalPlant
from flexshape.plants.statespace import ReferenceInput, StateSpaceOutput, StateSpacePlant, eigen_modes
from flexshape.validate import InputError

MOVE = bang_bang(100.0, 5000.0)


def _oscillators(modes):
    """Block-diagonal A of unit-gain oscillators with damped frequencies and zeta; B, C for position in/out."""
    n = len(modes)
    A = np.zeros((2 * n, 2 * n))
    B = np.zeros((2 * n, 1))
    C = np.zeros((1, 2 * n))
    for i, (wd, z) in enumerate(modes):
        wn = wd / math.sqrt(1 - z * z)
        A[2 * i, 2 * i + 1] = 1.0
        A[2 * i + 1, 2 * i : 2 * i + 2] = (-wn * wn, -2 * z * wn)
        B[2 * i + 1, 0] = wn * wn
        C[0, 2 * i] = 1.0 / n
    return A, B, C


def test_the_modes_are_the_eigenvalue_pairs():
    truth = [(2 * math.pi * 95.0, 0.02), (2 * math.pi * 40.0, 0.05), (2 * math.pi * 7.0, 0.3)]
    plant = StateSpacePlant(*_oscillators(truth), [[0.0]])
    modes = plant.modes()
    want = sorted(truth)
    np.testing.assert_allclose(modes.frequencies_rad_s, [w for w, _ in want], rtol=1e-10)
    np.testing.assert_allclose(modes.damping_ratios, [z for _, z in want], rtol=1e-9)


def test_a_real_pole_is_not_a_mode():
    modes = eigen_modes([[-5.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -100.0, -2.0]])
    assert len(modes) == 1
    assert modes.damping_ratios[0] == pytest.approx(0.1)


def test_the_simulation_is_scipy_lsim_on_the_held_input():
    plant = StateSpacePlant(*_oscillators([(2 * math.pi * 40.0, 0.05)]), [[0.0]], distance=100.0)
    response = plant.simulate(MOVE)
    A, B, C, D = plant.state_space()
    u = lti.held_inputs([MOVE], 1.0 / plant.rate_hz, response.t.size)[0]
    _, y, _ = signal.lsim((A, B, C, D), u, response.t, interp=False)
    assert np.max(np.abs(response.states[:, -1] - y)) <= 1e-9 * float(np.max(np.abs(y)))
    np.testing.assert_allclose(response.output, np.abs(y - MOVE.at(response.t).position), atol=1e-9 * 100.0)


def test_a_state_space_copy_of_a_modal_plant_scores_the_same():
    modal = ModalPlant.from_hz([40.0, 95.0], [0.05, 0.02], participation=[0.7, 0.3], distance=100.0, output=ModalOutput.DEFLECTION)
    A, B, C, D = modal.state_space()
    ss = StateSpacePlant(
        A, B[:, 2:], C, D[:, 2:], distance=100.0, input=ReferenceInput.ACCELERATION,
        output=StateSpaceOutput.DEFLECTION, metric=modal.metric, rate_hz=modal.rate_hz, hold_s=modal.hold_s,
    )  # fmt: skip
    a, b = evaluate_profile(modal, MOVE), evaluate_profile(ss, MOVE)
    assert a.settling_time == pytest.approx(b.settling_time, abs=1e-9)
    assert a.peak_residual_acceleration == pytest.approx(b.peak_residual_acceleration, rel=1e-9)
    np.testing.assert_allclose(ss.modes().frequencies_rad_s, modal.modes().frequencies_rad_s, rtol=1e-10)


def test_from_a_transfer_function_and_forced_response():
    control = pytest.importorskip("control")
    w, z = 2 * math.pi * 40.0, 0.05
    plant = StateSpacePlant.from_control(control.tf([w * w], [1, 2 * z * w, w * w]), distance=100.0)
    assert isinstance(plant, Plant) and isinstance(plant, BatchPlant)
    assert plant.modes().damping_ratios[0] == pytest.approx(z, rel=1e-9)
    response = plant.simulate(MOVE)
    u = lti.held_inputs([MOVE], 1.0 / plant.rate_hz, response.t.size)[0][:, 0]
    sys_d = control.sample_system(control.tf([w * w], [1, 2 * z * w, w * w]), 1.0 / plant.rate_hz, method="zoh")
    y = np.asarray(control.forced_response(sys_d, response.t, u).outputs).ravel()
    assert np.max(np.abs(response.states[:, -1] - y)) <= 1e-9 * 100.0
    many = plant.evaluate_many([MOVE])[0]
    assert many.settling_time == pytest.approx(plant.metric.score(response).settling_time, abs=1e-9)


@pytest.mark.parametrize(
    ("args", "kw", "message"),
    [
        (([[0, 1]], [[0]], [[1, 0]]), {}, r"A must be square"),
        (([[0, 1], [-4, -1]], [[0], [1], [2]], [[1, 0]]), {}, r"B must have shape 2 x 1"),
        (([[0, 1], [-4, -1]], [[0], [1]], [[1, 0, 0]]), {}, r"C must have shape 1 x 2"),
        (([[0, 1], [4, -1]], [[0], [1]], [[1, 0]]), {}, r"unstable eigenvalue"),
        (([[0, float("nan")], [-4, -1]], [[0], [1]], [[1, 0]]), {}, r"A must contain only finite numbers"),
        (([["a", 1], [-4, -1]], [[0], [1]], [[1, 0]]), {}, r"A must be a matrix of numbers"),
        (([[0, 1], [-4, -1]], [[0], [1]], [[1, 0]]), {"input": "jerk"}, r"unknown input 'jerk'"),
        ((np.eye(201), np.ones((201, 1)), np.ones((1, 201))), {}, r"at most 200 states"),
    ],
)
def test_bad_matrices_are_refused_in_one_line(args, kw, message):
    with pytest.raises(InputError, match=message) as info:
        StateSpacePlant(*args, **kw)
    assert "\n" not in str(info.value)


def test_from_control_refuses_other_objects():
    pytest.importorskip("control")
    with pytest.raises(InputError, match=r"takes a control.StateSpace or TransferFunction"):
        StateSpacePlant.from_control("1/s")
