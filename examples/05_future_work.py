"""Thesis Sec. 5.3 future work, measured: weight the modes differently, normalise the two terms.

For each a_max the best total move time over a log grid of rho is found for
the thesis objective and for each variant, on the simulated default robot.
Because rho is swept, only the *ratio* of the mode weights matters.

Run: python examples/05_future_work.py   (about a minute on 2 cores)
Writes docs/future_work.csv; summarised in docs/future_work.md.
"""

import csv
from pathlib import Path

import numpy as np

from flexshape.families.table import get_profile
from flexshape.plants import evaluate_profiles, load_plant
from flexshape.plants.arm.modes import default_modes_rad_s
from flexshape.thesis import MOTOR_MOVE, VERSINE_V_MAX

MODES = default_modes_rad_s()
RHO = np.geomspace(1e-3, 1e3, 97)
VARIANTS = {
    "thesis objective": {},
    "mode weights 1 : 0.25": {"mode_weights": [1.0, 0.25]},
    "mode weights 1 : 0.5": {"mode_weights": [1.0, 0.5]},
    "mode weights 1 : 2": {"mode_weights": [1.0, 2.0]},
    "normalised terms": {"normalize": True},
}


def best(basis, a_max, options):
    kw = {"v_max": VERSINE_V_MAX} if basis == "versine" else {}
    profiles = [get_profile(basis, MOTOR_MOVE, a_max, modes_rad_s=MODES, rho=r, **kw, **options) for r in RHO]
    metrics = evaluate_profiles(load_plant(), profiles)
    totals = np.array([m.total_move_time for m in metrics])
    k = int(np.argmin(totals))
    return RHO[k], metrics[k]


rows = []
for basis in ("ramped-sinusoid", "versine"):
    for a_max in (30.0, 45.0, 60.0, 75.0):
        base = None
        for name, options in VARIANTS.items():
            rho, m = best(basis, a_max, options)
            base = m.total_move_time if base is None else base
            rows.append([basis, a_max, name, rho, m.actuation_time, m.settling_time, m.total_move_time, m.total_move_time / base - 1])
            print(f"{basis:16s} a_max {a_max:4g} {name:22s} rho* {rho:9.4g}  total {m.total_move_time:.4f} s ({rows[-1][-1]:+.2%})")

out = Path(__file__).resolve().parents[1] / "docs" / "future_work.csv"
with out.open("w", newline="") as fh:
    w = csv.writer(fh)
    w.writerow(["basis", "a_max", "variant", "best_rho", "actuation_time_s", "settling_time_s", "total_move_time_s", "vs_thesis_objective"])
    w.writerows(rows)
print(f"wrote {out}")
