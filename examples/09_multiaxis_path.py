"""Several axes: a synchronized shaped move, a path through waypoints both ways, and the arm's three paths.

Run: python examples/09_multiaxis_path.py [OUT_DIR]

Writes a wide CSV and a JointTrajectory-style JSON of the blended path, and
prints the totals of stop-and-go against blended and the arm's path table.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from flexshape.motion import blended, get_multiaxis_profile, stop_and_go
from flexshape.study.paths import compare_arm_paths

MODES, ZETAS = [3.63, 16.72], [0.03, 0.06]


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    move = get_multiaxis_profile("ramped-sinusoid", [6.0, 3.0, -1.5], [45.0, 30.0, 45.0], modes_rad_s=MODES)
    print(move, [round(float(a), 3) for a in move.peak_acceleration()])

    pts = np.array([[0.0, 0.0, 0.0], [1.0, 0.5, -1.0], [2.0, 0.2, -1.5], [1.0, 1.0, 0.0]])
    legs = stop_and_go(pts, "zvd", 20.0, v_max=3.0, modes_rad_s=MODES, zeta=ZETAS, names=["x", "y", "z"])
    smooth = blended(pts, 20.0, v_max=3.0, j_max=200.0, shaper="zv", modes_rad_s=MODES, zeta=ZETAS, names=["x", "y", "z"])
    print(f"stop-and-go {legs.total_time:.3f} s, blended {smooth.total_time:.3f} s, deviations {np.round(smooth.deviations, 3).tolist()}")
    sampled = smooth.sample(1000.0)
    np.savetxt(out / "path.csv", sampled.columns(), delimiter=",", header=",".join(sampled.header()), comments="", fmt="%.10g")
    (out / "path.json").write_text(json.dumps(sampled.joint_trajectory()))

    for row in compare_arm_paths(a_max=45.0).rows:
        print(f"{row.path:10s} total {row.total_move_time:.3f} s, residual {row.peak_residual_acceleration:.3f} m/s^2")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("out/multiaxis"))
