"""Machine models behind one protocol: :class:`Plant`, its metric, evaluation and loading.

A rigid axis with damped modes is :class:`ModalPlant`, any linear model
:class:`StateSpacePlant`; the thesis's arm lives in :mod:`flexshape.plants.arm`; everything above the
plants reaches a machine only through the names re-exported here.
"""

from flexshape.plants import base, defaults, evaluate, loading, metrics, modal, servo, statespace
from flexshape.plants.base import *  # noqa: F403
from flexshape.plants.defaults import *  # noqa: F403
from flexshape.plants.evaluate import *  # noqa: F403
from flexshape.plants.loading import *  # noqa: F403
from flexshape.plants.metrics import *  # noqa: F403
from flexshape.plants.modal import *  # noqa: F403
from flexshape.plants.servo import *  # noqa: F403
from flexshape.plants.statespace import *  # noqa: F403

__all__ = [
    *base.__all__,
    *defaults.__all__,
    *metrics.__all__,
    *evaluate.__all__,
    *loading.__all__,
    *modal.__all__,
    *servo.__all__,
    *statespace.__all__,
]
