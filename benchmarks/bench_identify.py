"""Time and memory of identifying 10 minutes of 3.2 kHz three-axis accelerometer data.

Run: ``PYTHONPATH=src python benchmarks/bench_identify.py [--minutes 10] [--keep PATH]``.

The data is a synthetic resonance test written in Klipper's raw format
(``#time,accel_x,accel_y,accel_z``, ``%.6f``, mm/s^2): x rings at 38 and
96 Hz, y at 61 Hz, z holds gravity; 10 minutes at 3 200 Hz is 1 920 000 rows
(about 75 MB).  Each measured step runs in its own child process so that its
peak resident memory (``resource.getrusage(RUSAGE_CHILDREN).ru_maxrss``) is
its own:

* flexshape: ``flexshape.identify.identify(path)`` - bounded read with
  ``numpy.loadtxt``, the data checks, the choice of method, a Welch PSD of each
  axis at 0.1 Hz resolution, peak picking and the half-power fits;
* command: ``flexshape identify PATH --band-hz 10,200 --max-modes 3 --json``
  in-process, the same work plus the command's parsing and JSON output;
* baseline: ``numpy.genfromtxt`` of the same file plus one
  ``scipy.signal.welch`` of one axis at the same resolution - the plain way to
  get a spectrum, with no checks and no identification.

The budget is 10 s and 1 GB for the flexshape steps.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

FS = 3200.0
BUDGET_S, BUDGET_MB = 10.0, 1024.0


def _write(path: Path, minutes: float) -> None:
    from flexshape.identify import forced_response, write_klipper_raw

    duration = 60.0 * minutes
    x = forced_response([38.0, 96.0], [0.05, 0.04], fs=FS, duration_s=duration, seed=1).channels["a"]
    y = forced_response([61.0], [0.06], fs=FS, duration_s=duration, seed=2).channels["a"]
    z = 9806.65 + np.random.default_rng(3).normal(0.0, 30.0, x.size)
    t = 812.25 + np.arange(x.size) / FS
    write_klipper_raw(path, t, np.column_stack([1200.0 * x, 900.0 * y, z]), stats="#adxl345 synthetic")


def _child(step: str, path: str) -> None:
    t0 = time.perf_counter()
    if step == "identify":
        from flexshape.identify import identify

        r = identify(path, band_hz=(10.0, 200.0), max_modes=3)
        out = {"modes": [[round(m.frequency_hz, 2), round(m.zeta, 4)] for m in r.modes], "method": r.method.value}
    elif step == "command":
        import contextlib
        import io

        from flexshape.cli import main as cli_main

        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            cli_main(["identify", path, "--band-hz", "10,200", "--max-modes", "3", "--json"])
        doc = json.loads(buf.getvalue())
        out = {"modes": [[round(m["frequency_hz"], 2), round(m["zeta"], 4)] for m in doc["modes"]], "method": doc["method"]}
    else:
        from scipy import signal

        data = np.genfromtxt(path, delimiter=",", comments="#")
        f, p = signal.welch(data[:, 1], fs=FS, nperseg=int(FS / 0.1))
        out = {"peak_hz": round(float(f[np.argmax(p)]), 2)}
    out["seconds"] = time.perf_counter() - t0
    out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # Linux reports KiB
    print(json.dumps(out))


def _run(step: str, path: Path) -> dict:
    env = dict(os.environ)
    src = str(Path(__file__).resolve().parents[1] / "src")
    env["PYTHONPATH"] = src + os.pathsep + env.get("PYTHONPATH", "")
    proc = subprocess.run([sys.executable, __file__, "--child", step, str(path)], capture_output=True, text=True, env=env, check=True)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--keep", type=Path, default=None, help="write the CSV here and keep it")
    ap.add_argument("--child", nargs=2, metavar=("STEP", "PATH"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        _child(*args.child)
        return
    with tempfile.TemporaryDirectory() as tmp:
        path = args.keep or Path(tmp) / "raw_data_bench.csv"
        t0 = time.perf_counter()
        _write(path, args.minutes)
        rows = int(args.minutes * 60 * FS)
        print(f"wrote {rows} rows, {path.stat().st_size / 1e6:.1f} MB in {time.perf_counter() - t0:.1f} s")
        ours = _run("identify", path)
        command = _run("command", path)
        base = _run("baseline", path)
    print(f"flexshape identify : {ours['seconds']:6.2f} s, peak RSS {ours['peak_rss_mb']:6.0f} MB, {ours['method']} -> {ours['modes']}")
    print(
        f"flexshape command  : {command['seconds']:6.2f} s, peak RSS {command['peak_rss_mb']:6.0f} MB, {command['method']} -> {command['modes']}"
    )
    print(f"genfromtxt + welch : {base['seconds']:6.2f} s, peak RSS {base['peak_rss_mb']:6.0f} MB, peak at {base['peak_hz']} Hz")
    print(
        f"ratio (baseline / flexshape): time {base['seconds'] / ours['seconds']:.2f}x, memory {base['peak_rss_mb'] / ours['peak_rss_mb']:.2f}x"
    )
    ok = all(r["seconds"] <= BUDGET_S and r["peak_rss_mb"] <= BUDGET_MB for r in (ours, command))
    print(f"budget {BUDGET_S:.0f} s and {BUDGET_MB:.0f} MB: {'met' if ok else 'MISSED'}")


if __name__ == "__main__":
    main()
