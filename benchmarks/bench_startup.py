"""Start-up: ``import flexshape`` and ``flexshape profile ... --json`` end to end, against plain baselines in the same run.

Run: python benchmarks/bench_startup.py [--repeats N]

Each figure is the minimum and the median wall time of ``N`` fresh
interpreters, run in turn with their baselines so that all see the same
load: ``python -c pass``, ``import numpy``, ``import numba`` (what any
compiled path costs), and the eager face (``flexshape.__all__``, which
imports every public module, as ``import flexshape`` did before it was lazy).
Targets: ``import flexshape`` <= 0.25 s, the profile command <= 0.8 s.
The on-disk kernel cache is warmed by one run first.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"

CASES = {
    "python -c pass": ["-c", "pass"],
    "import numpy": ["-c", "import numpy"],
    "import numba": ["-c", "import numba"],
    "import flexshape": ["-c", "import flexshape"],
    "eager face (flexshape.__all__)": ["-c", "import flexshape; flexshape.__all__"],
    "flexshape profile --a-max 45 --json": ["-m", "flexshape.cli", "profile", "--a-max", "45", "--json"],
}


def _wall(args: list[str]) -> float:
    env = {**os.environ, "PYTHONPATH": f"{SRC}{os.pathsep}{os.environ.get('PYTHONPATH', '')}"}
    t0 = time.perf_counter()
    subprocess.run([sys.executable, *args], env=env, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="fresh interpreters per case")
    args = parser.parse_args()
    print(f"load: {open('/proc/loadavg').read().split()[:3]} (1, 5, 15 min)")
    for case in CASES.values():  # warm the disk caches (bytecode, numba kernels)
        _wall(case)
    times: dict[str, list[float]] = {k: [] for k in CASES}
    for _ in range(args.repeats):
        for name, case in CASES.items():
            times[name].append(_wall(case))
    base = min(times["python -c pass"])
    for name, ts in times.items():
        print(f"  {name:38s}: min {min(ts):6.3f} s  median {statistics.median(ts):6.3f} s  (min - bare python {min(ts) - base:6.3f} s)")
    lazy, eager = min(times["import flexshape"]), min(times["eager face (flexshape.__all__)"])
    cli, numba = min(times["flexshape profile --a-max 45 --json"]), min(times["import numba"])
    print(f"import flexshape: {lazy:.3f} s (target <= 0.25 s), the eager face {eager:.3f} s: ratio {eager / lazy:.1f}x")
    print(f"profile command : {cli:.3f} s (target <= 0.8 s), {cli / numba:.2f}x a bare 'import numba' ({numba:.3f} s)")
    print(f"load: {open('/proc/loadavg').read().split()[:3]} (1, 5, 15 min)")


if __name__ == "__main__":
    main()
