"""Build a vibration-minimising move for two modes, sample it at 2 kHz, plot it.

Run: python examples/01_shaped_move.py  (writes out/01_shaped_move.png and .csv)
"""

from pathlib import Path

import numpy as np

from flexshape.families.table import get_profile
from flexshape.plots import plot_profiles

MODES_RAD_S = [3.629, 16.726]  # the thesis robot at theta = (0, 0)

out = Path("out")
soft = get_profile("ramped-sinusoid", 6.0, 45.0, modes_rad_s=MODES_RAD_S, rho=0.4)
firm = get_profile("ramped-sinusoid", 6.0, 45.0, modes_rad_s=MODES_RAD_S, rho=1.0)
for prof in (soft, firm):
    print(f"rho = {prof.info.rho:<5g} actuation {prof.duration:.4f} s  Gamma {prof.info.gamma:.4f}")
samples = firm.sample(2000.0)
out.mkdir(exist_ok=True)
np.savetxt(out / "01_shaped_move.csv", samples.columns(), delimiter=",", header="t,position,velocity,acceleration", comments="")
plot_profiles([soft, firm], ["rho = 0.4", "rho = 1"], modes_rad_s=MODES_RAD_S, band=0.1, path=out / "01_shaped_move.png")
print(f"wrote {out / '01_shaped_move.png'} (Fig. 4.7 of the thesis, recomputed)")
