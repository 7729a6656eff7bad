"""All plotting lives here; matplotlib is imported lazily with the Agg backend.

Every function returns the matplotlib ``Figure`` and, given ``path``, also
saves it there (PNG by default, any format matplotlib knows by extension).
The functions are grouped by what they draw: profiles and their spectra
(:mod:`~flexshape.plots.profiles`), the arm (:mod:`~flexshape.plots.arm`), the linear
plants (:mod:`~flexshape.plots.linear`) and
the study (:mod:`~flexshape.plots.study`).
"""

from flexshape.plots._base import figure_png_base64
from flexshape.plots.arm import plot_modes, plot_response, plot_settling
from flexshape.plots.linear import plot_signals
from flexshape.plots.motion import plot_trajectory
from flexshape.plots.profiles import (
    plot_profiles,
    plot_sensitivity,
    plot_shaper,
    profile_band,
)
from flexshape.plots.study import (
    plot_comparison,
    plot_optima,
    plot_residual_and_settling,
    plot_sweep,
)

__all__ = [
    "figure_png_base64",
    "plot_comparison",
    "plot_modes",
    "plot_optima",
    "plot_profiles",
    "plot_residual_and_settling",
    "plot_response",
    "plot_sensitivity",
    "plot_settling",
    "plot_shaper",
    "plot_signals",
    "plot_sweep",
    "plot_trajectory",
    "profile_band",
]
