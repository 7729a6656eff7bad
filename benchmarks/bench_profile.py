"""Speed of evaluating profiles: ``Profile.at`` on its compiled kernel vs the exact evaluator, in the same run.

Run: python benchmarks/bench_profile.py [--repeats N]

The reference is ``Profile.exact_at`` (the closed form in numpy for the shaped
families, scipy's PPoly for the piecewise-polynomial ones): what ``at`` did
before.  Targets: one scalar ``at(t)`` <= 2 us, a vectorised ``at`` >= 20 M
samples/s, ``sample(2000)`` of a 2-s profile <= 100 us.  The shaped families
sample through their grid evaluator (angle addition, no kernel); the column
"kernel" samples the same profile through its (already built) Chebyshev
kernel instead, as before: a first ``sample`` used to cost that plus the build.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time
from functools import partial

import numpy as np

from flexshape.families.table import get_profile

MODES = [3.63, 16.72]
CASES = [
    ("ramped-sinusoid", {"rho": 0.435}),
    ("versine", {"v_max": 6.0, "rho": 2.5}),
    ("bang-bang", {}),
    ("trapezoid", {"v_max": 6.0}),
    ("zvd", {"zeta": 0.02}),
    ("s-curve", {"jerk": 100.0}),
]


def _median(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def _scalar(fn, n: int = 2000) -> float:
    """Seconds per call of ``fn(t)`` over ``n`` times in the move, best of 5 rounds."""
    ts = [float(x) for x in np.linspace(0.01, 0.99, n)]
    best = np.inf
    for _ in range(5):
        t0 = time.perf_counter()
        for t in ts:
            fn(t)
        best = min(best, (time.perf_counter() - t0) / n)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=50)
    args = parser.parse_args()
    print(f"load: {open('/proc/loadavg').read().split()[:3]} (1, 5, 15 min)")
    print(f"{'family':16s} {'build':>9s} {'at(t) us':>18s} {'at(array) M/s':>20s} {'sample(2000) us':>31s}")
    print(f"{'':16s} {'kernel us':>9s} {'fast / exact':>18s} {'fast / exact':>20s} {'fast / kernel / exact':>31s}")
    for name, kw in CASES:
        modes = None if name in ("bang-bang", "trapezoid", "s-curve") else MODES
        a_max = 6.0 if name in ("bang-bang", "s-curve") else 45.0  # bang-bang at 6 rad/s^2 lasts 2 s
        p = get_profile(name, 6.0, a_max, modes_rad_s=modes, **kw)
        t0 = time.perf_counter()
        p.kernel()  # the kernel is built on first use and kept
        build = time.perf_counter() - t0
        t = np.linspace(0.0, p.duration, 20001)
        p.at(t), p.at(0.5)
        fast_s, exact_s = _scalar(p.at), _scalar(p.exact_at, 200)
        fast_v, exact_v = _median(partial(p.at, t), args.repeats), _median(partial(p.exact_at, t), max(5, args.repeats // 5))
        n_samples = p.sample(2000.0).t.size
        fast_smp = _median(partial(p.sample, 2000.0), args.repeats)
        kernel_smp = _median(partial(dataclasses.replace(p, grid=None).sample, 2000.0), args.repeats)
        grid = np.arange(n_samples) / 2000.0
        exact_smp = _median(partial(p.exact_at, grid), max(5, args.repeats // 5))
        print(
            f"{name:16s} {build * 1e6:9.0f} {fast_s * 1e6:8.2f} / {exact_s * 1e6:7.1f} {t.size / fast_v / 1e6:9.1f} / {t.size / exact_v / 1e6:8.2f} "
            f"{fast_smp * 1e6:10.1f} / {kernel_smp * 1e6:7.1f} / {exact_smp * 1e6:9.1f}   ({n_samples} samples, {p.duration:.3f} s)"
        )


if __name__ == "__main__":
    main()
