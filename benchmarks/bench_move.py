"""Speed of a blended, shaped path: 6 axes through 20 waypoints, sampled at 1 kHz, against a plain chained Ruckig path in the same run.

Run: python benchmarks/bench_move.py [--repeats N]

flexshape: plan the chained Ruckig path (intermediate velocities chosen per
axis), read it back as exact constant-jerk pieces, convolve it with a ZVD
shaper for two modes (9 impulses), find the closest approach to every
waypoint, and sample position, velocity, acceleration and jerk at 1 kHz.
Target: <= 50 ms.

Baseline ("plain"): the same chained segments planned by Ruckig and sampled
the usual way, ``Trajectory.at_time`` once per controller tick, unshaped and
without the deviation search.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from flexshape.motion.blend import intermediate_velocities
from flexshape.motion.waypoints import blended

AXES, WAYPOINTS, RATE = 6, 20, 1000.0
MODES, ZETAS = [3.63, 16.72], [0.02, 0.05]
A_MAX, V_MAX, J_MAX = 20.0, 3.0, 200.0


def _points(seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.cumsum(rng.normal(size=(WAYPOINTS, AXES)), axis=0)


def _flexshape(points: np.ndarray):
    path = blended(points, A_MAX, v_max=V_MAX, j_max=J_MAX, modes_rad_s=MODES, zeta=ZETAS)
    return path, path.sample(RATE)


def _plain(points: np.ndarray) -> tuple[float, np.ndarray]:
    from ruckig import InputParameter, Ruckig, Trajectory

    a, vm, jm = (np.full(AXES, x) for x in (A_MAX, V_MAX, J_MAX))
    vel = intermediate_velocities(points, a, vm, jm)
    planner = Ruckig(AXES)
    total, rows = 0.0, []
    for k in range(WAYPOINTS - 1):
        inp = InputParameter(AXES)
        inp.current_position, inp.current_velocity, inp.current_acceleration = list(points[k]), list(vel[k]), [0.0] * AXES
        inp.target_position, inp.target_velocity, inp.target_acceleration = list(points[k + 1]), list(vel[k + 1]), [0.0] * AXES
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = list(vm), list(a), list(jm)
        traj = Trajectory(AXES)
        planner.calculate(inp, traj)
        local = np.arange(np.ceil(total * RATE), (total + traj.duration) * RATE) / RATE - total
        rows += [traj.at_time(float(t)) for t in local]
        total += traj.duration
    return total, np.array([r[0] for r in rows])


def _median(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=20)
    args = parser.parse_args()
    print(f"load: {open('/proc/loadavg').read().split()[:3]} (1, 5, 15 min)")
    pts = _points()
    path, sampled = _flexshape(pts)  # warm: numba compile, imports
    plain_time, _plain_pos = _plain(pts)
    fast = _median(lambda: _flexshape(pts), args.repeats)
    slow = _median(lambda: _plain(pts), args.repeats)
    print(
        f"{AXES} axes x {WAYPOINTS} waypoints, {sampled.t.size} samples at {RATE:g} Hz ({path.total_time:.2f} s shaped, {plain_time:.2f} s unshaped)"
    )
    print(f"  largest waypoint deviation of the shaped path: {float(np.max(path.deviations)):.3g} (axis units)")
    print(f"  flexshape blended + ZVD-shaped, with deviations: {1e3 * fast:8.2f} ms  (target <= 50 ms)")
    print(f"  plain Ruckig chain, at_time per tick:            {1e3 * slow:8.2f} ms")
    print(f"  ratio plain / flexshape: {slow / fast:.2f}")


if __name__ == "__main__":
    main()
