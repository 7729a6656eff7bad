"""Speed of one move on a modal plant: the compiled path against the reference path and ``scipy.signal.lsim``.

Run: ``PYTHONPATH=src taskset -c 0 python benchmarks/bench_modal.py [--repeats N]``.

The plant: a printer axis with two modes (42 Hz, zeta 0.05; 68 Hz, zeta 0.08;
participations 0.8, 0.2), an ideal servo, the tool acceleration as output,
lengths in mm.  The move: bang-bang over 100 mm at 5000 mm/s^2 (0.28 s),
then the hold the settling rule sets (the record runs 1.4 s, 3046 samples).
Each timing is the median of ``--repeats`` calls after a warm-up (the
compiled kernels and the plant's discretization, eigen-decomposition and
sparse layout are built once per plant and kept), the new and the reference
path interleaved call by call:

* ``evaluate``: :meth:`ModalPlant.evaluate_many` of one move, the metric
  alone (what the sweep, the comparison and ``evaluate_profiles`` call);
  reference :func:`flexshape.plants._sparse_zoh.reference_metrics`;
* ``simulate``: :meth:`ModalPlant.simulate`, every state at every sample;
  reference :func:`flexshape.plants._sparse_zoh.reference_responses`;
* ``evaluate_profile``: :func:`flexshape.plants.evaluate.evaluate_profile`,
  the user-facing call (``simulate`` plus :meth:`ResidualMetric.score` of the
  whole record);
* ``batch``: ``evaluate_many`` of 64 moves (a_max 1000..20000), per move;
* baseline: ``scipy.signal.lsim(..., interp=False)`` on the same held input
  and time grid, with the continuous ``(A, B, C, D)``: it discretizes and
  runs its own loop on every call.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np
from scipy import signal

from flexshape.families.elementary import bang_bang
from flexshape.plants import _sparse_zoh as sz
from flexshape.plants import lti
from flexshape.plants.evaluate import evaluate_profile
from flexshape.plants.modal import ModalPlant


def _interleaved(fns: dict[str, object], repeats: int) -> dict[str, float]:
    """Median seconds per call of each function, called in turn ``repeats`` times after one warm-up."""
    times: dict[str, list[float]] = {k: [] for k in fns}
    for fn in fns.values():
        fn()  # type: ignore[operator]
    for _ in range(repeats):
        for k, fn in fns.items():
            t0 = time.perf_counter()
            fn()  # type: ignore[operator]
            times[k].append(time.perf_counter() - t0)
    return {k: statistics.median(v) for k, v in times.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=300)
    args = parser.parse_args()
    plant = ModalPlant.from_hz([42.0, 68.0], [0.05, 0.08], participation=[0.8, 0.2], distance=100.0, length_unit="mm")
    move = bang_bang(100.0, 5000.0)
    batch = [bang_bang(100.0, a) for a in np.linspace(1000.0, 20000.0, 64)]
    response = plant.simulate(move)
    assert plant.rate_hz is not None
    held = lti.held_inputs([move], 1.0 / plant.rate_hz, response.t.size)[0]
    system = plant.state_space()
    print(f"load before: {os.getloadavg()}")

    t = _interleaved(
        {
            "evaluate": lambda: plant.evaluate_many([move]),
            "evaluate (reference)": lambda: sz.reference_metrics(plant, [move]),
            "simulate": lambda: plant.simulate(move),
            "simulate (reference)": lambda: sz.reference_responses(plant, [move]),
            "evaluate_profile": lambda: evaluate_profile(plant, move),
        },
        args.repeats,
    )
    t.update(
        {
            f"batch of 64 {k}": v / len(batch)
            for k, v in _interleaved(
                {"": lambda: plant.evaluate_many(batch), "(reference)": lambda: sz.reference_metrics(plant, batch)},
                max(3, args.repeats // 30),
            ).items()
        }
    )
    t["scipy.signal.lsim"] = _interleaved({"": lambda: signal.lsim(system, held, response.t, interp=False)}, max(5, args.repeats // 30))[""]

    _, y, _ = signal.lsim(system, held, response.t, interp=False)
    diff = float(np.max(np.abs(y - response.states[:, -1])) / np.max(np.abs(y)))
    print(f"plant: {plant}; {response.t.size} samples at {plant.rate_hz:.0f} Hz ({response.t[-1]:.3f} s)")
    for k, v in t.items():
        print(f"{k:28s} {v * 1e6:10.1f} us per move")
    print(
        f"evaluate: {t['evaluate (reference)'] / t['evaluate']:.1f}x faster than the reference, {t['scipy.signal.lsim'] / t['evaluate']:.0f}x than lsim"
    )
    print(
        f"simulate: {t['simulate (reference)'] / t['simulate']:.1f}x faster than the reference, {t['scipy.signal.lsim'] / t['simulate']:.0f}x than lsim"
    )
    print(f"batch:    {t['batch of 64 (reference)'] / t['batch of 64 ']:.1f}x faster than the reference")
    same = plant.evaluate_many([move]) == sz.reference_metrics(plant, [move])
    print(f"max relative difference from lsim: {diff:.2e}; metrics equal to the reference: {same}")
    print(f"load after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
