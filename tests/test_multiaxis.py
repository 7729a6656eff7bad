"""Synchronized multi-axis moves: every axis reaches its distance, rests, keeps its limits, and ends with the others."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flexshape.families import get_profile
from flexshape.motion import multiaxis
from flexshape.motion.jerk import profile_jerk
from flexshape.motion.multiaxis import get_multiaxis_profile, per_axis
from flexshape.validate import InputError

REL = 1e-9


def _distances(n):
    mag = st.floats(0.05, 20.0)
    return st.lists(st.tuples(mag, st.sampled_from([-1.0, 1.0])).map(lambda x: x[0] * x[1]), min_size=n, max_size=n)


@st.composite
def moves(draw):
    k = draw(st.integers(1, 6))
    d = draw(_distances(k))
    a = draw(st.lists(st.floats(1.0, 100.0), min_size=k, max_size=k))
    family = draw(st.sampled_from(["bang-bang", "trapezoid", "zvd", "s-curve"]))
    vm = draw(st.lists(st.floats(0.5, 20.0), min_size=k, max_size=k)) if family in ("trapezoid", "s-curve") or draw(st.booleans()) else None
    jm = draw(st.lists(st.floats(20.0, 500.0), min_size=k, max_size=k)) if family == "s-curve" else None
    return family, d, a, vm, jm


def _check_invariants(m, d, a, vm, jm):
    T = m.duration
    end = m.at(T)
    np.testing.assert_allclose(end.position, d, rtol=REL, atol=1e-12)
    np.testing.assert_allclose(m.final_position(), d, rtol=REL, atol=1e-12)
    assert np.all(end.velocity == 0.0) and np.all(end.acceleration == 0.0)
    t = np.linspace(0.0, T, 4001)
    pt = m.at(t)
    assert np.all(np.abs(pt.acceleration) <= np.asarray(a) * (1 + REL))
    assert np.all(m.peak_acceleration() <= np.asarray(a) * (1 + REL))
    if vm is not None:
        assert np.all(np.abs(pt.velocity) <= np.asarray(vm) * (1 + REL))
        assert np.all(m.peak_velocity() <= np.asarray(vm) * (1 + REL))
    if jm is not None:
        assert np.all(np.abs(pt.jerk) <= np.asarray(jm) * (1 + REL))
    rate = 1000.0
    s = m.sample(rate)
    last = int(np.ceil(T * rate - 1e-9))
    assert s.t.size == last + 1
    for i in range(len(d)):  # every axis comes to rest at the same sample, the first at or after T
        moving = (s.position[:, i] != d[i]) | (s.velocity[:, i] != 0.0)
        assert not np.any(moving[last:])
        assert moving[last - 1] or np.isclose(s.position[last - 1, i], d[i], rtol=0, atol=1e-15)
        assert np.flatnonzero(moving)[-1] == last - 1 or not np.any(moving)


@settings(max_examples=60)
@given(moves())
def test_every_axis_reaches_rests_keeps_its_limits_and_ends_with_the_others(move):
    family, d, a, vm, jm = move
    modes = [3.63] if family == "zvd" else None
    m = get_multiaxis_profile(family, d, a, v_max=vm, j_max=jm, modes_rad_s=modes)
    assert m.shared_modes and len(m.axes) == len(d)
    _check_invariants(m, d, a, vm, jm)


@settings(max_examples=20)
@given(st.integers(1, 4).flatmap(lambda k: st.tuples(_distances(k), st.lists(st.floats(5.0, 80.0), min_size=k, max_size=k))))
def test_axes_shaped_for_their_own_modes_keep_limits_and_end_together(case):
    d, a = case
    modes = [[2.0 + 3.0 * i] for i in range(len(d))]
    m = get_multiaxis_profile("zvd", d, a, modes_rad_s=modes)
    assert not m.shared_modes
    _check_invariants(m, d, a, None, None)
    for ax in m.to_dict()["axes"]:  # re-solved: the notches stay on each axis's modes
        assert ax["frequency_scale"] == pytest.approx(1.0, abs=1e-9)


def _residual(m, i, omega):
    t = np.linspace(0.0, m.duration, 200001)
    acc = m.at(t).acceleration[:, i]
    return abs(np.trapezoid(acc * np.exp(1j * omega * t), t))


def test_each_axis_keeps_its_own_notch_after_synchronization():
    m = get_multiaxis_profile("zvd", [6.0, 2.0], [45.0, 45.0], modes_rad_s=[[3.63], [11.0]])
    bb = get_multiaxis_profile("bang-bang", [6.0, 2.0], [45.0, 45.0])
    for i, w in enumerate((3.63, 11.0)):
        assert _residual(m, i, w) < 1e-4 * _residual(bb, i, w)


def test_shared_shape_is_the_same_normalized_profile_on_every_axis():
    m = get_multiaxis_profile("ramped-sinusoid", [6.0, -3.0, 1.5], [45.0, 10.0, 45.0], modes_rad_s=[3.63, 16.72])
    t = np.linspace(0.0, m.duration, 501)
    pos = m.at(t).position
    np.testing.assert_allclose(pos[:, 1] / -3.0, pos[:, 0] / 6.0, rtol=1e-12, atol=1e-14)
    assert m.peak_acceleration()[1] == pytest.approx(10.0, rel=1e-9)  # the binding axis runs at its limit


def test_an_axis_without_travel_rests():
    m = get_multiaxis_profile("bang-bang", [6.0, 0.0], 45.0)
    pt = m.at(np.linspace(0, m.duration, 11))
    assert np.all(pt.position[:, 1] == 0.0) and np.all(pt.velocity[:, 1] == 0.0)


def test_a_family_that_cannot_be_resolved_is_stretched_and_reports_the_shift(monkeypatch):
    monkeypatch.setattr(multiaxis, "STRETCH_ONLY", frozenset({"zvd"}))
    m = get_multiaxis_profile("zvd", [6.0, 1.0], 45.0, modes_rad_s=[[3.63], [8.0]])
    ax = m.to_dict()["axes"][1]
    assert not ax["resolved"] and ax["frequency_scale"] < 0.99
    assert ax["frequency_scale"] == pytest.approx(ax["own_actuation_time"] / m.duration, rel=1e-12)


def test_to_dict_has_the_axes_and_the_shared_time():
    rec = get_multiaxis_profile("bang-bang", [6.0, 3.0], [45.0, 30.0]).to_dict()
    assert rec["actuation_time"] == pytest.approx(2 * np.sqrt(6.0 / 45.0), rel=1e-12)
    assert [set(ax) >= {"distance", "peak_acceleration", "peak_velocity", "final_position"} for ax in rec["axes"]] == [True, True]


@pytest.mark.parametrize(
    "kwargs,needle",
    [
        ({"distances": [6.0, 3.0], "a_max": [45.0, 30.0, 1.0]}, "a_max has 3 values for 2 axes"),
        ({"distances": [6.0, 3.0], "a_max": [45.0, 0.0]}, "a_max[2] must be > 0"),
        ({"distances": [6.0, 3.0], "a_max": 45.0, "v_max": -1.0}, "v_max[1] must be > 0"),
        ({"distances": [0.0, 0.0], "a_max": 45.0}, "every distance is 0"),
        ({"distances": [1.0] * 65, "a_max": 45.0}, "1 to 64 axes"),
        ({"distances": [6.0, 3.0], "a_max": 45.0, "modes_rad_s": [[3.6]]}, "needs 2 lists of modes"),
        ({"distances": [6.0, 3.0], "a_max": 45.0, "names": ["x"]}, "1 axis names for 2 axes"),
    ],
)
def test_bad_input_is_refused_with_one_line(kwargs, needle):
    with pytest.raises(InputError, match=None) as err:
        get_multiaxis_profile("bang-bang", **kwargs)
    assert needle in str(err.value) and "\n" not in str(err.value)


def test_get_profile_moves_one_axis_and_points_to_the_multiaxis_builder():
    with pytest.raises(InputError, match="get_multiaxis_profile"):
        get_profile("bang-bang", [6.0, 3.0], 45.0)
    assert type(get_profile("bang-bang", 6.0, 45.0)).__name__ == "Profile"


def test_per_axis_broadcasts_one_value():
    assert per_axis("a_max", [3.0], 3).tolist() == [3.0, 3.0, 3.0]


@pytest.mark.parametrize("family,kwargs", [("s-curve", {"v_max": 6.0, "jerk": 200.0}), ("ramped-sinusoid", {"modes_rad_s": [3.63, 16.72]})])
def test_profile_jerk_is_the_derivative_of_the_acceleration(family, kwargs):
    prof = get_profile(family, 6.0, 30.0, **kwargs)
    t = np.linspace(0.01, prof.duration - 0.01, 997)
    h = 1e-6
    fd = (prof.at(t + h).acceleration - prof.at(t - h).acceleration) / (2 * h)
    jerk = profile_jerk(prof, t)
    smooth = np.abs(fd - jerk) < 1e-3 * np.max(np.abs(jerk))
    assert smooth.mean() > 0.97  # all but the samples that straddle a jerk step
    assert np.all(profile_jerk(prof, [-1.0, prof.duration, prof.duration + 1]) == 0.0)
