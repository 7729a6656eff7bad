"""Many Gamma solves at once: a grid of ``(a_max, rho)`` on one basis and set of modes.

:func:`solve_grid` validates once, builds the frequency points once, and runs
every robust solve of the grid in one compiled call
(:func:`flexshape.shaping._scan_kernels.solve_many`) that shares the basis
constants, the work space, the last peak's place on the grid and, across
the ``rho`` values of one ``a_max``, the scan bounds' ``rho``-free sums.  Each entry equals the single solve that
:func:`~flexshape.shaping.builders.ramped_sinusoid` (or the versine's segment
at the given cruise velocity) runs (``tests/test_shaping_grid.py``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from flexshape import validate as v
from flexshape.profile import Profile
from flexshape.shaping import _scan_kernels
from flexshape.shaping.basis import Basis, get_basis
from flexshape.shaping.builders import _ramped_profile, _Segment, versine
from flexshape.shaping.gamma import GammaSolution
from flexshape.shaping.objective import ShapingProblem, make_problem
from flexshape.shaping.peaks import TAU_GRID
from flexshape.shaping.prepared import GAMMA_SCAN, basis_constants, scan_constants

__all__ = ["GridSolution", "solve_grid"]


@dataclass(frozen=True, eq=False)
class GridSolution:
    """Gamma solves over ``a_max x rho``; arrays are indexed ``[i_a, i_rho]``.

    Attributes
    ----------
    problem : ShapingProblem
        The shared problem (its ``rho`` is the grid's first).
    distance : float
        The travel ``y_f`` in rad.
    velocity : float, optional
        Versine: the cruise velocity ``v_c`` of the segments, rad/s.
    a_max, rho : ndarray
        The grid's axes.
    t_s : ndarray, shape (n_a,)
        Reference time ``T_s`` per ``a_max``.
    gamma : ndarray
        The exact-move ``Gamma = T_f / T_s`` (``Profile.info.gamma``); NaN where no fixed point was found.
    gamma_root : ndarray
        The robust solver's fixed point of the parabolic-peak map.
    evaluations : ndarray of int
        Evaluations of the Gamma map per solve.
    coefficients : ndarray, shape (n_a, n_rho, L)
        Normalised ``B*_l = B_l / SF`` (``Profile.info.coefficients``).
    scale_factor : ndarray
        ``SF`` of the raw fit.
    converged : ndarray of bool
    """

    problem: ShapingProblem
    distance: float
    velocity: float | None
    a_max: np.ndarray
    rho: np.ndarray
    t_s: np.ndarray
    gamma: np.ndarray
    gamma_root: np.ndarray
    evaluations: np.ndarray
    coefficients: np.ndarray
    scale_factor: np.ndarray
    converged: np.ndarray

    def __repr__(self) -> str:
        return (
            f"GridSolution({self.problem.basis.name}, {self.a_max.size} a_max x {self.rho.size} rho, {int(self.converged.sum())} converged)"
        )

    @property
    def profile_time(self) -> np.ndarray:
        """``T_f = Gamma T_s`` in s."""
        return self.gamma * self.t_s[:, None]

    def profile(self, i_a: int, i_rho: int) -> Profile:
        """The profile at grid point ``(i_a, i_rho)``.

        The ramped sinusoid is built from the stored solve (no new solve); the
        versine runs :func:`~flexshape.shaping.builders.versine` with
        ``v_max = velocity`` (its cruise-velocity search needs further solves).
        """
        if not self.converged[i_a, i_rho]:
            raise v.InputError(f"no fixed point at a_max={self.a_max[i_a]:g}, rho={self.rho[i_rho]:g}")
        pb, a, rho = self.problem, float(self.a_max[i_a]), float(self.rho[i_rho])
        if pb.basis.segments == 2:
            return versine(
                self.distance,
                a,
                list(pb.modes_rad_s),
                self.velocity,
                rho=rho,
                band=pb.band,  # type: ignore[arg-type]
                points=_points(pb),
                harmonics=pb.basis.harmonics,
                mode_weights=list(pb.weights[:: _points(pb)]),
                normalize=pb.normalize,
            )
        sf = float(self.scale_factor[i_a, i_rho])
        t_s = float(self.t_s[i_a])
        sol = GammaSolution(float(self.gamma_root[i_a, i_rho]), True, "robust", int(self.evaluations[i_a, i_rho]))
        seg = _Segment(sol, self.coefficients[i_a, i_rho] * sf, sf, float(self.gamma[i_a, i_rho]) * t_s)
        problem = ShapingProblem(pb.basis, pb.omega_rad_s, pb.weights, rho, pb.normalize, pb.modes_rad_s, pb.band)
        return _ramped_profile(problem, seg, t_s, self.distance, a)

    def to_dict(self) -> dict[str, Any]:
        """The grid as plain lists (NaN where a solve failed)."""
        return {
            "basis": self.problem.basis.name,
            "distance": self.distance,
            "velocity": self.velocity,
            "a_max": self.a_max.tolist(),
            "rho": self.rho.tolist(),
            "gamma": self.gamma.tolist(),
            "evaluations": self.evaluations.tolist(),
            "converged": self.converged.tolist(),
            "coefficients": self.coefficients.tolist(),
        }


def _points(problem: ShapingProblem) -> int:
    return problem.omega_rad_s.size // max(1, problem.modes_rad_s.size)


def solve_grid(
    basis: Basis | str,
    modes_rad_s: Sequence[float],
    a_max_values: Sequence[float],
    rho_values: Sequence[float],
    *,
    distance: float = 6.0,
    velocity: float | None = None,
    band: float | None = None,
    points: int | None = None,
    mode_weights: Sequence[float] | None = None,
    normalize: bool = False,
) -> GridSolution:
    """Robust Gamma solves for every ``(a_max, rho)`` pair, in one compiled loop.

    Parameters
    ----------
    basis : Basis or str
        A basis, or a basis name (20 harmonics).
    modes_rad_s : sequence of float
        Vibration modes in rad/s.
    a_max_values, rho_values : sequence of float
        The grid's axes: peak accelerations (rad/s^2) and spectral weights.
    distance : float
        Travel ``y_f`` in rad (sets ``T_s`` of the ramped sinusoid, Eq. 2.16).
    velocity : float, optional
        Versine: the segments' cruise velocity ``v_c`` in rad/s (``T_s = v_c / a_max``, Eq. 2.29).
    band, points, mode_weights, normalize
        As for :func:`~flexshape.shaping.builders.ramped_sinusoid`.

    Returns
    -------
    GridSolution

    Examples
    --------
    >>> g = solve_grid("ramped-sinusoid", [3.63, 16.72], [45.0], [0.435])
    >>> g
    GridSolution(ramped-sinusoid, 1 a_max x 1 rho, 1 converged)
    >>> round(float(g.gamma[0, 0]), 4), round(g.profile(0, 0).duration, 4)
    (2.7111, 1.9799)
    """
    normalize = v.flag("normalize", normalize)
    b = get_basis(basis) if isinstance(basis, str) else basis
    a_vals = np.array([v.positive("a_max", x) for x in np.atleast_1d(a_max_values)], dtype=float)
    rhos = np.array([v.nonnegative("rho", x) for x in np.atleast_1d(rho_values)], dtype=float)
    yf = abs(v.nonzero("distance", distance))
    vel = None if velocity is None else v.positive("velocity", velocity)
    problem = make_problem(b.name, modes_rad_s, float(rhos[0]) if rhos.size else None, band, points, b.harmonics, mode_weights, normalize)
    t_s = np.array([b.reference_time(yf, a, vel) for a in a_vals])
    k = basis_constants(b)
    c = scan_constants(b)
    rho_flat = np.ascontiguousarray(np.broadcast_to(rhos[None, :], (a_vals.size, rhos.size)).ravel())
    ts_flat = np.ascontiguousarray(np.broadcast_to(t_s[:, None], (a_vals.size, rhos.size)).ravel())
    status, roots, counts, _, coeffs, sfs, exact = _scan_kernels.solve_many(
        k.kind,
        k.poles,
        c.p2,
        c.q,
        c.dinv,
        c.lam_min,
        c.m_norm,
        c.row_norm,
        k.gram,
        k.projection,
        k.moment,
        problem.omega_rad_s,
        problem.weights,
        rho_flat,
        bool(problem.normalize),
        ts_flat,
        GAMMA_SCAN,
        k.phi_grid,
        TAU_GRID,
        True,
    )
    shape = (a_vals.size, rhos.size)
    ok = status == 0
    with np.errstate(invalid="ignore"):
        normalised = np.where(ok[:, None], coeffs / np.where(ok, sfs, 1.0)[:, None], np.nan)
    return GridSolution(
        problem,
        yf,
        vel,
        a_vals,
        rhos,
        t_s,
        np.where(ok, exact, np.nan).reshape(shape),
        roots.reshape(shape),
        counts.reshape(shape),
        normalised.reshape((*shape, b.harmonics)),
        sfs.reshape(shape),
        ok.reshape(shape),
    )
