"""Speed of one robust time-optimal solve for the thesis move.

Run: python benchmarks/bench_timeoptimal.py [--repeats N] [--skip-baseline] [--sweep N] [--velocity] [--long]

The move: 6 rad, a_max = 6 rad/s^2 (bang-bang exactly 2 s), v_max = 6 rad/s,
modes 3.63 and 16.72 rad/s with damping 0.028 and 0.065, 11 points in +-10 %
of each mode, residual <= 5 % of the bang-bang's, duration on the 2 kHz
controller grid, 2.5 ms acceleration knots.

* fast: the default search (``search="secant"``): a coarse-knot search locates
  the duration, then few warm-started, row-generated highspy LPs on the fine
  knots.
* reference: the previous default (``search="reference"``): regula falsi with
  one full scipy ``linprog`` LP per step.  Timed interleaved with the fast
  path in the same run; wall and CPU (process) time, since the machine is shared.
* baseline: the plain version, once: one variable per 2 kHz controller tick
  and bisection on the duration.
* ``--velocity``: two moves where v_max binds (the LP gains velocity variables
  and links), fast and reference once each.
* ``--long``: a 900 rad move with modes at 3.6, 16 and 41 Hz, 21 points a
  band, with the coarse knots resolving the top band point (the default) and
  without (128 coarse knots over the move, the previous rule), interleaved.
* ``--sweep N``: N random moves (bands, modes, limits): the durations of the
  fast and reference paths must agree (reported as the largest relative gap).

Target: fast median <= 0.2 s.  The figures that matter are the ratios.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

from flexshape.families import _timeoptimal_highs
from flexshape.families.timeoptimal import robust_time_optimal

MOVE = dict(distance=6.0, a_max=6.0, modes_rad_s=(3.63, 16.72), v_max=6.0, zeta=(0.028, 0.065), rate_hz=2000.0)


def _timed(move=MOVE, **options):
    t0, c0 = time.perf_counter(), time.process_time()
    result = robust_time_optimal(**move, **options)
    return time.perf_counter() - t0, time.process_time() - c0, result


def _load() -> str:
    return "load average " + " ".join(f"{x:.2f}" for x in os.getloadavg())


def _sweep(count: int) -> None:
    rng = np.random.default_rng(7)
    worst, t_fast, t_ref = 0.0, 0.0, 0.0
    for i in range(count):
        nm = int(rng.integers(1, 3))
        move = dict(
            distance=float(rng.uniform(0.5, 8.0)),
            a_max=float(rng.uniform(4.0, 40.0)),
            modes_rad_s=tuple(float(w) for w in rng.uniform(3.0, 30.0, nm)),
            zeta=tuple(float(z) for z in rng.uniform(0.0, 0.08, nm)),
            v_max=None if rng.random() < 0.4 else float(rng.uniform(1.0, 8.0)),
            band=(float(rng.uniform(0.02, 0.25)), float(rng.uniform(0.02, 0.25))),
            residual_tol=float(rng.uniform(0.03, 0.3)),
            rate_hz=1000.0,
            knot_dt=5e-3,
        )
        wf, _, f = _timed(move)
        wr, _, r = _timed(move, search="reference")
        gap = abs(f.duration_s - r.duration_s) / r.duration_s
        worst, t_fast, t_ref = max(worst, gap), t_fast + wf, t_ref + wr
        print(f"  move {i}: T fast {f.duration_s:.4f} s, reference {r.duration_s:.4f} s, {wf:.3f} vs {wr:.3f} s wall")
    print(f"sweep: {count} moves, largest duration gap {100 * worst:.4f} %, total {t_fast:.2f} s fast vs {t_ref:.2f} s reference")


VELOCITY_MOVES = (
    dict(distance=6.0, a_max=30.0, modes_rad_s=(3.63, 16.72), zeta=(0.028, 0.065), v_max=3.0),
    dict(distance=1.0, a_max=30.0, modes_rad_s=(3.63, 16.72), v_max=0.25),  # a 4.35 s coast
)


def _velocity() -> None:
    for move in VELOCITY_MOVES:
        wf, cf, f = _timed(move)
        wr, cr, r = _timed(move, search="reference")
        print(
            f"v_max {move['v_max']:g}: fast {wf:.3f} s wall / {cf:.3f} s CPU, reference {wr:.3f} / {cr:.3f} s "
            f"({cr / cf:.1f}x CPU); T {f.duration_s:.4f} vs {r.duration_s:.4f} s, {f.knots} knots"
        )


LONG_MOVE = dict(distance=900.0, a_max=45.0, modes_rad_s=tuple(2 * np.pi * f for f in (3.6, 16.0, 41.0)), points=21)


def _long(repeats: int) -> None:
    """The long move with and without the coarse knots' resolution rule, interleaved."""
    rule = _timeoptimal_highs.COARSE_KNOTS_PER_PERIOD
    times: dict[str, list[float]] = {"resolved": [], "128 knots": []}
    for _ in range(repeats):
        for name, per_period in (("resolved", rule), ("128 knots", 1e-12)):
            _timeoptimal_highs.COARSE_KNOTS_PER_PERIOD = per_period
            try:
                wall, _, res = _timed(LONG_MOVE)
            finally:
                _timeoptimal_highs.COARSE_KNOTS_PER_PERIOD = rule
            times[name].append(wall)
            print(f"  {name:9s}: {wall:6.2f} s wall, T = {res.duration_s:.4f} s, {res.lp_solves} LPs, {res.knots} knots")
    fast, slow = min(times["resolved"]), min(times["128 knots"])
    print(f"long move: resolved {fast:.2f} s, 128 coarse knots {slow:.2f} s (min of {repeats}); ratio {slow / fast:.1f}x")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--skip-baseline", action="store_true")
    parser.add_argument("--sweep", type=int, default=0)
    parser.add_argument("--velocity", action="store_true")
    parser.add_argument("--long", action="store_true", help="also time the 900 rad, three-mode move")
    args = parser.parse_args()
    _timed(), _timed(search="reference")  # warm-up (imports, HiGHS, kernels)
    print(_load())
    fast, ref = [], []
    for _ in range(args.repeats):  # interleaved
        fast.append(_timed())
        ref.append(_timed(search="reference"))
    fw, fc = statistics.median(t for t, _, _ in fast), statistics.median(c for _, c, _ in fast)
    rw, rc = statistics.median(t for t, _, _ in ref), statistics.median(c for _, c, _ in ref)
    f, r = fast[0][2], ref[0][2]
    print(
        f"fast:      median {fw:.3f} s wall, {fc:.3f} s CPU over {args.repeats}; T = {f.duration_s:.4f} s, {f.knots} knots, {f.lp_solves} LPs"
    )
    print(
        f"reference: median {rw:.3f} s wall, {rc:.3f} s CPU over {args.repeats}; T = {r.duration_s:.4f} s, {r.knots} knots, {r.lp_solves} LPs"
    )
    print(
        f"ratio reference / fast: {rw / fw:.1f}x wall, {rc / fc:.1f}x CPU; duration difference {1e3 * (f.duration_s - r.duration_s):+.1f} ms"
    )
    print(f"target fast <= 0.2 s: {'met' if fw <= 0.2 else 'NOT met'} (wall), {'met' if fc <= 0.2 else 'NOT met'} (CPU); {_load()}")
    if not args.skip_baseline:
        slow, _, b = _timed(knot_dt=1.0 / MOVE["rate_hz"], search="bisect")
        print(f"baseline:  {slow:.3f} s (1 solve); T = {b.duration_s:.4f} s, {b.knots} knots, {b.lp_solves} LPs")
    if args.velocity:
        _velocity()
    if args.sweep:
        _sweep(args.sweep)
    if args.long:
        _long(max(1, min(args.repeats, 2)))
    print(_load())


if __name__ == "__main__":
    main()
