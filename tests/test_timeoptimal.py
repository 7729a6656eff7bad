"""The robust time-optimal LP profile (flexshape.families.timeoptimal).

Checks the LP's guarantees independently: the residual at every band point
is recomputed from the exact profile by flexshape.families.sensitivity, the travel and
the limits from the profile itself.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import check_rest_to_rest
from flexshape.families import timeoptimal as to
from flexshape.families.elementary import bang_bang_duration
from flexshape.families.sensitivity import reference_level, residual_acceleration
from flexshape.families.table import get_profile
from flexshape.shaping import frequency_points
from flexshape.validate import InputError

MODES = (3.63, 16.72)
ZETAS = (0.028, 0.065)
FAST = dict(knot_dt=1e-2, rate_hz=200.0)  # coarse grids keep the tests fast


def _band_check(p, distance, a_max, modes, zetas, residual_tol, weights=(1.0, 1.0), band=(0.10, 0.10), points=11):
    """Max over bands of residual / tolerance, from the exact profile."""
    worst = 0.0
    for w, z, wt in zip(modes, zetas, weights, strict=True):
        omega = w * np.linspace(1 - band[0], 1 + band[1], points)
        tol = residual_tol * reference_level(distance, a_max, omega, z) / wt
        worst = max(worst, float(np.max(residual_acceleration(p, omega, z) / tol)))
    return worst


@pytest.fixture(scope="module")
def thesis():
    return to.robust_time_optimal(6.0, 6.0, MODES, v_max=6.0, zeta=ZETAS, knot_dt=5e-3)


def test_thesis_move_meets_tolerance_and_limits(thesis):
    """Thesis move (6 rad, a_max 6, v_max 6): residual <= 5 % of bang-bang in both +-10 % bands."""
    p = thesis.profile
    check_rest_to_rest(p, 6.0, 6.0, 6.0)
    assert _band_check(p, 6.0, 6.0, MODES, ZETAS, 0.05) <= 1.0 + 1e-6
    np.testing.assert_allclose(np.max(thesis.band_residual), _band_check(p, 6.0, 6.0, MODES, ZETAS, 0.05), rtol=1e-6)
    assert thesis.duration_s > bang_bang_duration(6.0, 6.0)
    np.testing.assert_allclose(thesis.duration_s * 2000, round(thesis.duration_s * 2000), atol=1e-9)  # on the 2 kHz grid
    np.testing.assert_allclose(thesis.duration_s - thesis.lower_bound_s, 1 / 2000, rtol=1e-9)


def test_one_tick_shorter_is_infeasible(thesis):
    """Shortest on the grid: the farthest move one tick shorter falls short of the target."""
    pb = to._Problem(6.0, 6.0, 6.0, None, *_bands_arrays(6.0, 6.0, 0.05), 5e-3, 8)
    assert to._farthest(pb, thesis.lower_bound_s).d_max < 6.0
    assert to._farthest(pb, thesis.duration_s).d_max >= 6.0


def _bands_arrays(d, a, tol_frac, weights=(1.0, 1.0)):
    omega, zeta, mode = to.RobustBands(MODES, ZETAS, 0.10, 0.10, 11, weights).frequencies()
    ref = np.array([reference_level(d, a, omega[mode == m], ZETAS[m]) for m in range(2)])
    return omega, zeta, tol_frac * ref[mode] / np.asarray(weights)[mode]


def test_loose_tolerance_gives_bang_bang_duration():
    """With a tolerance the bang-bang meets even through the octagon (1.2 > 1 / cos(pi/8)), it is the bang-bang duration."""
    r = to.robust_time_optimal(6.0, 6.0, MODES, residual_tol=1.2, **FAST)
    assert r.duration_s <= bang_bang_duration(6.0, 6.0) + 1 / 200


def test_tighter_tolerance_is_longer_and_secant_equals_bisect():
    """Monotone in the tolerance; both searches give the same duration with fewer secant solves."""
    loose = to.robust_time_optimal(6.0, 30.0, MODES, zeta=ZETAS, residual_tol=0.2, **FAST)
    tight = to.robust_time_optimal(6.0, 30.0, MODES, zeta=ZETAS, residual_tol=0.02, **FAST)
    bis = to.robust_time_optimal(6.0, 30.0, MODES, zeta=ZETAS, residual_tol=0.02, search="bisect", **FAST)
    assert loose.duration_s <= tight.duration_s
    np.testing.assert_allclose(bis.duration_s, tight.duration_s, rtol=1e-12)
    assert tight.lp_solves <= bis.lp_solves


def test_mode_weights_tighten_that_mode():
    """Weight 3 on mode 1: its band residual <= tol / 3, and the move is no shorter."""
    base = to.robust_time_optimal(6.0, 30.0, MODES, zeta=ZETAS, **FAST)
    heavy = to.robust_time_optimal(6.0, 30.0, MODES, zeta=ZETAS, mode_weights=[3.0, 1.0], **FAST)
    assert _band_check(heavy.profile, 6.0, 30.0, MODES, ZETAS, 0.05, weights=(3.0, 1.0)) <= 1 + 1e-6
    assert heavy.duration_s >= base.duration_s


def test_binding_velocity_and_jerk_limits():
    """v_max binds and is respected exactly; the knot-to-knot acceleration change is <= jerk h."""
    r = to.robust_time_optimal(6.0, 30.0, MODES, zeta=ZETAS, v_max=3.0, jerk=2000.0, **FAST)
    p = r.profile
    check_rest_to_rest(p, 6.0, 30.0, 3.0)
    # binding: the farthest move is scaled down by d / d_max (within one 5 ms tick of travel)
    np.testing.assert_allclose(p.peak_velocity, 3.0, rtol=1e-2)
    knots = p.info.breaks
    acc = p.at(0.5 * (knots[:-1] + knots[1:])).acceleration
    steps = np.abs(np.diff(np.concatenate([[0.0], acc, [0.0]])))
    assert np.max(steps) <= 2000.0 * p.info.knot_dt_s * (1 + 1e-6)
    assert _band_check(p, 6.0, 30.0, MODES, ZETAS, 0.05) <= 1 + 1e-6


def test_asymmetric_band():
    """band=(0.25, 0.05): the bound holds on 0.75..1.05 of each mode, recomputed exactly."""
    r = to.robust_time_optimal(6.0, 30.0, MODES, zeta=ZETAS, band=(0.25, 0.05), points=16, **FAST)
    assert _band_check(r.profile, 6.0, 30.0, MODES, ZETAS, 0.05, band=(0.25, 0.05), points=16) <= 1 + 1e-6
    np.testing.assert_allclose(frequency_points([10.0], (0.25, 0.05), 3), [7.5, 9.0, 10.5], rtol=1e-15)


def test_monotonic_forbids_reversal():
    """monotonic=True: velocity >= 0 at every knot (piecewise linear, so everywhere); no shorter."""
    free = to.robust_time_optimal(6.0, 75.0, MODES, zeta=ZETAS, v_max=6.0, **FAST)
    mono = to.robust_time_optimal(6.0, 75.0, MODES, zeta=ZETAS, v_max=6.0, monotonic=True, **FAST)
    knots = mono.profile.info.breaks
    assert np.min(free.profile.at(free.profile.info.breaks).velocity) < -0.1  # the free optimum backs up here
    assert np.min(mono.profile.at(knots).velocity) >= -1e-9 * 6.0
    assert mono.duration_s >= free.duration_s
    check_rest_to_rest(mono.profile, 6.0, 75.0, 6.0)
    neg = to.robust_time_optimal(-6.0, 75.0, MODES, zeta=ZETAS, monotonic=True, **FAST)
    assert np.max(neg.profile.at(neg.profile.info.breaks).velocity) <= 1e-9 * 6.0


def test_slow_velocity_limit_long_coast():
    """A v_max far below the bang-bang's peak: a long coast, still found (bracket scales with the trapezoid)."""
    r = to.robust_time_optimal(1.0, 30.0, MODES, zeta=ZETAS, v_max=0.25, **FAST)
    check_rest_to_rest(r.profile, 1.0, 30.0, 0.25)
    assert r.duration_s >= 1.0 / 0.25


def test_family_row():
    """get_profile('time-optimal') forwards options and returns the same profile."""
    p = get_profile("time-optimal", -6.0, 30.0, v_max=6.0, modes_rad_s=MODES, zeta=ZETAS, **FAST)
    r = to.robust_time_optimal(-6.0, 30.0, MODES, v_max=6.0, zeta=ZETAS, **FAST)
    np.testing.assert_allclose(p.duration, r.duration_s, rtol=1e-15)
    check_rest_to_rest(p, -6.0, 30.0, 6.0)


@settings(max_examples=12, deadline=None)
@given(
    distance=st.floats(0.2, 10.0).flatmap(lambda d: st.sampled_from([d, -d])),
    a_max=st.floats(5.0, 80.0),
    v_max=st.one_of(st.none(), st.floats(1.0, 10.0)),
    modes=st.lists(st.floats(3.0, 30.0), min_size=1, max_size=2),
    residual_tol=st.floats(0.03, 0.3),
)
def test_invariants(distance, a_max, v_max, modes, residual_tol):
    """Random moves: rest to rest, limits, and the residual bound recomputed from the exact profile."""
    r = to.robust_time_optimal(distance, a_max, modes, v_max=v_max, residual_tol=residual_tol, **FAST)
    check_rest_to_rest(r.profile, distance, a_max, v_max)
    assert _band_check(r.profile, distance, a_max, modes, (0.0,) * len(modes), residual_tol, (1.0,) * len(modes)) <= 1 + 1e-6


@pytest.mark.parametrize(
    "kwargs, word",
    [
        (dict(residual_tol=0.0), "residual_tol"),
        (dict(zeta=[0.1, 0.1, 0.1]), "zeta"),
        (dict(zeta=1.2), "zeta"),
        (dict(mode_weights=[1.0, -1.0]), "mode_weights"),
        (dict(band=1.5), "band"),
        (dict(band=(0.1, 0.1, 0.1)), "band"),
        (dict(points=0), "points"),
        (dict(knot_dt=-1.0), "knot_dt"),
        (dict(sides=3), "sides"),
        (dict(search="newton"), "search"),
        (dict(jerk=0.0), "jerk"),
        (dict(v_max=float("inf")), "v_max"),
    ],
)
def test_bad_input_names_the_value(kwargs, word):
    with pytest.raises(InputError, match=word):
        to.robust_time_optimal(6.0, 30.0, MODES, **kwargs)


def test_bad_modes_and_family_options():
    with pytest.raises(InputError, match="modes_rad_s"):
        to.robust_time_optimal(6.0, 30.0, [0.0])
    with pytest.raises(InputError, match="rho"):
        get_profile("time-optimal", 6.0, 30.0, modes_rad_s=MODES, rho=1.0)


def test_at_least_as_robust_as_another_profile():
    """band_peaks(zvd) as per-mode residual_tol: worst band residual no larger than ZVD's, and shorter."""
    zvd = get_profile("zvd", 6.0, 30.0, v_max=6.0, modes_rad_s=MODES, zeta=ZETAS)
    peaks = to.band_peaks(zvd, 30.0, MODES, ZETAS)
    assert peaks.shape == (2,)
    r = to.robust_time_optimal(6.0, 30.0, MODES, v_max=6.0, zeta=ZETAS, residual_tol=peaks, **FAST)
    for w, z in zip(MODES, ZETAS, strict=True):
        pts = w * np.linspace(0.9, 1.1, 11)
        assert np.max(residual_acceleration(r.profile, pts, z)) <= np.max(residual_acceleration(zvd, pts, z)) * (1 + 1e-6)
    assert r.duration_s < zvd.duration
    check_rest_to_rest(r.profile, 6.0, 30.0, 6.0)


@pytest.mark.parametrize("search", ["secant", "reference"])
def test_progress_is_told_of_every_lp(search):
    """One call per LP, coarse and fine, each a tick: the result's tick reaches the move, the tick before it does not."""
    seen = []
    kw = dict(modes_rad_s=MODES, zeta=ZETAS, search=search, **FAST)
    r = to.robust_time_optimal(6.0, 30.0, progress=lambda T, knots, travel: seen.append((T, knots, travel)), **kw)
    assert len(seen) == r.lp_solves >= 2
    assert all(abs(T * FAST["rate_hz"] - round(T * FAST["rate_hz"])) < 1e-9 and knots >= 2 for T, knots, _ in seen)
    rate = FAST["rate_hz"]
    fine = {round(T * rate): travel for T, knots, travel in seen if knots == max(2, int(np.ceil(T / FAST["knot_dt"] - 1e-9)))}
    assert fine[round(r.duration_s * rate)] >= 6.0 > fine[round(r.lower_bound_s * rate)]  # fine LPs only, not the coarse
    assert r.duration_s == to.robust_time_optimal(6.0, 30.0, **kw).duration_s  # the display changes nothing


def test_progress_must_be_callable():
    with pytest.raises(InputError, match="progress must be callable, got 3"):
        to.robust_time_optimal(6.0, 30.0, MODES, progress=3, **FAST)
