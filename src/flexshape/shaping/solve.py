"""Command shaping with constrained peak acceleration (thesis Chapter 2).

For a basis of ``L`` harmonics the shaped acceleration is
``a(t) = a_max f(t/T_f) / SF`` with ``f = sum_l B_l Phi_l`` (Eqs. 2.3, 2.4, 2.7).
The coefficients minimise the least-squares distance to the target waveform
plus ``rho`` times the spectral energy at the frequency points (Eqs. 2.11,
2.22):

    J(B) = int_0^1 (target - f)^2 dtau + rho sum_i w_i Omega_i^2 |F(Omega_i)|^2,
    Omega_i = omega_i T_f,

whose normal equations are ``(G + rho S^T W S) B = b`` (Eqs. 2.12-2.15,
2.19, 2.23-2.26).  ``T_f = Gamma T_s`` couples the fit to the time penalty
``Gamma``, which must be a fixed point ``Gamma = g(Gamma)`` of the map that
turns a fit into the duration that makes the move exact (Eqs. 2.17, 2.18,
2.27, 2.28).

Two solvers find that fixed point:

``"robust"`` (default)
    ``g(Gamma) >= 1`` always (no ``|f| <= 1`` profile beats bang-bang) and
    ``g`` tends to a constant as ``Gamma -> inf`` (the penalty vanishes), so
    ``h = Gamma - g(Gamma)`` has a root in ``[1, inf)``.  A vectorised scan
    brackets the smallest root and Brent's method polishes it.
``"thesis"``
    The thesis's procedure: fixed-point iteration from the guesses 2, 5, 10
    with Aitken's delta-squared step every fourth value (Eq. 2.20), converged
    when two successive values differ by less than 1e-5.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional, Sequence

import numpy as np
from scipy.optimize import brentq

from flexshape.shaping import _kernels
from flexshape import validate as v
from flexshape.shaping.basis import RampedSinusoidBasis, VersineBasis, get_basis
from flexshape.profile import Profile, ProfilePoint

__all__ = [
    "ShapingError",
    "ShapingProblem",
    "GammaSolution",
    "frequency_points",
    "fit_coefficients",
    "scale_factor",
    "gamma_map",
    "solve_gamma",
    "ramped_sinusoid",
    "versine",
    "DEFAULT_RHO",
    "make_problem",
    "ConvergenceReport",
    "solver_convergence",
    "DEFAULT_BAND",
]

#: Default spectral weights: the thesis's optimum at a_max = 45 rad/s^2 (Tables 4.1, 4.2).
DEFAULT_RHO = {"ramped-sinusoid": 0.435, "versine": 2.5}
#: Default half-width of the band around each mode (Sections 2.3 and 2.4).
DEFAULT_BAND = {"ramped-sinusoid": 0.10, "versine": 0.05}
DEFAULT_POINTS = 11
THESIS_GUESSES = (2.0, 5.0, 10.0)
THESIS_TOL = 1e-5

_GRID_HALF = 512  # samples of tau in [0, 1/2]; both bases are (anti)symmetric about 1/2
_GAMMA_SCAN = np.geomspace(1.0, 400.0, 241)  # ratio 1.025 between neighbours
_SCAN_CHUNK = 24


class ShapingError(v.InputError):
    """No shaped profile exists for the given inputs (the message names them)."""


@dataclass(frozen=True)
class ShapingProblem:
    """The least-squares problem for one basis, move and set of modes.

    Attributes
    ----------
    basis : RampedSinusoidBasis or VersineBasis
    omega_rad_s : ndarray
        Frequency points in rad/s (:func:`frequency_points`).
    weights : ndarray
        Relative weight of each frequency point (1 in the thesis).
    rho : float
        Spectral weighting factor (>= 0).
    normalize : bool
        Divide the spectral term by the target waveform's own spectral energy
        at the points (thesis Sec. 5.3), making ``rho`` comparable across bases.
    """

    basis: RampedSinusoidBasis | VersineBasis
    omega_rad_s: np.ndarray
    weights: np.ndarray
    rho: float
    normalize: bool = False


@dataclass(frozen=True)
class GammaSolution:
    """Result of the Gamma fixed-point solve."""

    gamma: float
    converged: bool
    method: str
    evaluations: int
    guess: Optional[float] = None  # thesis solver: the initial guess that converged


def frequency_points(modes_rad_s: Sequence[float], band: float, points: int) -> np.ndarray:
    """Equally spaced points in ``[1 - band, 1 + band]`` times each mode (Secs. 2.3, 2.4).

    Parameters
    ----------
    modes_rad_s : sequence of float
        Natural frequencies in rad/s.
    band : float
        Relative half-width, in (0, 1): 0.10 for the ramped sinusoid, 0.05 for the versine.
    points : int
        Points per mode (11 in the thesis; 1 puts a single point on the mode).
    """
    modes = v.positive_array("modes", modes_rad_s)
    b = v.open_unit("band", band)
    n = v.positive_int("points", points)
    rel = np.linspace(1 - b, 1 + b, n) if n > 1 else np.ones(1)
    return np.concatenate([m * rel for m in modes])


def _target_spectrum(basis_name: str, omega: np.ndarray) -> np.ndarray:
    """``|F_target(Omega)|`` of the fit target: bang-bang +-1 or a constant 1."""
    om = np.maximum(np.abs(omega), 1e-12)
    if basis_name == "ramped-sinusoid":
        return 4 * np.sin(om / 4) ** 2 / om
    return 2 * np.abs(np.sin(om / 2)) / om


def _normal_matrices(problem: ShapingProblem, t_f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``A = G + rho S^T W S`` and ``b`` for each duration in ``t_f``; shapes ``(n, L, L)``, ``(L,)``."""
    basis = problem.basis
    om = np.outer(np.atleast_1d(t_f), problem.omega_rad_s)  # (n, P)
    s = basis.spectral_kernel(om.ravel()).reshape(om.shape + (basis.harmonics,))
    w = problem.rho * problem.weights * om**2
    if problem.normalize:
        w = w / np.sum(problem.weights * om**2 * _target_spectrum(basis.name, om) ** 2, axis=1, keepdims=True)
    a = basis.gram()[None] + np.einsum("npl,np,npm->nlm", s, w, s)
    return a, basis.target_projection()


def fit_coefficients(problem: ShapingProblem, t_f: float | np.ndarray) -> np.ndarray:
    """Coefficients ``B_l`` minimising the objective for profile time ``T_f`` (Eqs. 2.12, 2.19, 2.26).

    Returns shape ``(L,)`` for scalar ``t_f`` and ``(n, L)`` for an array.
    """
    a, b = _normal_matrices(problem, t_f)
    coeffs = np.linalg.solve(a, np.broadcast_to(b, a.shape[:2])[..., None])[..., 0]
    return coeffs[0] if np.ndim(t_f) == 0 else coeffs


_TAU_GRID = np.linspace(0.0, 0.5, _GRID_HALF + 1)


def _basis_grid(basis) -> np.ndarray:
    key = (basis.name, basis.harmonics)
    if key not in _GRID_CACHE:
        _GRID_CACHE[key] = basis.phi(_TAU_GRID)
    return _GRID_CACHE[key]


_GRID_CACHE: dict = {}


def scale_factor(basis, coefficients: np.ndarray, exact: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """``SF = max |f(tau)|`` and where it is attained (Eq. 2.7).

    Vectorised over rows of ``coefficients``.  ``|f|`` is sampled on a grid of
    ``[0, 1/2]`` (both bases are symmetric or antisymmetric about 1/2).  With
    ``exact`` the three largest local maxima are polished by Newton steps on
    ``f' = 0`` (exact to rounding); otherwise the largest is refined by a
    parabola through its neighbours (relative error ~1e-6), which is what the
    Gamma iteration uses.
    """
    c = np.atleast_2d(coefficients)
    vals = np.abs(c @ _basis_grid(basis).T)  # (n, N)
    local = np.zeros_like(vals, dtype=bool)
    local[:, 1:-1] = (vals[:, 1:-1] >= vals[:, :-2]) & (vals[:, 1:-1] >= vals[:, 2:])
    local[:, 0] = vals[:, 0] >= vals[:, 1]
    local[:, -1] = vals[:, -1] >= vals[:, -2]
    masked = np.where(local, vals, -np.inf)
    if exact:
        sf, where = _newton_peaks(basis, c, vals, masked)
    else:
        sf, where = _parabolic_peak(masked, vals)
    return (sf[0], where[0]) if np.ndim(coefficients) == 1 else (sf, where)


def _parabolic_peak(masked: np.ndarray, vals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    rows = np.arange(vals.shape[0])
    k = np.argmax(masked, axis=1)
    inner = (k > 0) & (k < vals.shape[1] - 1)
    km, kp = np.clip(k - 1, 0, None), np.clip(k + 1, None, vals.shape[1] - 1)
    y0, y1, y2 = vals[rows, km], vals[rows, k], vals[rows, kp]
    curv = y0 - 2 * y1 + y2
    ok = inner & (curv < 0)
    den = np.where(ok, curv, -1.0)
    shift = np.where(ok, 0.5 * (y0 - y2) / den, 0.0)
    peak = np.where(ok, y1 - 0.25 * (y0 - y2) * shift, y1)
    return peak, _TAU_GRID[k] + shift * _TAU_GRID[1]


def _newton_peaks(basis, c: np.ndarray, vals: np.ndarray, masked: np.ndarray, steps: int = 4):
    k = min(3, masked.shape[1])
    idx = np.argpartition(-masked, k - 1, axis=1)[:, :k]  # (n, k)
    tau = _TAU_GRID[idx]
    h = _TAU_GRID[1]
    for _ in range(steps):
        d1 = np.einsum("nkl,nl->nk", basis.dphi(tau), c)
        d2 = np.einsum("nkl,nl->nk", basis.d2phi(tau), c)
        step = np.where(d2 != 0, -d1 / np.where(d2 != 0, d2, 1.0), 0.0)
        tau = np.clip(tau + np.clip(step, -h, h), 0.0, 0.5)
    refined = np.abs(np.einsum("nkl,nl->nk", basis.phi(tau), c))
    grid_best = np.take_along_axis(vals, idx, axis=1)
    use_refined = refined >= grid_best
    best = np.where(use_refined, refined, grid_best)
    where = np.where(use_refined, tau, _TAU_GRID[idx])
    j = np.argmax(best, axis=1)
    rows = np.arange(c.shape[0])
    return best[rows, j], where[rows, j]


def _travel(basis, coefficients: np.ndarray) -> np.ndarray:
    """The moment that fixes the move: distance (ramped sinusoid) or velocity gain (versine)."""
    moment = basis.end_position() if basis.name == "ramped-sinusoid" else basis.end_velocity()
    return coefficients @ moment


def _gamma_from_fit(basis_name: str, sf: np.ndarray, travel: np.ndarray) -> np.ndarray:
    """Eq. 2.18 (corrected: ``sqrt(3 SF / sum(B_l/alpha_l))``) or Eq. 2.28 (``SF / sum B_l``)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        if basis_name == "ramped-sinusoid":
            g = np.sqrt(sf / (4.0 * travel))
        else:
            g = sf / travel
    return np.where(travel > 0, g, np.nan)


def gamma_map(problem: ShapingProblem, t_s: float, gamma: float | np.ndarray, exact: bool = False) -> np.ndarray:
    """``g(Gamma)``: fit at ``T_f = Gamma T_s``, normalise, return the exact-move ``Gamma``.

    NaN where the fit moves the wrong way (``sum B_l m_l <= 0``).  ``exact``
    selects the Newton-polished scale factor (see :func:`scale_factor`).
    """
    g = np.atleast_1d(np.asarray(gamma, dtype=float))
    coeffs = fit_coefficients(problem, g * t_s)
    sf, _ = scale_factor(problem.basis, coeffs, exact=exact)
    out = _gamma_from_fit(problem.basis.name, np.atleast_1d(sf), _travel(problem.basis, coeffs))
    return out[0] if np.ndim(gamma) == 0 else out


def compiled_gamma_map(problem: ShapingProblem, t_s: float) -> Callable[[np.ndarray], np.ndarray]:
    """The numba twin of :func:`gamma_map` (parabolic scale factor), bound to one problem.

    Returns a function of an array of Gammas.  The solvers use it; it agrees
    with :func:`gamma_map` to rounding (``tests/test_shaping.py``).
    """
    basis = problem.basis
    kind = _kernels.RAMPED_SINUSOID if basis.name == "ramped-sinusoid" else _kernels.VERSINE
    poles = basis.alphas if kind == _kernels.RAMPED_SINUSOID else basis.poles
    moment = basis.end_position() if kind == _kernels.RAMPED_SINUSOID else basis.end_velocity()
    args = (
        kind,
        np.ascontiguousarray(poles, dtype=float),
        np.ascontiguousarray(basis.gram()),
        np.ascontiguousarray(basis.target_projection(), dtype=float),
        np.ascontiguousarray(moment, dtype=float),
        np.ascontiguousarray(problem.omega_rad_s, dtype=float),
        np.ascontiguousarray(problem.weights, dtype=float),
        float(problem.rho),
        bool(problem.normalize),
        float(t_s),
    )
    grid = np.ascontiguousarray(_basis_grid(basis))
    return lambda gammas: _kernels.gamma_map_many(*args, np.atleast_1d(np.asarray(gammas, dtype=float)), grid)


def _bracket(g_many: Callable[[np.ndarray], np.ndarray]) -> tuple[float, float, int]:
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


def _map(problem: ShapingProblem, t_s: float, engine: str) -> Callable[[np.ndarray], np.ndarray]:
    if engine == "numba":
        return compiled_gamma_map(problem, t_s)
    if engine == "numpy":
        return lambda gammas: np.atleast_1d(gamma_map(problem, t_s, np.atleast_1d(gammas)))
    raise v.InputError(f"engine must be 'numba' or 'numpy', got {engine!r}")


def _solve_robust(problem: ShapingProblem, t_s: float, engine: str = "numba") -> GammaSolution:
    g_many = _map(problem, t_s, engine)
    lo, hi, n = _bracket(g_many)
    count = [n]

    def f(x: float) -> float:
        count[0] += 1
        return x - float(g_many(x)[0])

    root = brentq(f, lo, hi, xtol=1e-12, rtol=1e-13)
    return GammaSolution(root, True, "robust", count[0])


def _aitken(x0: float, x1: float, x2: float) -> float:
    """Eq. 2.20: ``(x0 x2 - x1^2) / (x2 - 2 x1 + x0)``; falls back to ``x2``."""
    den = x2 - 2 * x1 + x0
    return x2 if den == 0 else (x0 * x2 - x1 * x1) / den


def _iterate_thesis(g: Callable[[float], float], guess: float, max_iter: int = 200) -> tuple[Optional[float], int]:
    """Fixed-point iteration with an Aitken step every fourth value; ``(gamma, evaluations)``."""
    history = [guess]
    for n in range(1, max_iter + 1):
        if len(history) % 4 == 3:
            nxt = _aitken(*history[-3:])
        else:
            nxt = g(history[-1])
        if not np.isfinite(nxt) or nxt <= 0:
            return None, n
        if abs(nxt - history[-1]) < THESIS_TOL:
            return nxt, n
        history.append(nxt)
    return None, max_iter


def _solve_thesis(problem: ShapingProblem, t_s: float, engine: str = "numba", guesses: Sequence[float] = THESIS_GUESSES) -> GammaSolution:
    g_many = _map(problem, t_s, engine)
    g = lambda x: float(g_many(x)[0])  # noqa: E731
    total = 0
    for guess in guesses:
        root, n = _iterate_thesis(g, guess)
        total += n
        if root is not None:
            return GammaSolution(root, True, "thesis", total, guess)
    raise ShapingError(f"the thesis iteration did not converge from the initial guesses {', '.join(f'{x:g}' for x in guesses)}")


SOLVERS = {"robust": _solve_robust, "thesis": _solve_thesis}


def solve_gamma(problem: ShapingProblem, t_s: float, solver: str = "robust", engine: str = "numba") -> GammaSolution:
    """Find ``Gamma = g(Gamma)`` with the named solver (``"robust"`` or ``"thesis"``).

    ``engine="numpy"`` runs the same algorithm on the plain numpy
    :func:`gamma_map`: the reference the benchmark compares against.
    """
    try:
        fn = SOLVERS[solver]
    except KeyError:
        raise v.InputError(f"solver must be one of {', '.join(SOLVERS)}, got {solver!r}") from None
    return fn(problem, t_s, engine)


def make_problem(
    basis_name: str,
    modes_rad_s: Sequence[float],
    rho: Optional[float],
    band: Optional[float],
    points: Optional[int],
    harmonics: int,
    mode_weights: Optional[Sequence[float]],
    normalize: bool,
) -> ShapingProblem:
    """Validated :class:`ShapingProblem` with the thesis defaults filled in."""
    rho = DEFAULT_RHO[basis_name] if rho is None else v.nonnegative("rho", rho)
    band = DEFAULT_BAND[basis_name] if band is None else band
    points = DEFAULT_POINTS if points is None else points
    omega = frequency_points(modes_rad_s, band, points)
    n_modes = omega.size // v.positive_int("points", points)
    if mode_weights is None:
        weights = np.ones(omega.size)
    else:
        mw = np.atleast_1d(np.asarray(mode_weights, dtype=float))
        if mw.size != n_modes:
            raise v.InputError(f"mode_weights needs one weight per mode ({n_modes}), got {mw.size}")
        for x in mw:
            v.nonnegative("mode_weights", x)
        weights = np.repeat(mw, points)
    return ShapingProblem(get_basis(basis_name, harmonics), omega, weights, rho, bool(normalize))


def _describe(basis_name: str, a_max: float, rho: float, extra: str = "") -> str:
    return f"{basis_name} with a_max={a_max:g} rad/s^2, rho={rho:g}{extra}"


def _shape(problem: ShapingProblem, t_s: float, solver: str, context: str):
    """Solve Gamma and return ``(solution, coefficients, sf, t_f)`` for an exact move."""
    try:
        sol = solve_gamma(problem, t_s, solver)
    except ShapingError as exc:
        raise ShapingError(f"{context}: {exc}") from None
    coeffs = fit_coefficients(problem, sol.gamma * t_s)
    sf, _ = scale_factor(problem.basis, coeffs, exact=True)
    gamma_exact = float(_gamma_from_fit(problem.basis.name, np.atleast_1d(sf), np.atleast_1d(_travel(problem.basis, coeffs)))[0])
    return sol, coeffs, float(sf), gamma_exact * t_s


def _info(problem: ShapingProblem, sol: GammaSolution, coeffs: np.ndarray, sf: float, t_f: float, t_s: float, **extra) -> dict:
    return {
        "gamma": t_f / t_s,
        "gamma_solver": sol.method,
        "gamma_evaluations": sol.evaluations,
        "gamma_guess": sol.guess,
        "solver_status": "converged",
        "coefficients": (coeffs / sf).tolist(),  # normalised B_l* (Eq. 2.7)
        "scale_factor": sf,
        "profile_time": t_f,
        "t_s": t_s,
        "rho": problem.rho,
        "harmonics": problem.basis.harmonics,
        "frequency_points_rad_s": problem.omega_rad_s.tolist(),
        "weights": problem.weights.tolist(),
        "normalize": problem.normalize,
        **extra,
    }


_TAU_FULL = np.linspace(0.0, 1.0, 2049)


def _peak_velocity(basis, coeffs: np.ndarray) -> float:
    """``max |sum B_l int Phi_l|`` over [0, 1] (dimensionless), grid plus parabola."""
    key = (basis.name, basis.harmonics, "integral")
    if key not in _GRID_CACHE:
        _GRID_CACHE[key] = basis.integral(_TAU_FULL)
    vals = np.abs(_GRID_CACHE[key] @ coeffs)
    k = int(np.argmax(vals))
    if 0 < k < vals.size - 1:
        y0, y1, y2 = vals[k - 1 : k + 2]
        curv = y0 - 2 * y1 + y2
        if curv < 0:
            return float(y1 - 0.125 * (y0 - y2) ** 2 / curv)
    return float(vals[k])


def ramped_sinusoid(
    distance: float,
    a_max: float,
    modes_rad_s: Sequence[float],
    *,
    rho: Optional[float] = None,
    band: Optional[float] = None,
    points: Optional[int] = None,
    harmonics: int = 20,
    solver: str = "robust",
    mode_weights: Optional[Sequence[float]] = None,
    normalize: bool = False,
) -> Profile:
    """One-segment shaped profile from ramped sinusoids (Section 2.3).

    Parameters
    ----------
    distance : float
        Signed travel ``y_f`` in rad; negative gives the mirrored move.
    a_max : float
        Peak acceleration in rad/s^2; the profile attains it exactly.
    modes_rad_s : sequence of float
        Vibration modes in rad/s.
    rho : float, optional
        Spectral weighting factor; default 0.435.
    band, points : optional
        Relative half-width (default 0.10) and count (default 11) of the
        frequency points around each mode.
    harmonics : int
        Number of harmonics ``L`` (default 20).
    solver : {"robust", "thesis"}
        Gamma solver, see the module docstring.
    mode_weights : sequence of float, optional
        One relative penalty weight per mode (thesis Sec. 5.3).
    normalize : bool
        Normalise the spectral term by the bang-bang's (thesis Sec. 5.3).

    Returns
    -------
    Profile
        ``info`` holds ``gamma``, normalised ``coefficients``, ``profile_time``
        and the frequency points.

    Notes
    -----
    ``T_s = 2 sqrt(y_f / a_max)`` (Eq. 2.16), ``T_f = Gamma T_s`` (Eq. 2.17),
    ``Gamma = sqrt(3 SF / sum_l B_l / alpha_l)`` (Eq. 2.18, corrected).  The
    final ``T_f`` is recomputed from the converged coefficients so the move
    ends at ``y_f`` to rounding.

    References
    ----------
    .. [1] Y. Wu, "Command shaping with constrained peak input acceleration to
       minimize residual vibration in a flexible-joint robot", MS thesis,
       Purdue University, 2016, Sec. 2.3.
    .. [2] P. H. Meckl, "Robust motion control of flexible systems using
       feedforward forcing functions", IEEE Trans. Control Syst. Technol., 1994.
    """
    y = v.nonzero("distance", distance)
    a = v.positive("a_max", a_max)
    problem = make_problem("ramped-sinusoid", modes_rad_s, rho, band, points, harmonics, mode_weights, normalize)
    t_s = 2.0 * np.sqrt(abs(y) / a)
    sol, coeffs, sf, t_f = _shape(problem, t_s, solver, _describe("ramped-sinusoid", a, problem.rho))
    basis = problem.basis
    c = a / sf

    def evaluate(t: np.ndarray) -> ProfilePoint:
        second, first, phi = basis.shapes(np.asarray(t, dtype=float) / t_f)
        return ProfilePoint(c * t_f**2 * (second @ coeffs), c * t_f * (first @ coeffs), c * (phi @ coeffs))

    info = _info(problem, sol, coeffs, sf, t_f, t_s)
    prof = Profile("ramped-sinusoid", t_f, abs(y), a, c * t_f * _peak_velocity(basis, coeffs), evaluate, info)
    return prof.scaled(np.sign(y))


def versine(
    distance: float,
    a_max: float,
    modes_rad_s: Sequence[float],
    v_max: Optional[float] = None,
    *,
    rho: Optional[float] = None,
    band: Optional[float] = None,
    points: Optional[int] = None,
    harmonics: int = 20,
    solver: str = "robust",
    mode_weights: Optional[Sequence[float]] = None,
    normalize: bool = False,
) -> Profile:
    """Accelerate / coast / decelerate profile from versines (Section 2.4).

    Parameters
    ----------
    distance : float
        Signed travel ``y_f`` in rad.
    a_max : float
        Peak acceleration in rad/s^2 (attained in both shaped segments).
    modes_rad_s : sequence of float
        Vibration modes in rad/s.
    v_max : float, optional
        Velocity limit in rad/s.  Without it the two segments meet with no coast.
    rho, band, points, harmonics, solver, mode_weights, normalize
        As for :func:`ramped_sinusoid`; defaults ``rho = 2.5``, ``band = 0.05``.

    Notes
    -----
    A segment reaching cruise velocity ``v_c`` lasts ``T_f = Gamma_V T_s`` with
    ``T_s = v_c / a_max`` (Eq. 2.29) and ``Gamma_V = SF / sum B_l`` (Eq. 2.28);
    its mirror decelerates.  The two segments travel ``v_c T_f``; the coast at
    ``v_c`` covers the rest.  When the segments at ``v_c = v_max`` would
    overshoot, ``v_c < v_max`` is found by Brent's method so that
    ``v_c T_f(v_c) = y_f`` (the thesis is silent on this case).
    """
    y = v.nonzero("distance", distance)
    a = v.positive("a_max", a_max)
    vm = None if v_max is None else v.positive("v_max", v_max)
    problem = make_problem("versine", modes_rad_s, rho, band, points, harmonics, mode_weights, normalize)
    context = _describe("versine", a, problem.rho, "" if vm is None else f", v_max={vm:g} rad/s")
    yf = abs(y)

    def segment(v_c: float):
        return _shape(problem, v_c / a, solver, context)

    v_c = vm
    seg = segment(vm) if vm is not None else None
    if seg is None or vm * seg[3] > yf:
        v_c, seg = _cruise_velocity(segment, a, yf, vm, context)
    if vm is not None and _overshoot(problem.basis, seg) * v_c > vm * (1 + 1e-12):
        # f changes sign inside the segment, so v overshoots v_c: lower v_c until max |v| = v_max.
        peak = lambda x: _overshoot(problem.basis, segment(x)) * x - vm  # noqa: E731
        v_c = brentq(peak, 0.5 * vm / _overshoot(problem.basis, seg), v_c, xtol=1e-14, rtol=1e-14)
        seg = segment(v_c)
    sol, coeffs, sf, t_f = seg
    t_coast = max(yf / v_c - t_f, 0.0)
    prof = _versine_profile(problem, coeffs, sf, t_f, t_coast, a, v_c, yf)
    info = _info(problem, sol, coeffs, sf, t_f, v_c / a, cruise_velocity=v_c, coast_time=t_coast, segments=2)
    return Profile(prof.kind, prof.duration, prof.distance, prof.peak_acceleration, prof.peak_velocity, prof.evaluate, info).scaled(
        np.sign(y)
    )


def _overshoot(basis, seg) -> float:
    """``max |v| / v_c`` of one versine segment (1 when its acceleration never changes sign)."""
    coeffs = seg[1]
    return _peak_velocity(basis, coeffs) / float(np.sum(coeffs @ basis.end_velocity()))


def _cruise_velocity(segment, a: float, yf: float, vm: Optional[float], context: str):
    """Find ``v_c`` with ``v_c T_f(v_c) = y_f`` (two segments, no coast)."""
    # Segments scale as T_f ~ v_c, travel ~ v_c^2: bracket from the bang-bang peak velocity.
    v_hi = np.sqrt(a * yf) if vm is None else vm
    while segment(v_hi)[3] * v_hi < yf:
        v_hi *= 1.5
        if v_hi > 1e6:
            raise ShapingError(f"{context}: no cruise velocity reaches the distance {yf:g} rad")
    v_lo = v_hi / 2
    while segment(v_lo)[3] * v_lo > yf:
        v_lo /= 2
    root = brentq(lambda x: segment(x)[3] * x - yf, v_lo, v_hi, xtol=1e-14, rtol=1e-14)
    seg = segment(root)
    if abs(seg[3] * root - yf) <= 1e-12 * yf:
        return root, seg
    # The smallest Gamma root jumped with v_c: bisect, keeping the lower end
    # short of y_f, where the segments plus a short coast are exact.
    seg_lo = segment(v_lo)
    while v_hi - v_lo > 1e-12 * v_hi:
        mid = 0.5 * (v_lo + v_hi)
        seg_mid = segment(mid)
        if seg_mid[3] * mid > yf:
            v_hi = mid
        else:
            v_lo, seg_lo = mid, seg_mid
    return v_lo, seg_lo


def _versine_profile(problem, coeffs, sf, t_f, t_coast, a, v_c, yf) -> Profile:
    basis = problem.basis
    c = a / sf
    t1, t2, t3 = t_f, t_f + t_coast, 2 * t_f + t_coast
    p1 = c * t_f**2 * float(basis.double_integral(np.array(1.0)) @ coeffs)

    def evaluate(t: np.ndarray) -> ProfilePoint:
        t = np.asarray(t, dtype=float)
        acc_seg, dec_seg = t <= t1, t >= t2
        pos = p1 + v_c * (t - t1)  # the coast, overwritten in the shaped segments
        vel = np.full_like(t, v_c)
        acc = np.zeros_like(t)
        if np.any(acc_seg):
            second, first, phi = basis.shapes(t[acc_seg] / t_f)
            pos[acc_seg] = c * t_f**2 * (second @ coeffs)
            vel[acc_seg] = c * t_f * (first @ coeffs)
            acc[acc_seg] = c * (phi @ coeffs)
        if np.any(dec_seg):
            tau = (t[dec_seg] - t2) / t_f
            second, first, phi = basis.shapes(tau)
            pos[dec_seg] = p1 + v_c * t_coast + v_c * t_f * tau - c * t_f**2 * (second @ coeffs)
            vel[dec_seg] = v_c - c * t_f * (first @ coeffs)
            acc[dec_seg] = -c * (phi @ coeffs)
        return ProfilePoint(pos, vel, acc)

    peak_v = c * t_f * _peak_velocity(basis, coeffs)
    return Profile("versine", t3, yf, a, peak_v, evaluate, {})


@dataclass(frozen=True)
class ConvergenceReport:
    """How often each Gamma solver converges over a grid of (a_max, rho)."""

    basis: str
    total: int
    robust_converged: int
    thesis_converged: int
    thesis_by_guess: dict
    thesis_other_root: int  # thesis converged, but not to the smallest fixed point

    @property
    def robust_rate(self) -> float:
        return self.robust_converged / self.total

    @property
    def thesis_rate(self) -> float:
        return self.thesis_converged / self.total


def solver_convergence(
    basis_name: str,
    a_max_values: Sequence[float],
    rho_values: Sequence[float],
    modes_rad_s: Sequence[float],
    distance: float = 6.0,
    v_max: float = 6.0,
) -> ConvergenceReport:
    """Run both Gamma solvers on every (a_max, rho) and count convergence (Sec. 2.3).

    ``T_s`` is Eq. 2.16 for the ramped sinusoid and Eq. 2.29 (at ``v_max``)
    for the versine.
    """
    robust = thesis = other = 0
    by_guess = {g: 0 for g in THESIS_GUESSES}
    for a in a_max_values:
        t_s = 2 * np.sqrt(distance / a) if basis_name == "ramped-sinusoid" else v_max / a
        for rho in rho_values:
            problem = make_problem(basis_name, modes_rad_s, rho, None, None, 20, None, False)
            try:
                ref = solve_gamma(problem, t_s, "robust").gamma
                robust += 1
            except ShapingError:
                ref = None
            try:
                sol = solve_gamma(problem, t_s, "thesis")
            except ShapingError:
                continue
            thesis += 1
            by_guess[sol.guess] += 1
            other += ref is None or abs(sol.gamma - ref) > 1e-4 * ref
    n = len(a_max_values) * len(rho_values)
    return ConvergenceReport(basis_name, n, robust, thesis, by_guess, other)
