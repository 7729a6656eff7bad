"""The arm's figures (Figs. 3.4, 4.2, 4.5/4.14) through the plant and its results."""

import numpy as np

from flexshape.families.elementary import bang_bang
from flexshape.plants.arm import ArmPlant
from flexshape.plants.base import mode_curve
from flexshape.plants.evaluate import simulate_move
from flexshape.plots import plot_settling


def test_figures_are_written(tmp_path):
    arm = ArmPlant()
    run = simulate_move(arm, bang_bang(6.0, 20.0), hold_s=1.0)
    mode_curve(arm, np.linspace(0, np.pi, 7)).plot(tmp_path / "modes.png")
    fig = arm.plot_response(run.response, tmp_path / "resp.png")
    assert len(fig.axes) == 10
    run.plot(tmp_path / "settle.png")
    r = run.response
    plot_settling(r.t, r.output, 1.0954, float("inf"), 0.3, tmp_path / "unsettled.png")
    for name in ("modes", "resp", "settle", "unsettled"):
        assert (tmp_path / f"{name}.png").stat().st_size > 1000
