"""``conforms`` against ``isinstance`` on every runtime protocol of the plants, for plants and for things that are not."""

import types
from functools import partial

import pytest

from flexshape._protocols import conforms, protocol_members
from flexshape.plants import base
from flexshape.plants.arm import ArmPlant
from flexshape.plants.modal import ModalPlant

PROTOCOLS = [base.Plant, base.BatchPlant, base.ConfigurablePlant, base.StudyDefaultsPlant, base.DescribedPlant]


class _Partial:
    """A plant missing ``variations`` and with ``identity`` set to None."""

    name, distance, metric = "half", 1.0, None
    identity = None

    def modes(self, configuration=None):
        return None

    def simulate(self, profile, *, hold_s=None):
        return None


class _Duck(_Partial):
    """Every member of ``Plant`` and nothing more (no base class)."""

    def identity(self):
        return "x"

    def variations(self):
        return []


def _candidates():
    modal = ModalPlant.from_hz([42.0, 68.0], [0.05, 0.08], participation=[0.8, 0.2], distance=100.0, length_unit="mm")
    namespace = types.SimpleNamespace(**{name: (lambda: None) if method else 1.0 for name, method in protocol_members(base.BatchPlant)})
    return [ArmPlant(), modal, _Duck(), _Partial(), namespace, 3, "plant", None, object(), partial(print), ModalPlant]


@pytest.mark.parametrize("protocol", PROTOCOLS, ids=lambda p: p.__name__)
def test_conforms_is_isinstance(protocol):
    decided = [(type(obj).__name__, conforms(obj, protocol), isinstance(obj, protocol)) for obj in _candidates()]
    assert all(mine == typing_s for _, mine, typing_s in decided), decided
    assert any(mine for _, mine, _ in decided) and not all(mine for _, mine, _ in decided)  # both answers occur


def test_the_members_are_typings():
    assert [name for name, _ in protocol_members(base.Plant)] == [
        "distance",
        "identity",
        "metric",
        "modes",
        "name",
        "simulate",
        "variations",
    ]
    assert dict(protocol_members(base.BatchPlant))["evaluate_many"] is True
    assert dict(protocol_members(base.Plant))["name"] is False  # a property is data, not a method
