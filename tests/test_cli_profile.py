"""``flexshape profile`` on its one-shot numpy engine prints what the compiled engine prints.

The command solves and samples on :data:`flexshape.cli.profile.ONE_SHOT_ENGINE`
(``"numpy"``); with the compiled engine swapped in, every JSON number
(vibrations included) agrees to 1e-12 of its scale (5e-11 for the versine,
whose fit amplifies its Gamma difference; see ``tests/test_profile_engines.py``),
and the written samples to their last printed digit (plus 5e-12 of the
column's scale: the shaped acceleration on the arm differs by 1.3e-12).
"""

import csv
import json

import numpy as np
import pytest

import flexshape.cli.profile as cli_profile
from conftest import run_cli

REL = {"versine": 5e-11}


def _profile(capsys, monkeypatch, engine, *args):
    monkeypatch.setattr(cli_profile, "ONE_SHOT_ENGINE", engine)
    code, out, err = run_cli(capsys, "profile", *args)
    assert code == 0, err
    return out


def _numbers(record):
    """Every number of a JSON record, flattened in key order (lists and nested records included)."""
    if isinstance(record, bool) or record is None or isinstance(record, str):
        return []
    if isinstance(record, (int, float)):
        return [float(record)]
    if isinstance(record, dict):
        return [x for key in record for x in _numbers(record[key])]
    return [x for item in record for x in _numbers(item)]


def test_the_command_runs_on_the_numpy_engine():
    assert cli_profile.ONE_SHOT_ENGINE == "numpy"


@pytest.mark.parametrize("basis", ["ramped-sinusoid", "versine", "bang-bang", "zvd", "s-curve"])
def test_json_is_the_same_on_both_engines(capsys, monkeypatch, basis):
    args = ("--basis", basis, "--a-max", "45", "--json")
    fast = json.loads(_profile(capsys, monkeypatch, "numpy", *args))
    ref = json.loads(_profile(capsys, monkeypatch, "compiled", *args))
    assert list(fast) == list(ref)  # the same keys in the same order
    assert fast["basis"] == ref["basis"] == basis and fast["samples"] == ref["samples"]
    a, b = np.array(_numbers(fast)), np.array(_numbers(ref))
    assert a.shape == b.shape
    rel = REL.get(basis, 1e-12)
    np.testing.assert_allclose(a, b, rtol=rel, atol=rel * max(abs(ref["distance"]), ref["peak_acceleration"]))
    if ref["gamma"] is not None:
        assert abs(fast["gamma"] - ref["gamma"]) <= 1e-12 * ref["gamma"]


def test_csv_and_plot_on_the_numpy_engine(capsys, monkeypatch, tmp_path):
    fast_csv, ref_csv, png = tmp_path / "fast.csv", tmp_path / "ref.csv", tmp_path / "p.png"
    text = _profile(capsys, monkeypatch, "numpy", "--a-max", "45", "-o", str(fast_csv), "--plot", str(png))
    assert f"wrote samples: {fast_csv}" in text and f"wrote plot: {png}" in text
    assert png.stat().st_size > 1000
    _profile(capsys, monkeypatch, "compiled", "--a-max", "45", "-o", str(ref_csv))
    with open(fast_csv, newline="") as f, open(ref_csv, newline="") as g:
        rows_f, rows_g = list(csv.reader(f)), list(csv.reader(g))
    assert rows_f[0] == rows_g[0] and len(rows_f) == len(rows_g) > 3000
    x, y = np.array(rows_f[1:], dtype=float), np.array(rows_g[1:], dtype=float)
    scale = np.max(np.abs(y), axis=0)
    # the file holds 10 significant digits, and the shaped acceleration differs by up to 1.3e-12 of its peak (measured)
    digit = 10.0 ** (np.floor(np.log10(np.maximum(np.abs(y), 1e-300))) - 9)
    assert np.all(np.abs(x - y) <= digit + 5e-12 * scale)


def test_a_terminal_sees_the_time_optimal_search_count_its_lps(capsys, monkeypatch):
    """On a terminal (faked here) the LPs are counted on stderr as they run; stdout is the same as without."""
    args = ("profile", "--basis", "time-optimal", "--a-max", "30")
    code, plain, quiet = run_cli(capsys, *args)
    assert code == 0 and "time-optimal search" not in quiet
    monkeypatch.setattr(cli_profile, "show_progress", lambda as_json: not as_json)
    code, out, err = run_cli(capsys, *args)
    assert code == 0 and out == plain
    assert "time-optimal search" in err and "LP" in err and "reaches" in err
