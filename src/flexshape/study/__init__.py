"""The study on any plant: grid sweeps of the thesis bases and the comparison of every family."""

from flexshape.study import compare, fidelity, robust, sweep
from flexshape.study.compare import *  # noqa: F403
from flexshape.study.fidelity import *  # noqa: F403
from flexshape.study.robust import *  # noqa: F403
from flexshape.study.sweep import *  # noqa: F403

__all__ = [*compare.__all__, *fidelity.__all__, *robust.__all__, *sweep.__all__]
