"""Speed of ``fourier_transform`` on a simulation's record: the chirp-z path against the direct sum, interleaved.

Run: ``PYTHONPATH=src python benchmarks/bench_spectrum.py [--repeats N]``.

The record is that of a response figure (``plots.arm.plot_response``): 12 s
at 2 kHz (24,001 samples) of which a 2-s move is nonzero, at 600 equally
spaced frequencies up to 300 rad/s.  "direct" is the sum the function made
before (an exponential per sample and frequency, over the whole record,
``spectra._weighted_dft``); "new" is ``fourier_transform`` (the rest skipped,
one ``scipy.signal.czt``).  Both are timed after a warm-up (scipy.signal's
import, about 1 s, is paid once).
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from flexshape.shaping import spectra


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    t = np.arange(24001) / 2000.0
    a = np.zeros_like(t)
    moving = t < 2.0
    a[moving] = 45.0 * np.sin(2 * np.pi * t[moving] / 2.0)
    om = np.linspace(0.0, 300.0, 600)
    w = np.empty_like(t)
    dt = np.diff(t)
    w[0], w[-1] = dt[0] / 2, dt[-1] / 2
    w[1:-1] = (dt[:-1] + dt[1:]) / 2
    new = spectra.fourier_transform(t, a, om)  # warm-up: scipy.signal's import
    direct_times, new_times = [], []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        direct = spectra._weighted_dft(om, t, w * a)
        t1 = time.perf_counter()
        new = spectra.fourier_transform(t, a, om)
        direct_times.append(t1 - t0)
        new_times.append(time.perf_counter() - t1)
    gap = float(np.max(np.abs(new - direct)) / np.sum(np.abs(w * a)))
    d, n = min(direct_times), min(new_times)
    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"direct sum {d * 1e3:.1f} ms, fourier_transform {n * 1e3:.2f} ms (min of {args.repeats}); ratio {d / n:.0f}x")
    print(f"largest difference {gap:.2e} of sum |w a|")


if __name__ == "__main__":
    main()
