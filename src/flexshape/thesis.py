"""Every number flexshape takes from the thesis, each with its citation.

Y. Wu, *Command shaping with constrained peak input acceleration to minimize
residual vibration in a flexible-joint robot*, MS thesis, Purdue University,
2016.  The robot's own parameters (Table 3.1) live in the arm's TOML file
(``data/robot_default.toml``); the experimental optima of Tables 4.1 and 4.2
are shipped as CSV and read by :func:`thesis_optima`.

This module sits at the bottom of the package: the shaping defaults, the
arm, the study and the report all read their thesis numbers from here.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from importlib import resources

from flexshape.validate import InputError

__all__ = [
    "THRESHOLD_M_S2",
    "LINK_MOVE",
    "GEAR_RATIO",
    "MOTOR_MOVE",
    "CONTROL_RATE_HZ",
    "VERSINE_V_MAX",
    "BANG_BANG_A_MAX",
    "BANG_BANG",
    "A_MAX_GRID",
    "RHO_GRID",
    "BAND",
    "POINTS_PER_MODE",
    "OPTIMAL_RHO_AT_45",
    "GAMMA_GUESSES",
    "GAMMA_TOL",
    "BenchmarkMove",
    "THESIS_TABLES",
    "ThesisOptimum",
    "thesis_optima",
]

#: Settling threshold on the endpoint acceleration |OB''|, m/s^2 (Sec. 4.1).
THRESHOLD_M_S2 = 0.3
#: The link-side move of every experiment: both links through 1.2 rad (Sec. 4.1).
LINK_MOVE = 1.2
#: Harmonic-drive gear ratio between motor and link (Table 3.1: r = 5).
GEAR_RATIO = 5.0
#: The same move on the motor side, rad (LINK_MOVE x GEAR_RATIO).
MOTOR_MOVE = LINK_MOVE * GEAR_RATIO
#: Computed-torque controller rate, Hz (Sec. 3.4).
CONTROL_RATE_HZ = 2000.0
#: Velocity limit of the versine profiles, rad/s (Sec. 4.4.1).
VERSINE_V_MAX = 6.0
#: Peak acceleration of the bang-bang benchmark, rad/s^2 (Sec. 4.2).
BANG_BANG_A_MAX = 6.0
#: Peak-acceleration grid of the sweeps: start, stop, step in rad/s^2 (Secs. 4.3, 4.4).
A_MAX_GRID = (30.0, 75.0, 5.0)
#: Spectral-weight grids of the sweeps: start, stop, step (Secs. 4.3, 4.4).
RHO_GRID = {"ramped-sinusoid": (0.005, 1.5, 0.005), "versine": (0.05, 10.0, 0.05)}
#: Relative half-width of the frequency band around each mode (Secs. 2.3, 2.4).
BAND = {"ramped-sinusoid": 0.10, "versine": 0.05}
#: Frequency points per mode band (Secs. 2.3, 2.4).
POINTS_PER_MODE = 11
#: The optimal spectral weights at a_max = 45 rad/s^2 (Tables 4.1, 4.2).
OPTIMAL_RHO_AT_45 = {"ramped-sinusoid": 0.435, "versine": 2.5}
#: Initial guesses of the thesis's Gamma iteration (Sec. 2.3).
GAMMA_GUESSES = (2.0, 5.0, 10.0)
#: Convergence tolerance of the thesis's Gamma iteration (Sec. 2.3).
GAMMA_TOL = 1e-5


@dataclass(frozen=True)
class BenchmarkMove:
    """A move measured on the arm: actuation, settling and total move time in s."""

    actuation_time: float
    settling_time: float
    total_move_time: float


#: The bang-bang benchmark on the arm at a_max = 6 rad/s^2 (Sec. 4.2).
BANG_BANG = BenchmarkMove(2.0, 3.2985, 5.2985)

THESIS_TABLES = {
    "ramped-sinusoid": "table_4_1_ramped_sinusoid.csv",
    "versine": "table_4_2_versine.csv",
}


@dataclass(frozen=True)
class ThesisOptimum:
    """One row of Table 4.1 or 4.2 (measured on the physical arm)."""

    basis: str
    a_max: float
    rho: float
    actuation_time: float
    settling_time: float
    total_move_time: float


def thesis_optima(basis: str) -> list[ThesisOptimum]:
    """The thesis table for ``basis`` ("ramped-sinusoid" is 4.1, "versine" is 4.2)."""
    if basis not in THESIS_TABLES:
        raise InputError(f"no thesis table for basis {basis!r}; expected one of {', '.join(THESIS_TABLES)}")
    text = resources.files("flexshape").joinpath("data").joinpath(THESIS_TABLES[basis]).read_text()
    rows = csv.DictReader(io.StringIO(text))
    return [
        ThesisOptimum(
            basis,
            float(r["a_max_rad_s2"]),
            float(r["rho"]),
            float(r["actuation_time_s"]),
            float(r["settling_time_s"]),
            float(r["total_move_time_s"]),
        )
        for r in rows
    ]
