"""How often each Gamma solver converges over a grid of ``(a_max, rho)`` (Sec. 2.3)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from flexshape import thesis
from flexshape.shaping.gamma import solve_gamma
from flexshape.shaping.objective import ShapingError, make_problem

__all__ = ["ConvergenceReport", "solver_convergence"]


@dataclass(frozen=True)
class ConvergenceReport:
    """How often each Gamma solver converges over a grid of (a_max, rho).

    Attributes
    ----------
    basis : str
    total : int
        Grid points tried.
    robust_converged, thesis_converged : int
        Points where each solver found a fixed point.
    thesis_by_guess : dict
        Thesis convergences per initial guess.
    thesis_other_root : int
        Thesis converged, but not to the smallest fixed point.
    """

    basis: str
    total: int
    robust_converged: int
    thesis_converged: int
    thesis_by_guess: dict
    thesis_other_root: int

    @property
    def robust_rate(self) -> float:
        return self.robust_converged / self.total

    @property
    def thesis_rate(self) -> float:
        return self.thesis_converged / self.total

    def to_dict(self) -> dict:
        return {
            "basis": self.basis,
            "total": self.total,
            "robust_converged": self.robust_converged,
            "thesis_converged": self.thesis_converged,
            "thesis_by_guess": dict(self.thesis_by_guess),
            "thesis_other_root": self.thesis_other_root,
        }


def solver_convergence(
    basis_name: str,
    a_max_values: Sequence[float],
    rho_values: Sequence[float],
    modes_rad_s: Sequence[float],
    distance: float = thesis.MOTOR_MOVE,
    v_max: float = thesis.VERSINE_V_MAX,
) -> ConvergenceReport:
    """Run both Gamma solvers on every (a_max, rho) and count convergence (Sec. 2.3).

    ``T_s`` is the basis's reference time: Eq. 2.16 for the ramped sinusoid,
    Eq. 2.29 (at ``v_max``) for the versine.

    Examples
    --------
    >>> r = solver_convergence("ramped-sinusoid", [45.0], [0.1, 0.435], [3.63, 16.72])
    >>> r.total, r.robust_converged
    (2, 2)
    """
    robust = thesis_count = other = 0
    by_guess = {g: 0 for g in thesis.GAMMA_GUESSES}
    for a in a_max_values:
        for rho in rho_values:
            problem = make_problem(basis_name, modes_rad_s, rho)
            t_s = problem.basis.reference_time(distance, a, v_max)
            try:
                ref = solve_gamma(problem, t_s, "robust").gamma
                robust += 1
            except ShapingError:
                ref = None
            try:
                sol = solve_gamma(problem, t_s, "thesis")
            except ShapingError:
                continue
            thesis_count += 1
            if sol.guess is not None:
                by_guess[sol.guess] += 1
            other += ref is None or abs(sol.gamma - ref) > 1e-4 * ref
    n = len(a_max_values) * len(rho_values)
    return ConvergenceReport(basis_name, n, robust, thesis_count, by_guess, other)
