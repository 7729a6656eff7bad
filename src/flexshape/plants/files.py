"""The plant-file formats of the modal and the state-space plants (the ``kind`` rows of :mod:`.loading`).

Each reader takes the parsed TOML document (without ``kind``) and refuses an
unknown key or a bad value with one line naming the key.  The formats, with
their units, are documented in ``docs/plants.md``; the modal format is the
one :meth:`flexshape.identify.result.Identification.to_toml` writes.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import replace
from typing import Any

from flexshape import validate as v
from flexshape.plants.metrics import ResidualMetric
from flexshape.plants.modal import MAX_RESONANCES, ModalPlant, Resonance
from flexshape.plants.servo import IdealServo, PDServo
from flexshape.plants.statespace import StateSpacePlant

__all__ = ["modal_from_mapping", "state_space_from_mapping", "MODAL_KEYS", "STATE_SPACE_KEYS"]

_COMMON = ("name", "distance", "length_unit", "output", "threshold", "hold_s", "rate_hz")
#: Top-level keys of a modal plant file.
MODAL_KEYS = (*_COMMON, "frequency_unit", "zeta_unit", "participation_unit", "modes", "servo")
_MODE_KEYS = ("frequency_hz", "frequency_rad_s", "zeta", "participation", "frequency_uncertainty_hz", "zeta_uncertainty")
_SERVO_KEYS = ("type", "bandwidth_hz", "bandwidth_rad_s", "zeta")
#: Top-level keys of a state-space plant file.
STATE_SPACE_KEYS = (*_COMMON, "A", "B", "C", "D", "input", "time_unit")


def _refuse_unknown(where: str, data: Mapping[str, Any], allowed: Iterable[str]) -> None:
    allowed = tuple(allowed)
    for key in data:
        if key not in allowed:
            raise v.InputError(f"unknown key {where + str(key)!r}; expected one of {', '.join(allowed)}")


def _number(key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise v.InputError(f"{key} must be a number, got {value!r}")
    return v.finite(key, value)


def _text(key: str, value: Any) -> str:
    if not isinstance(value, str):
        raise v.InputError(f"{key} must be a string, got {value!r}")
    return value


def _common(data: Mapping[str, Any], default_name: str) -> dict[str, Any]:
    kw: dict[str, Any] = {"name": _text("name", data.get("name", default_name))}
    if "distance" in data:
        kw["distance"] = _number("distance", data["distance"])
    if "length_unit" in data:
        kw["length_unit"] = _text("length_unit", data["length_unit"])
    for key in ("hold_s", "rate_hz"):
        if key in data:
            kw[key] = _number(key, data[key])
    return kw


def _metric(data: Mapping[str, Any], plant: Any) -> Any:
    if "threshold" not in data:
        return plant
    threshold = v.positive("threshold", _number("threshold", data["threshold"]))
    return replace(plant, metric=ResidualMetric(threshold=threshold, quiet_s=plant.metric.quiet_s, unit=plant.metric.unit))


def _servo(data: Any) -> Any:
    if not isinstance(data, Mapping):
        raise v.InputError('[servo] must be a table with type = "ideal" or "pd"')
    _refuse_unknown("servo.", data, _SERVO_KEYS)
    kind = _text("servo.type", data.get("type", "ideal"))
    if kind == "ideal":
        extra = sorted(set(data) - {"type"})
        if extra:
            raise v.InputError(f"servo.{extra[0]} is not used by an ideal servo")
        return IdealServo()
    if kind != "pd":
        raise v.InputError(f'servo.type must be "ideal" or "pd", got {kind!r}')
    if ("bandwidth_hz" in data) == ("bandwidth_rad_s" in data):
        raise v.InputError("a pd servo needs exactly one of servo.bandwidth_hz or servo.bandwidth_rad_s")
    if "bandwidth_hz" in data:
        w = 2.0 * math.pi * v.positive("servo.bandwidth_hz", _number("servo.bandwidth_hz", data["bandwidth_hz"]))
    else:
        w = _number("servo.bandwidth_rad_s", data["bandwidth_rad_s"])
    return PDServo(w, _number("servo.zeta", data.get("zeta", 0.7)))


def modal_from_mapping(data: Mapping[str, Any]) -> Any:
    """A :class:`~flexshape.plants.modal.ModalPlant` from a parsed modal plant file.

    Examples
    --------
    >>> plant = modal_from_mapping({"modes": [{"frequency_hz": 40.0, "zeta": 0.05}], "distance": 100.0})
    >>> plant
    ModalPlant('modal', 1 mode, distance=100 m, threshold=633 m/s^2)
    """
    _refuse_unknown("", data, MODAL_KEYS)
    unit = _text("frequency_unit", data.get("frequency_unit", "Hz"))
    if unit not in ("Hz", "rad/s"):
        raise v.InputError(f'frequency_unit must be "Hz" or "rad/s", got {unit!r}')
    for key, want in (("zeta_unit", "1"), ("participation_unit", "1")):
        if key in data and data[key] != want:
            raise v.InputError(f"{key} must be {want!r}, got {data[key]!r}")
    modes = data.get("modes")
    if not isinstance(modes, list) or not modes:
        raise v.InputError("a modal plant file needs a [[modes]] table per mode (frequency_hz, zeta)")
    if len(modes) > MAX_RESONANCES:
        raise v.InputError(f"a modal plant file takes at most {MAX_RESONANCES} [[modes]], got {len(modes)}")
    resonances = []
    for i, mode in enumerate(modes):
        where = f"modes[{i}]."
        if not isinstance(mode, Mapping):
            raise v.InputError(f"modes[{i}] must be a table")
        _refuse_unknown(where, mode, _MODE_KEYS)
        if ("frequency_hz" in mode) == ("frequency_rad_s" in mode):
            raise v.InputError(f"{where[:-1]} needs exactly one of frequency_hz or frequency_rad_s")
        if "zeta" not in mode:
            raise v.InputError(f"{where[:-1]} needs zeta")
        zeta = _number(where + "zeta", mode["zeta"])
        part = _number(where + "participation", mode.get("participation", 1.0))
        for key in ("frequency_uncertainty_hz", "zeta_uncertainty"):
            if key in mode:
                _number(where + key, mode[key])
        if "frequency_hz" in mode:
            f = v.positive(where + "frequency_hz", _number(where + "frequency_hz", mode["frequency_hz"]))
            w = 2.0 * math.pi * f
        else:
            w = v.positive(where + "frequency_rad_s", _number(where + "frequency_rad_s", mode["frequency_rad_s"]))
        try:
            resonances.append(Resonance(w, zeta, part))
        except v.InputError as exc:
            raise v.InputError(f"{where[:-1]}: {exc}") from None
    kw = _common(data, "modal")
    if "servo" in data:
        kw["servo"] = _servo(data["servo"])
    if "output" in data:
        kw["output"] = _text("output", data["output"])
    return _metric(data, ModalPlant(tuple(resonances), **kw))


def state_space_from_mapping(data: Mapping[str, Any]) -> Any:
    """A :class:`~flexshape.plants.statespace.StateSpacePlant` from a parsed state-space plant file.

    Examples
    --------
    >>> doc = {"A": [[0.0, 1.0], [-400.0, -2.0]], "B": [[0.0], [400.0]], "C": [[1.0, 0.0]], "D": [[0.0]]}
    >>> state_space_from_mapping(doc).modes()
    Modes(frequencies_rad_s=[19.975], damping_ratios=[0.05])
    """
    _refuse_unknown("", data, STATE_SPACE_KEYS)
    if "time_unit" in data and data["time_unit"] != "s":
        raise v.InputError(f'time_unit must be "s", got {data["time_unit"]!r}')
    for key in ("A", "B", "C"):
        if key not in data:
            raise v.InputError(f"a state-space plant file needs {key} (an array of rows)")
    kw = _common(data, "state-space")
    for key in ("input", "output"):
        if key in data:
            kw[key] = _text(key, data[key])
    plant = StateSpacePlant(data["A"], data["B"], data["C"], data.get("D", [[0.0]]), **kw)
    return _metric(data, plant)
