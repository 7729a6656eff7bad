"""Settling of linear plants from the exact free response: against long brute-force records."""

import math

import numpy as np
import pytest

from flexshape.families import bang_bang, get_profile, trapezoid
from flexshape.plants.base import Modes
from flexshape.plants.evaluate import evaluate_profile
from flexshape.plants.modal import ModalOutput, ModalPlant
from flexshape.plants.servo import PDServo
from flexshape.plants.settling import FreeResponse, never_settles
from flexshape.plants.statespace import StateSpacePlant

PRINTER = ModalPlant.from_hz([40.0], 0.05, distance=1.0)
TWO = ModalPlant.from_hz([40.0, 95.0], [0.05, 0.02], participation=[0.7, 0.3], distance=100.0, length_unit="mm")
W, Z = 2 * math.pi * 40.0, 0.05
POSITION = StateSpacePlant([[0, 1], [-W * W, -2 * Z * W]], [[0], [W * W]], [[1, 0]], [[0]], distance=1.0)

CASES = {
    "printer bang-bang": (PRINTER, bang_bang(1.0, 5000.0)),
    "printer s-curve": (PRINTER, get_profile("s-curve", 1.0, 5000.0, modes_rad_s=[W])),
    "two modes": (TWO, trapezoid(100.0, 5000.0, 300.0)),
    "pd servo": (ModalPlant.from_hz([40.0], 0.05, distance=1.0, servo=PDServo(2 * math.pi * 150.0, 0.8)), bang_bang(1.0, 5000.0)),
    "deflection": (ModalPlant.from_hz([40.0], 0.05, distance=1.0, output=ModalOutput.DEFLECTION), bang_bang(1.0, 5000.0)),
    "state-space position": (POSITION, bang_bang(1.0, 5000.0)),
}


@pytest.mark.parametrize("key", sorted(CASES))
def test_the_settling_time_is_that_of_a_long_brute_force_record(key):
    plant, move = CASES[key]
    exact = plant.evaluate_many([move])[0]
    brute = evaluate_profile(plant, move, hold_s=12.0)  # far past any crossing
    assert exact.settled and brute.settled
    assert exact.settling_time == pytest.approx(brute.settling_time, abs=1e-12)
    assert exact.peak_residual_acceleration == pytest.approx(brute.peak_residual_acceleration, rel=1e-12)
    assert evaluate_profile(plant, move).total_move_time == pytest.approx(exact.total_move_time, abs=1e-12)  # simulate() too


def test_an_unshaped_printer_move_settles_finitely():
    """The old fixed hold (five decay time constants) was too short for this move: inf."""
    m = PRINTER.evaluate_many([bang_bang(1.0, 5000.0)])[0]
    assert m.settled and 0.5 < m.settling_time < 1.0
    assert m.settling_time > 5.0 / (Z * PRINTER.resonances[0].natural_frequency_rad_s)  # past the old record's end


def test_the_record_is_no_longer_than_the_bound_needs():
    response = PRINTER.simulate(bang_bang(1.0, 5000.0))
    m = PRINTER.metric.score(response)
    extra = response.t[-1] - response.profile_end_s - m.settling_time - PRINTER.metric.quiet_s
    assert 0.0 <= extra < 0.1  # the bound is within a tenth of a second of the crossing


def test_an_undamped_mode_never_settles_and_says_why():
    plant = ModalPlant.from_hz([40.0], 0.0, distance=1.0)
    m = plant.evaluate_many([bang_bang(1.0, 5000.0)])[0]
    assert not m.settled and math.isinf(m.total_move_time)
    assert "mode 1 (40 Hz) is undamped" in never_settles(plant.modes())
    assert never_settles(PRINTER.modes()) == ""
    # a move that leaves the undamped mode still settles: a ZV shaper designed for it
    zv = get_profile("zv", 1.0, 5000.0, modes_rad_s=[2 * math.pi * 40.0], zeta=0.0)
    assert plant.evaluate_many([zv])[0].settled


def test_the_bound_is_rigorous_along_the_free_response():
    A, B, C, _ = TWO.state_space()
    free = FreeResponse.of(A, B, C)
    x = np.array([100.0, 0.0, 0.01, -3.0, -0.02, 5.0])
    u = np.array([100.0, 0.0, 0.0])
    g = free.amplitudes(x, u)
    t = np.linspace(0.0, 0.5, 2001)
    y = (g[None, :] * np.exp(np.outer(t, free.rates))).sum(axis=1).real
    envelope = (np.abs(g)[None, :] * np.exp(np.outer(t, free.rates.real))).sum(axis=1)
    assert np.all(np.abs(y) <= envelope * (1 + 1e-12))
    assert float(np.sum(g).real) == pytest.approx(float(C[0] @ x), rel=1e-9)  # the modes make up the whole output here
    quiet = free.quiet_after(x, u, 0.0, 1.0)
    assert float(np.sum(np.abs(g) * np.exp(free.rates.real * quiet))) == pytest.approx(1.0, rel=1e-9)


def test_a_steady_offset_at_the_threshold_never_settles():
    free = FreeResponse.of(np.array([[0.0, 1.0], [-100.0, -2.0]]), np.zeros((2, 3)), np.array([[1.0, 0.0]]))
    assert math.isinf(free.quiet_after(np.zeros(2), np.zeros(3), 2.0, 1.0))
    assert free.quiet_after(np.zeros(2), np.zeros(3), 0.5, 1.0) == 0.0
    assert never_settles(Modes(np.array([1.0, 2.0]), np.array([0.0, 0.0]))).startswith("mode 1 (0.1592 Hz), mode 2")
