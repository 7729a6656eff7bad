"""Smoke tests of the robot figures (Figs. 3.4, 4.2, 4.5/4.14)."""

import numpy as np

from flexshape.plants.arm.metrics import simulate_move
from flexshape.plants.arm.modes import default_modes_rad_s, robot_modes
from flexshape.plots import plot_modes, plot_response, plot_settling
from flexshape.families.elementary import bang_bang


def test_figures_are_written(tmp_path):
    run = simulate_move(bang_bang(6.0, 20.0), hold_s=1.0)
    sim = run.simulation
    plot_modes(robot_modes(None, np.linspace(0, np.pi, 7)), tmp_path / "modes.png")
    fig = plot_response(sim, tmp_path / "resp.png", modes_rad_s=list(default_modes_rad_s()))
    assert len(fig.axes) == 10
    plot_settling(sim.t, sim.endpoint_acceleration, 1.0954, run.metrics.settling_time, 0.3, tmp_path / "settle.png")
    plot_settling(sim.t, sim.endpoint_acceleration, 1.0954, float("inf"), 0.3, tmp_path / "unsettled.png")
    for name in ("modes", "resp", "settle", "unsettled"):
        assert (tmp_path / f"{name}.png").stat().st_size > 1000
