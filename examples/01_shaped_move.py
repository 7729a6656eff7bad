"""Build a vibration-minimising move for two modes, sample it at 2 kHz, plot it.

Run: python examples/01_shaped_move.py  (writes out/01_shaped_move.png and .csv)
"""

from pathlib import Path

import numpy as np

from flexshape.families.table import get_profile
from flexshape.plants.arm.modes import default_modes_rad_s
from flexshape.plots import plot_profiles
from flexshape.thesis import BAND, CONTROL_RATE_HZ, MOTOR_MOVE

MODES_RAD_S = [float(w) for w in default_modes_rad_s()]  # the thesis robot at theta = (0, 0)
A_MAX = 45.0  # rad/s^2
BASIS = "ramped-sinusoid"

out = Path("out")
soft, firm = (get_profile(BASIS, MOTOR_MOVE, A_MAX, modes_rad_s=MODES_RAD_S, rho=rho) for rho in (0.4, 1.0))
for rho, prof in ((0.4, soft), (1.0, firm)):
    print(f"rho = {rho:<5g} actuation {prof.duration:.4f} s  Gamma {prof.info.gamma:.4f}")
samples = firm.sample(CONTROL_RATE_HZ)
out.mkdir(exist_ok=True)
np.savetxt(out / "01_shaped_move.csv", samples.columns(), delimiter=",", header="t,position,velocity,acceleration", comments="")
plot_profiles([soft, firm], ["rho = 0.4", "rho = 1"], modes_rad_s=MODES_RAD_S, band=BAND[BASIS], path=out / "01_shaped_move.png")
print(f"wrote {out / '01_shaped_move.png'} (Fig. 4.7 of the thesis, recomputed)")
