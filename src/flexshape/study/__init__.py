"""The study on any plant: grid sweeps of the thesis bases, the comparison of every family and the recommendation."""

from flexshape.study import compare, recommendation, sweep
from flexshape.study.compare import *  # noqa: F403
from flexshape.study.recommendation import *  # noqa: F403
from flexshape.study.sweep import *  # noqa: F403

__all__ = [*compare.__all__, *recommendation.__all__, *sweep.__all__]
