"""A machine given as a transfer function: shape a move for it, simulate it, check against python-control.

The axis: a servo that positions the carriage with a 40 Hz, zeta = 0.05
flexible mode between carriage and tool, tool position from the reference
position (lengths in mm).  Needs the optional extra: pip install 'flexshape[control]'.

Run: python examples/08_state_space.py
"""

import math

import control
import numpy as np

from flexshape.families.table import get_profile
from flexshape.plants import lti
from flexshape.plants.evaluate import simulate_move
from flexshape.plants.statespace import StateSpacePlant

W, ZETA = 2 * math.pi * 40.0, 0.05  # the mode: rad/s, damping ratio
DISTANCE, A_MAX = 100.0, 5000.0  # mm, mm/s^2

axis = control.tf([W * W], [1.0, 2 * ZETA * W, W * W])  # tool position / reference position
plant = StateSpacePlant.from_control(axis, distance=DISTANCE, length_unit="mm", name="axis-40hz")
modes = plant.modes()
print(f"{plant}\n  mode from the eigenvalues: {modes.frequencies_hz[0]:.3f} Hz, zeta {modes.damping_ratios[0]:.4f}")

design = {"modes_rad_s": modes.frequencies_rad_s.tolist(), "zeta": modes.damping_ratios.tolist()}
for family, options in (("bang-bang", {}), ("zv", design), ("zvd", design)):
    prof = get_profile(family, DISTANCE, A_MAX, **options)
    run = simulate_move(plant, prof)
    m = run.metrics
    print(
        f"  {family:9s} actuation {m.actuation_time:.4f} s, settling {m.settling_time:.4f} s, "
        f"peak residual {m.peak_residual_acceleration:.4g} {run.unit} (threshold {run.threshold:g})"
    )

# The cross-check: python-control simulates the same system on the same held input.
response = run.response
held = lti.held_inputs([prof], 1.0 / plant.rate_hz, response.t.size)[0][:, 0]
sampled = control.sample_system(axis, 1.0 / plant.rate_hz, method="zoh")
theirs = np.asarray(control.forced_response(sampled, response.t, held).outputs).ravel()
ours = response.states[:, -1]
print(f"control.forced_response (zero-order hold) vs flexshape: max difference {np.max(np.abs(theirs - ours)):.3g} mm")
continuous = np.asarray(control.forced_response(axis, response.t, prof.at(response.t).position).outputs).ravel()
print(f"control.forced_response (continuous, linear interpolation): max difference {np.max(np.abs(continuous - ours)):.3g} mm")
