"""Benchmark the sweep: moves per second of the default thesis sweep, and against one-at-a-time solve_ivp.

Usage::

    PYTHONPATH=src python benchmarks/bench_sweep.py                  # the real default sweep
    PYTHONPATH=src python benchmarks/bench_sweep.py --sample 10 --workers 2
    PYTHONPATH=src python benchmarks/bench_sweep.py --engine-only    # engine overhead, no physics
    PYTHONPATH=src:benchmarks python benchmarks/bench_sweep.py --against-reference  # lane kernels vs the reference kernel

The sweep column is the whole pipeline per point (profile, simulation,
metrics, spectrum, store) on all workers.  The baseline simulates ``--sample``
points drawn from the same grid one at a time, in this process, with
``scipy.integrate.solve_ivp`` (LSODA, rtol 1e-6) on the plant
(``robot.full_dynamics``) under the computed-torque law
(``control.computed_torque``) evaluated continuously on the exact profile,
over the same window (profile plus ``simulate.DEFAULT_HOLD_S``).  The baseline
times the integration only, so the ratio is conservative.

``--against-reference`` runs the same sweep twice more, interleaved: once as
is and once with the arm simulated by the reference kernel
(``simulator.run_moves_reference`` on padded references, the path the lane
kernels replaced), and prints the ratio of the two elapsed times.
"""

from __future__ import annotations

import argparse
import json
import random
import statistics
import sys
import tempfile
import time
from pathlib import Path

from flexshape.study.sweep.grid import PointResult, thesis_spec
from flexshape.study.sweep.runner import default_workers, run_sweep


def null_evaluator(spec, points):
    """Trivial metrics, to time the engine (chunking, processes, store) alone."""
    return [PointResult(p.basis, p.a_max, p.rho, "ok", 1.0, 0.1, 1.1 + p.rho / p.a_max) for p in points]


def _reference_summary(robot, references, *, x0=None, substeps=None):
    """``simulate_batch_summary`` through the reference kernel on padded references."""
    import numpy as np

    from flexshape.plants.arm.batch import BatchSummary
    from flexshape.plants.arm.simulator import run_moves_reference

    refs = list(references)
    n = max(r.n for r in refs)
    P, V, A = np.empty((len(refs), n, 2)), np.zeros((len(refs), n, 2)), np.zeros((len(refs), n, 2))
    for i, r in enumerate(refs):
        P[i, : r.n], V[i, : r.n], A[i, : r.n] = r.position, r.velocity, r.acceleration
        P[i, r.n :] = r.position[-1]
    X, _, _, E, sat = run_moves_reference(robot, robot.start_state, 1, P, V, A, 1)
    return BatchSummary([E[i, : r.n] for i, r in enumerate(refs)], X[:, 0, :].copy(), sat.copy())


def reference_kernel_evaluator(spec, points):
    """The thesis evaluator with the arm simulated by the reference kernel (the baseline of ``--against-reference``)."""
    import flexshape.plants.arm.plant as arm_plant
    from flexshape.study.sweep.evaluate import evaluate_chunk

    arm_plant.simulate_batch_summary = _reference_summary  # this worker process only
    return evaluate_chunk(spec, points)


def time_sweep(spec, workers: int, chunk_size: int) -> dict:
    """Run ``spec`` into a fresh store; return points, seconds and moves per second."""
    with tempfile.TemporaryDirectory() as tmp:
        result = run_sweep(spec, Path(tmp) / "bench.sqlite", workers=workers, chunk_size=chunk_size, progress=sys.stderr.isatty())
    return {
        "points": result.points_computed,
        "failed": result.points_failed,
        "elapsed_s": result.elapsed_s,
        "moves_per_s": result.points_computed / result.elapsed_s,
        "workers": workers,
        "chunk_size": chunk_size,
    }


def solve_ivp_move(profile, robot) -> float:
    """Seconds to integrate one closed-loop move with solve_ivp (the one-at-a-time baseline)."""
    import numpy as np
    from scipy.integrate import solve_ivp

    from flexshape.plants.arm.control import computed_torque
    from flexshape.plants.arm.model import full_dynamics
    from flexshape.plants.arm.simulator import DEFAULT_HOLD_S

    start = np.asarray(robot.start_state, dtype=float)
    limits = np.asarray(robot.torque_limits, dtype=float)

    def rhs(t, x):
        p = profile.at(t)
        pos = start[2:4] + p.position
        u = computed_torque(robot, x, pos, (p.velocity, p.velocity), (p.acceleration, p.acceleration))
        return full_dynamics(robot, x, np.clip(u, -limits, limits))

    t0 = time.perf_counter()
    solve_ivp(rhs, (0.0, profile.duration + DEFAULT_HOLD_S), start, method="LSODA", rtol=1e-6, atol=1e-9)
    return time.perf_counter() - t0


def time_one_at_a_time(spec, sample: int, seed: int = 0) -> dict:
    """Simulate ``sample`` grid points one by one with :func:`solve_ivp_move`."""
    from flexshape.study.sweep.evaluate import get_profile_for
    from flexshape.validate import InputError

    modes = spec.plant.modes().frequencies_rad_s
    times = []
    for p in random.Random(seed).sample(list(spec.points()), sample):
        grid = spec.basis(p.basis)
        try:
            profile = get_profile_for(p, spec.distance, grid.v_max, modes, grid.options_dict)
        except InputError:
            continue
        times.append(solve_ivp_move(profile, spec.plant.robot))
    median = statistics.median(times) if times else float("nan")
    return {"points": len(times), "median_s_per_move": median, "moves_per_s": 1.0 / median}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=default_workers())
    ap.add_argument("--chunk-size", type=int, default=32)
    ap.add_argument("--sample", type=int, default=10, help="points simulated one at a time with solve_ivp")
    ap.add_argument("--engine-only", action="store_true", help="time the engine with a trivial evaluator")
    ap.add_argument("--against-reference", action="store_true", help="also time the sweep on the reference kernel, interleaved")
    args = ap.parse_args()
    if args.engine_only:
        spec = thesis_spec(plant_id="none", evaluator="bench_sweep:null_evaluator")
        print(json.dumps({"engine_only": time_sweep(spec, args.workers, args.chunk_size)}, indent=2))
        return
    from flexshape.study.sweep.runner import build_spec

    spec = build_spec()
    if args.against_reference:
        import os

        ref_spec = build_spec(evaluator="bench_sweep:reference_kernel_evaluator")
        runs = []
        for which, s in (("lanes", spec), ("reference", ref_spec), ("lanes", spec), ("reference", ref_spec)):
            load = os.getloadavg()[0]
            runs.append({"kernel": which, "load_at_start": load, **time_sweep(s, args.workers, args.chunk_size)})
            print(json.dumps(runs[-1]), flush=True)
        best = {k: min(r["elapsed_s"] for r in runs if r["kernel"] == k) for k in ("lanes", "reference")}
        print(json.dumps({"best_elapsed_s": best, "reference_over_lanes": best["reference"] / best["lanes"]}, indent=2))
        return
    sweep = time_sweep(spec, args.workers, args.chunk_size)
    single = time_one_at_a_time(spec, args.sample)
    ratio = sweep["moves_per_s"] / single["moves_per_s"]
    print(json.dumps({"sweep": sweep, "solve_ivp_one_at_a_time": single, "speedup": ratio}, indent=2))


if __name__ == "__main__":
    main()
