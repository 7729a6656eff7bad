"""``--plant`` on every command with modal and state-space plant files, ``--modes-hz``, and their refusals."""

from __future__ import annotations

import json
import math
from importlib import resources

import pytest

from conftest import run_cli

PRINTER = str(resources.files("flexshape").joinpath("data/printer_axis.toml"))
STATE_SPACE = str(resources.files("flexshape").joinpath("data/state_space_axis.toml"))


@pytest.mark.parametrize("flag", ["--plant", "--robot"])
def test_profile_takes_the_plant_modes_and_move(capsys, flag):
    code, out, _ = run_cli(capsys, "profile", flag, PRINTER, "--basis", "zv", "--a-max", "5000", "--json")
    data = json.loads(out)
    assert code == 0 and data["distance"] == pytest.approx(100.0, rel=1e-12)
    assert data["modes_rad_s"] == pytest.approx([2 * math.pi * 42.0, 2 * math.pi * 68.0], rel=1e-12)


def test_modes_hz_is_modes_in_rad_s(capsys):
    args = ("profile", "--plant", PRINTER, "--basis", "ramped-sinusoid", "--a-max", "5000", "--json")
    _, by_hz, _ = run_cli(capsys, *args, "--modes-hz", "40,60")
    _, by_rad, _ = run_cli(capsys, *args, "--modes", f"{2 * math.pi * 40.0!r},{2 * math.pi * 60.0!r}")
    a, b = json.loads(by_hz), json.loads(by_rad)
    assert a["modes_rad_s"] == pytest.approx(b["modes_rad_s"], rel=1e-15)
    assert a["actuation_time"] == pytest.approx(b["actuation_time"], rel=1e-12)


@pytest.mark.parametrize("path", [PRINTER, STATE_SPACE])
def test_simulate_on_a_plant_file(capsys, tmp_path, path):
    trace = tmp_path / "trace.csv"
    code, out, _ = run_cli(capsys, "simulate", "--plant", path, "--basis", "zv", "--a-max", "5000", "--json", "-o", str(trace))
    data = json.loads(out)
    assert code == 0 and data["settled"] and data["distance"] == pytest.approx(100.0, rel=1e-12)
    assert data["settling_time"] == pytest.approx(0.0, abs=0.02)
    assert trace.read_text(encoding="utf-8").startswith("t,")
    code, text, _ = run_cli(capsys, "simulate", "--plant", path, "--basis", "bang-bang", "--a-max", "5000")
    assert code == 0 and "mm" in text


def test_modes_of_a_modal_plant(capsys):
    code, out, _ = run_cli(capsys, "modes", "--plant", PRINTER, "--json")
    assert code == 0 and json.loads(out)["modes_hz"] == pytest.approx([42.0, 68.0])
    code, out, _ = run_cli(capsys, "modes", "--plant", PRINTER)
    assert code == 0 and "42.0000" in out and "theta2" not in out


def test_compare_on_a_modal_plant(capsys, tmp_path):
    code, out, _ = run_cli(
        capsys, "compare", "--plant", PRINTER, "--a-max", "5000", "--families", "bang-bang,zv",
        "--store", str(tmp_path / "none.sqlite"), "--json",
    )  # fmt: skip
    rows = {r["family"]: r for r in json.loads(out)["results"]}
    assert code == 0 and rows["zv"]["total_move_time"] < rows["bang-bang"]["total_move_time"]


def test_sweep_on_a_modal_plant(capsys, tmp_path):
    code, out, _ = run_cli(
        capsys, "sweep", "--plant", PRINTER, "--basis", "ramped-sinusoid", "--a-max", "5000", "--rho", "0.4",
        "--workers", "1", "--store", str(tmp_path / "s.sqlite"), "--json",
    )  # fmt: skip
    data = json.loads(out)
    assert code == 0 and data["points_done"] == 1 and data["optimal"][0]["a_max"] == 5000.0


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("simulate", "--plant", PRINTER, "--robot", PRINTER, "--basis", "zv", "--a-max", "5000"), "either --plant or --robot"),
        (("profile", "--plant", PRINTER, "--a-max", "5000", "--modes", "3", "--modes-hz", "4"), "either --modes"),
        (("profile", "--a-max", "5", "--modes-hz", "4:3:1"), "--modes-hz range is reversed"),
        (("profile", "--a-max", "5", "--modes-hz", "x"), "--modes-hz must look like"),
        (("analyze", "log.csv", "--plant", PRINTER), "analyze reads the arm's own log"),
        (("modes", "--plant", PRINTER, "--theta2", "0.3"), "has no configuration"),
        (("report", "--plant", PRINTER, "--robot", PRINTER), "either --plant or --robot"),
        (("sweep", "--plant", PRINTER, "--robot", PRINTER), "either --plant or --robot"),
        (("compare", "--plant", PRINTER, "--robot", PRINTER), "either --plant or --robot"),
    ],
)
def test_bad_plant_options_exit_2_with_one_line(capsys, args, message):
    code, _out, err = run_cli(capsys, *args)
    assert code == 2
    assert err.count("\n") == 1 and message in err


def test_a_bad_plant_file_exits_2_naming_the_key(capsys, tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('kind = "modal"\n[[modes]]\nfrequency_hz = 40.0\nzeta = 2.0\n', encoding="utf-8")
    for command in (("profile", "--a-max", "5"), ("simulate", "--basis", "zv", "--a-max", "5"), ("modes",)):
        code, _out, err = run_cli(capsys, *command, "--plant", str(path))
        assert code == 2 and err.count("\n") == 1 and "bad.toml: modes[0]" in err


@pytest.mark.parametrize("path", [PRINTER, STATE_SPACE])
def test_simulate_plots_the_linear_plant_response(capsys, tmp_path, path):
    fig = tmp_path / "resp.png"
    code, _out, _ = run_cli(capsys, "simulate", "--plant", path, "--basis", "bang-bang", "--a-max", "5000", "--plot", str(fig))
    assert code == 0 and fig.stat().st_size > 1000 and (tmp_path / "resp-settling.png").stat().st_size > 1000
