"""Profile plots shade the band the profile was designed with, not a guess from its kind."""

from types import SimpleNamespace

import numpy as np
import pytest

from flexshape.families.table import get_profile
from flexshape.plots import plot_profiles, profile_band

MODES = [3.629, 16.726]


def _spans(fig):
    """(left, right) in rad/s of every shaded band on the spectrum axis."""
    ax = fig.axes[-1]
    out = []
    for p in ax.patches:
        xs = [p.get_x(), p.get_x() + p.get_width()] if hasattr(p, "get_width") else np.asarray(p.get_xy())[:, 0]
        out.append((float(min(xs)), float(max(xs))))
    return sorted(out)


@pytest.fixture(scope="module")
def shaped():
    return get_profile("ramped-sinusoid", 6.0, 45.0, modes_rad_s=MODES, rho=0.435, band=0.05)


def test_the_given_band_is_shaded_around_each_mode(shaped):
    spans = _spans(plot_profiles([shaped], modes_rad_s=MODES, band=0.05))
    np.testing.assert_allclose(spans, [(w * 0.95, w * 1.05) for w in MODES], rtol=1e-6)


def test_without_a_band_the_profiles_own_band_is_used(shaped):
    from dataclasses import replace

    own = replace(shaped, info=replace(shaped.info, band=0.2))
    assert profile_band(own) == 0.2 and profile_band(SimpleNamespace(info=SimpleNamespace(band=0.05))) == 0.05
    spans = _spans(plot_profiles([own], modes_rad_s=MODES))
    np.testing.assert_allclose(spans, [(w * 0.8, w * 1.2) for w in MODES], rtol=1e-6)
    assert _spans(plot_profiles([get_profile("bang-bang", 6.0, 45.0)], modes_rad_s=MODES)) == []  # no band of its own: none shaded


def test_cli_profile_plot_uses_the_band_the_user_gave(tmp_path, monkeypatch):
    from flexshape import plots
    from flexshape.cli import main

    seen = {}
    monkeypatch.setattr(plots, "plot_profiles", lambda *a, **kw: seen.update(kw))
    with pytest.raises(SystemExit) as exc:
        main(
            [
                "profile",
                "--a-max",
                "45",
                "--rho",
                "0.435",
                "--modes",
                "3.629,16.726",
                "--band",
                "0.07",
                "--plot",
                str(tmp_path / "p.png"),
                "--json",
            ]
        )
        raise SystemExit(0)
    assert exc.value.code == 0
    assert seen["band"] == 0.07
