"""The command line: JSON keys, files, and one-line errors with exit status 2."""

import json
import re
import subprocess
import sys

import numpy as np
import pytest

from conftest import run_cli

PROFILE_KEYS = {
    "basis",
    "actuation_time",
    "profile_time",
    "gamma",
    "peak_acceleration",
    "peak_velocity",
    "final_position",
    "final_velocity",
    "coefficients",
    "modes_rad_s",
    "frequency_points_rad_s",
}


def test_profile_json_has_the_documented_keys(capsys):
    code, out, _ = run_cli(
        capsys, "profile", "--basis", "ramped-sinusoid", "--a-max", "45", "--rho", "0.435", "--modes", "3.629,16.726", "--json"
    )
    assert code == 0
    data = json.loads(out)
    assert PROFILE_KEYS <= set(data)
    assert data["final_position"] == pytest.approx(6.0, rel=1e-9)
    assert data["peak_acceleration"] == pytest.approx(45.0, rel=1e-12)
    assert len(data["coefficients"]) == 20 and len(data["frequency_points_rad_s"]) == 22


def test_profile_writes_csv_json_and_png(capsys, tmp_path):
    csv_path, png, js = tmp_path / "p.csv", tmp_path / "p.png", tmp_path / "p.json"
    code, _, _ = run_cli(
        capsys,
        "profile",
        "--basis",
        "versine",
        "--a-max",
        "45",
        "--v-max",
        "6",
        "--modes",
        "3.6,16.7",
        "-o",
        str(csv_path),
        "--plot",
        str(png),
    )
    assert code == 0
    header = csv_path.read_text().splitlines()[0]
    assert header == "t,position,velocity,acceleration,jerk"
    data = np.loadtxt(csv_path, delimiter=",", skiprows=1)
    np.testing.assert_allclose(np.diff(data[:, 0]), 5e-4, rtol=1e-6)
    assert data[-1, 1] == pytest.approx(6.0, rel=1e-9)
    assert png.stat().st_size > 10_000
    code, _, _ = run_cli(capsys, "profile", "--basis", "bang-bang", "--a-max", "6", "--rate", "1000", "-o", str(js))
    assert code == 0 and len(json.loads(js.read_text())["t"]) == 2001


def test_negative_distance_gives_the_mirrored_move(capsys):
    code, out, _ = run_cli(capsys, "profile", "--a-max", "45", "--distance", "-6", "--modes", "3.6,16.7", "--json")
    assert code == 0 and json.loads(out)["final_position"] == pytest.approx(-6.0, rel=1e-9)


@pytest.mark.parametrize(
    "args,needle",
    [
        (["--a-max", "0"], "a_max must be > 0, got 0"),
        (["--a-max", "-3"], "a_max must be > 0, got -3"),
        (["--a-max", "45", "--v-max", "-1", "--basis", "versine"], "v_max must be > 0, got -1"),
        (["--a-max", "45", "--harmonics", "0"], "harmonics must be a positive integer, got 0"),
        (["--a-max", "45", "--rho", "-0.5"], "rho must be >= 0, got -0.5"),
        (["--a-max", "nan"], "a_max must be finite, got nan"),
        (["--a-max", "45", "--distance", "inf"], "distance must be finite, got inf"),
        (["--a-max", "45", "--rho", "nan"], "rho must be finite"),
        (["--a-max", "45", "--distance", "0"], "distance must be nonzero, got 0"),
        (["--a-max", "45", "--modes", "3.6,0"], "modes must be > 0, got 0"),
        (["--a-max", "45", "--modes", "3.6,nan"], "modes must be finite"),
        (["--a-max", "45", "--band", "1.2"], "band must lie in (0, 1), got 1.2"),
        (["--a-max", "45", "--band", "0"], "band must lie in (0, 1), got 0"),
        (["--a-max", "45", "--basis", "nope"], "'--basis'"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, args, needle):
    base = ["profile", "--modes", "3.6,16.7"] if "--modes" not in args else ["profile"]
    code, _out, err = run_cli(capsys, *base, *args)
    assert code == 2
    assert needle in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_console_script_has_no_traceback_on_bad_input():
    proc = subprocess.run(
        [sys.executable, "-m", "flexshape.cli", "profile", "--a-max", "-1", "--modes", "3"], capture_output=True, text=True
    )
    assert proc.returncode == 2
    assert proc.stderr.strip() == "flexshape: error: a_max must be > 0, got -1"


COMMANDS = ("profile", "modes", "simulate", "analyze", "sweep", "report", "compare")


@pytest.mark.parametrize("command", ("", *COMMANDS))
def test_help_is_plain_text_and_shows_json_as_a_flag(capsys, command):
    code, out, _ = run_cli(capsys, *([command] if command else []), "--help")
    assert code == 0 and "Usage: flexshape" in out
    assert out.isascii(), "help must carry no rich markup, box drawing or emoji"
    assert "<bool>" not in out and "BOOLEAN" not in out
    if command:
        assert re.search(r"^\s+--json\s+Print one JSON object\.$", out, re.MULTILINE)


@pytest.fixture
def profile_calls(monkeypatch):
    """Record the keywords ``get_profile`` gets from the CLI, and stop there."""
    import flexshape.cli.profile as cli_profile

    calls = []

    def fake(name, distance, a_max, **kwargs):
        calls.append(kwargs)
        raise cli_profile.InputError("stopped before building")

    monkeypatch.setattr(cli_profile, "get_profile", fake)
    return calls


@pytest.mark.parametrize("command", ["profile", "simulate"])
@pytest.mark.parametrize(
    "option, text, expected",
    [
        ("--modes", "3.6,16.7", [3.6, 16.7]),
        ("--modes", "3.6:16.7:13.1", [3.6, 16.7]),
        ("--zeta", "0.03,0.06", [0.03, 0.06]),
        ("--zeta", "0.03:0.06:0.03", [0.03, 0.06]),
    ],
)
def test_profile_options_take_a_list_or_a_range(capsys, profile_calls, command, option, text, expected):
    args = [command, "--basis", "zv", "--a-max", "45", option, text]
    if option == "--zeta":
        args += ["--modes", "3.6,16.7"]
    code, _, err = run_cli(capsys, *args)
    assert code == 2 and "stopped before building" in err
    key = "modes_rad_s" if option == "--modes" else "zeta"
    assert profile_calls[0][key] == pytest.approx(expected)


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--modes", "3.6;16.7"], "--modes must look like A,B,C (a list) or A:B:STEP"),
        (["--modes", "16.7:3.6:1"], "--modes range is reversed"),
        (["--modes", "3.6:16.7:0"], "--modes step must be > 0"),
        (["--basis", "zv", "--modes", "3.6", "--zeta", "0.1,"], "--zeta must look like A,B,C"),
    ],
)
def test_bad_list_or_range_exits_2_with_one_line(capsys, args, needle):
    code, _, err = run_cli(capsys, "profile", "--a-max", "45", *args)
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and needle in err and "Traceback" not in err


@pytest.mark.parametrize(
    "args, band",
    [
        (["--basis", "ramped-sinusoid", "--band", "0.2"], 0.2),
        (["--basis", "ramped-sinusoid"], 0.10),
        (["--basis", "versine", "--v-max", "6", "--band", "0.15"], 0.15),
        (["--basis", "versine", "--v-max", "6"], 0.05),
        (["--basis", "bang-bang"], None),
    ],
)
def test_plot_band_follows_the_band_option(capsys, monkeypatch, tmp_path, args, band):
    import flexshape.plots

    seen = {}
    monkeypatch.setattr(flexshape.plots, "plot_profiles", lambda *a, **kw: seen.update(kw))
    code, _, _ = run_cli(capsys, "profile", "--a-max", "45", "--modes", "3.6,16.7", *args, "--plot", str(tmp_path / "p.png"))
    assert code == 0
    assert seen["band"] == (pytest.approx(band) if band is not None else None)


def test_bare_command_prints_the_help_and_succeeds(capsys):
    code, out, err = run_cli(capsys)
    assert code == 0 and "Commands:" in out and "compare" in out and err == ""


def test_profile_json_reports_vibrations_against_bang_bang(capsys):
    code, out, _ = run_cli(capsys, "profile", "--basis", "zvd", "--a-max", "30", "--json")
    assert code == 0
    data = json.loads(out)
    assert PROFILE_KEYS <= set(data) and {"vibrations", "bang_bang_time", "shaping_time"} <= set(data)
    assert len(data["vibrations"]) == 2
    for m in data["vibrations"]:
        assert m["vibrations_percent"] == pytest.approx(0.0, abs=1e-9)
        assert 0.0 < m["worst_vibrations_percent"] < 5.0 and m["band"] == 0.1
    assert data["bang_bang_time"] == pytest.approx(2 * np.sqrt(6.0 / 30.0), rel=1e-12)
    assert data["shaping_time"] == pytest.approx(data["actuation_time"] - data["bang_bang_time"], rel=1e-12)
