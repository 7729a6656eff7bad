"""``Profile.at`` through its compiled :class:`~flexshape.profile.PiecewiseKernel` against the exact evaluator.

Every family's kernel must reproduce ``Profile.exact_at`` (the closed form or
scipy's PPoly) to 1e-12 of the profile's scale, scalar and vectorised, on
sorted and unsorted times, before, inside and after the move.
"""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from conftest import THESIS_MODES
from flexshape.families.table import FAMILIES, ModeUse, get_profile
from flexshape.profile import PiecewiseKernel, SeriesKind, from_piecewise_acceleration
from flexshape.validate import InputError

CHEAP = [name for name in FAMILIES if name != "time-optimal"]


def _assert_kernel_is_exact(profile, t):
    # the profile's scale of each quantity, not the sampled values' (a lone sample at a zero crossing has none)
    scales = (abs(profile.distance), profile.peak_velocity, profile.peak_acceleration)
    fast, ref = profile.at(t), profile.exact_at(t)
    for a, b, scale in zip(fast, ref, scales, strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * scale)
        assert np.shape(a) == np.shape(b)


def _build(name, distance, a_max):
    row = FAMILIES[name]
    modes = None if row.modes is ModeUse.UNUSED else list(THESIS_MODES)
    v_max = 6.0 if name in ("trapezoid", "versine") else None
    return get_profile(name, distance, a_max, v_max=v_max, modes_rad_s=modes)


@pytest.mark.parametrize("name", list(FAMILIES))
def test_every_family_kernel_matches_its_exact_evaluator(name):
    prof = _build(name, 6.0, 45.0)
    assert prof.kernel is not None
    t = np.linspace(-0.1, prof.duration + 0.1, 4001)
    _assert_kernel_is_exact(prof, t)
    rng = np.random.default_rng(0)
    _assert_kernel_is_exact(prof, rng.uniform(-0.1, prof.duration + 0.1, 2000))  # unsorted
    _assert_kernel_is_exact(prof, t.reshape(4001, 1)[::7])  # 2-D, not contiguous


@given(
    st.sampled_from(CHEAP),
    st.one_of(st.floats(0.1, 20.0), st.floats(-20.0, -0.1)),
    st.floats(5.0, 100.0),
    st.lists(st.floats(0.0, 1.0), min_size=1, max_size=30),
)
def test_kernels_match_for_random_moves(name, distance, a_max, fractions):
    prof = _build(name, distance, a_max)
    t = np.asarray(fractions) * prof.duration
    _assert_kernel_is_exact(prof, np.sort(t))
    _assert_kernel_is_exact(prof, t)
    for x in t[:5]:  # the scalar path
        fast, ref = prof.at(float(x)), prof.exact_at(float(x))
        for a, b in zip(fast, ref, strict=True):
            assert abs(float(a) - float(b)) <= 1e-12 * max(abs(prof.distance), prof.peak_acceleration, prof.peak_velocity)


def test_ends_and_rest_are_exact():
    prof = get_profile("ramped-sinusoid", 6.0, 45.0, modes_rad_s=list(THESIS_MODES))
    start, end = prof.at(0.0), prof.at(prof.duration)
    assert float(start.position) == 0.0 and float(start.velocity) == 0.0
    final = prof.final
    assert float(end.position) == float(final.position) and float(end.velocity) == float(final.velocity)
    before, after = prof.at(np.array([-1.0, np.nan])), prof.at(prof.duration + 1.0)
    assert before.position.tolist() == [0.0, 0.0] and before.acceleration.tolist() == [0.0, 0.0]
    assert float(after.position) == 6.0 and float(after.velocity) == 0.0 == float(after.acceleration)


def test_mirrored_profile_has_mirrored_kernel():
    up = get_profile("versine", 6.0, 45.0, v_max=6.0, modes_rad_s=list(THESIS_MODES))
    down = get_profile("versine", -6.0, 45.0, v_max=6.0, modes_rad_s=list(THESIS_MODES))
    t = np.linspace(0, up.duration, 101)
    for a, b in zip(up.at(t), down.at(t), strict=True):
        np.testing.assert_array_equal(a, -b)


def test_power_kernel_of_a_piecewise_polynomial():
    prof = from_piecewise_acceleration("ramp", np.array([0.0, 1.0, 2.0]), np.array([[1.0, -1.0], [0.0, 1.0]]))
    kern = prof.kernel()
    assert isinstance(kern, PiecewiseKernel) and kern.kind is SeriesKind.POWER
    assert repr(kern) == "PiecewiseKernel(power, 2 pieces, 4 terms)"
    _assert_kernel_is_exact(prof, np.linspace(-0.5, 2.5, 301))
    np.testing.assert_allclose(prof.at(0.5).position, 0.5**3 / 6, rtol=1e-15)


def test_sample_uses_the_kernel_and_matches_exact():
    prof = get_profile("ramped-sinusoid", 6.0, 45.0, modes_rad_s=list(THESIS_MODES))
    s = prof.sample(2000.0)
    ref = prof.exact_at(s.t)
    np.testing.assert_allclose(s.acceleration, ref.acceleration, rtol=1e-12, atol=1e-12 * 45.0)
    np.testing.assert_allclose(s.position, ref.position, rtol=1e-12, atol=1e-12 * 6.0)


@pytest.mark.parametrize("name", ["ramped-sinusoid", "versine", "trapezoid"])
@pytest.mark.parametrize("engine", ["compiled", "numpy"])
def test_the_scalar_fast_path_is_the_array_path_bit_for_bit(name, engine):
    prof = _build(name, 6.0, 45.0).with_engine(engine)
    times = [-1.0, -0.0, 0.0, 1e-300, 0.37 * prof.duration, prof.duration, prof.duration + 2.0]
    times += [float(x) for x in np.random.default_rng(5).uniform(0.0, prof.duration, 40)]
    for t in times:
        for given_as in (t, np.float64(t), np.array(t)):
            point = prof.at(given_as)
            row = prof.at(np.array([t]))
            for x, y in zip(point, row, strict=True):
                # a number gives numpy floats, a 0-d array 0-d arrays (as before the fast path)
                assert type(x) is (np.ndarray if isinstance(given_as, np.ndarray) else np.float64)
                assert np.shape(x) == () and x.tobytes() == y[0].tobytes(), (t, type(given_as))
    if name == "trapezoid":
        assert prof.at(2).position == prof.at(2.0).position  # an int is a time too


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf"), np.float64("nan")])
def test_the_scalar_fast_path_still_refuses_non_finite_times(bad):
    prof = _build("ramped-sinusoid", 6.0, 45.0)
    with pytest.raises(InputError, match="time t must be finite"):
        prof.at(bad)
