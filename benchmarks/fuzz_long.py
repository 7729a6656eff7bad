"""The long fuzz run: both fuzz suites with many more examples, and the counts of what they tried.

Usage::

    PYTHONPATH=src python benchmarks/fuzz_long.py                 # the long profile (400 examples per command/function)
    PYTHONPATH=src python benchmarks/fuzz_long.py --examples 25   # the CI size, with its counts

It prints one JSON object: inputs tried, clean errors (exit 2 with one line, or
InputError/TypeError), runs that succeeded and passed their checks, failures.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--examples", type=int, default=None, help="examples per command and per function (default: the long profile)")
    args = parser.parse_args()
    counts = Path(tempfile.mkdtemp()) / "counts.json"
    env = dict(os.environ, FLEXSHAPE_FUZZ_COUNTS=str(counts), PYTHONPATH=os.pathsep.join([str(ROOT / "src"), str(ROOT / "tests")]))
    if args.examples is None:
        env["FLEXSHAPE_FUZZ_PROFILE"] = "fuzz-long"
    else:
        env["FLEXSHAPE_FUZZ_EXAMPLES"] = str(args.examples)
    cmd = [
        sys.executable,
        "-m",
        "pytest",
        "-p",
        "no:cacheprovider",
        "-q",
        "-W",
        "ignore",
        "tests/test_fuzz_cli.py",
        "tests/test_fuzz_api.py",
    ]
    code = subprocess.run(cmd, cwd=ROOT, env=env).returncode
    result = json.loads(counts.read_text()) if counts.exists() else {}
    result.setdefault("failures", 0)
    result.setdefault("api failures", 0)
    print(json.dumps({"pytest_exit": code, **result}, indent=1, sort_keys=True))
    return code


if __name__ == "__main__":
    raise SystemExit(main())
