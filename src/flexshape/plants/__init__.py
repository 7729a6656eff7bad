"""Machine models behind one protocol: :class:`Plant`, its metric, evaluation and loading.

The thesis's arm lives in :mod:`flexshape.plants.arm`; everything above the
plants reaches a machine only through the names re-exported here.
"""

from flexshape.plants import base, evaluate, loading, metrics, path
from flexshape.plants.base import *  # noqa: F403
from flexshape.plants.evaluate import *  # noqa: F403
from flexshape.plants.loading import *  # noqa: F403
from flexshape.plants.metrics import *  # noqa: F403
from flexshape.plants.path import *  # noqa: F403

__all__ = [*base.__all__, *metrics.__all__, *evaluate.__all__, *loading.__all__, *path.__all__]
