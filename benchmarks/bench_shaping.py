"""Speed of one shaped-profile solve and of a 10 x 200 (a_max, rho) grid.

Run: python benchmarks/bench_shaping.py [--repeats N]

The compiled Gamma map (numba) is timed against the same algorithm on the
plain numpy reference implementation, in the same run; the figure that
matters is the ratio.  Target: median <= 2 ms a solve on one core.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np

from flexshape import shaping

MODES = (3.629, 16.726)


def _time_solves(fn, cases, repeats=1):
    times = []
    for _ in range(repeats):
        for case in cases:
            t0 = time.perf_counter()
            fn(*case)
            times.append(time.perf_counter() - t0)
    return times


def gamma_solve(a_max, rho, engine):
    """The Gamma fixed-point solve alone, on the named engine."""
    problem = shaping.make_problem("ramped-sinusoid", MODES, rho, None, None, 20, None, False)
    shaping.solve_gamma(problem, 2 * np.sqrt(6.0 / a_max), "robust", engine=engine)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=200, help="single-solve repetitions")
    args = parser.parse_args()
    shaping.ramped_sinusoid(6.0, 45.0, MODES, rho=0.435)  # JIT warm-up (cached on disk afterwards)
    n_ref = max(10, args.repeats // 10)

    full = _time_solves(lambda: shaping.ramped_sinusoid(6.0, 45.0, MODES, rho=0.435), [()], args.repeats)
    fast = _time_solves(lambda: gamma_solve(45.0, 0.435, "numba"), [()], args.repeats)
    ref = _time_solves(lambda: gamma_solve(45.0, 0.435, "numpy"), [()], n_ref)
    print("one ramped-sinusoid solve (L = 20, 22 frequency points, a_max = 45, rho = 0.435), one core")
    print(f"  full profile (Gamma solve, exact SF, Profile) : median {statistics.median(full) * 1e3:7.3f} ms  (target <= 2 ms)")
    print(f"  Gamma solve, numba map                        : median {statistics.median(fast) * 1e3:7.3f} ms")
    print(f"  Gamma solve, numpy reference (same algorithm) : median {statistics.median(ref) * 1e3:7.3f} ms")
    print(f"  ratio numpy / numba                           : {statistics.median(ref) / statistics.median(fast):6.1f}x")

    grid = [(a, rho) for a in np.arange(30.0, 80.0, 5.0) for rho in np.arange(1, 201) * 0.005]
    t0 = time.perf_counter()
    per = _time_solves(lambda a, rho: shaping.ramped_sinusoid(6.0, a, MODES, rho=rho), grid)
    total = time.perf_counter() - t0
    sub = grid[:: max(1, len(grid) // 50)]
    per_fast = _time_solves(lambda a, rho: gamma_solve(a, rho, "numba"), sub)
    per_ref = _time_solves(lambda a, rho: gamma_solve(a, rho, "numpy"), sub)
    print(
        f"10 x 200 grid (a_max 30..75, rho 0.005..1): {len(grid)} full profiles in {total:.2f} s, "
        f"median {statistics.median(per) * 1e3:.3f} ms each"
    )
    print(
        f"  Gamma solve on {len(sub)} of the points: numba median {statistics.median(per_fast) * 1e3:.3f} ms, "
        f"numpy median {statistics.median(per_ref) * 1e3:.3f} ms, ratio {statistics.median(per_ref) / statistics.median(per_fast):.1f}x"
    )

    vs = _time_solves(lambda: shaping.versine(6.0, 45.0, MODES, 6.0, rho=2.5), [()], max(10, args.repeats // 4))
    print(f"one versine profile (a_max 45, v_max 6, rho 2.5, with coast): median {statistics.median(vs) * 1e3:.3f} ms")


if __name__ == "__main__":
    main()
