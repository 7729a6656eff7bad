"""Identification on the arm's own simulated data: the fitted ring-down gives the linearized modes."""

from dataclasses import replace

import pytest

from flexshape.families.elementary import bang_bang
from flexshape.identify import TimeSeries, identify
from flexshape.plants.arm import ArmPlant
from flexshape.plants.arm.model import default_robot


def test_the_arms_own_bang_bang_ring_down_gives_its_linearized_end_modes():
    """The arm's simulated ring-down after a bang-bang, fitted, matches the closed loop linearized at the end pose.

    Coulomb friction is switched off: the linearization (Sec. 3.5) has none,
    and a friction-locked joint rings at other frequencies than the free one.
    """
    arm = ArmPlant(replace(default_robot(), d1=0.0, d2=0.0, d3=0.0, d4=0.0))
    response = arm.simulate(bang_bang(6.0, 6.0), hold_s=12.0)
    sim = response.extra["simulation"]
    tail = sim.t >= response.profile_end_s + 0.05
    link1 = TimeSeries(sim.t[tail] - sim.t[tail][0], {"link1_acceleration": sim.ddtheta[tail, 0]}, unit="rad/s^2")
    found = identify(link1, method="decay", band_hz=(0.3, 10.0), max_modes=2).modes_object()
    truth = arm.modes(float(sim.theta[-1, 1]))
    assert found.frequencies_rad_s == pytest.approx(truth.frequencies_rad_s, rel=0.02)
    assert found.damping_ratios[0] == pytest.approx(truth.damping_ratios[0], rel=0.1)
