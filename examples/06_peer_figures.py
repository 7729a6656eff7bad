"""Draw the two figures of docs/peers.md: sensitivity curves and the peer profiles.

Run: python examples/06_peer_figures.py   (writes docs/figures/peers_*.png)
"""

from pathlib import Path

from flexshape.families.sensitivity import sensitivity_curves
from flexshape.families.table import get_profile
from flexshape.plants.arm import ArmPlant
from flexshape.plots import plot_profiles, plot_sensitivity
from flexshape.thesis import BAND, MOTOR_MOVE, VERSINE_V_MAX

design = ArmPlant().modes(0.0)
modes, zetas = [float(w) for w in design.frequencies_rad_s], [float(z) for z in design.damping_ratios]
A_MAX, V_MAX = 30.0, VERSINE_V_MAX  # rad/s^2, rad/s
profiles = {
    "trapezoid": get_profile("trapezoid", MOTOR_MOVE, A_MAX, v_max=V_MAX),
    "zvd": get_profile("zvd", MOTOR_MOVE, A_MAX, v_max=V_MAX, modes_rad_s=modes, zeta=zetas),
    "s-curve": get_profile("s-curve", MOTOR_MOVE, A_MAX, v_max=V_MAX, modes_rad_s=modes),
    "time-optimal": get_profile("time-optimal", MOTOR_MOVE, A_MAX, v_max=V_MAX, modes_rad_s=modes, zeta=zetas),
    "ramped-sinusoid": get_profile("ramped-sinusoid", MOTOR_MOVE, A_MAX, modes_rad_s=modes, rho=0.24),
}
out = Path(__file__).resolve().parents[1] / "docs" / "figures"
out.mkdir(parents=True, exist_ok=True)
curves = [c for prof in profiles.values() for c in sensitivity_curves(prof, modes, a_max=A_MAX)]
plot_sensitivity(curves, out / "peers_sensitivity.png")
peers = [p for k, p in profiles.items() if k != "ramped-sinusoid"]
plot_profiles(
    peers, [k for k in profiles if k != "ramped-sinusoid"], modes_rad_s=modes, band=BAND["ramped-sinusoid"], path=out / "peers_profiles.png"
)
print(f"wrote {out}/peers_sensitivity.png and peers_profiles.png")
