"""Simulate the thesis's bang-bang benchmark and a shaped move on the two-link arm.

Run: python examples/03_simulate_robot.py   (writes out/03_*.png)
"""

from pathlib import Path

from flexshape.families.elementary import bang_bang
from flexshape.families.table import get_profile
from flexshape.plants.arm import ArmPlant
from flexshape.plants.evaluate import simulate_move
from flexshape.plots import plot_response

arm = ArmPlant()  # Table 3.1, documented choices in src/flexshape/data/robot_default.toml
modes = [float(w) for w in arm.modes().frequencies_rad_s]
out = Path("out")
moves = {
    "bang-bang": bang_bang(arm.distance, 6.0),  # Sec. 4.2: 2 s at 6 rad/s^2
    "ramped-sinusoid": get_profile("ramped-sinusoid", arm.distance, 45.0, modes_rad_s=modes, rho=0.435),
}
for name, prof in moves.items():
    run = simulate_move(arm, prof)
    m = run.metrics
    print(
        f"{name:16s} actuation {m.actuation_time:.4f} s  settling {m.settling_time:.4f} s  total {m.total_move_time:.4f} s  "
        f"peak residual {m.peak_residual_acceleration:.3f} m/s^2"
    )
    sim = run.response.extra["simulation"]  # the arm's own record, for its ten-panel plot
    plot_response(sim, out / f"03_{name}_response.png", gear_ratio=arm.robot.r, modes_rad_s=modes, title=name)
    run.plot(out / f"03_{name}_settling.png")
print(f"wrote {out}/03_*.png (Figs. 4.5, 4.14 and 4.2 of the thesis, simulated)")
