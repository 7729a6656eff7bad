"""The thesis study on the identified and on the calibrated arm, against Tables 4.1 and 4.2.

Calibrates the link dissipation on the bang-bang benchmark only, then runs
the full sweeps (one process) and writes under src/flexshape/data/fidelity/:

* ``calibration.json``  -- the fit;
* ``optima.csv``        -- every case's optimum per basis and a_max beside the thesis's;
* ``goal.csv``          -- per case and basis, the a_max matching in rho (x1.3) and total (3 %).

Cases: ``identified`` (versine per segment), ``identified-mirrored`` (versine
mirrored), ``calibrated`` (per segment), ``calibrated-mirrored``.

    PYTHONPATH=src python benchmarks/fidelity_study.py [--quick]
"""

from __future__ import annotations

import argparse
import csv
import json
import time
from pathlib import Path

from flexshape.plants.arm.calibrate import calibrate_dissipation
from flexshape.plants.arm.plant import ArmPlant
from flexshape.study.fidelity import fidelity_rows, goal_summary, study_optima

OUT = Path(__file__).resolve().parents[1] / "src" / "flexshape" / "data" / "fidelity"


def _write_csv(path: Path, rows: list[dict]) -> None:
    tmp = path.with_suffix(".tmp")
    with tmp.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{x:.6g}" if isinstance(x, float) else x) for k, x in r.items()})
    tmp.replace(path)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="a_max 45 only, coarse rho (a smoke run)")
    args = ap.parse_args()
    OUT.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    cal = calibrate_dissipation()
    print(cal, f"{time.time() - t0:.1f} s", flush=True)
    (OUT / "calibration.json").write_text(json.dumps(cal.to_dict(), indent=2) + "\n")
    a_max = (45.0,) if args.quick else None
    rho = None
    cases = [
        ("identified", ArmPlant(), ("ramped-sinusoid", "versine"), "per-segment"),
        ("identified-mirrored", ArmPlant(), ("versine",), "mirrored"),
        ("calibrated", cal.plant, ("ramped-sinusoid", "versine"), "per-segment"),
        ("calibrated-mirrored", cal.plant, ("versine",), "mirrored"),
    ]
    rows = []
    for name, plant, bases, tuning in cases:
        t = time.time()
        optima, _ = study_optima(plant, bases, versine_tuning=tuning, a_max=a_max, rho=rho)
        rows += fidelity_rows(name, optima)
        print(f"{name}: {len(optima)} optima in {time.time() - t:.0f} s", flush=True)
        _write_csv(OUT / "optima.csv", [r.to_dict() for r in rows])
        _write_csv(OUT / "goal.csv", goal_summary(rows))
    print(f"done in {time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()
