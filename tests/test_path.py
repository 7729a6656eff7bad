"""Modes along the move (plants/path.py)."""

from __future__ import annotations

import numpy as np
import pytest

from flexshape.plants.arm.plant import ArmPlant
from flexshape.plants.path import PathDesign, end_configuration, path_configurations, path_design_modes, path_modes, with_end_modes
from flexshape.validate import InputError


def test_the_arm_moves_link_2_from_0_to_1_2_rad():
    arm = ArmPlant()
    assert end_configuration(arm) == pytest.approx(1.2, abs=1e-15)
    np.testing.assert_allclose(path_configurations(arm, 3), [0.0, 0.6, 1.2], atol=1e-15)
    table = path_modes(arm, 2)
    np.testing.assert_allclose(table[1], arm.modes(1.2).frequencies_rad_s, rtol=1e-15)
    assert table[1, 1] / table[0, 1] == pytest.approx(0.832, abs=1e-3)  # the fast mode is 17 % lower at the end
    with pytest.raises(InputError, match="count must be <= 1000"):
        path_configurations(arm, 10_000)


def test_end_modes_are_added_only_for_per_segment_tuning():
    arm = ArmPlant()
    assert "end_modes_rad_s" not in with_end_modes(arm, {"segment_tuning": "mirrored"})
    assert "end_modes_rad_s" not in with_end_modes(arm, {"band": 0.05})
    given = with_end_modes(arm, {"segment_tuning": "per-segment", "end_modes_rad_s": [1.0, 2.0]})
    assert given["end_modes_rad_s"] == [1.0, 2.0]


def test_path_designs():
    arm = ArmPlant()
    start, b0 = path_design_modes(arm, PathDesign.START, 0.05)
    ends, b1 = path_design_modes(arm, PathDesign.ENDS, 0.05)
    span, b2 = path_design_modes(arm, PathDesign.SPAN, 0.05)
    assert len(start) == 2 and len(ends) == 4 and len(span) == 2 and b0 == b1 == 0.05
    lo, hi = span[1] * (1 - b2), span[1] * (1 + b2)
    assert lo <= min(ends[1], ends[3]) * 0.95 + 1e-9 and hi >= max(ends[1], ends[3]) * 1.05 - 1e-9
