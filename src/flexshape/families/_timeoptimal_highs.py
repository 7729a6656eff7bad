"""The farthest-travel LP by row generation and warm starts (highspy).

The same linear program as :func:`flexshape.families._timeoptimal_lp._farthest`
(module docstring of :mod:`flexshape.families.timeoptimal`), solved faster:

* **Row generation.**  Of the ``P`` polygon sides at each band point at most
  one or two bind (those facing the residual's phase); the LP starts with the
  rows of the previous duration and adds, per band point, the most violated
  side until every one of the ``P x points`` rows holds.  The restricted LP
  is a relaxation of the full one, so an optimum that satisfies all rows is
  the full LP's optimum.
* **Warm starts.**  Consecutive durations of the search give nearly the same
  LP; the dual simplex starts from the previous optimal basis (mapped onto the
  new knots when their count changed), usually a few iterations from the
  optimum.
* **Interruptible.**  Each solve runs in HiGHS's solver thread; Ctrl-C cancels
  it within 0.1 s (through :func:`scipy.optimize.linprog` HiGHS swallows SIGINT;
  :func:`flexshape.families._highs_run.run_solve`).

* **Velocity in its own variables.**  The velocity limit is added when it
  binds, as in the reference: when a solution without it exceeds ``v_max``, or
  at once when it surely binds.  The LP then takes the knot velocities ``w`` as
  its columns, with the limit as their bounds and ``x`` as their differences.
  It is the same LP as the reference's ``x`` plus ``w`` with link equalities,
  but with half the columns and no equality rows.  On a long coast it needs
  about 40 times fewer simplex iterations.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from flexshape.families._highs_run import run_solve, stdout_silenced
from flexshape.families._timeoptimal_lp import Report, _lower_bound, _Problem, _Reach, _reported, _residual_rows
from flexshape.validate import InputError

__all__: list[str] = []

#: A basis moves onto a knot count this close (relative); farther, a mapped basis costs more than none.
MAP_KNOTS = 0.1

#: A polygon row violated by more than this (in units of its bound) enters the LP.
ROW_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class _Warm:
    """What one LP hands the next of the same search: its rows and its optimal basis."""

    rows: np.ndarray  # polygon row indices in the model, in model order
    velocity: bool  # the knot-velocity variables and links are in the model
    n: int = 0  # knots of the basis (0: no basis)
    col_status: np.ndarray | None = None
    row_status: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class _Data:
    """The LP at one duration: cost, all polygon rows, the sparse limits."""

    T: float
    n: int
    travel: np.ndarray  # rad per unit x_k
    cost: np.ndarray
    rows: np.ndarray  # (points, n) complex residual rows in units of the tolerance
    sides: int
    jerk_step: float | None  # |x_r - x_{r-1}| bound, or None
    vel_step: float  # h a_max / v_max (0 without a velocity limit)
    lower: float  # lower bound on the knot velocities (0 when monotonic)


def _data(pb: _Problem, T: float) -> _Data:
    """Cost and rows exactly as :func:`flexshape.families._timeoptimal_lp._farthest` builds them."""
    n = max(2, int(np.ceil(T / pb.knot_dt - 1e-9)))
    h = T / n
    travel = h * (T - (np.arange(n) + 0.5) * h) * pb.a_max
    rows = pb.a_max * _residual_rows(T, n, pb.omega, pb.zeta) / pb.tol[:, None]
    jerk = None if pb.jerk is None else pb.jerk * h / pb.a_max
    if pb.monotonic:
        vel_step, lower = h * pb.a_max / (pb.v_max or pb.a_max * T), 0.0
    else:
        vel_step, lower = (0.0 if pb.v_max is None else h * pb.a_max / pb.v_max), -1.0
    return _Data(T, n, travel, travel / np.max(travel), rows, pb.sides, jerk, vel_step, lower)  # cost of largest 1


def _highs():
    """A silent HiGHS instance running the dual simplex without presolve (the reference's method)."""
    import highspy  # lazy: only the time-optimal family solves LPs

    with stdout_silenced():  # the first instance of a process prints HiGHS's banner on stdout, before any option applies
        h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.setOptionValue("presolve", "off")
    h.setOptionValue("solver", "simplex")
    h.setOptionValue("simplex_strategy", 1)  # dual
    h.setOptionValue("primal_feasibility_tolerance", 1e-9)
    h.setOptionValue("dual_feasibility_tolerance", 1e-9)
    return h


def _phases(sides: int) -> np.ndarray:
    """``e^{-j phi_p}`` of the polygon sides, as :func:`flexshape.families._timeoptimal_lp._polygon`."""
    return np.exp(-1j * 2 * np.pi * np.arange(sides) / sides)


def _polygon_rows(d: _Data, idx: np.ndarray, velocity: bool) -> tuple[np.ndarray, np.ndarray]:
    """Rows ``idx = p * points + i`` of the polygon inequalities ``Re(z_i e^{-j phi_p}) <= cos(pi/P)``.

    Over ``x``, or with ``velocity`` over the knot velocities ``w`` (:func:`_model`).
    """
    side, point = np.divmod(idx, d.rows.shape[0])
    A = (d.rows[point] * _phases(d.sides)[side][:, None]).real
    return (_over_w(A, d) if velocity else A), np.full(idx.size, np.cos(np.pi / d.sides))


def _over_w(A: np.ndarray, d: _Data) -> np.ndarray:
    """``A x`` as rows over ``w``: ``x_k = (w_k - w_{k-1}) / vel_step``, ``w_{-1} = w_{n-1} = 0``."""
    return (A[..., :-1] - A[..., 1:]) / d.vel_step


def _violation(d: _Data, x: np.ndarray) -> np.ndarray:
    """``(sides, points)`` excess of every polygon row at ``x`` (positive: violated)."""
    z = d.rows @ x
    return (_phases(d.sides)[:, None] * z[None, :]).real - np.cos(np.pi / d.sides)


def _add_dense_rows(h, A: np.ndarray, upper: np.ndarray) -> None:
    """Append rows ``A v <= upper`` over the first ``A.shape[1]`` columns."""
    k, n = A.shape
    if k == 0:
        return
    starts = (np.arange(k) * n).astype(np.int32)
    index = np.tile(np.arange(n, dtype=np.int32), k)
    h.addRows(k, np.full(k, -np.inf), upper, k * n, starts, index, np.ascontiguousarray(A).ravel())


def _add_sparse_rows(h, M, lower: np.ndarray, upper: np.ndarray) -> None:
    """Append rows ``lower <= M v <= upper`` (``M`` a scipy sparse matrix)."""
    M = M.tocsr()
    h.addRows(M.shape[0], lower, upper, M.nnz, M.indptr[:-1].astype(np.int32), M.indices.astype(np.int32), M.data)


def _model(d: _Data, rows: np.ndarray, velocity: bool):
    """HiGHS model of the farthest-travel LP with the polygon ``rows``.

    Without ``velocity``: columns ``x`` in ``[-1, 1]``; rows: final velocity
    ``sum x = 0``, the jerk rows, the polygon rows.  With ``velocity`` the
    columns are the knot velocities ``w_0..w_{n-2}`` in units of ``v_max``, in
    ``[lower, 1]`` (the limit is a column bound, the final velocity zero by
    construction): ``x_k = (w_k - w_{k-1}) / vel_step``, and ``|x_k| <= 1``
    becomes ``n`` two-entry rows.  The same LP as the reference's velocity
    variables and links, with half the columns and no equality rows.
    """
    import scipy.sparse as sp  # lazy: only the time-optimal family solves LPs

    n = d.n
    h = _highs()
    step = sp.diags([np.ones(n), -np.ones(n)], [0, -1], shape=(n + 1, n))  # (x_r - x_{r-1}), x_{-1} = x_n = 0
    if velocity:
        m = n - 1
        h.addVars(m, np.full(m, d.lower), np.ones(m))
        cost = _over_w(d.travel, d)
        h.changeColsCost(m, np.arange(m, dtype=np.int32), -cost / np.max(np.abs(cost)))
        diff = sp.diags([np.ones(n), -np.ones(n)], [0, -1], shape=(n, m))  # vel_step x = diff @ w
        _add_sparse_rows(h, diff, np.full(n, -d.vel_step), np.full(n, d.vel_step))
        if d.jerk_step is not None:
            _add_sparse_rows(h, step @ diff, np.full(n + 1, -d.jerk_step * d.vel_step), np.full(n + 1, d.jerk_step * d.vel_step))
    else:
        h.addVars(n, -np.ones(n), np.ones(n))
        h.changeColsCost(n, np.arange(n, dtype=np.int32), -d.cost)
        h.addRow(0.0, 0.0, n, np.arange(n, dtype=np.int32), np.ones(n))  # zero final velocity
        if d.jerk_step is not None:
            _add_sparse_rows(h, step, np.full(n + 1, -d.jerk_step), np.full(n + 1, d.jerk_step))
    _add_dense_rows(h, *_polygon_rows(d, rows, velocity))
    return h


def _x(h, d: _Data, velocity: bool) -> np.ndarray:
    """The knot accelerations (units of ``a_max``) of the solved model."""
    v = np.asarray(h.getSolution().col_value)
    if not velocity:
        return v[: d.n]
    return np.diff(np.concatenate([[0.0], v, [0.0]])) / d.vel_step


def _structural_rows(n: int, jerk: bool, velocity: bool) -> list[int]:
    """Sizes of the row blocks before the polygon rows: final velocity or acceleration rows, jerk."""
    return [n if velocity else 1] + ([n + 1] if jerk else [])


def _stretch(status: np.ndarray, size: int) -> np.ndarray:
    """Map a block of basis statuses onto ``size`` entries by normalised position.

    A basic entry stays basic at one of its images only, so the count of basic
    entries does not grow (HiGHS completes an alien basis that is short).
    """
    if status.size == size:
        return status
    src = np.minimum(status.size - 1, ((np.arange(size) + 0.5) * status.size / max(size, 1)).astype(int))
    out = status[src].copy()
    out[np.concatenate([[False], src[1:] == src[:-1]]) & (out == BASIC)] = LOWER
    return out


def _set_basis(h, d: _Data, warm: _Warm) -> None:
    """Start from ``warm``'s optimal basis, mapped onto ``d.n`` knots when their count moved."""
    assert warm.col_status is not None and warm.row_status is not None
    n0, n = warm.n, d.n
    if n == n0:
        h.setBasis(_basis(warm.col_status, warm.row_status))
        return
    cols = _stretch(warm.col_status, n - 1 if warm.velocity else n)
    blocks0 = _structural_rows(n0, d.jerk_step is not None, warm.velocity)
    blocks = _structural_rows(n, d.jerk_step is not None, warm.velocity)
    edges = np.cumsum([0, *blocks0])
    parts = [_stretch(warm.row_status[a:b], s) for a, b, s in zip(edges[:-1], edges[1:], blocks, strict=True)]
    h.setBasis(_basis(cols, np.concatenate([*parts, warm.row_status[edges[-1] :]]), alien=True))


def _statuses(values) -> np.ndarray:
    """HiGHS basis statuses as small integers."""
    return np.array([s.value for s in values], dtype=np.int8)


def _basis(cols: np.ndarray, rows: np.ndarray, alien: bool = False):
    """A HiGHS basis from integer statuses."""
    import highspy  # lazy: as _highs

    table = [highspy.HighsBasisStatus(i) for i in range(5)]
    basis = highspy.HighsBasis()
    basis.col_status = [table[s] for s in cols]
    basis.row_status = [table[s] for s in rows]
    basis.alien = alien
    basis.valid = True
    return basis


BASIC, LOWER = 1, 0  # HighsBasisStatus values


def _farthest_warm(pb: _Problem, T: float, warm: _Warm | None) -> tuple[_Reach, _Warm]:
    """:func:`flexshape.families._timeoptimal_lp._farthest` by row generation from ``warm``.

    Returns the farthest move and what the next LP of the search starts from.
    """
    d = _data(pb, T)
    n, points = d.n, d.rows.shape[0]
    likely = bool(pb.v_max is not None and pb.v_max < np.sqrt(pb.distance * pb.a_max))  # binds for bang-bang
    near = warm is not None and warm.n > 0 and abs(warm.n - n) <= MAP_KNOTS * n
    # a velocity limit that bound at a nearby duration stays (exact either way: the LP only gains a true constraint)
    velocity = pb.monotonic or likely or (near and warm is not None and warm.velocity)
    rows = np.zeros(0, dtype=int) if warm is None else warm.rows
    h = _model(d, rows, velocity)
    if near and warm is not None and warm.velocity == velocity:
        _set_basis(h, d, warm)
    present = np.zeros(d.sides * points, dtype=bool)
    present[rows] = True
    while True:
        run_solve(h, T)
        x = _x(h, d, velocity)
        viol = np.where(present.reshape(d.sides, points), -np.inf, _violation(d, x))
        best = np.argmax(viol, axis=0)
        hit = np.flatnonzero(viol[best, np.arange(points)] > ROW_TOL)
        if hit.size:  # the most violated side of every violated band point enters
            new = best[hit] * points + hit
            _add_dense_rows(h, *_polygon_rows(d, new, velocity))
            present[new] = True
            rows = np.concatenate([rows, new])
            continue
        if velocity or pb.v_max is None or np.max(np.abs(np.cumsum(x))) * d.vel_step <= 1 + 1e-9:
            break
        h, velocity = _model(d, rows, True), True  # the velocity limit binds: over the knot velocities (no basis)
    basis = h.getBasis()
    out = _Warm(rows, velocity, n, _statuses(basis.col_status), _statuses(basis.row_status))
    return _Reach(T, x, float(d.travel @ x)), out


#: Knots of the coarse search that locates the duration before the fine LPs.
COARSE_KNOTS = 128

#: Fewest coarse knots per period of the highest band point.  Coarser knots alias the mode: ``d_max(T)``
#: then jumps by 2x between neighbouring ticks, and the coarse search lands far from the fine optimum.
COARSE_KNOTS_PER_PERIOD = 8


def _search_warm(pb: _Problem, rate: float, coarse_knots: int = COARSE_KNOTS, report: Report | None = None) -> tuple[_Reach, int, int]:
    """As :func:`flexshape.families._timeoptimal_lp._search` (same result), in fewer and cheaper LPs.

    A search on a coarse knot grid (``coarse_knots`` knots over the unconstrained duration, or
    :data:`COARSE_KNOTS_PER_PERIOD` per period of the highest band point if that is finer; LPs of
    a few ms) locates the duration and the local exponent of ``d_max ~ T^p``; the
    fine search starts there and usually needs two warm-started LPs: the
    shortest feasible tick and the infeasible one before it.  ``report`` is
    told of every LP, coarse and fine.
    """
    lb = _lower_bound(pb.distance, pb.a_max, pb.v_max)
    lb_tick = max(1, int(np.floor(lb * rate)))
    start, slope, solves, warm = None, None, 0, _Warm(np.zeros(0, dtype=int), False)
    coarse_dt = min(lb / coarse_knots, 2.0 * np.pi / (COARSE_KNOTS_PER_PERIOD * float(np.max(pb.omega))))
    if coarse_dt > 2 * pb.knot_dt:  # skipped when the fine grid is hardly finer
        coarse = replace(pb, knot_dt=coarse_dt)
        (r_c, _, slope, n_c, warm_c) = _ticks(coarse, rate, lb, lb_tick, None, None, None, report)
        start, solves, warm = round(r_c.T * rate), n_c, warm_c
    reach, lower, _, n_f, _ = _ticks(pb, rate, lb, lb_tick, start, slope, warm, report)
    return reach, lower, solves + n_f


#: First guess of the exponent ``p`` in ``d_max ~ T^p`` near the optimum (2 for the bang-bang alone).
EXPONENT = 4.0


def _ticks(
    pb: _Problem,
    rate: float,
    lb: float,
    lb_tick: int,
    start: int | None,
    slope: float | None,
    warm: _Warm | None,
    report: Report | None = None,
) -> tuple[_Reach, int, float | None, int, _Warm]:
    """Smallest tick with ``d_max >= |y_f|``, from ``start`` (or the unconstrained duration's tick).

    Regula falsi (Illinois) on ``log(d_max / |y_f|)`` against ``log k``, where
    ``d_max`` is close to a power of the duration; before a bracket is known it
    steps by the local exponent ``slope`` (overshooting a little from above, to
    bracket at once).  Returns ``(reach, largest infeasible tick, exponent,
    solves, warm)``.
    """
    y, dt = pb.distance, 1.0 / rate
    lo = hi = None
    f_lo = f_hi = 0.0
    r_hi = None
    side, solves, last = 0, 0, None
    k = lb_tick if start is None else start
    while True:
        if k * dt > 20 * lb:
            raise InputError("no profile within 20x the unconstrained duration meets residual_tol; loosen it")
        r, warm = _farthest_warm(pb, k * dt, warm)
        r, solves = _reported(r, report), solves + 1
        f = float(np.log(max(r.d_max, 1e-300) / y))
        if last is not None and last[0] != k and (f - last[1]) / np.log(k / last[0]) > 0:
            slope = (f - last[1]) / float(np.log(k / last[0]))
        last = (k, f)
        if f >= 0:
            hi, r_hi, f_hi = k, r, f
            f_lo = f_lo / 2 if side == +1 else f_lo  # Illinois: halve the stale end
            side = +1
            if k == lb_tick:  # the unconstrained optimum already meets the tolerance
                return r, k - 1, slope, solves, warm
        else:
            lo, f_lo = k, f
            f_hi = f_hi / 2 if side == -1 else f_hi
            side = -1
        p = EXPONENT if slope is None else slope
        if lo is not None and hi is not None:
            if hi - lo <= 1:
                assert r_hi is not None
                return r_hi, lo, slope, solves, warm
            u = np.log(lo) + np.log(hi / lo) * (-f_lo) / (f_hi - f_lo)
            k = min(max(round(float(np.exp(u))), lo + 1), hi - 1)
        elif hi is not None:
            k = max(lb_tick, min(hi - 1, int(np.floor(hi * np.exp(-1.1 * f_hi / p)))))
        else:
            assert lo is not None
            k = min(int(np.ceil(lo * 1.5)), max(lo + 1, int(np.ceil(lo * np.exp(-f_lo / p)))))
