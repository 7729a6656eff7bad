"""Recompute the actuation times of thesis Tables 4.1 and 4.2 and the Gamma-solver convergence.

Run: python examples/02_thesis_tables.py
Writes docs/reproduction_actuation.csv (checked by tests/test_shaping.py).
"""

import csv
from importlib import resources
from pathlib import Path

import numpy as np

from flexshape.shaping import ramped_sinusoid, solver_convergence, versine

MODES = (3.629, 16.726)
rows = []
for basis, table, fn, kw in [
    ("ramped-sinusoid", "table_4_1_ramped_sinusoid.csv", ramped_sinusoid, {}),
    ("versine", "table_4_2_versine.csv", versine, {"v_max": 6.0}),
]:
    text = resources.files("flexshape").joinpath("data", table).read_text()
    for row in csv.DictReader(text.splitlines()):
        a, rho, thesis = float(row["a_max_rad_s2"]), float(row["rho"]), float(row["actuation_time_s"])
        prof = fn(6.0, a, MODES, rho=rho, **kw)
        rows.append([basis, a, rho, thesis, round(prof.duration, 6), round(prof.info.gamma, 6), round(prof.duration / thesis - 1, 6)])
        print(f"{basis:16s} a_max {a:4g} rho {rho:6g}  thesis {thesis:.4f} s  ours {prof.duration:.4f} s  ({rows[-1][-1]:+.2%})")

out = Path(__file__).resolve().parents[1] / "docs" / "reproduction_actuation.csv"
with out.open("w", newline="") as fh:
    w = csv.writer(fh)
    w.writerow(["basis", "a_max_rad_s2", "rho", "thesis_actuation_time_s", "ours_actuation_time_s", "gamma", "relative_error"])
    w.writerows(rows)
print(f"wrote {out}")

a_grid = np.arange(30, 80, 5)
for basis, rho_grid in [("ramped-sinusoid", np.arange(1, 201) * 0.005), ("versine", np.arange(1, 201) * 0.05)]:
    rep = solver_convergence(basis, a_grid, rho_grid, MODES)
    print(
        f"{basis}: robust {rep.robust_rate:.1%}, thesis {rep.thesis_rate:.1%} of {rep.total} "
        f"(by first guess {rep.thesis_by_guess}; {rep.thesis_other_root} at a larger fixed point)"
    )
