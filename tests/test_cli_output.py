"""What the command line writes: JSON-ready values and atomic files."""

import json
from pathlib import Path

import numpy as np
import pytest

from flexshape.cli.output import emit_json, jsonable, result_dict, write_csv, write_json
from flexshape.plants.base import MoveMetrics


def test_jsonable_turns_numpy_paths_and_non_finite_numbers_into_json():
    data = jsonable({"a": np.arange(2), "b": np.float64("nan"), "c": np.bool_(True), "d": Path("x/y"), 1: (np.int32(3),)})
    assert data == {"a": [0, 1], "b": None, "c": True, "d": "x/y", "1": [3]}


def test_emit_json_prints_exactly_one_object(capsys):
    emit_json({"x": float("inf"), "y": [1.5]})
    assert json.loads(capsys.readouterr().out) == {"x": None, "y": [1.5]}


def test_result_dict_prefers_to_dict():
    m = MoveMetrics(1.0, 2.0, 3.0, 0.1, 0.0, False, True)
    assert result_dict(m)["total_move_time"] == 3.0 and set(result_dict(m)) == set(m.to_dict())


def test_write_csv_has_the_header_and_leaves_no_temporary_file(tmp_path):
    path = tmp_path / "sub" / "x.csv"
    write_csv(path, ["t", "y"], np.column_stack([[0.0, 1.0], [2.0, 3.0]]))
    assert path.read_text().splitlines() == ["t,y", "0,2", "1,3"]
    assert [p.name for p in path.parent.iterdir()] == ["x.csv"]


def test_a_failed_write_keeps_the_old_file(tmp_path):
    path = tmp_path / "x.json"
    write_json(path, {"old": 1})
    with pytest.raises(TypeError):
        write_json(path, {"new": object()})
    assert json.loads(path.read_text()) == {"old": 1}
    assert [p.name for p in tmp_path.iterdir()] == ["x.json"]
