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
