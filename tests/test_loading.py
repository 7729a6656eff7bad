"""Loading a plant from a TOML file: the table of kinds, the arm's layout, errors naming file and key."""

from __future__ import annotations

from importlib import resources

import pytest

from flexshape.plants.arm import ArmPlant, load_robot
from flexshape.plants.loading import KINDS, default_plant, load_plant
from flexshape.validate import InputError

ARM_TOML = resources.files("flexshape").joinpath("data/robot_default.toml").read_text(encoding="utf-8")


def test_no_path_is_the_built_in_arm():
    assert load_plant() == default_plant() == ArmPlant()
    assert "arm" in KINDS


@pytest.mark.parametrize("head", ["", 'kind = "arm"\n'])
def test_an_arm_file_with_or_without_kind_loads_as_the_arm(tmp_path, head):
    path = tmp_path / "plant.toml"
    path.write_text(head + ARM_TOML.replace("k5 = 2.848", "k5 = 3.0"), encoding="utf-8")
    plant = load_plant(path)
    assert isinstance(plant, ArmPlant) and plant.robot.k5 == 3.0
    if not head:
        assert plant.robot == load_robot(path)
    assert plant.identity() != ArmPlant().identity()


def test_an_unknown_kind_names_the_file_and_the_kinds(tmp_path):
    path = tmp_path / "beam.toml"
    path.write_text('kind = "beam"\n', encoding="utf-8")
    with pytest.raises(InputError, match=r"beam\.toml: kind = 'beam' is not a plant kind; expected one of arm, modal, state-space"):
        load_plant(path)


def test_a_bad_key_names_the_file_and_the_key(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('kind = "arm"\n' + ARM_TOML.replace("k5 = 2.848", "k5 = -1.0"), encoding="utf-8")
    with pytest.raises(InputError, match=r"bad\.toml: model\.k5"):
        load_plant(path)
    path.write_text("kind = 'arm'\n[model\n", encoding="utf-8")
    with pytest.raises(InputError, match="not valid TOML"):
        load_plant(path)
    with pytest.raises(InputError, match="cannot read plant file"):
        load_plant(tmp_path / "missing.toml")


def test_the_identification_file_loads_as_a_modal_plant(tmp_path):
    import numpy as np

    from flexshape.identify.result import Identification, IdentifiedMode, Method
    from flexshape.plants.modal import ModalPlant

    modes = [IdentifiedMode.from_hz(42.0, 0.05, 1.0, 0.05, 0.004), IdentifiedMode.from_hz(71.5, 0.031, 0.5, 0.1, 0.003)]
    found = Identification(Method.DECAY, modes, np.zeros(3), np.zeros(3))
    path = tmp_path / "axis.toml"
    path.write_text(found.to_toml("axis_x"), encoding="utf-8")
    plant = load_plant(path)
    assert isinstance(plant, ModalPlant) and plant.name == "axis_x"
    np.testing.assert_allclose(plant.modes().frequencies_hz, [42.0, 71.5], rtol=1e-12)
    np.testing.assert_allclose(plant.modes().damping_ratios, [0.05, 0.031], rtol=1e-12)
    np.testing.assert_allclose([r.participation for r in plant.resonances], found.participation(), rtol=1e-6)


def test_a_modal_file_in_rad_s_with_servo_output_and_units(tmp_path):
    import math

    from flexshape.plants.modal import ModalOutput
    from flexshape.plants.servo import PDServo

    path = tmp_path / "m.toml"
    path.write_text(
        'kind = "modal"\nfrequency_unit = "rad/s"\nlength_unit = "mm"\ndistance = 50.0\noutput = "deflection"\n'
        'threshold = 0.02\n[servo]\ntype = "pd"\nbandwidth_hz = 150.0\nzeta = 0.9\n'
        "[[modes]]\nfrequency_rad_s = 250.0\nzeta = 0.04\n",
        encoding="utf-8",
    )
    plant = load_plant(path)
    assert plant.modes().frequencies_rad_s.tolist() == [250.0]
    assert plant.servo == PDServo(2 * math.pi * 150.0, 0.9) and plant.output is ModalOutput.DEFLECTION
    assert plant.metric.threshold == 0.02 and plant.metric.unit == "mm" and plant.distance == 50.0


@pytest.mark.parametrize("name", ["printer_axis.toml", "state_space_axis.toml"])
def test_the_example_plant_files_load(name):
    path = resources.files("flexshape").joinpath(f"data/{name}")
    plant = load_plant(str(path))
    assert plant.distance == 100.0 and len(plant.modes()) >= 1
    assert plant.metric.unit.startswith("mm")


def test_a_state_space_file_loads(tmp_path):
    path = tmp_path / "ss.toml"
    path.write_text(
        'kind = "state-space"\nA = [[0.0, 1.0], [-400.0, -4.0]]\nB = [[0.0], [400.0]]\nC = [[1.0, 0.0]]\ndistance = 2.0\n',
        encoding="utf-8",
    )
    plant = load_plant(path)
    assert plant.modes().damping_ratios.tolist() == pytest.approx([0.1])
    assert plant.distance == 2.0 and plant.D.tolist() == [[0.0]]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('kind = "modal"\nfoo = 1\n[[modes]]\nfrequency_hz = 40.0\nzeta = 0.05\n', r"unknown key 'foo'"),
        ('kind = "modal"\n[[modes]]\nfrequency_hz = 40.0\nzeta = 0.05\ndamping = 1\n', r"unknown key 'modes\[0\]\.damping'"),
        ('kind = "modal"\n', r"needs a \[\[modes\]\] table"),
        ('kind = "modal"\n[[modes]]\nzeta = 0.05\n', r"modes\[0\] needs exactly one of frequency_hz or frequency_rad_s"),
        ('kind = "modal"\n[[modes]]\nfrequency_hz = 40.0\n', r"modes\[0\] needs zeta"),
        ('kind = "modal"\n[[modes]]\nfrequency_hz = -40.0\nzeta = 0.05\n', r"modes\[0\]\.frequency_hz must be > 0"),
        ('kind = "modal"\n[[modes]]\nfrequency_hz = 40.0\nzeta = 1.5\n', r"modes\[0\]: resonance zeta must lie in \[0, 1\)"),
        ('kind = "modal"\n[[modes]]\nfrequency_hz = "40"\nzeta = 0.05\n', r"modes\[0\]\.frequency_hz must be a number"),
        ('kind = "modal"\nfrequency_unit = "kHz"\n[[modes]]\nfrequency_hz = 40.0\nzeta = 0.05\n', r"frequency_unit must be"),
        ('kind = "modal"\n[servo]\ntype = "pid"\n[[modes]]\nfrequency_hz = 40.0\nzeta = 0.05\n', r"servo\.type must be"),
        ('kind = "modal"\n[servo]\ntype = "pd"\n[[modes]]\nfrequency_hz = 40.0\nzeta = 0.05\n', r"exactly one of servo\.bandwidth_hz"),
        ('kind = "modal"\noutput = "jerk"\n[[modes]]\nfrequency_hz = 40.0\nzeta = 0.05\n', r"unknown output 'jerk'"),
        ('kind = "modal"\nthreshold = -1.0\n[[modes]]\nfrequency_hz = 40.0\nzeta = 0.05\n', r"threshold must be > 0"),
        ('kind = "state-space"\nA = [[0.0]]\nB = [[1.0]]\n', r"needs C"),
        ('kind = "state-space"\nA = [[0.0, 1.0]]\nB = [[1.0]]\nC = [[1.0]]\n', r"A must be square"),
        ('kind = "state-space"\nA = [[-1.0]]\nB = [[1.0]]\nC = [[1.0]]\nE = 1\n', r"unknown key 'E'"),
    ],
)
def test_a_bad_modal_or_state_space_file_names_the_file_and_the_key(tmp_path, text, message):
    path = tmp_path / "plant.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(InputError, match=r"plant\.toml: .*" + message) as info:
        load_plant(path)
    assert "\n" not in str(info.value)
