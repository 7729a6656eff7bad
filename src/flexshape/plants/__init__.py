"""Machine models behind one protocol: :class:`Plant`, its metric, evaluation and loading.

A rigid axis with damped modes is :class:`ModalPlant`, any linear model
:class:`StateSpacePlant`; the thesis's arm lives in :mod:`flexshape.plants.arm`; everything above the
plants reaches a machine only through the names re-exported here.
"""

from typing import TYPE_CHECKING

from flexshape._lazy import lazy_face

# Lazy (PEP 562): a name imports only the module that defines it.
__getattr__, __dir__ = lazy_face(
    __name__,
    [
        ("flexshape.plants.base", None),
        ("flexshape.plants.defaults", None),
        ("flexshape.plants.metrics", None),
        ("flexshape.plants.evaluate", None),
        ("flexshape.plants.loading", None),
        ("flexshape.plants.modal", None),
        ("flexshape.plants.path", None),
        ("flexshape.plants.servo", None),
        ("flexshape.plants.statespace", None),
    ],
    submodules={
        name: f"{__name__}.{name}"
        for name in (
            "arm",
            "base",
            "defaults",
            "evaluate",
            "files",
            "loading",
            "lti",
            "metrics",
            "modal",
            "path",
            "servo",
            "statespace",
        )
    },
)

if TYPE_CHECKING:  # the eager face, for type checkers
    from flexshape.plants import base, defaults, evaluate, loading, metrics, modal, path, servo, statespace  # noqa: F401
    from flexshape.plants.base import *  # noqa: F403
    from flexshape.plants.defaults import *  # noqa: F403
    from flexshape.plants.evaluate import *  # noqa: F403
    from flexshape.plants.loading import *  # noqa: F403
    from flexshape.plants.metrics import *  # noqa: F403
    from flexshape.plants.modal import *  # noqa: F403
    from flexshape.plants.path import *  # noqa: F403
    from flexshape.plants.servo import *  # noqa: F403
    from flexshape.plants.statespace import *  # noqa: F403
