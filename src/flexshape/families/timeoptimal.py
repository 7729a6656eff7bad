"""The robust time-optimal profile: the shortest move that leaves little vibration.

The acceleration is piecewise constant on ``N`` equal knots over ``[0, T]``
(``u_k = a_max x_k``, ``h = T / N``).  For a fixed duration ``T`` one linear
program finds the *farthest* rest-to-rest travel ``d_max(T)``: maximize the
final position ``sum_k h (T - m_k) a_max x_k`` (``m_k`` the knot mid-points,
exact) subject to

* ``|x_k| <= 1`` (peak acceleration);
* zero final velocity ``sum_k x_k = 0`` (exact);
* optionally ``|v| <= v_max`` at the knots (exact: the velocity is piecewise
  linear), through velocity variables so the matrix stays sparse;
* optionally an acceleration slew limit ``|x_{k+1} - x_k| <= jerk h / a_max``
  (with ``x_{-1} = x_N = 0``): the jerk of the knot values' linear interpolant;
* for every frequency point ``omega_i`` of every mode band, the residual of
  :mod:`flexshape.families.sensitivity`, ``(omega_i^2 / omega_d,i) |sum_k x_k G_ik| a_max``
  with ``G_ik = int_{knot k} exp(lambda_i (T - tau)) d tau`` (exact), bounded
  by ``tol_i``.  The disc ``|z| <= tol`` is replaced by the inscribed regular
  ``P``-gon ``Re(z e^{-j 2 pi p / P}) <= tol cos(pi / P)``, ``p = 0..P-1``, so
  the magnitude bound holds exactly (conservative by at most ``1 - cos(pi/P)``).

The tolerance is relative: ``tol_i = residual_tol * ref_m / w_m`` where
``ref_m`` is the largest residual of the bang-bang move at the same distance
and ``a_max`` over mode ``m``'s band (:func:`flexshape.robustness.reference_level`)
and ``w_m`` the mode's weight.  ``residual_tol = 0.05`` thus guarantees at
most 5 % of the bang-bang's worst vibration at every band point.

The constraints are convex, symmetric and homogeneous, so the target
``|y_f|`` is feasible at ``T`` exactly when ``d_max(T) >= |y_f|``.  The
shortest such ``T`` on the controller grid (multiples of ``1 / rate_hz``) is
found by regula falsi on ``d_max(T) - |y_f|`` (or bisection), each step one
HiGHS dual-simplex solve (:func:`scipy.optimize.linprog`); the farthest move
is then scaled down to the target.

References
----------
.. [1] T. Singh and S. R. Vadali, "Robust time-optimal control: frequency
   domain approach," J. Guidance, Control, and Dynamics 17(2), 346-353, 1994.
.. [2] L. Y. Pao and W. E. Singhose, "Robust minimum time control of flexible
   structures," Automatica 34(2), 229-236, 1998.
.. [3] Q. Huangfu and J. A. J. Hall, "Parallelizing the dual revised simplex
   method," Math. Prog. Comp. 10, 119-142, 2018 (HiGHS).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional, Sequence

import numpy as np
import scipy.sparse as sp
from scipy.optimize import linprog

from flexshape import validate as v
from flexshape.profile import Profile, from_piecewise_acceleration
from flexshape.families.elementary import bang_bang_duration, trapezoid
from flexshape.families.sensitivity import reference_level, residual_acceleration
from flexshape.validate import InputError

__all__ = ["RobustBands", "TimeOptimalResult", "robust_time_optimal", "band_frequencies", "band_peaks"]


@dataclass(frozen=True)
class RobustBands:
    """The frequency points the residual constraint must hold at.

    Attributes
    ----------
    modes_rad_s : tuple of float
        Modelled natural frequencies, rad/s.
    zetas : tuple of float
        Damping ratio per mode.
    below, above : float
        Band extent below and above each mode as fractions (0.10 and 0.10 =
        +-10 %, as the thesis's ramped sinusoid).
    points : int
        Equally spaced points per band (11 in the thesis).
    weights : tuple of float
        Per-mode weights; mode ``m``'s tolerance is divided by ``w_m``.
    """

    modes_rad_s: tuple[float, ...]
    zetas: tuple[float, ...]
    below: float = 0.10
    above: float = 0.10
    points: int = 11
    weights: tuple[float, ...] = ()

    def frequencies(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(omega_rad_s, zeta, mode_index)`` of every point, flattened."""
        r = np.linspace(1 - self.below, 1 + self.above, self.points)
        omega = np.outer(self.modes_rad_s, r)
        zeta = np.repeat(self.zetas, self.points)
        mode = np.repeat(np.arange(len(self.modes_rad_s)), self.points)
        return omega.ravel(), zeta, mode


@dataclass(frozen=True, eq=False)
class TimeOptimalResult:
    """Outcome of :func:`robust_time_optimal`.

    Attributes
    ----------
    profile : Profile
        The shortest feasible profile (``kind = "time-optimal"``).
    duration_s : float
        Its duration (a multiple of the controller period).
    lower_bound_s : float
        The largest duration proven infeasible by the bisection (or the
        unconstrained bang-bang/trapezoid duration).
    knots : int
        Number of piecewise-constant acceleration pieces.
    lp_solves : int
        Number of LPs solved.
    band_residual : ndarray
        Exact residual at every band point divided by its tolerance (<= 1).
    """

    profile: Profile
    duration_s: float
    lower_bound_s: float
    knots: int
    lp_solves: int
    band_residual: np.ndarray = field(repr=False)


def band_frequencies(modes_rad_s: Sequence[float], band: float | Sequence[float] = 0.10, points: int = 11) -> np.ndarray:
    """The ``points`` equally spaced frequencies of each mode's band, flattened (see ``band``)."""
    below, above = _band_extent(band)
    return RobustBands(tuple(modes_rad_s), (0.0,) * len(modes_rad_s), below, above, points).frequencies()[0]


def band_peaks(
    profile: Profile,
    a_max: float,
    modes_rad_s: Sequence[float],
    zeta: Sequence[float] | float = 0.0,
    band: float | Sequence[float] = 0.10,
    points: int = 11,
) -> np.ndarray:
    """Per mode, the largest residual of ``profile`` over the band points, in units of ``residual_tol``.

    That is, the residual divided by the reference level
    :func:`robust_time_optimal` uses for a move of the same distance at
    ``a_max`` (the bang-bang's worst residual in the band).  Passing the
    result as ``residual_tol`` (same ``a_max``, bands and damping) asks for the
    shortest profile whose worst residual in every band is no larger than
    ``profile``'s.
    """
    modes = v.positive_array("modes_rad_s", modes_rad_s)
    z = _per_mode("zeta", zeta, modes.size, v.nonnegative)
    below, above = _band_extent(band)
    omega, zz, mode = RobustBands(tuple(modes), tuple(z), below, above, v.positive_int("points", points)).frequencies()
    peaks = []
    for m in range(modes.size):
        w = omega[mode == m]
        level = reference_level(profile.distance, v.positive("a_max", a_max), w, z[m])
        peaks.append(float(np.max(residual_acceleration(profile, w, z[m]))) / level)
    return np.array(peaks)


def _band_extent(band) -> tuple[float, float]:
    """``band`` as ``(below, above)``: one fraction for both, or a pair."""
    pair = np.atleast_1d(np.asarray(band, dtype=float))
    if pair.size == 1:
        pair = np.repeat(pair, 2)
    if pair.size != 2:
        raise InputError(f"band must be one fraction or a (below, above) pair, got {band!r}")
    return v.open_unit("band", pair[0]), v.nonnegative("band", pair[1])


def _residual_rows(T: float, n: int, omega: np.ndarray, zeta: np.ndarray) -> np.ndarray:
    """Complex ``(omega^2/omega_d) G_ik`` for knots of width ``T/n`` (module docstring)."""
    h = T / n
    wd = omega * np.sqrt(1 - zeta**2)
    lam = (-zeta * omega + 1j * wd)[:, None]
    start = np.arange(n)[None, :] * h
    G = np.exp(lam * (T - start)) * (1 - np.exp(-lam * h)) / lam
    return (omega**2 / wd)[:, None] * G


def _polygon(rows: np.ndarray, tol: np.ndarray, sides: int) -> tuple[np.ndarray, np.ndarray]:
    """Inequalities ``Re(z e^{-j phi_p}) <= tol cos(pi/P)`` for every row ``z``."""
    phi = 2 * np.pi * np.arange(sides) / sides
    A = np.concatenate([(rows * np.exp(-1j * p)).real for p in phi])
    b = np.tile(tol * np.cos(np.pi / sides), sides)
    return A, b


@dataclass(frozen=True)
class _Problem:
    """Everything except the duration: limits and scaled tolerances."""

    distance: float  # |y_f|, rad
    a_max: float  # rad/s^2
    v_max: Optional[float]  # rad/s
    jerk: Optional[float]  # rad/s^3
    omega: np.ndarray  # band points, rad/s
    zeta: np.ndarray
    tol: np.ndarray  # residual bound per band point, rad/s^2
    knot_dt: float  # s
    sides: int
    monotonic: bool = False  # forbid velocity reversal


@dataclass(frozen=True, eq=False)
class _Reach:
    """The farthest rest-to-rest move of duration ``T``: ``x`` reaches ``d_max`` rad."""

    T: float
    x: np.ndarray
    d_max: float


def _farthest(pb: _Problem, T: float) -> _Reach:
    """Maximize the travel at duration ``T`` under all constraints (HiGHS LPs).

    The constraints are symmetric, convex and scale-invariant downwards, so
    every travel in ``[0, d_max]`` is feasible at ``T``: feasibility of the
    target is ``d_max >= |y_f|``.  The velocity limit is added only when the
    solution without it exceeds ``v_max`` (or at once when ``v_max`` is below
    the bang-bang's peak velocity ``sqrt(d a_max)``): then through knot velocities
    ``w_k = w_{k-1} + h a_max x_{k-1} / v_max`` bounded by 1 (exact, since the
    velocity is piecewise linear between knots; sparse).
    """
    n = max(2, int(np.ceil(T / pb.knot_dt - 1e-9)))
    h = T / n
    travel = h * (T - (np.arange(n) + 0.5) * h) * pb.a_max  # rad per unit x_k
    rows = pb.a_max * _residual_rows(T, n, pb.omega, pb.zeta) / pb.tol[:, None]
    ub = [_polygon(rows, np.ones(pb.tol.size), pb.sides)]
    if pb.jerk is not None:
        D = sp.diags([np.ones(n), -np.ones(n)], [0, -1], shape=(n + 1, n))
        step = np.full(n + 1, pb.jerk * h / pb.a_max)
        ub += [(D, step), (-D, step)]
    cost = travel / (pb.a_max * T**2)
    if pb.monotonic:  # velocity >= 0 throughout; a_max T never binds as an upper bound
        x = _max_travel(cost, ub, h * pb.a_max / (pb.v_max or pb.a_max * T), T, lower=0.0)
        return _Reach(T, x, float(travel @ x))
    vel_step = 0.0 if pb.v_max is None else h * pb.a_max / pb.v_max
    likely = pb.v_max is not None and pb.v_max < np.sqrt(pb.distance * pb.a_max)  # binds for bang-bang
    x = _max_travel(cost, ub, vel_step if likely else 0.0, T)
    if not likely and pb.v_max is not None and np.max(np.abs(np.cumsum(x))) * vel_step > 1 + 1e-9:
        x = _max_travel(cost, ub, vel_step, T)
    return _Reach(T, x, float(travel @ x))


def _max_travel(cost: np.ndarray, ub: list, vel_step: float, T: float, lower: float = -1.0) -> np.ndarray:
    """One LP: maximize ``cost @ x``, ``|x| <= 1``, zero final velocity, ``ub`` rows.

    With ``vel_step > 0`` the knot velocities (in units of v_max) are extra
    variables in ``[lower, 1]`` linked by ``w_k - w_{k-1} - vel_step x_{k-1} = 0``.
    """
    n = cost.size
    nv = n - 1 if vel_step > 0 else 0
    A_ub = sp.vstack([sp.csr_matrix(A) for A, _ in ub])
    A_eq = sp.csr_matrix(np.ones((1, n)))
    if nv:
        A_ub = sp.hstack([A_ub, sp.csr_matrix((A_ub.shape[0], nv))])
        link = sp.hstack([-vel_step * sp.eye(nv, n), sp.diags([np.ones(nv), -np.ones(nv - 1)], [0, -1])])
        A_eq = sp.vstack([sp.hstack([A_eq, sp.csr_matrix((1, nv))]), link])
    res = linprog(
        -np.concatenate([cost, np.zeros(nv)]),
        A_ub=A_ub.tocsr(),
        b_ub=np.concatenate([b for _, b in ub]),
        A_eq=A_eq.tocsr(),
        b_eq=np.zeros(A_eq.shape[0]),
        bounds=[(-1.0, 1.0)] * n + [(lower, 1.0)] * nv,
        method="highs-ds",
        options={"presolve": False},
    )
    if res.status != 0:
        raise RuntimeError(f"HiGHS failed at T = {T:g} s: {res.message}")
    return res.x[:n]


def _polish(x: np.ndarray, A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Clip to ``[-1, 1]`` and satisfy the end conditions ``A x = b`` to rounding.

    The correction is the least-norm step on the unsaturated knots; it is of
    the order of the solver's feasibility tolerance.
    """
    x = np.clip(x, -1.0, 1.0)
    free = np.abs(x) < 1 - 1e-6
    Af = A[:, free]
    x[free] += Af.T @ np.linalg.solve(Af @ Af.T, b - A @ x)
    return x


def _lower_bound(distance: float, a_max: float, v_max: Optional[float]) -> float:
    """Duration of the unconstrained time-optimal move (bang-bang or trapezoid)."""
    if v_max is None:
        return bang_bang_duration(distance, a_max)
    return trapezoid(distance, a_max, v_max).duration


def robust_time_optimal(
    distance: float,
    a_max: float,
    modes_rad_s: Sequence[float],
    *,
    v_max: Optional[float] = None,
    jerk: Optional[float] = None,
    zeta: Sequence[float] | float = 0.0,
    band: float | Sequence[float] = 0.10,
    points: int = 11,
    residual_tol: float | Sequence[float] = 0.05,
    mode_weights: Optional[Sequence[float]] = None,
    rate_hz: float = 2000.0,
    knot_dt: float = 2.5e-3,
    sides: int = 8,
    search: str = "secant",
    monotonic: bool = False,
) -> TimeOptimalResult:
    """The shortest piecewise-constant acceleration with bounded residual in every band.

    Parameters
    ----------
    distance : float
        Signed travel, rad.
    a_max : float
        Acceleration limit, rad/s^2.
    modes_rad_s : sequence of float
        Modelled natural frequencies, rad/s.
    v_max : float, optional
        Velocity limit, rad/s.
    jerk : float, optional
        Acceleration slew limit, rad/s^3 (module docstring).
    zeta : float or sequence
        Damping ratio per mode (or one for all).
    band : float or (float, float)
        Band extent as a fraction of each mode: ``0.1`` is +-10 %; a pair
        ``(below, above)`` gives an asymmetric band, e.g. ``(0.2, 0.05)``
        for a payload that can only lower the frequency.
    points : int
        Equally spaced frequencies per band.
    residual_tol : float or sequence of float
        Allowed residual as a fraction of the bang-bang's worst residual in the
        band (module docstring); one value, or one per mode (e.g. from
        :func:`band_peaks` of another profile, to get the shortest profile at
        least as robust as it in every band).
    mode_weights : sequence of float, optional
        Per-mode weights (default all 1); a weight of 2 halves that mode's tolerance.
    rate_hz : float
        Controller rate; the duration is a multiple of ``1 / rate_hz``.
    knot_dt : float
        Target width of the acceleration pieces in s (the decision grid);
        ``1 / rate_hz`` puts one variable per controller tick.
    sides : int
        Polygon sides ``P >= 4`` approximating each magnitude bound.
    search : {"secant", "bisect"}
        Root search on the duration (see :func:`_search`); same result,
        ``"bisect"`` needs more LP solves.
    monotonic : bool
        Forbid velocity reversal (``v >= 0`` at every knot for a positive
        move): the unconstrained optimum may back up briefly.

    Returns
    -------
    TimeOptimalResult

    Raises
    ------
    InputError
        For bad inputs, or when no profile up to 20 times the unconstrained
        (bang-bang or trapezoid) duration satisfies the tolerance.
    """
    y = v.nonzero("distance", distance)
    a = v.positive("a_max", a_max)
    modes = v.positive_array("modes_rad_s", modes_rad_s)
    vm = None if v_max is None else v.positive("v_max", v_max)
    jk = None if jerk is None else v.positive("jerk", jerk)
    z = _per_mode("zeta", zeta, modes.size, v.nonnegative)
    if np.any(z >= 1):
        raise InputError(f"zeta must be < 1, got {float(np.max(z)):g}")
    w = _per_mode("mode_weights", 1.0 if mode_weights is None else mode_weights, modes.size, v.positive)
    below, above = _band_extent(band)
    npts = v.positive_int("points", points)
    tol_frac = _per_mode("residual_tol", residual_tol, modes.size, v.positive)
    rate = v.positive("rate_hz", rate_hz)
    kdt = v.positive("knot_dt", knot_dt)
    if not isinstance(sides, (int, np.integer)) or sides < 4:
        raise InputError(f"sides must be an integer >= 4, got {sides!r}")
    bands = RobustBands(tuple(modes), tuple(z), below, above, npts, tuple(w))
    omega, zz, mode = bands.frequencies()
    ref = np.array([reference_level(y, a, omega[mode == m], z[m]) for m in range(modes.size)])
    tol = tol_frac[mode] * ref[mode] / w[mode]
    if search not in ("secant", "bisect"):
        raise InputError(f"search must be 'secant' or 'bisect', got {search!r}")
    pb = _Problem(abs(y), a, vm, jk, omega, zz, tol, max(kdt, 1 / rate), int(sides), bool(monotonic))
    reach, lower, solves = _search(pb, rate, search)
    return _result(pb, reach, lower, rate, solves, y)


def _per_mode(name: str, value, n: int, check) -> np.ndarray:
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if arr.size == 1:
        arr = np.full(n, arr[0])
    if arr.size != n:
        raise InputError(f"{name} needs one value per mode ({n}), got {arr.size}")
    return np.array([check(name, x) for x in arr])


def _search(pb: _Problem, rate: float, search: str) -> tuple[_Reach, int, int]:
    """Smallest tick count ``k`` with ``d_max(k / rate) >= |y_f|``; returns (reach, k_infeasible, solves).

    ``search = "secant"`` uses regula falsi (Illinois variant) on ``d_max(T)``,
    rounded to ticks; ``"bisect"`` halves the bracket.  Both stop when the
    bracket is one tick wide, so the result is the same.
    """
    dt, y = 1.0 / rate, pb.distance
    lo = max(1, int(np.floor(_lower_bound(pb.distance, pb.a_max, pb.v_max) * rate)))
    r_lo = _farthest(pb, lo * dt)
    solves = 1
    if r_lo.d_max >= y:  # the unconstrained optimum already meets the tolerance
        return r_lo, lo - 1, solves
    hi = int(np.ceil(lo * 1.2))
    r_hi = _farthest(pb, hi * dt)
    solves += 1
    while r_hi.d_max < y:
        lo, r_lo, hi = hi, r_hi, int(np.ceil(hi * 1.5))
        if hi * dt > 20 * _lower_bound(pb.distance, pb.a_max, pb.v_max):
            raise InputError("no profile within 20x the unconstrained duration meets residual_tol; loosen it")
        r_hi, solves = _farthest(pb, hi * dt), solves + 1
    f_lo, f_hi, side = r_lo.d_max - y, r_hi.d_max - y, 0
    while hi - lo > 1:
        if search == "secant":
            k = int(round(lo + (hi - lo) * (-f_lo) / (f_hi - f_lo)))
            k = min(max(k, lo + 1), hi - 1)
        else:
            k = (lo + hi) // 2
        r, solves = _farthest(pb, k * dt), solves + 1
        f = r.d_max - y
        if f >= 0:
            hi, r_hi, f_hi = k, r, f
            f_lo = f_lo / 2 if side == +1 else f_lo  # Illinois: halve the stale end
            side = +1
        else:
            lo, f_lo = k, f
            f_hi = f_hi / 2 if side == -1 else f_hi
            side = -1
    return r_hi, lo, solves


def _result(pb: _Problem, reach: _Reach, lower_ticks: int, rate: float, solves: int, y: float) -> TimeOptimalResult:
    """Scale the farthest move down to the target travel and wrap it as a profile."""
    T, n = reach.T, reach.x.size
    h = T / n
    mid = (np.arange(n) + 0.5) * h
    ends = np.vstack([np.full(n, h / T), (h / T) * (1 - mid / T)])
    x = _polish(reach.x * (pb.distance / reach.d_max), ends, np.array([0.0, pb.distance / (pb.a_max * T**2)]))
    knots = np.linspace(0.0, T, n + 1)
    band = np.abs(_residual_rows(T, n, pb.omega, pb.zeta) @ (pb.a_max * x)) / pb.tol
    info = {
        "breaks": knots,
        "knot_dt_s": h,
        "lp_solves": solves,
        "lower_bound_s": lower_ticks / rate,
        "band_residual_max": float(np.max(band)),  # residual / tolerance, <= 1
    }
    prof = from_piecewise_acceleration("time-optimal", knots, (pb.a_max * x)[None, :], info)
    return TimeOptimalResult(prof.scaled(np.sign(y)), T, lower_ticks / rate, n, solves, band)
