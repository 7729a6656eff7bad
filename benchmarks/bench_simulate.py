"""Speed of one 10 s closed-loop move at 2 kHz: numba RK4 simulator vs scipy LSODA.

Run: ``PYTHONPATH=src python benchmarks/bench_simulate.py [--repeats N]``.

The move is the Sec. 4.2 benchmark (bang-bang, a_max = 6 rad/s^2, 6 rad at
both motors, 2 s) followed by 8 s at rest: 10 s, 20 001 controller samples,
full model (Eq. 3.1) under computed torque (Eq. 3.29-3.31).

* flexshape: :func:`flexshape.plants.arm.simulator.simulate` (2 kHz zero-order
  hold, one RK4 step per period, the lane kernels), median of ``--repeats``
  runs after a JIT warm-up, interleaved with the reference kernel
  (:func:`flexshape.plants.arm.simulator.run_moves_reference`, the scalar
  kernel the lanes replace) on the same move.
* batch: :func:`flexshape.plants.arm.batch.simulate_batch_summary` on 64
  moves against the reference kernel's ``prange`` batch, on all cores.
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
from flexshape.plants.arm.simulator import reference_from_profiles, run_moves_reference, simulate


def _reference_kernel(robot, ref, moves: int = 1) -> None:
    P, V, A = (np.repeat(a[None], moves, axis=0) for a in (ref.position, ref.velocity, ref.acceleration))
    run_moves_reference(robot, robot.start_state, 1, P, V, A, ref.n if moves == 1 else 1)


def _numba_times(robot, ref, repeats: int) -> tuple[list[float], list[float], object]:
    """Times of :func:`simulate` and of the reference kernel on the same move, interleaved."""
    res = simulate(robot, ref)  # JIT warm-up (cached after the first run)
    _reference_kernel(robot, ref)
    times, ref_times = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = simulate(robot, ref)
        t1 = time.perf_counter()
        _reference_kernel(robot, ref)
        times.append(t1 - t0)
        ref_times.append(time.perf_counter() - t1)
    return times, ref_times, res


def _batch_rates(robot, ref, moves: int = 64, repeats: int = 3) -> tuple[float, float]:
    """Best moves/s of the lane batch and of the reference kernel's batch, interleaved."""
    refs = [ref] * moves
    simulate_batch_summary(robot, refs[:2])  # JIT warm-up
    _reference_kernel(robot, ref, 2)
    fast = slow = 0.0
    for _ in range(repeats):
        t0 = time.perf_counter()
        simulate_batch_summary(robot, refs)
        t1 = time.perf_counter()
        _reference_kernel(robot, ref, moves)
        fast, slow = max(fast, moves / (t1 - t0)), max(slow, moves / (time.perf_counter() - t1))
    return fast, slow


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
    times, ref_times, res = _numba_times(robot, ref, args.repeats)
    fast = statistics.median(times)
    runs = [_lsoda(robot, prof, t_end) for _ in range(max(1, args.baseline_repeats))]
    slow_times = [r[0] for r in runs]
    slow, sol = statistics.median(slow_times), runs[0][1]
    diff = np.max(np.abs(sol.y[:4, -1] - res.theta[-1]))
    print(f"move: bang-bang 6 rad at 6 rad/s^2, {t_end:g} s simulated, {ref.n} samples at {robot.gains.rate_hz:g} Hz")
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"cores visible: {os.cpu_count()}, load average {load:.2f} (other processes inflate the median)")
    print(f"flexshape numba RK4 (2 kHz ZOH): median {fast * 1e3:.2f} ms over {args.repeats} runs (min {min(times) * 1e3:.2f} ms)")
    kref = statistics.median(ref_times)
    print(
        f"reference scalar kernel (same move, interleaved): median {kref * 1e3:.2f} ms (min {min(ref_times) * 1e3:.2f} ms); "
        f"lanes / reference {fast / kref:.2f} median, {min(times) / min(ref_times):.2f} min"
    )
    print(
        f"scipy solve_ivp LSODA rtol 1e-6: median {slow * 1e3:.0f} ms over {len(runs)} runs (min {min(slow_times) * 1e3:.0f} ms; "
        f"{sol.nfev} rhs evaluations, status {sol.status})"
    )
    print(f"speed-up: {slow / fast:.0f}x median/median, {min(slow_times) / min(times):.0f}x min/min   (targets: <= 3 ms a move, >= 300x)")
    print(f"final link angles differ by {diff:.2e} rad (continuous vs 2 kHz sampled control)")
    lanes, scalar = _batch_rates(robot, ref)
    print(
        f"batch (simulate_batch_summary, all cores): {lanes:.0f} moves/s of {t_end:g} s; "
        f"reference kernel batch {scalar:.0f} moves/s ({lanes / scalar:.2f}x; target >= 700 moves/s)"
    )
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"load average at the end {load:.2f}")


if __name__ == "__main__":
    main()
