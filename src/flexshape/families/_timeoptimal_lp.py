"""The linear programs behind :func:`flexshape.families.timeoptimal.robust_time_optimal`.

For a fixed duration ``T`` one HiGHS LP finds the farthest rest-to-rest
travel ``d_max(T)`` under the acceleration, velocity, slew and band-residual
constraints (:func:`_farthest`); :func:`_search` finds the shortest ``T`` on
the controller grid with ``d_max(T) >= |y_f|``.  The formulation is in the
docstring of :mod:`flexshape.families.timeoptimal`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from flexshape._interrupt import interruptible
from flexshape.families.elementary import bang_bang_duration, trapezoid
from flexshape.validate import InputError

__all__: list[str] = []

#: What a search tells of each LP it solves: the duration tried (s), its knots, the farthest travel (rad).
Report = Callable[[float, int, float], None]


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
    v_max: float | None  # rad/s
    jerk: float | None  # rad/s^3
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
    import scipy.sparse as sp  # lazy: only the time-optimal family solves LPs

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
    import scipy.sparse as sp  # lazy: only the time-optimal family solves LPs
    from scipy.optimize import linprog  # lazy: as scipy.sparse

    n = cost.size
    nv = n - 1 if vel_step > 0 else 0
    A_ub = sp.vstack([sp.csr_matrix(A) for A, _ in ub])
    A_eq = sp.csr_matrix(np.ones((1, n)))
    if nv:
        A_ub = sp.hstack([A_ub, sp.csr_matrix((A_ub.shape[0], nv))])
        link = sp.hstack([-vel_step * sp.eye(nv, n), sp.diags([np.ones(nv), -np.ones(nv - 1)], [0, -1])])
        A_eq = sp.vstack([sp.hstack([A_eq, sp.csr_matrix((1, nv))]), link])
    res = interruptible(  # one HiGHS solve takes seconds: Ctrl-C must not wait for it
        linprog,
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


def _lower_bound(distance: float, a_max: float, v_max: float | None) -> float:
    """Duration of the unconstrained time-optimal move (bang-bang or trapezoid)."""
    if v_max is None:
        return bang_bang_duration(distance, a_max)
    return trapezoid(distance, a_max, v_max).duration


def _reported(reach: _Reach, report: Report | None) -> _Reach:
    """``reach``, after telling ``report`` of it (duration, knots, farthest travel)."""
    if report is not None:
        report(reach.T, reach.x.size, reach.d_max)
    return reach


def _search(pb: _Problem, rate: float, search: str, report: Report | None = None) -> tuple[_Reach, int, int]:
    """Smallest tick count ``k`` with ``d_max(k / rate) >= |y_f|``; returns (reach, k_infeasible, solves).

    ``search = "secant"`` uses regula falsi (Illinois variant) on ``d_max(T)``,
    rounded to ticks; ``"bisect"`` halves the bracket.  Both stop when the
    bracket is one tick wide, so the result is the same.  ``report`` is told
    of every LP.
    """
    dt, y = 1.0 / rate, pb.distance
    lo = max(1, int(np.floor(_lower_bound(pb.distance, pb.a_max, pb.v_max) * rate)))
    farthest = lambda T: _reported(_farthest(pb, T), report)  # noqa: E731
    r_lo = farthest(lo * dt)
    solves = 1
    if r_lo.d_max >= y:  # the unconstrained optimum already meets the tolerance
        return r_lo, lo - 1, solves
    hi = int(np.ceil(lo * 1.2))
    r_hi = farthest(hi * dt)
    solves += 1
    while r_hi.d_max < y:
        lo, r_lo, hi = hi, r_hi, int(np.ceil(hi * 1.5))
        if hi * dt > 20 * _lower_bound(pb.distance, pb.a_max, pb.v_max):
            raise InputError("no profile within 20x the unconstrained duration meets residual_tol; loosen it")
        r_hi, solves = farthest(hi * dt), solves + 1
    f_lo, f_hi, side = r_lo.d_max - y, r_hi.d_max - y, 0
    while hi - lo > 1:
        if search == "secant":
            k = round(lo + (hi - lo) * (-f_lo) / (f_hi - f_lo))
            k = min(max(k, lo + 1), hi - 1)
        else:
            k = (lo + hi) // 2
        r, solves = farthest(k * dt), solves + 1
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
