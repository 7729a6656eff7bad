"""evaluate_profile takes a batch plant's scoring path, with the metrics of its full simulation."""

from importlib import resources

import numpy as np
import pytest

from flexshape.families.table import get_profile
from flexshape.plants.arm import ArmPlant
from flexshape.plants.evaluate import evaluate_profile, simulate_move
from flexshape.plants.loading import load_plant


def _plant(name):
    if name == "arm":
        return ArmPlant(), 6.0, 45.0
    return load_plant(str(resources.files("flexshape").joinpath("data/printer_axis.toml"))), 100.0, 5000.0


@pytest.mark.parametrize("name", ["arm", "modal"])
@pytest.mark.parametrize("family", ["bang-bang", "zv"])
def test_scoring_path_equals_the_full_simulation(name, family):
    plant, distance, a_max = _plant(name)
    profile = get_profile(family, distance=distance, a_max=a_max, modes_rad_s=list(plant.modes().frequencies_rad_s))
    fast = evaluate_profile(plant, profile)
    full = simulate_move(plant, profile).metrics
    assert fast.settled == full.settled and fast.torque_saturated == full.torque_saturated
    for key in ("actuation_time", "settling_time", "total_move_time", "peak_residual_acceleration"):
        np.testing.assert_allclose(getattr(fast, key), getattr(full, key), rtol=1e-12, atol=0, err_msg=key)
    np.testing.assert_allclose(fast.final_link_error, full.final_link_error, rtol=1e-9, atol=1e-12 * distance)
