"""Speed of one move on a modal plant: flexshape's zero-order-hold simulation vs ``scipy.signal.lsim``.

Run: ``PYTHONPATH=src python benchmarks/bench_modal.py [--repeats N]``.

The plant: a printer axis with two modes (42 Hz, zeta 0.05; 68 Hz, zeta 0.08;
participations 0.8, 0.2), an ideal servo, the tool acceleration as output,
lengths in mm.  The move: bang-bang over 100 mm at 5000 mm/s^2 (0.28 s),
then the plant's default hold.  Three timings, median of ``--repeats`` runs
after a warm-up (the compiled kernels and the plant's discretization are
built once):

* ``evaluate``: :meth:`ModalPlant.evaluate_many` of one move -- the metric
  (the recurrence during the move, the rest of the record from the cached
  free-response matrices), what the sweep and comparison call;
* ``simulate``: :meth:`ModalPlant.simulate` -- every state at every sample;
* baseline: ``scipy.signal.lsim(..., interp=False)`` on the same held input
  and time grid, with the continuous system given as ``(A, B, C, D)``; lsim
  discretizes and runs its own loop on every call.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from scipy import signal

from flexshape.families.elementary import bang_bang
from flexshape.plants import lti
from flexshape.plants.modal import ModalPlant


def _median(fn, repeats: int) -> float:
    fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=200)
    args = parser.parse_args()
    plant = ModalPlant.from_hz([42.0, 68.0], [0.05, 0.08], participation=[0.8, 0.2], distance=100.0, length_unit="mm")
    move = bang_bang(100.0, 5000.0)
    response = plant.simulate(move)
    held = lti.held_inputs([move], 1.0 / plant.rate_hz, response.t.size)[0]
    system = plant.state_space()

    t_eval = _median(lambda: plant.evaluate_many([move]), args.repeats)
    t_sim = _median(lambda: plant.simulate(move), args.repeats)
    t_lsim = _median(lambda: signal.lsim(system, held, response.t, interp=False), max(5, args.repeats // 10))

    _, y, _ = signal.lsim(system, held, response.t, interp=False)
    diff = float(np.max(np.abs(y - response.states[:, -1])) / np.max(np.abs(y)))
    print(f"plant: {plant}; {response.t.size} samples at {plant.rate_hz:.0f} Hz ({response.t[-1]:.3f} s)")
    print(f"evaluate (metric only): {t_eval * 1e6:9.1f} us per move  (target <= 100 us)")
    print(f"simulate (all states):  {t_sim * 1e6:9.1f} us per move")
    print(f"scipy.signal.lsim:      {t_lsim * 1e6:9.1f} us per move")
    print(f"ratio lsim / evaluate: {t_lsim / t_eval:.1f}x; lsim / simulate: {t_lsim / t_sim:.1f}x")
    print(f"max relative difference from lsim: {diff:.2e}")


if __name__ == "__main__":
    main()
