"""Benchmark the sweep: moves per second of the default thesis sweep, and against one-at-a-time solve_ivp.

Usage::

    PYTHONPATH=src python benchmarks/bench_sweep.py                  # the real default sweep
    PYTHONPATH=src python benchmarks/bench_sweep.py --engine-only    # engine overhead, no physics
    PYTHONPATH=src python benchmarks/bench_sweep.py --sample 20 --workers 2

The real run needs the profile families, the robot and the batch simulator
(imported lazily).  The one-at-a-time baseline simulates ``--sample`` points
drawn from the same grid, each with ``--baseline`` (``module:function`` called
as ``f(profile, robot, threshold=...)``; by default the single-move
``solve_ivp`` simulation ``flexshape.metrics:evaluate_profile``), in this
process, and the ratio compares moves per second of the two.
"""

from __future__ import annotations

import argparse
import json
import random
import sys
import tempfile
import time
from pathlib import Path

from flexshape.sweep import default_workers, load_evaluator, run_sweep
from flexshape.sweep_grid import PointResult, thesis_spec


def null_evaluator(spec, points):
    """Trivial metrics, to time the engine (chunking, processes, store) alone."""
    return [PointResult(p.basis, p.a_max, p.rho, "ok", 1.0, 0.1, 1.1 + p.rho / p.a_max) for p in points]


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


def time_one_at_a_time(spec, sample: int, baseline: str, seed: int = 0) -> dict:
    """Simulate ``sample`` grid points one by one with the ``baseline`` simulator."""
    from flexshape.sweep_eval import get_profile_for
    from flexshape.modes import default_modes_rad_s
    from flexshape.validate import InputError

    simulate = load_evaluator(baseline)
    modes = default_modes_rad_s(spec.robot)
    points = random.Random(seed).sample(list(spec.points()), sample)
    start, done = time.perf_counter(), 0
    for p in points:
        grid = spec.basis(p.basis)
        try:
            profile = get_profile_for(p, spec.distance, grid.v_max, modes, grid.options_dict)
        except InputError:
            continue
        simulate(profile, spec.robot, threshold=spec.threshold)
        done += 1
    elapsed = time.perf_counter() - start
    rate = done / elapsed if elapsed else float("nan")
    return {"baseline": baseline, "points": done, "elapsed_s": elapsed, "moves_per_s": rate}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=default_workers())
    ap.add_argument("--chunk-size", type=int, default=32)
    ap.add_argument("--sample", type=int, default=20, help="points simulated one at a time for the baseline")
    ap.add_argument("--baseline", default="flexshape.metrics:evaluate_profile")
    ap.add_argument("--engine-only", action="store_true", help="time the engine with a trivial evaluator")
    args = ap.parse_args()
    if args.engine_only:
        spec = thesis_spec(robot_id="none", evaluator="bench_sweep:null_evaluator")
        print(json.dumps({"engine_only": time_sweep(spec, args.workers, args.chunk_size)}, indent=2))
        return
    from flexshape.sweep import build_spec

    spec = build_spec()
    sweep = time_sweep(spec, args.workers, args.chunk_size)
    single = time_one_at_a_time(spec, args.sample, args.baseline)
    report = {"sweep": sweep, "one_at_a_time": single, "speedup": sweep["moves_per_s"] / single["moves_per_s"]}
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
