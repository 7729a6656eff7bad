"""Speed of shaped-profile solves: compiled end to end vs the step-by-step reference, in the same run.

Run: python benchmarks/bench_shaping.py [--repeats N]

Every figure is a median over repetitions, with the reference path (the
Gamma map in numba or numpy, the Python scan, scipy's brentq, the numpy fit
and scale factor) timed in the same run and interleaved with the compiled
one, so the ratio holds under the machine's load.  Targets: ramped sinusoid
<= 150 us, versine <= 250 us, a grid >= 20,000 solves/s on one core.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np
from numba import njit

from flexshape import shaping
from flexshape.families.table import get_profile
from flexshape.shaping import _solve_kernels, prepared

MODES = [3.63, 16.72]


def _interleaved(fns: dict, repeats: int) -> dict:
    """Median seconds of each callable, timed in turn ``repeats`` times."""
    times: dict = {k: [] for k in fns}
    for _ in range(repeats):
        for name, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t0)
    return {k: statistics.median(v) for k, v in times.items()}


@njit(cache=True)
def _g_loop(n, kind, poles, gram, projection, moment, omega, weights, rho, t_s, phi_grid):
    """``n`` evaluations of the compiled ``g(Gamma)`` (the scan's unit of work)."""
    s = np.empty((omega.size, poles.size))
    a = np.empty((poles.size, poles.size))
    b = np.empty(poles.size)
    vals = np.empty(phi_grid.shape[0])
    x = 0.0
    for i in range(n):
        x += _solve_kernels._g(
            kind, poles, gram, projection, moment, omega, weights, rho, False, t_s, 2.0 + 1e-6 * i, phi_grid, s, a, b, vals
        )
    return x


@njit(cache=True)
def _solve_loop(n, a, rhs):
    """``n`` LAPACK solves of one 20 x 20 system (what each evaluation does once)."""
    x = 0.0
    for _ in range(n):
        x += np.linalg.solve(a, rhs)[0]
    return x


def floor(problem: shaping.ShapingProblem, t_s: float, evaluations: int) -> dict:
    """The cost of one ``g`` evaluation and of one 20 x 20 solve, and the scan + Brent floor they imply."""
    k = prepared.basis_constants(problem.basis)
    args = (k.kind, k.poles, k.gram, k.projection, k.moment, problem.omega_rad_s, problem.weights, float(problem.rho), t_s, k.phi_grid)
    a = shaping.normal_matrices(problem, 2.0 * t_s)[0][0]
    _g_loop(1, *args), _solve_loop(1, a, k.projection)
    n = 2000
    t0 = time.perf_counter()
    _g_loop(n, *args)
    per_g = (time.perf_counter() - t0) / n
    t0 = time.perf_counter()
    _solve_loop(n, a, k.projection)
    per_solve = (time.perf_counter() - t0) / n
    return {"g": per_g, "solve": per_solve, "evaluations": evaluations, "floor": evaluations * per_g}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=200, help="repetitions per figure")
    args = parser.parse_args()
    r = args.repeats
    print(f"load: {open('/proc/loadavg').read().split()[:3]} (1, 5, 15 min)")
    fresh = shaping.objective._build_problem  # make_problem without its memo: the validation and the frequency points
    m = _interleaved(
        {
            "shared": lambda: shaping.make_problem("ramped-sinusoid", MODES, rho=0.435),
            "fresh": lambda: fresh("ramped-sinusoid", MODES, 0.435, None, None, 20, None, False),
        },
        r,
    )
    print(
        f"make_problem, shared: median {m['shared'] * 1e6:6.1f} us; built afresh {m['fresh'] * 1e6:6.1f} us, ratio {m['fresh'] / m['shared']:4.1f}x"
    )

    rs = lambda engine: shaping.ramped_sinusoid(6.0, 45.0, MODES, rho=0.435, engine=engine)  # noqa: E731
    vs = lambda engine: shaping.versine(6.0, 45.0, MODES, 6.0, rho=2.5, engine=engine)  # noqa: E731
    for fn in (rs, vs):  # JIT warm-up (cached on disk afterwards)
        fn("compiled"), fn("numba")
    table = lambda: get_profile("ramped-sinusoid", 6.0, 45.0, modes_rad_s=MODES, rho=0.435)  # noqa: E731
    m = _interleaved({"compiled": lambda: rs("compiled"), "table": table, "numba": lambda: rs("numba"), "numpy": lambda: rs("numpy")}, r)
    print("ramped-sinusoid profile (6 rad, a_max 45, rho 0.435, L = 20, 22 points), one core")
    print(f"  compiled end to end                  : median {m['compiled'] * 1e6:8.1f} us   (target <= 150 us)")
    print(f"  the same through get_profile         : median {m['table'] * 1e6:8.1f} us")
    print(f"  reference, numba map (previous path) : median {m['numba'] * 1e6:8.1f} us   ratio {m['numba'] / m['compiled']:5.1f}x")
    print(f"  reference, numpy map                 : median {m['numpy'] * 1e6:8.1f} us   ratio {m['numpy'] / m['compiled']:5.1f}x")

    m = _interleaved({"compiled": lambda: vs("compiled"), "numba": lambda: vs("numba")}, max(20, r // 4))
    print("versine profile (6 rad, a_max 45, v_max 6, rho 2.5, with coast)")
    print(f"  compiled end to end                  : median {m['compiled'] * 1e6:8.1f} us   (target <= 250 us)")
    print(f"  reference, numba map (previous path) : median {m['numba'] * 1e6:8.1f} us   ratio {m['numba'] / m['compiled']:5.1f}x")

    pb = shaping.make_problem("ramped-sinusoid", MODES, rho=0.435)
    t_s = 2 * np.sqrt(6.0 / 45.0)
    seg = prepared.solve_segment(pb, t_s)
    exact_scan = prepared.solve_segment_exact_scan(pb, t_s)
    m = _interleaved(
        {
            "compiled": lambda: prepared.solve_segment(pb, t_s),
            "residual": lambda: prepared.solve_segment(pb, t_s, lean=False),
            "exact": lambda: prepared.solve_segment_exact_scan(pb, t_s),
            "numba": lambda: shaping.solve_gamma(pb, t_s, engine="numba"),
        },
        r,
    )
    f = floor(pb, t_s, exact_scan.evaluations)
    print("Gamma solve alone and its floor")
    print(
        f"  certified scan + Brent + exact SF    : median {m['compiled'] * 1e6:8.1f} us "
        f"({seg.evaluations} exact evaluations of g, {seg.bounds} bounds)"
    )
    print(f"  the same, residual bound (previous)  : median {m['residual'] * 1e6:8.1f} us   ratio {m['residual'] / m['compiled']:5.2f}x")
    print(
        f"  exact scan + Brent (reference)       : median {m['exact'] * 1e6:8.1f} us ({exact_scan.evaluations} evaluations)"
        f"   ratio {m['exact'] / m['compiled']:5.1f}x"
    )
    print(f"  reference scan + brentq (numba map)  : median {m['numba'] * 1e6:8.1f} us   ratio {m['numba'] / m['compiled']:5.1f}x")
    print(f"  one compiled g(Gamma)                : {f['g'] * 1e6:8.2f} us, of which one 20 x 20 LAPACK solve {f['solve'] * 1e6:.2f} us")
    print(
        f"  exact scan's floor = evaluations x g : {f['floor'] * 1e6:8.1f} us  (the certified solve is {m['compiled'] / f['floor']:.2f}x it)"
    )

    a_vals, rhos = np.arange(30.0, 80.0, 5.0), np.arange(1, 201) * 0.005
    sub = [(a, rho) for a in a_vals[::3] for rho in rhos[::40]]

    def reference_loop() -> None:
        for a, rho in sub:
            shaping.solve_gamma(shaping.make_problem("ramped-sinusoid", MODES, rho=rho), 2 * np.sqrt(6.0 / a), engine="numba")

    # best of three, alternated: the first full grid also pays one-off costs (problems built, caches filled)
    totals, ref_times = [], []
    for _ in range(3):
        t0 = time.perf_counter()
        grid = shaping.solve_grid("ramped-sinusoid", MODES, a_vals, rhos)
        totals.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        reference_loop()
        ref_times.append(time.perf_counter() - t0)
    total, ref_rate = min(totals), len(sub) / min(ref_times)
    print(
        f"solve_grid 10 x 200 (a_max 30..75, rho 0.005..1): {grid.gamma.size} solves in {total:.3f} s = {grid.gamma.size / total:,.0f} solves/s "
        f"(target >= 20,000), {grid.evaluations.mean():.1f} exact evaluations each"
    )
    print(
        f"  reference solve_gamma loop (numba map) on {len(sub)} of the points: {ref_rate:,.0f} solves/s, "
        f"ratio {grid.gamma.size / total / ref_rate:.1f}x"
    )


if __name__ == "__main__":
    main()
