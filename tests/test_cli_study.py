"""The study commands take several values as a list A,B,C or a range A:B:STEP."""

import pytest

import flexshape.study.compare as study_compare
import flexshape.study.sweep.runner as sweep_runner
from conftest import run_cli
from flexshape.validate import InputError


@pytest.fixture
def calls(monkeypatch):
    """Record the arguments of the sweep spec and of the comparison, and stop there."""
    seen = []

    def stop(*args, **kwargs):
        seen.append(args)
        raise InputError("stopped before running")

    monkeypatch.setattr(sweep_runner, "build_spec", stop)  # the commands import them when they run
    monkeypatch.setattr(study_compare, "compare_families", stop)
    return seen


@pytest.mark.parametrize(
    "args, position, expected",
    [
        (["sweep", "--a-max", "30,45,60"], 1, (30.0, 45.0, 60.0)),
        (["sweep", "--a-max", "30:60:15"], 1, (30.0, 45.0, 60.0)),
        (["sweep", "--a-max", "30:40:5", "--rho", "0.1,0.2"], 2, (0.1, 0.2)),
        (["sweep", "--a-max", "30:40:5", "--rho", "0.1:0.3:0.1"], 2, (0.1, 0.2, 0.3)),
        (["compare", "--a-max", "30:75:15", "--families", "bang-bang,zv"], 1, (30.0, 45.0, 60.0, 75.0)),
        (["compare", "--a-max", "30,45", "--families", "bang-bang,zv"], 1, (30.0, 45.0)),
        (["compare", "--a-max", "45", "--families", "bang-bang, zv"], 2, ("bang-bang", "zv")),
    ],
)
def test_several_values_are_a_list_or_a_range(capsys, calls, tmp_path, args, position, expected):
    code, _, err = run_cli(capsys, *args, "--store", str(tmp_path / "none.sqlite"))
    assert code == 2 and "stopped before running" in err
    got = tuple(calls[0][position])
    assert got == (pytest.approx(expected) if isinstance(expected[0], float) else expected)


@pytest.mark.parametrize(
    "args, needle",
    [
        (["compare", "--a-max", "75:30:15"], "--a-max range is reversed"),
        (["compare", "--a-max", "30;45"], "--a-max must look like A,B,C (a list) or A:B:STEP"),
        (["compare", "--a-max", "45", "--families", "zv,"], "--families must look like NAME,NAME"),
        (["sweep", "--rho", "0.1:0.5:0"], "--rho step must be > 0"),
    ],
)
def test_bad_list_or_range_exits_2_with_one_line(capsys, calls, tmp_path, args, needle):
    code, _, err = run_cli(capsys, *args, "--store", str(tmp_path / "none.sqlite"))
    assert code == 2 and len(err.strip().splitlines()) == 1 and needle in err
    assert calls == []


def test_scheduler_without_dask_exits_2_with_one_line(capsys, monkeypatch, tmp_path):
    import sys

    monkeypatch.setitem(sys.modules, "distributed", None)  # as if the dask extra were not installed
    code, out, err = run_cli(capsys, "sweep", "--a-max", "45", "--store", str(tmp_path / "s.sqlite"), "--scheduler", "tcp://127.0.0.1:9")
    assert code == 2 and out == ""
    assert err == "flexshape: error: --scheduler needs Dask, which is not installed: pip install 'flexshape[dask]'\n"


@pytest.mark.parametrize("command", ["sweep", "report"])
def test_workers_above_the_bound_exit_2_before_any_work(capsys, tmp_path, command):
    """Both commands refuse more than MAX_WORKERS_PER_CORE processes a core, in one line, and write nothing."""
    bound = sweep_runner.MAX_WORKERS_PER_CORE * sweep_runner.default_workers()
    out = ["--out", str(tmp_path / "r")] if command == "report" else []
    code, printed, err = run_cli(capsys, command, "--store", str(tmp_path / "s.sqlite"), "--workers", str(bound + 1), *out)
    assert code == 2 and printed == "" and err.strip().count("\n") == 0
    assert f"--workers {bound + 1} is above the bound {bound}" in err
    assert list(tmp_path.iterdir()) == []
