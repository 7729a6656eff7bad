"""Benchmark the sweep evaluator phase by phase: ms per move for the solve, kernel build, sampling, simulation, metric, spectrum.

Usage::

    PYTHONPATH=src taskset -c 0 python benchmarks/bench_sweep_phases.py --points 256 --repeats 5
    PYTHONPATH=src taskset -c 0 python benchmarks/bench_sweep_phases.py --before OLD/src   # alternate with an earlier tree

Each run is a fresh interpreter evaluating the same random grid points in
chunks of 32, the way ``evaluate_chunk`` does, with a timer around each
phase; the figures are the smallest over the runs, phase by phase, in ms per
move averaged over all moves.  With ``--before`` the runs of the two trees
alternate.  ``--keep-memory`` makes this tree's runs keep freed memory the
way the pool workers do (:func:`flexshape.study.sweep._worker.keep_freed_memory`).
"reference sampling" includes whatever sampling builds first (a tree that
samples through the Chebyshev kernel builds it there).
"""

from __future__ import annotations

import argparse
import json
import os
import random
import subprocess
import sys
import time
from collections import defaultdict
from pathlib import Path

CHUNK = 32


def measure(points: int, seed: int) -> dict:
    """Phase times of ``points`` random points of the default sweep, in this process (ms per move)."""
    from flexshape.plants.arm.batch import simulate_batch_summary
    from flexshape.shaping.spectra import average_magnitude
    from flexshape.study.sweep import evaluate as ev
    from flexshape.study.sweep.runner import build_spec

    spec = build_spec()
    sample = sorted(random.Random(seed).sample(list(spec.points()), points))
    timers: dict[str, float] = defaultdict(float)

    def timed(key, f, *args):
        t0 = time.perf_counter()
        out = f(*args)
        timers[key] += time.perf_counter() - t0
        return out

    def chunk(pts):
        plant = ev.spec_plant(spec)
        modes = ev._modes(plant)
        options = ev._design_options(plant, spec)
        built = {}
        for p in pts:
            grid = spec.basis(p.basis)
            built[p] = timed(f"solve {p.basis}", ev.get_profile_for, p, spec.distance, grid.v_max, modes, options[p.basis])
        refs = [timed("reference sampling", plant.reference, prof) for prof in built.values()]
        summary = timed("arm simulation", simulate_batch_summary, plant.robot, refs)
        for ref, acc in zip(refs, summary.endpoint_acceleration, strict=True):
            timed("metric", plant.metric.residual, ref.t, acc, ref.profile_end_s)
        freqs = ev._frequencies(spec, modes)
        for p, prof in built.items():
            timed(f"spectrum {p.basis}", average_magnitude, prof, freqs[p.basis])

    chunk(sample[:2])  # numba's start-up and the caches, outside the figures
    timers.clear()
    t0 = time.perf_counter()
    for i in range(0, len(sample), CHUNK):
        chunk(sample[i : i + CHUNK])
    total = time.perf_counter() - t0
    out = {k: 1e3 * v / points for k, v in timers.items()}
    out["total"] = 1e3 * total / points
    out["non-kernel"] = out["total"] - out["arm simulation"]
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=256)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--before", help="src directory of an earlier tree, timed alternately")
    ap.add_argument("--keep-memory", action="store_true", help="this tree's runs keep freed memory, as the pool workers do")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        if args.keep_memory:
            from flexshape.study.sweep._worker import keep_freed_memory

            keep_freed_memory()
        print(json.dumps(measure(args.points, args.seed)))
        return
    here = str(Path(__file__).resolve().parents[1] / "src")
    trees = {"this": here} if args.before is None else {"before": str(Path(args.before).resolve()), "this": here}
    runs: dict[str, list[dict]] = {name: [] for name in trees}
    for _ in range(args.repeats):
        for name, src in trees.items():
            cmd = [sys.executable, __file__, "--child", "--points", str(args.points), "--seed", str(args.seed)]
            if args.keep_memory and name == "this":
                cmd.append("--keep-memory")
            load = os.getloadavg()[0]
            out = subprocess.run(cmd, env={**os.environ, "PYTHONPATH": src}, capture_output=True, text=True, check=True)
            runs[name].append({"load": load, **json.loads(out.stdout.strip().splitlines()[-1])})
    keys = [*sorted({k for rs in runs.values() for r in rs for k in r} - {"load", "total", "non-kernel"}), "non-kernel", "total"]
    print(f"{'ms per move (min of ' + str(args.repeats) + ')':32s}" + "".join(f"{name:>10s}" for name in trees))
    for k in keys:
        print(f"{k:32s}" + "".join(f"{min(r.get(k, float('nan')) for r in runs[name]):10.3f}" for name in trees))
    print("load (1 min) at each run:", {name: [round(r["load"], 2) for r in rs] for name, rs in runs.items()})


if __name__ == "__main__":
    main()
