"""One small study shared by the report's test files (computed once per test process)."""

import functools
import tempfile
from pathlib import Path

import numpy as np

#: The reduced grid: one a_max, a few rho of the ramped sinusoid; the comparison at that a_max only.
A_MAX = 45.0
RHO = tuple(np.round(np.arange(0.3, 0.65, 0.05), 3))


@functools.lru_cache(maxsize=1)
def small_study():
    """A :class:`~flexshape.report.study.Study` on the reduced grid, with its store in a fresh temporary directory."""
    from flexshape.report.study import run_study
    from flexshape.study.sweep.runner import build_spec, run_sweep

    store = Path(tempfile.mkdtemp(prefix="flexshape-report-")) / "sweep.sqlite"
    run_sweep(build_spec(("ramped-sinusoid",), (A_MAX,), RHO), store, workers=1)
    return run_study(store, compare_a_max=(A_MAX,))
