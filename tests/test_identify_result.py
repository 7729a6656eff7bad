"""The identification result: JSON form, Modes, modal plant file, repr and plot."""

import sys

import numpy as np
import pytest

from flexshape.identify import Identification, IdentifiedMode, Method, forced_response, free_decay, identify
from flexshape.plants.base import Modes

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

MODE_KEYS = {"frequency_hz", "frequency_rad_s", "zeta", "amplitude", "frequency_uncertainty_hz", "zeta_uncertainty"}


@pytest.fixture(scope="module")
def decay_result():
    return identify(free_decay([61.0, 25.0], [0.02, 0.03], [0.5, 1.0], fs=1000.0, seed=3))


@pytest.fixture(scope="module")
def psd_result():
    return identify(forced_response([30.0, 75.0], [0.05, 0.04], fs=300.0, duration_s=120.0, seed=2))


def test_to_dict_has_exactly_method_and_modes(decay_result, psd_result):
    for r, name in ((decay_result, "decay"), (psd_result, "psd")):
        d = r.to_dict()
        assert set(d) == {"method", "modes"} and d["method"] == name
        assert len(d["modes"]) == 2
        for m in d["modes"]:
            assert set(m) == MODE_KEYS and all(isinstance(v, float) for v in m.values())
            assert m["frequency_rad_s"] == pytest.approx(2 * np.pi * m["frequency_hz"])


def test_modes_are_sorted_by_frequency(decay_result):
    f = [m.frequency_hz for m in decay_result.modes]
    assert f == sorted(f) and f[0] == pytest.approx(25.0, rel=0.01)


def test_modes_object(decay_result):
    m = decay_result.modes_object()
    assert isinstance(m, Modes) and len(m) == 2
    np.testing.assert_allclose(m.frequencies_hz, [25.0, 61.0], rtol=0.01)
    np.testing.assert_allclose(m.damping_ratios, [0.03, 0.02], rtol=0.1)


def test_repr_is_short(decay_result, psd_result):
    for r in (decay_result, psd_result):
        text = repr(r)
        assert text.startswith("Identification(method=") and len(text) < 200 and "array" not in text
    assert "±" in repr(decay_result.modes[0])


def test_to_toml_is_a_modal_plant_file(decay_result, psd_result):
    for r in (decay_result, psd_result):
        doc = tomllib.loads(r.to_toml("axis_x"))
        assert doc["kind"] == "modal" and doc["name"] == "axis_x" and doc["frequency_unit"] == "Hz"
        assert len(doc["modes"]) == 2
        assert {"frequency_hz", "zeta", "participation"} <= set(doc["modes"][0])
        assert sum(m["participation"] for m in doc["modes"]) == pytest.approx(1.0, abs=1e-5)
        np.testing.assert_allclose([m["frequency_hz"] for m in doc["modes"]], [x.frequency_hz for x in r.modes], rtol=1e-5)
    # the decay's larger ring-down has the larger share
    shares = [m["participation"] for m in tomllib.loads(decay_result.to_toml())["modes"]]
    assert shares[0] > shares[1]


def test_plot_draws_both_kinds(decay_result, psd_result, tmp_path):
    for r, name in ((decay_result, "decay.png"), (psd_result, "psd.png")):
        fig = r.plot(str(tmp_path / name))
        assert (tmp_path / name).stat().st_size > 5000
        ax = fig.axes[0]
        assert len(ax.lines) >= (4 if r.method is Method.PSD else 2)  # data and fit; the spectrum's floor and peaks too
        assert np.isfinite(r.fit).any() and r.fit.size == r.x.size


def test_empty_identification_has_no_participation():
    r = Identification(Method.PSD, [], np.zeros(2), np.zeros(2))
    assert r.participation().size == 0 and r.to_dict() == {"method": "psd", "modes": []}
    m = IdentifiedMode.from_hz(10.0, 0.05, 1.0, 0.1, 0.01)
    assert m.frequency_rad_s == pytest.approx(20 * np.pi)
