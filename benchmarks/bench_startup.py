"""Start-up: ``import flexshape`` and ``flexshape profile ... --json`` end to end, against plain baselines in the same run.

Run: python benchmarks/bench_startup.py [--repeats N] [--core C] [--before SRC]

Each figure is the minimum and the median wall time of ``N`` fresh
interpreters, run in turn with their baselines so that all see the same
load: ``python -c pass``, ``import numpy``, ``import numba`` (what any
compiled path costs), the eager face (``flexshape.__all__``, which imports
every public module, as ``import flexshape`` did before it was lazy), and the
profile command twice: as shipped (its one-shot numpy engine, no numba) and
with the compiled engine swapped in (numba's import and first calls).
``--before SRC`` adds the same command run from another tree's ``src``
(e.g. ``git archive`` of an older commit), and ``--core C`` pins every run
to one core (``taskset``).  Each case also reports its CPU time (user +
system), which the load hardly changes: on a loaded machine it is the better
estimate of the idle wall time.  Targets: ``import flexshape`` <= 0.25 s, the
profile command <= 0.8 s.  One warm-up run of each case first fills the disk
caches (bytecode, numba kernels); the runs write bytecode even when the
environment sets ``PYTHONDONTWRITEBYTECODE``, as an installed package has it.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
PROFILE_ARGS = ["profile", "--a-max", "45", "--json"]
COMPILED = "import sys, flexshape.cli.profile as p; p.ONE_SHOT_ENGINE = 'compiled'; from flexshape.cli import main; main(sys.argv[1:])"

CASES: dict[str, tuple[list[str], Path]] = {
    "python -c pass": (["-c", "pass"], SRC),
    "import numpy": (["-c", "import numpy"], SRC),
    "import numba": (["-c", "import numba"], SRC),
    "import flexshape": (["-c", "import flexshape"], SRC),
    "eager face (flexshape.__all__)": (["-c", "import flexshape; flexshape.__all__"], SRC),
    "profile, numpy engine (shipped)": (["-m", "flexshape.cli", *PROFILE_ARGS], SRC),
    "profile, compiled engine": (["-c", COMPILED, *PROFILE_ARGS], SRC),
}


def _load() -> str:
    return " ".join(open("/proc/loadavg").read().split()[:3])


def _cpu() -> float:
    use = resource.getrusage(resource.RUSAGE_CHILDREN)
    return use.ru_utime + use.ru_stime


def _wall(args: list[str], src: Path, core: int | None) -> tuple[float, float]:
    """Wall time and CPU time (user + system) of one fresh interpreter running ``args``."""
    env = {k: x for k, x in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["PYTHONPATH"] = f"{src}{os.pathsep}{os.environ.get('PYTHONPATH', '')}"
    pin = ["taskset", "-c", str(core)] if core is not None and shutil.which("taskset") else []
    t0, c0 = time.perf_counter(), _cpu()
    subprocess.run([*pin, sys.executable, *args], env=env, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0, _cpu() - c0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="fresh interpreters per case")
    parser.add_argument("--core", type=int, default=None, help="pin every run to this core (taskset)")
    parser.add_argument("--before", type=Path, default=None, help="another tree's src directory to run the profile command from")
    args = parser.parse_args()
    cases = dict(CASES)
    if args.before is not None:
        cases["profile, --before tree"] = (["-m", "flexshape.cli", *PROFILE_ARGS], args.before.resolve())
    print(f"load before: {_load()} (1, 5, 15 min); core: {'any' if args.core is None else args.core}")
    for argv, src in cases.values():  # warm the disk caches (bytecode, numba kernels)
        _wall(argv, src, args.core)
    times: dict[str, list[float]] = {k: [] for k in cases}
    cpu: dict[str, list[float]] = {k: [] for k in cases}
    for _ in range(args.repeats):
        for name, (argv, src) in cases.items():  # interleaved: every case sees the same load
            wall, used = _wall(argv, src, args.core)
            times[name].append(wall)
            cpu[name].append(used)
    base = min(times["python -c pass"])
    print("  wall time (what a user waits; inflated by the load), and CPU time (user + system: about the idle machine's wall time)")
    for name, ts in times.items():
        print(
            f"  {name:34s}: wall min {min(ts):6.3f} s  median {statistics.median(ts):6.3f} s  (min - bare python {min(ts) - base:6.3f} s)"
            f"  | CPU min {min(cpu[name]):6.3f} s  median {statistics.median(cpu[name]):6.3f} s"
        )
    lazy, eager = min(times["import flexshape"]), min(times["eager face (flexshape.__all__)"])
    cli, compiled = min(times["profile, numpy engine (shipped)"]), min(times["profile, compiled engine"])
    numpy_, numba = min(times["import numpy"]), min(times["import numba"])
    print(f"import flexshape: {lazy:.3f} s (target <= 0.25 s), the eager face {eager:.3f} s: ratio {eager / lazy:.1f}x")
    print(
        f"profile command : {cli:.3f} s (target <= 0.8 s); compiled engine {compiled:.3f} s: ratio {compiled / cli:.2f}x; "
        f"{cli / numpy_:.1f}x a bare 'import numpy' ({numpy_:.3f} s), {cli / numba:.2f}x a bare 'import numba' ({numba:.3f} s)"
    )
    c_cli, c_compiled = min(cpu["profile, numpy engine (shipped)"]), min(cpu["profile, compiled engine"])
    print(f"profile CPU     : {c_cli:.3f} s; compiled engine {c_compiled:.3f} s: ratio {c_compiled / c_cli:.2f}x")
    if "profile, --before tree" in times:
        before, c_before = min(times["profile, --before tree"]), min(cpu["profile, --before tree"])
        print(
            f"before tree     : wall {before:.3f} s: ratio {before / cli:.2f}x; CPU {c_before:.3f} s: ratio {c_before / c_cli:.2f}x the shipped command"
        )
    print(f"load after: {_load()} (1, 5, 15 min)")


if __name__ == "__main__":
    main()
