"""The arm calibrated on the bang-bang benchmark only (plants/arm/calibrate.py)."""

from __future__ import annotations

import shutil
from dataclasses import replace
from importlib import resources
from pathlib import Path

import pytest

from flexshape import thesis
from flexshape.plants.arm.calibrate import calibrate_dissipation, scaled_dissipation
from flexshape.plants.arm.model import default_robot
from flexshape.validate import InputError

COARSE = {"scan": 5, "xtol": 0.1}


def test_calibration_meets_the_benchmark_within_its_bounds():
    cal = calibrate_dissipation(**COARSE)
    assert 1.0 <= cal.scale <= 5.0
    assert cal.settling <= thesis.BANG_BANG.settling_time < cal.identified_settling
    assert cal.identified_settling == pytest.approx(7.79, abs=0.05)
    assert cal.parameters["c1"] == pytest.approx(cal.scale * default_robot().c1, rel=1e-12)
    assert cal.robot.c3 == default_robot().c3 and cal.robot.k5 == default_robot().k5
    assert set(cal.to_dict()) >= {"scale", "settling", "target_settling", "parameters"}
    assert repr(cal).startswith("Calibration(scale=")


def test_calibration_ignores_tables_4_1_and_4_2(tmp_path, monkeypatch):
    """Tables 4.1/4.2 changed in a copy of the package data: the calibrated parameters do not move."""
    before = calibrate_dissipation(**COARSE)
    data = tmp_path / "flexshape"
    shutil.copytree(Path(str(resources.files("flexshape").joinpath("data"))), data / "data")
    for name in thesis.THESIS_TABLES.values():
        path = data / "data" / name
        lines = path.read_text().splitlines()
        scaled = [lines[0]] + [",".join(f"{1.7 * float(x):g}" for x in ln.split(",")) for ln in lines[1:]]
        path.write_text("\n".join(scaled) + "\n")
    monkeypatch.setattr(thesis.resources, "files", lambda _pkg: data)
    assert thesis.thesis_optima("versine")[0].rho == pytest.approx(1.7 * 1.1)  # the copy is what is read
    after = calibrate_dissipation(**COARSE)
    assert after.parameters == before.parameters and after.scale == before.scale


def test_calibration_follows_the_benchmark():
    slower = replace(thesis.BANG_BANG, settling_time=5.0)
    assert calibrate_dissipation(benchmark=slower, **COARSE).scale < calibrate_dissipation(**COARSE).scale
    with pytest.raises(InputError, match="no dissipation scale"):
        calibrate_dissipation(benchmark=replace(thesis.BANG_BANG, settling_time=0.01), **COARSE)
    with pytest.raises(InputError, match="scale must be > 0"):
        scaled_dissipation(default_robot(), 0.0)
