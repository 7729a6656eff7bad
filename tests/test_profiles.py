"""Profile objects, sampling, bang-bang and trapezoid (thesis Sec. 4.2)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from conftest import check_rest_to_rest
from flexshape.families.elementary import bang_bang, trapezoid
from flexshape.profile import from_piecewise_acceleration, from_table
from flexshape.validate import InputError


def test_thesis_benchmark_bang_bang_lasts_2_s():
    """Sec. 4.2 / Fig. 4.3: a_max = 6 rad/s^2 over 6 rad is a 2 s bang-bang (Eq. 2.16)."""
    prof = bang_bang(6.0, 6.0)
    assert prof.duration == pytest.approx(2.0, rel=1e-15)
    assert prof.peak_velocity == pytest.approx(6.0, rel=1e-15)
    np.testing.assert_allclose(prof.at(np.array([0.5, 1.0, 1.5])).acceleration, [6.0, -6.0, -6.0])


@given(st.one_of(st.floats(0.01, 100), st.floats(-100, -0.01)), st.floats(0.1, 500), st.one_of(st.none(), st.floats(0.05, 50)))
def test_trapezoid_invariants(distance, a_max, v_max):
    prof = trapezoid(distance, a_max, v_max)
    check_rest_to_rest(prof, distance, a_max, v_max)


def test_trapezoid_coasts_at_v_max_and_is_time_optimal():
    prof = trapezoid(6.0, 45.0, 6.0)
    assert prof.duration == pytest.approx(6.0 / 6.0 + 6.0 / 45.0, rel=1e-14)
    assert prof.at(np.array([0.5])).velocity[0] == pytest.approx(6.0)


def test_sample_lies_on_the_controller_grid_and_ends_at_rest():
    prof = bang_bang(6.0, 45.0)
    s = prof.sample(2000.0, hold_s=0.01)
    np.testing.assert_allclose(np.diff(s.t), 5e-4, rtol=1e-9)
    assert s.t[-1] >= prof.duration + 0.01 - 1e-12
    assert s.position[-1] == pytest.approx(6.0, rel=1e-12) and s.velocity[-1] == 0.0
    np.testing.assert_allclose(s.at(s.t[:5]).position, s.position[:5], rtol=1e-15)
    assert s.rate_hz == pytest.approx(2000.0)
    assert s.columns().shape == (s.t.size, 4)


def test_piecewise_polynomial_velocity_and_position_are_exact_antiderivatives():
    """A linear acceleration ramp: v = a t^2/(2T) ... integrated in closed form."""
    prof = from_piecewise_acceleration("ramp", np.array([0.0, 1.0, 2.0]), np.array([[2.0, -2.0], [0.0, 2.0]]))
    t = np.array([0.5, 1.0, 1.5, 2.0])
    acc_expected = np.array([1.0, 2.0, 1.0, 0.0])
    np.testing.assert_allclose(prof.at(t).acceleration, acc_expected, atol=1e-15)
    np.testing.assert_allclose(prof.at(np.array([1.0])).velocity, [1.0], rtol=1e-15)
    np.testing.assert_allclose(prof.final.velocity, 2.0, rtol=1e-15)
    assert prof.peak_acceleration == pytest.approx(2.0)


def test_from_table_rejects_bad_time_axes():
    t = np.array([0.0, 0.1, 0.1, 0.3])
    with pytest.raises(InputError, match=r"strictly increasing, but t\[2\] = 0.1"):
        from_table(t, t, t, t)
    with pytest.raises(InputError, match="NaN"):
        from_table(np.array([0.0, 1.0]), np.array([0.0, np.nan]), np.zeros(2), np.zeros(2))


@pytest.mark.parametrize("args,match", [((0.0, 6.0), "distance must be nonzero"), ((6.0, 0.0), "a_max must be > 0, got 0")])
def test_bang_bang_bad_input(args, match):
    with pytest.raises(InputError, match=match):
        bang_bang(*args)


def test_profile_repr_is_short_and_to_dict_has_the_cli_keys():
    prof = bang_bang(6.0, 6.0)
    text = repr(prof)
    assert text.startswith("Profile('bang-bang'") and "duration=2 s" in text and len(text) < 200
    record = prof.to_dict()
    assert list(record) == [
        "basis", "actuation_time", "profile_time", "gamma", "peak_acceleration", "peak_velocity", "distance",
        "final_position", "final_velocity", "coefficients", "modes_rad_s", "frequency_points_rad_s", "rho",
        "solver", "coast_time", "cruise_velocity", "segments",
    ]  # fmt: skip
    assert record["basis"] == "bang-bang" and record["gamma"] is None and record["coefficients"] == []
    assert record["profile_time"] == prof.duration and record["final_position"] == pytest.approx(6.0, rel=1e-15)
    assert prof.info.to_dict() == {}


def test_shaped_profile_record_and_info():
    from conftest import THESIS_MODES
    from flexshape.shaping import ShapedInfo, versine

    prof = versine(6.0, 45.0, THESIS_MODES, 6.0)
    assert isinstance(prof.info, ShapedInfo) and prof.info.segments == 2 and prof.info.band == 0.05
    record = prof.to_dict()
    assert record["basis"] == "versine" and record["gamma"] == prof.info.gamma and record["solver"] == "robust"
    assert record["modes_rad_s"] == list(THESIS_MODES) and len(record["frequency_points_rad_s"]) == 22
    assert record["coast_time"] == prof.info.coast_time and record["cruise_velocity"] == prof.info.cruise_velocity
    info = prof.info.to_dict()
    assert info["basis"] == "versine" and isinstance(info["coefficients"], list) and len(info["coefficients"]) == 20
    assert "coefficients=<20 values>" in repr(prof.info)


def test_every_family_names_its_profiles():
    from flexshape.families import FAMILIES, get_profile

    for name in FAMILIES:
        kw = {} if name == "ramped-sinusoid" else {"v_max": 6.0}
        options = {"knot_dt": 0.02, "points": 3, "residual_tol": 0.5} if name == "time-optimal" else {}
        prof = get_profile(name, 6.0, 30.0, modes_rad_s=[3.63], **kw, **options)
        assert prof.kind == name


def test_family_options_come_from_the_table():
    from flexshape.families import FAMILIES, get_profile

    # The versine takes the shaping options of the ramped sinusoid, plus its segment tuning.
    assert FAMILIES["versine"].options == (*FAMILIES["ramped-sinusoid"].options, "segment_tuning", "end_modes_rad_s")
    assert FAMILIES["s-curve"].needs_modes(()) and not FAMILIES["s-curve"].needs_modes(("jerk",))
    assert not FAMILIES["bang-bang"].needs_modes(()) and FAMILIES["zv"].needs_modes(("jerk",))
    with pytest.raises(InputError, match="profile family 'trapezoid' does not take option"):
        get_profile("trapezoid", 6.0, 30.0, v_max=6.0, rho=1.0)


def test_per_mode_broadcasts_and_names_the_value():
    from flexshape import validate as v

    np.testing.assert_array_equal(v.per_mode("zeta", 0.1, 3, v.nonnegative), [0.1, 0.1, 0.1])
    np.testing.assert_array_equal(v.per_mode("zeta", [0.1, 0.2], 2), [0.1, 0.2])
    with pytest.raises(InputError, match="zeta needs one value per mode"):
        v.per_mode("zeta", [0.1, 0.2], 3)
    with pytest.raises(InputError, match="w needs one weight per mode"):
        v.per_mode("w", [1.0], 2, broadcast=False, noun="weight")
    with pytest.raises(InputError, match="zeta must be >= 0"):
        v.per_mode("zeta", -0.1, 2, v.nonnegative)
