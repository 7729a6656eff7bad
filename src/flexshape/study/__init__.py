"""The study on any plant: grid sweeps of the thesis bases, the comparison of every family, the recommendation and the arm's paths."""

from flexshape.study import compare, fidelity, paths, recommendation, robust, sweep
from flexshape.study.compare import *  # noqa: F403
from flexshape.study.fidelity import *  # noqa: F403
from flexshape.study.paths import *  # noqa: F403
from flexshape.study.recommendation import *  # noqa: F403
from flexshape.study.robust import *  # noqa: F403
from flexshape.study.sweep import *  # noqa: F403

__all__ = [*compare.__all__, *fidelity.__all__, *paths.__all__, *recommendation.__all__, *robust.__all__, *sweep.__all__]
