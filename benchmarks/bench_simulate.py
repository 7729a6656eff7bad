"""Speed of one 10 s closed-loop move at 2 kHz: numba RK4 simulator vs scipy LSODA.

Run: ``PYTHONPATH=src python benchmarks/bench_simulate.py [--repeats N]``.

The move is the Sec. 4.2 benchmark (bang-bang, a_max = 6 rad/s^2, 6 rad at
both motors, 2 s) followed by 8 s at rest: 10 s, 20 001 controller samples,
full model (Eq. 3.1) under computed torque (Eq. 3.29-3.31).

* flexshape: :func:`flexshape.simulate.simulate` (2 kHz zero-order hold, one
  RK4 step per period), median of ``--repeats`` runs after a JIT warm-up.
* baseline: ``scipy.integrate.solve_ivp(method="LSODA", rtol=1e-6)`` on the
  same plant (:func:`flexshape.robot.full_dynamics`) with the same control law
  (:func:`flexshape.control.computed_torque`) evaluated continuously on the
  exact profile, in one call.  Integrating the 20 000 hold intervals one
  solve_ivp call each would be far slower still; the continuous loop is the
  fastest scipy formulation, so the ratio printed is conservative.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np
from scipy.integrate import solve_ivp

from flexshape.families.elementary import bang_bang
from flexshape.plants.arm.batch import simulate_batch_summary
from flexshape.plants.arm.control import computed_torque
from flexshape.plants.arm.model import default_robot, full_dynamics
from flexshape.plants.arm.simulator import reference_from_profiles, simulate


def _numba_times(robot, ref, repeats: int) -> tuple[list[float], object]:
    res = simulate(robot, ref)  # JIT warm-up (cached after the first run)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = simulate(robot, ref)
        times.append(time.perf_counter() - t0)
    return times, res


def _batch_rate(robot, ref, moves: int = 64) -> float:
    refs = [ref] * moves
    simulate_batch_summary(robot, refs[:2])  # JIT warm-up
    t0 = time.perf_counter()
    simulate_batch_summary(robot, refs)
    return moves / (time.perf_counter() - t0)


def _lsoda(robot, profile, t_end: float):
    limits = robot.torque_limits

    def rhs(t, x):
        p = profile.at(t)
        u = computed_torque(robot, x, (p.position, p.position), (p.velocity, p.velocity), (p.acceleration, p.acceleration))
        return full_dynamics(robot, x, np.clip(u, -limits, limits))

    t0 = time.perf_counter()
    sol = solve_ivp(rhs, (0.0, t_end), robot.start_state, method="LSODA", rtol=1e-6, atol=1e-9)
    return time.perf_counter() - t0, sol


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=30, help="numba runs (median and min reported)")
    ap.add_argument("--baseline-repeats", type=int, default=3, help="LSODA runs")
    args = ap.parse_args()
    robot = default_robot()
    prof = bang_bang(robot.motor_move, 6.0)
    ref = reference_from_profiles(prof, prof, rate_hz=robot.gains.rate_hz, hold_s=8.0)
    t_end = float(ref.t[-1])
    times, res = _numba_times(robot, ref, args.repeats)
    fast = statistics.median(times)
    runs = [_lsoda(robot, prof, t_end) for _ in range(max(1, args.baseline_repeats))]
    slow_times = [r[0] for r in runs]
    slow, sol = statistics.median(slow_times), runs[0][1]
    diff = np.max(np.abs(sol.y[:4, -1] - res.theta[-1]))
    print(f"move: bang-bang 6 rad at 6 rad/s^2, {t_end:g} s simulated, {ref.n} samples at {robot.gains.rate_hz:g} Hz")
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"cores visible: {os.cpu_count()}, load average {load:.2f} (other processes inflate the median)")
    print(f"flexshape numba RK4 (2 kHz ZOH): median {fast * 1e3:.2f} ms over {args.repeats} runs (min {min(times) * 1e3:.2f} ms)")
    print(
        f"scipy solve_ivp LSODA rtol 1e-6: median {slow * 1e3:.0f} ms over {len(runs)} runs (min {min(slow_times) * 1e3:.0f} ms; "
        f"{sol.nfev} rhs evaluations, status {sol.status})"
    )
    print(f"speed-up: {slow / fast:.0f}x median/median, {min(slow_times) / min(times):.0f}x min/min   (targets: <= 5 ms a move, >= 150x)")
    print(f"final link angles differ by {diff:.2e} rad (continuous vs 2 kHz sampled control)")
    print(f"batch (simulate_batch_summary, all cores): {_batch_rate(robot, ref):.0f} moves/s of {t_end:g} s")


if __name__ == "__main__":
    main()
