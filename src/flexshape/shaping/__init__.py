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

from flexshape.shaping import basis, builders, convergence, gamma, grid, info, objective, peaks, prepared, segments, spectra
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

__all__: list[str] = []
for _module in (basis, objective, peaks, prepared, gamma, info, builders, segments, grid, convergence, spectra):
    __all__ += _module.__all__
del _module
