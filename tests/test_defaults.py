"""Study defaults as a plant capability: the thesis's on the arm, scaled on a linear plant."""

import math

import pytest

from flexshape import thesis
from flexshape.families import bang_bang
from flexshape.plants.arm import ArmPlant
from flexshape.plants.base import StudyDefaultsPlant
from flexshape.plants.defaults import THESIS_STUDY_DEFAULTS, scaled_study_defaults, study_defaults
from flexshape.plants.modal import ModalPlant
from flexshape.plants.statespace import StateSpacePlant
from flexshape.study.compare import DEFAULT_A_MAX, compare_families
from flexshape.study.sweep.grid import grid_values, thesis_spec
from flexshape.validate import InputError

PRINTER = ModalPlant.from_hz([40.0], 0.05, distance=100.0, length_unit="mm")


def test_the_arm_keeps_the_thesis_study():
    d = ArmPlant().study_defaults()
    assert d is THESIS_STUDY_DEFAULTS and isinstance(ArmPlant(), StudyDefaultsPlant)
    assert d.a_max_grid == grid_values("a_max", *thesis.A_MAX_GRID) and d.a_max_values == DEFAULT_A_MAX
    assert d.v_max == thesis.VERSINE_V_MAX and d.benchmark_a_max == thesis.BANG_BANG_A_MAX and d.thesis_figures
    assert d.rho_stride == 1
    spec = thesis_spec(plant=ArmPlant())
    assert spec.a_max == grid_values("a_max", *thesis.A_MAX_GRID)
    assert [g.v_max for g in spec.bases] == [None, thesis.VERSINE_V_MAX]


def test_a_linear_plant_scales_its_own():
    d = PRINTER.study_defaults()
    assert not d.thesis_figures and d.rho_stride > 1
    # the benchmark's bang-bang lasts eight periods of the mode; the grid spans a factor of about 2.5 from half of it
    assert 2 * math.sqrt(100.0 / d.benchmark_a_max) == pytest.approx(8 / 40.0, rel=0.02)
    assert d.a_max_grid[0] == d.benchmark_a_max / 2 and 2.3 < d.a_max_grid[-1] / d.a_max_grid[0] < 2.6
    assert set(d.a_max_values) <= set(d.a_max_grid) and len(d.a_max_values) == 4
    assert d.v_max == pytest.approx(0.5 * math.sqrt(100.0 * d.benchmark_a_max))
    w = 2 * math.pi * 40.0
    ss = StateSpacePlant([[0, 1], [-w * w, -0.1 * w]], [[0], [w * w]], [[1, 0]], [[0]], distance=100.0)
    assert ss.study_defaults().a_max_grid == pytest.approx(PRINTER.study_defaults().a_max_grid, rel=0.02)
    spec = thesis_spec(("versine",), plant=PRINTER)
    assert spec.a_max == d.a_max_grid and spec.bases[0].v_max == d.v_max
    with pytest.raises(InputError, match="at least one vibration mode"):
        scaled_study_defaults(ss.modes().__class__([], []), 1.0)


def test_a_plant_without_the_capability_gets_the_thesis_study():
    assert study_defaults(object()) is THESIS_STUDY_DEFAULTS


def test_compare_takes_the_plants_a_max_and_versine_limit():
    d = PRINTER.study_defaults()
    comp = compare_families(PRINTER, None, ("bang-bang", "versine"), variations=[PRINTER.variations()[0]])
    assert sorted({r.a_max for r in comp.results}) == list(d.a_max_values)
    versine = comp.profiles[("versine", d.a_max_values[0])]
    assert versine.peak_velocity == pytest.approx(d.v_max, rel=1e-6)  # not the thesis's 6 rad/s
    bb = PRINTER.evaluate_many([bang_bang(100.0, d.benchmark_a_max)])[0]
    assert bb.settled
