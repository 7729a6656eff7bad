"""The study report: trend checks of Secs. 4.3-4.4 and a complete report on a small sweep."""

import json

import numpy as np
import pytest

from flexshape.cli import main
from flexshape.report.checks import trend_checks
from flexshape.report.page import build_report
from flexshape.study.sweep.optima import Optimum


def _opt(basis, a, total, edge=False, rho=0.3):
    return Optimum(basis, a, rho, total - 0.01, 0.01, total, edge, 50)


def test_trend_checks_hold_for_the_thesis_pattern():
    """Table 4.1: interior optima, total falling with a_max, all far below bang-bang (5.2985 s)."""
    optima = [_opt("ramped-sinusoid", a, t) for a, t in [(30, 2.107), (35, 2.0805), (40, 2.016)]]
    checks = trend_checks(optima, 5.2985)
    assert [c.holds for c in checks] == [True, True, True]


def test_trend_checks_report_each_departure_with_numbers():
    optima = [_opt("versine", 30, 1.94), _opt("versine", 35, 1.95, edge=True), _opt("versine", 40, 3.0)]
    interior, falls, below = trend_checks(optima, 5.0)
    assert not interior.holds and "a_max = 35" in interior.detail
    assert not falls.holds and "30 to 35" in falls.detail
    assert not below.holds and "3.0000 s" in below.detail


@pytest.fixture(scope="module")
def small_report(tmp_path_factory):
    """A 2 x 12 ramped-sinusoid sweep on the default robot, then the report from it (comparison at one a_max)."""
    from flexshape.report.render import render_report
    from flexshape.report.study import run_study
    from flexshape.study.sweep.runner import build_spec, run_sweep

    tmp = tmp_path_factory.mktemp("report")
    store = tmp / "sweep.sqlite"
    spec = build_spec(("ramped-sinusoid",), (40.0, 60.0), tuple(np.round(np.arange(0.05, 0.65, 0.05), 3)))
    run_sweep(spec, store, workers=1)
    return render_report(run_study(store, compare_a_max=(40.0,)), tmp / "out"), tmp


def test_report_is_one_self_contained_html_file_with_tables(small_report):
    res, _ = small_report
    page = res.html.read_text()
    assert page.startswith("<!doctype html>")
    assert page.count("data:image/png;base64,") >= 10  # figures are embedded, not linked
    assert 'src="http' not in page and "src='http" not in page
    for heading in ("Method", "The plant and its modes", "The bang-bang benchmark", "Ramped sinusoid", "Discussion"):
        assert heading in page
    rows = res.tables["optimal_ramped-sinusoid"].read_text().splitlines()
    assert rows[0].startswith("a_max,ρ,actuation") and len(rows) == 3
    assert res.points_done == res.points_total == 24


def test_report_reuses_the_store_and_cli_prints_json(small_report, capsys):
    _res, tmp = small_report
    with pytest.raises(SystemExit) as exc:
        main(["report", "--store", str(tmp / "sweep.sqlite"), "--out", str(tmp / "again"), "--json"])
        raise SystemExit(0)
    assert exc.value.code == 0
    data = json.loads(capsys.readouterr().out)
    assert data["swept"] is False and data["points_done"] == 24
    assert {o["a_max"] for o in data["optimal"]} == {40.0, 60.0}
    assert all({"name", "holds", "detail"} <= set(c) for c in data["checks"])


def test_report_refuses_a_store_made_for_another_robot(small_report, tmp_path):
    """A store from another plant is a clear error, and the store is left as it was."""
    from importlib import resources

    from flexshape.validate import InputError

    _, tmp = small_report
    text = resources.files("flexshape").joinpath("data", "robot_default.toml").read_text()
    other = tmp_path / "stiffer.toml"
    other.write_text(text.replace("k5 = 2.848", "k5 = 3.2", 1))
    store = tmp / "sweep.sqlite"
    before = store.stat().st_size
    with pytest.raises(InputError, match="another plant"):
        build_report(store, tmp_path / "out", robot_path=other)
    assert store.stat().st_size == before
