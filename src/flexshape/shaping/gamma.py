"""The time penalty ``Gamma``: the fixed point that makes a fitted move exact.

``T_f = Gamma T_s`` couples the fit to ``Gamma``, which must be a fixed point
``Gamma = g(Gamma)`` of the map that turns a fit into the duration that makes
the move exact (Eqs. 2.17, 2.18, 2.27, 2.28).  Two solvers find it
(:data:`SOLVERS`):

``"robust"`` (default)
    ``g(Gamma) >= 1`` always (no ``|f| <= 1`` profile beats bang-bang) and
    ``g`` tends to a constant as ``Gamma -> inf`` (the penalty vanishes), so
    ``h = Gamma - g(Gamma)`` has a root in ``[1, inf)``.  A vectorised scan
    brackets the smallest root and Brent's method polishes it.
``"thesis"``
    The thesis's procedure: fixed-point iteration from the guesses 2, 5, 10
    with Aitken's delta-squared step every fourth value (Eq. 2.20), converged
    when two successive values differ by less than 1e-5
    (:data:`flexshape.thesis.GAMMA_GUESSES`, :data:`~flexshape.thesis.GAMMA_TOL`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from flexshape import thesis
from flexshape import validate as v
from flexshape.shaping.objective import ShapingError, ShapingProblem, fit_coefficients
from flexshape.shaping.peaks import basis_grid, scale_factor
from flexshape.shaping.prepared import solve_segment

__all__ = ["GammaSolution", "gamma_map", "compiled_gamma_map", "solve_gamma", "SOLVERS"]

_GAMMA_SCAN = np.geomspace(1.0, 400.0, 241)  # ratio 1.025 between neighbours
_SCAN_CHUNK = 24

GammaMap = Callable[[np.ndarray | float], np.ndarray]


@dataclass(frozen=True)
class GammaSolution:
    """Result of the Gamma fixed-point solve.

    Attributes
    ----------
    gamma : float
        The fixed point.
    converged : bool
    method : str
        The solver's name.
    evaluations : int
        Evaluations of ``g``.
    guess : float, optional
        Thesis solver: the initial guess that converged.
    """

    gamma: float
    converged: bool
    method: str
    evaluations: int
    guess: float | None = None


def gamma_map(problem: ShapingProblem, t_s: float, gamma: float | np.ndarray, exact: bool = False) -> np.ndarray:
    """``g(Gamma)``: fit at ``T_f = Gamma T_s``, normalise, return the exact-move ``Gamma``.

    NaN where the fit moves the wrong way (``sum B_l m_l <= 0``, with ``m``
    the basis's travel moment).  ``exact`` selects the Newton-polished scale
    factor (see :func:`~flexshape.shaping.peaks.scale_factor`).
    """
    g = np.atleast_1d(np.asarray(gamma, dtype=float))
    basis = problem.basis
    coeffs = fit_coefficients(problem, g * t_s)
    sf, _ = scale_factor(basis, coeffs, exact=exact)
    out = basis.gamma_from_fit(np.atleast_1d(sf), coeffs @ basis.travel_moment())
    return out[0] if np.ndim(gamma) == 0 else out


def compiled_gamma_map(problem: ShapingProblem, t_s: float) -> GammaMap:
    """The numba twin of :func:`gamma_map` (parabolic scale factor), bound to one problem.

    Returns a function of an array of Gammas.  The solvers use it; it agrees
    with :func:`gamma_map` to rounding (``tests/test_shaping.py``).
    """
    from flexshape.shaping import _kernels  # numba: only the compiled map needs it

    basis = problem.basis
    args = (
        int(basis.kernel_kind),
        np.ascontiguousarray(basis.poles, dtype=float),
        np.ascontiguousarray(basis.gram()),
        np.ascontiguousarray(basis.target_projection(), dtype=float),
        np.ascontiguousarray(basis.travel_moment(), dtype=float),
        np.ascontiguousarray(problem.omega_rad_s, dtype=float),
        np.ascontiguousarray(problem.weights, dtype=float),
        float(problem.rho),
        bool(problem.normalize),
        float(t_s),
    )
    grid = np.ascontiguousarray(basis_grid(basis))
    return lambda gammas: _kernels.gamma_map_many(*args, np.atleast_1d(np.asarray(gammas, dtype=float)), grid)


def _bracket(g_many: GammaMap) -> tuple[float, float, int]:
    """Scan ``h = Gamma - g(Gamma)`` upward from 1 in chunks; return the first sign change."""
    scan = _GAMMA_SCAN
    evaluations = 0
    for lo in range(0, scan.size, _SCAN_CHUNK):
        chunk = scan[max(lo - 1, 0) : lo + _SCAN_CHUNK]
        h = chunk - g_many(chunk)
        evaluations += chunk.size
        ok = np.isfinite(h[:-1]) & np.isfinite(h[1:]) & (h[:-1] <= 0) & (h[1:] > 0)
        if np.any(ok):
            k = int(np.argmax(ok))
            return float(chunk[k]), float(chunk[k + 1]), evaluations
    raise ShapingError(f"no fixed point of the time penalty Gamma in [1, {scan[-1]:g}]")


_ENGINES = {
    "compiled": compiled_gamma_map,
    "numba": compiled_gamma_map,
    "numpy": lambda problem, t_s: lambda gammas: np.atleast_1d(gamma_map(problem, t_s, np.atleast_1d(gammas))),
}


def _map(problem: ShapingProblem, t_s: float, engine: str) -> GammaMap:
    try:
        return _ENGINES[engine](problem, t_s)
    except KeyError:
        raise v.InputError(f"engine must be 'compiled', 'numba' or 'numpy', got {engine!r}") from None


def _solve_robust(problem: ShapingProblem, t_s: float, engine: str = "numba") -> GammaSolution:
    g_many = _map(problem, t_s, engine)
    lo, hi, n = _bracket(g_many)
    count = [n]

    def f(x: float) -> float:
        count[0] += 1
        return x - float(g_many(x)[0])

    from flexshape.shaping._brent import brentq  # scipy's brentq step for step, without scipy.optimize's import

    root = brentq(f, lo, hi, xtol=1e-12, rtol=1e-13)
    return GammaSolution(root, True, "robust", count[0])


def _aitken(x0: float, x1: float, x2: float) -> float:
    """Eq. 2.20: ``(x0 x2 - x1^2) / (x2 - 2 x1 + x0)``; falls back to ``x2``."""
    den = x2 - 2 * x1 + x0
    return x2 if den == 0 else (x0 * x2 - x1 * x1) / den


def _iterate_thesis(g: Callable[[float], float], guess: float, max_iter: int = 200) -> tuple[float | None, int]:
    """Fixed-point iteration with an Aitken step every fourth value; ``(gamma, evaluations)``."""
    history = [guess]
    for n in range(1, max_iter + 1):
        if len(history) % 4 == 3:
            nxt = _aitken(*history[-3:])
        else:
            nxt = g(history[-1])
        if not np.isfinite(nxt) or nxt <= 0:
            return None, n
        if abs(nxt - history[-1]) < thesis.GAMMA_TOL:
            return nxt, n
        history.append(nxt)
    return None, max_iter


def _solve_thesis(
    problem: ShapingProblem, t_s: float, engine: str = "numba", guesses: Sequence[float] = thesis.GAMMA_GUESSES
) -> GammaSolution:
    g_many = _map(problem, t_s, engine)
    g = lambda x: float(g_many(x)[0])  # noqa: E731
    total = 0
    for guess in guesses:
        root, n = _iterate_thesis(g, guess)
        total += n
        if root is not None:
            return GammaSolution(root, True, "thesis", total, guess)
    raise ShapingError(f"the thesis iteration did not converge from the initial guesses {', '.join(f'{x:g}' for x in guesses)}")


#: The Gamma solvers by name: ``solver(problem, t_s, engine) -> GammaSolution``.
SOLVERS = {"robust": _solve_robust, "thesis": _solve_thesis}


def solve_gamma(problem: ShapingProblem, t_s: float, solver: str = "robust", engine: str = "compiled") -> GammaSolution:
    """Find ``Gamma = g(Gamma)`` with the named solver (``"robust"`` or ``"thesis"``).

    ``engine="compiled"`` (default) runs the robust solver's scan and Brent
    polish in one compiled routine (:func:`flexshape.shaping.prepared.solve_segment`;
    the thesis solver uses the compiled map).  ``"numba"`` steps through the
    same algorithm in Python on :func:`compiled_gamma_map`, and ``"numpy"`` on
    the plain numpy :func:`gamma_map`: the references the benchmark and the
    tests compare against.

    Examples
    --------
    >>> from flexshape.shaping import make_problem
    >>> pb = make_problem("ramped-sinusoid", [3.63, 16.72], rho=0.435)
    >>> round(solve_gamma(pb, 2 * (6.0 / 45.0) ** 0.5).gamma, 4)
    2.7111
    """
    try:
        fn = SOLVERS[solver]
    except KeyError:
        raise v.InputError(f"solver must be one of {', '.join(SOLVERS)}, got {solver!r}") from None
    if solver == "robust" and engine == "compiled":
        seg = solve_segment(problem, t_s)
        return GammaSolution(seg.gamma, True, "robust", seg.evaluations)
    return fn(problem, t_s, engine)
