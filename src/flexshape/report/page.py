"""The study report in one call: :func:`build_report` = :func:`run_study` then :func:`render_report`."""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

from flexshape.plants.base import Plant
from flexshape.plants.loading import load_plant
from flexshape.report.render import ReportResult, render_report
from flexshape.report.study import run_study
from flexshape.study.sweep.runner import worker_count

__all__ = ["DEFAULT_OUT", "build_report"]

DEFAULT_OUT = Path("out") / "report"


def build_report(
    store: str | Path = Path("out") / "sweep.sqlite",
    out_dir: str | Path = DEFAULT_OUT,
    *,
    robot_path: str | Path | None = None,
    workers: int | None = None,
    progress: bool = False,
    fidelity_dir: str | Path | None = None,
) -> ReportResult:
    """Run or reuse the default study and write ``out_dir/report.html`` plus CSV tables.

    Parameters
    ----------
    store : path
        SQLite sweep store.  An existing store is reused as it is (any grid);
        a missing one is filled with the default thesis study first.
    out_dir : path
        Where ``report.html`` and the CSV tables go.
    robot_path : path, optional
        Plant TOML (default: the built-in arm).
    workers : int, optional
        Sweep worker processes, and the processes that draw the figures (default: all cores).
    progress : bool
        Show the progress bars.
    fidelity_dir : path, optional
        Stored fidelity runs (default: the package's, on the built-in arm) for the section on the
        identified and calibrated plants against the thesis.

    Returns
    -------
    ReportResult
    """
    t0 = time.perf_counter()
    drawers = worker_count(workers)  # refused before any work, as the sweep refuses it
    study = run_study(store, plant=_load_plant(robot_path), workers=workers, progress=progress, fidelity_dir=fidelity_dir)
    res = render_report(study, out_dir, workers=drawers)
    return replace(res, elapsed_s=time.perf_counter() - t0)


def _load_plant(robot_path: str | Path | None) -> Plant:
    return load_plant(robot_path)
