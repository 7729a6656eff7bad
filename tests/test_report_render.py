"""The renderer computes nothing: every number on the page comes from the Study, escaped by the templates."""

import json
from dataclasses import replace

import pytest

from flexshape import _processes
from flexshape.report.render import fmt, render_report
from flexshape.thesis import BANG_BANG, BenchmarkMove
from report_fixtures import A_MAX, small_study


@pytest.fixture(scope="module")
def study():
    return small_study()


def test_study_has_a_short_repr_and_json_ready_dict(study):
    assert len(repr(study)) < 200 and "two-link" in repr(study)
    data = json.loads(json.dumps(study.to_dict()))
    assert {"points_done", "points_total", "swept", "elapsed_s", "optimal", "checks"} <= set(data)
    assert {o["a_max"] for o in data["optimal"]} == {A_MAX}
    assert data["bang_bang"]["a_max"] == 6.0 and data["verdicts"][0]["a_max"] == A_MAX


def test_the_study_holds_what_the_prose_uses(study):
    assert study.bang_bang.thesis == BANG_BANG
    lo, hi = study.plant.damping_range
    assert 0.0 < lo <= hi < 0.2
    assert study.plant.threshold == 0.3 and study.comparison.a_max_values == (A_MAX,)
    assert study.actuation_match is not None and study.actuation_match < 0.025  # Tables 4.1, 4.2 within 2.5 %
    assert [b.basis for b in study.bases] == ["ramped-sinusoid"] and len(study.bases[0].moves) == 1


def test_render_runs_no_simulation(study, tmp_path, monkeypatch):
    from flexshape.families import table
    from flexshape.plants import evaluate
    from flexshape.report import study as study_module
    from flexshape.study import compare

    def refuse(*args, **kwargs):
        raise AssertionError("the renderer must not compute")

    targets = (
        (evaluate, "simulate_move"),
        (evaluate, "evaluate_profiles"),
        (compare, "compare_families"),
        (table, "get_profile"),
        (study_module, "simulate_move"),
        (study_module, "compare_families"),
        (study_module, "get_profile"),
    )
    for mod, name in targets:
        monkeypatch.setattr(mod, name, refuse)
    res = render_report(study, tmp_path)
    assert res.html.exists() and set(res.tables) == {"optimal_ramped-sinusoid", "compare", "bang_bang", "sweep_points"}
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["report.html", *(p.name for p in res.tables.values())]
    )  # no temp files left


def test_every_number_in_the_prose_comes_from_the_study(study, tmp_path):
    plant = replace(study.plant, threshold=0.25, title="a <b>test</b> plant")
    bb = replace(study.bang_bang, thesis=BenchmarkMove(2.0, 9.8765, 11.8765))
    # the fidelity section quotes its own stored calibration target (tested below), so it is left out here
    page = render_report(replace(study, plant=plant, bang_bang=bb, fidelity=None), tmp_path).html.read_text(encoding="utf-8")
    assert "0.25 m/s²" in page and "0.3 m/s²" not in page
    assert fmt(BANG_BANG.settling_time) not in page and "9.8765" in page
    assert "a &lt;b&gt;test&lt;/b&gt; plant" in page and "<b>test</b>" not in page  # autoescaped
    assert "command shaping on a &lt;b&gt;test&lt;/b&gt; plant</h1>" in page


def test_the_fidelity_section_shows_both_plants_against_the_thesis(study, tmp_path):
    from flexshape.report.fidelity import load_fidelity

    section = load_fidelity()  # the runs shipped with the package
    page = render_report(replace(study, fidelity=section), tmp_path).html.read_text()
    assert "Closer to the arm" in page and "calibrated ρ" in page and "identified ρ" in page
    assert f"{section.calibration['target_settling']:.4f}" in page


def test_figures_drawn_in_worker_processes_are_the_ones_drawn_here(study, tmp_path, monkeypatch):
    """Two drawing processes give the same page, figure for figure; a pool is really used."""
    import concurrent.futures as cf
    import re

    from flexshape.report import figures

    pools = []

    class Counted(cf.ProcessPoolExecutor):
        def __init__(self, *args, **kwargs):
            pools.append(args)
            super().__init__(*args, **kwargs)

    monkeypatch.setattr(_processes.cf, "ProcessPoolExecutor", Counted)
    monkeypatch.setattr(figures, "POOL_MIN_FIGURES", 2)  # the small study has fewer figures than the default asks
    stamp = re.compile(r"\d{4}-\d\d-\d\d \d\d:\d\d UTC")
    here = stamp.sub("", render_report(study, tmp_path / "here").html.read_text(encoding="utf-8"))
    assert not pools
    pooled = stamp.sub("", render_report(study, tmp_path / "pool", workers=2).html.read_text(encoding="utf-8"))
    assert len(pools) == 1 and pooled == here and here.count("data:image/png;base64,") >= 4


def test_a_drawing_that_cannot_be_pickled_is_drawn_here(monkeypatch):
    from flexshape.families.elementary import bang_bang
    from flexshape.report import figures

    monkeypatch.setattr(figures, "POOL_MIN_FIGURES", 1)
    monkeypatch.setattr(_processes.cf, "ProcessPoolExecutor", None)  # starting a pool would fail
    move = bang_bang(6.0, 6.0)
    drawings = [figures.Drawing(lambda: move.plot(), "a lambda"), figures.Drawing(lambda: move.plot(band=0.2), "another")]
    assert [f.caption for f in figures.draw_all(drawings, workers=2)] == ["a lambda", "another"]


def test_a_drawing_process_that_dies_is_one_input_error(monkeypatch):
    import concurrent.futures as cf
    from concurrent.futures.process import BrokenProcessPool

    from matplotlib.figure import Figure as MplFigure

    from flexshape.report import figures
    from flexshape.validate import InputError

    class Killed:  # a pool whose worker the kernel killed
        def __init__(self, *args, **kwargs):
            pass

        def submit(self, fn, *args):
            future = cf.Future()
            future.set_exception(BrokenProcessPool("a child process terminated abruptly"))
            return future

        def shutdown(self, **kwargs):
            pass

    monkeypatch.setattr(figures, "POOL_MIN_FIGURES", 1)
    monkeypatch.setattr(_processes.cf, "ProcessPoolExecutor", Killed)
    with pytest.raises(InputError, match=r"a process drawing the report's figures died .*--workers 1"):
        figures.draw_all([figures.Drawing(MplFigure, "an empty figure")], workers=2)
