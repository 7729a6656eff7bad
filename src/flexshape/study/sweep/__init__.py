"""Grid sweeps over (basis, a_max, rho) on any plant, resumable from an SQLite store."""

from typing import TYPE_CHECKING

from flexshape._lazy import lazy_face

# Lazy (PEP 562): a name imports only the module that defines it.
__getattr__, __dir__ = lazy_face(
    __name__,
    [
        ("flexshape.study.sweep.grid", None),
        ("flexshape.study.sweep.optima", None),
        ("flexshape.study.sweep.runner", None),
        ("flexshape.study.sweep.store", None),
    ],
    submodules={
        name: f"{__name__}.{name}"
        for name in (
            "evaluate",
            "grid",
            "optima",
            "runner",
            "store",
        )
    },
)

if TYPE_CHECKING:  # the eager face, for type checkers
    from flexshape.study.sweep import grid, optima, runner, store  # noqa: F401
    from flexshape.study.sweep.grid import *  # noqa: F403
    from flexshape.study.sweep.optima import *  # noqa: F403
    from flexshape.study.sweep.runner import *  # noqa: F403
    from flexshape.study.sweep.store import *  # noqa: F403
