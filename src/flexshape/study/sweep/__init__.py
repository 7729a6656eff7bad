"""Grid sweeps over (basis, a_max, rho) on any plant, resumable from an SQLite store."""

from flexshape.study.sweep import grid, optima, runner, store
from flexshape.study.sweep.grid import *  # noqa: F403
from flexshape.study.sweep.optima import *  # noqa: F403
from flexshape.study.sweep.runner import *  # noqa: F403
from flexshape.study.sweep.store import *  # noqa: F403

__all__ = [*grid.__all__, *optima.__all__, *runner.__all__, *store.__all__]
