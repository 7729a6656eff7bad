"""Speed of one robust time-optimal solve for the thesis move (about 2 s).

Run: python benchmarks/bench_timeoptimal.py [--repeats N] [--skip-baseline]

The move: 6 rad, a_max = 6 rad/s^2 (bang-bang exactly 2 s), v_max = 6 rad/s,
modes 3.63 and 16.72 rad/s with damping 0.028 and 0.065, 11 points in +-10 %
of each mode, residual <= 5 % of the bang-bang's, duration on the 2 kHz
controller grid.

* fast: the default solver (2.5 ms acceleration knots, secant search on the
  duration, lazy velocity constraints).
* baseline: the plain version, measured in the same run: one variable per
  2 kHz controller tick and bisection on the duration.

Target: fast median <= 2 s.  The figure that matters is the ratio.
"""

from __future__ import annotations

import argparse
import statistics
import time

from flexshape.families.timeoptimal import robust_time_optimal

MOVE = dict(distance=6.0, a_max=6.0, modes_rad_s=(3.63, 16.72), v_max=6.0, zeta=(0.028, 0.065), rate_hz=2000.0)


def _timed(**options):
    t0 = time.perf_counter()
    result = robust_time_optimal(**MOVE, **options)
    return time.perf_counter() - t0, result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--skip-baseline", action="store_true")
    args = parser.parse_args()
    _timed()  # warm-up (imports, HiGHS)
    runs = [_timed() for _ in range(args.repeats)]
    fast = statistics.median(t for t, _ in runs)
    r = runs[0][1]
    print(f"fast:     median {fast:.3f} s over {args.repeats} solves; T = {r.duration_s:.4f} s, {r.knots} knots, {r.lp_solves} LPs")
    if args.skip_baseline:
        return
    slow, b = _timed(knot_dt=1.0 / MOVE["rate_hz"], search="bisect")
    print(f"baseline: {slow:.3f} s (1 solve); T = {b.duration_s:.4f} s, {b.knots} knots, {b.lp_solves} LPs")
    print(f"ratio baseline / fast: {slow / fast:.1f}x; duration difference {1e3 * (r.duration_s - b.duration_s):+.1f} ms")
    print(f"target fast <= 2 s: {'met' if fast <= 2.0 else 'NOT met'}")


if __name__ == "__main__":
    main()
