"""Command shaping with constrained peak acceleration (thesis Chapter 2).

* :mod:`~flexshape.shaping.basis` -- the :class:`Basis` protocol and the ramped-sinusoid and versine harmonics.
* :mod:`~flexshape.shaping.objective` -- the least-squares problem and its normal equations.
* :mod:`~flexshape.shaping.peaks` -- the scale factor ``SF`` and peak velocity of a fit.
* :mod:`~flexshape.shaping.gamma` -- the time penalty ``Gamma`` and its two solvers.
* :mod:`~flexshape.shaping.prepared` -- the Gamma-independent constants of a basis and the compiled solve.
* :mod:`~flexshape.shaping.builders` -- :func:`ramped_sinusoid` and :func:`versine` profiles.
* :mod:`~flexshape.shaping.segments` -- :func:`versine_per_segment`, each versine segment shaped for its own modes.
* :mod:`~flexshape.shaping.grid` -- :func:`solve_grid`, many solves over ``(a_max, rho)`` in one compiled loop.
* :mod:`~flexshape.shaping.info` -- :class:`ShapedInfo`, what a shaped profile records.
* :mod:`~flexshape.shaping.convergence` -- solver convergence over a grid.
* :mod:`~flexshape.shaping.spectra` -- Fourier transforms of any profile.
"""

from typing import TYPE_CHECKING

from flexshape._lazy import lazy_face

# Lazy (PEP 562): a name imports only the module that defines it.
__getattr__, __dir__ = lazy_face(
    __name__,
    [
        ("flexshape.shaping.basis", None),
        ("flexshape.shaping.objective", None),
        ("flexshape.shaping.peaks", None),
        ("flexshape.shaping.prepared", None),
        ("flexshape.shaping.gamma", None),
        ("flexshape.shaping.info", None),
        ("flexshape.shaping.builders", None),
        ("flexshape.shaping.segments", None),
        ("flexshape.shaping.grid", None),
        ("flexshape.shaping.convergence", None),
        ("flexshape.shaping.spectra", None),
    ],
    submodules={
        name: f"{__name__}.{name}"
        for name in (
            "basis",
            "builders",
            "convergence",
            "gamma",
            "grid",
            "info",
            "objective",
            "peaks",
            "prepared",
            "segments",
            "spectra",
        )
    },
)

if TYPE_CHECKING:  # the eager face, for type checkers
    from flexshape.shaping import basis, builders, convergence, gamma, grid, info, objective, peaks, prepared, segments, spectra  # noqa: F401
    from flexshape.shaping.basis import *  # noqa: F403
    from flexshape.shaping.builders import *  # noqa: F403
    from flexshape.shaping.convergence import *  # noqa: F403
    from flexshape.shaping.gamma import *  # noqa: F403
    from flexshape.shaping.grid import *  # noqa: F403
    from flexshape.shaping.info import *  # noqa: F403
    from flexshape.shaping.objective import *  # noqa: F403
    from flexshape.shaping.peaks import *  # noqa: F403
    from flexshape.shaping.prepared import *  # noqa: F403
    from flexshape.shaping.segments import *  # noqa: F403
    from flexshape.shaping.spectra import *  # noqa: F403
