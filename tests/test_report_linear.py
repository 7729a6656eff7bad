"""The report on a linear plant: its own benchmark and defaults, never the thesis's measurements as its own."""

import tempfile
from pathlib import Path

import numpy as np

from flexshape import thesis
from flexshape.plants.modal import ModalPlant
from flexshape.report.render import render_report
from flexshape.report.study import run_study
from flexshape.report.tables import bang_bang_table
from flexshape.study.sweep.runner import build_spec, run_sweep

PRINTER = ModalPlant.from_hz([40.0], 0.05, distance=100.0, length_unit="mm")


def test_a_linear_plants_report_shows_its_own_benchmark_and_no_thesis_figures():
    defaults = PRINTER.study_defaults()
    a = defaults.a_max_values[1]
    store = Path(tempfile.mkdtemp(prefix="flexshape-linear-")) / "sweep.sqlite"
    run_sweep(build_spec(("ramped-sinusoid",), (a,), tuple(np.round(np.arange(0.3, 0.65, 0.05), 3)), plant=PRINTER), store, workers=1)
    study = run_study(store, plant=PRINTER, compare_a_max=None)
    bb = study.bang_bang
    assert bb.thesis is None and bb.a_max == defaults.benchmark_a_max and bb.metrics.settled
    assert len(bang_bang_table(study).rows) == 1  # the simulation only, no "thesis experiment" row
    assert all(not b.thesis_rows for b in study.bases) and study.actuation_match is None
    assert study.versine_v_max == defaults.v_max
    html = render_report(study, store.parent / "report").html.read_text()
    assert "thesis experiment" not in html and "Discussion: simulation against the thesis" not in html
    assert f"{thesis.BANG_BANG.total_move_time:g}" not in html
