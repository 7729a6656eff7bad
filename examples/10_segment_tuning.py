"""Table 4.2's actuation times with the versine mirrored and tuned per segment.

The thesis's versine "is fine-tuned for each segment" (Sec. 2.4): here the
acceleration segment is shaped for the arm's modes at the start
configuration (theta2 = 0) and the deceleration segment for those at the end
(theta2 = 1.2 rad).  Writes src/flexshape/data/fidelity/versine_actuation.csv.

    PYTHONPATH=src python examples/10_segment_tuning.py
"""

from __future__ import annotations

import csv
from pathlib import Path

from flexshape import thesis
from flexshape.families.table import get_profile
from flexshape.plants.arm.plant import ArmPlant
from flexshape.plants.path import with_end_modes

OUT = Path(__file__).resolve().parents[1] / "src" / "flexshape" / "data" / "fidelity" / "versine_actuation.csv"


def main() -> None:
    arm = ArmPlant()
    modes = [float(w) for w in arm.modes().frequencies_rad_s]
    per_segment = with_end_modes(arm, {"segment_tuning": "per-segment"})
    rows = []
    for t in thesis.thesis_optima("versine"):
        kw = {"v_max": thesis.VERSINE_V_MAX, "modes_rad_s": modes, "rho": t.rho}
        mirrored = get_profile("versine", arm.distance, t.a_max, **kw).duration
        tuned = get_profile("versine", arm.distance, t.a_max, **kw, **per_segment).duration
        rows.append((t.a_max, t.rho, t.actuation_time, mirrored, mirrored / t.actuation_time - 1, tuned, tuned / t.actuation_time - 1))
    OUT.parent.mkdir(parents=True, exist_ok=True)
    tmp = OUT.with_suffix(".tmp")
    with tmp.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["a_max_rad_s2", "rho", "thesis_actuation_time_s", "mirrored_s", "mirrored_error", "per_segment_s", "per_segment_error"])
        w.writerows([[f"{x:.6g}" for x in r] for r in rows])
    tmp.replace(OUT)
    mean = lambda k: sum(abs(r[k]) for r in rows) / len(rows)  # noqa: E731
    print(f"mean |error|: mirrored {mean(4):.2%}, per segment {mean(6):.2%}; wrote {OUT}")


if __name__ == "__main__":
    main()
