"""The versine's cruise velocity: the secant search against Brent's method, the search it replaced.

``shaping.cruise.cruise_velocity`` stops once the two segments travel the
distance to 1e-13; Brent's method to ``xtol = 1e-14`` went on into the Gamma
solves' rounding (about 1e-13 of ``T_f``), where the travel is no longer
monotonic.  So the two agree to that rounding, not bit for bit: measured at
most 2.4e-13 relative over the 178 thesis sweep points that search, and the
tolerance here is 1e-11 (the cases below include Gamma jumps, where both
bisect to 1e-12).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flexshape.shaping import cruise, segments, versine
from flexshape.shaping._brent import brentq


def brent_cruise_velocity(segment, a, yf, vm, context):
    """The search as it was: a bracket by halving from the bang-bang peak velocity, Brent to 1e-14, bisection at a jump."""
    v_hi = math.sqrt(a * yf) if vm is None else vm
    while segment(v_hi).profile_time * v_hi < yf:
        v_hi *= 1.5
    v_lo = v_hi / 2
    while segment(v_lo).profile_time * v_lo > yf:
        v_lo /= 2
    root = brentq(lambda x: segment(x).profile_time * x - yf, v_lo, v_hi, xtol=1e-14, rtol=1e-14)
    seg = segment(root)
    if abs(seg.profile_time * root - yf) <= 1e-12 * yf:
        return root, seg
    seg_lo = segment(v_lo)
    while v_hi - v_lo > 1e-12 * v_hi:
        mid = 0.5 * (v_lo + v_hi)
        seg_mid = segment(mid)
        if seg_mid.profile_time * mid > yf:
            v_hi = mid
        else:
            v_lo, seg_lo = mid, seg_mid
    return v_lo, seg_lo


def _both(build):
    """The profile through the secant search and through Brent's, with each one's count of segment solves."""
    out = []
    for search in (cruise.cruise_velocity, brent_cruise_velocity):
        solves = []
        original = segments._shape

        def counted(*args, **kwargs):
            solves.append(args[1])
            return original(*args, **kwargs)

        with pytest.MonkeyPatch.context() as m:
            m.setattr(segments, "_shape", counted)
            m.setattr(segments, "cruise_velocity", search)
            m.setattr("flexshape.shaping.builders.cruise_velocity", search)
            m.setattr("flexshape.shaping.builders._shape", counted)
            out.append((build(), len(solves)))
    return out


def _assert_same_move(fast, slow):
    assert fast.info.cruise_velocity == pytest.approx(slow.info.cruise_velocity, rel=1e-11)
    assert fast.duration == pytest.approx(slow.duration, rel=1e-11)
    assert fast.info.coast_time == pytest.approx(slow.info.coast_time, abs=1e-11 * slow.duration)
    end = fast.final
    assert float(end.position) == pytest.approx(fast.distance, rel=1e-12) and abs(float(end.velocity)) <= 1e-10


@pytest.fixture(scope="module")
def thesis():
    """The default sweep's spec and, for its versine, the arm's modes and options."""
    from flexshape.study.sweep import evaluate as sweep_eval
    from flexshape.study.sweep.runner import build_spec

    spec = build_spec()
    plant = sweep_eval.spec_plant(spec)
    modes = sweep_eval._modes(plant)
    return spec, modes, sweep_eval._design_options(plant, spec)["versine"]


@pytest.mark.parametrize("a_max, rho", [(30.0, 2.55), (30.0, 5.05), (30.0, 8.8), (35.0, 8.65), (35.0, 9.9)])
def test_thesis_searches_agree_with_brent_in_fewer_solves(thesis, a_max, rho):
    """Points of the default sweep whose segments at v_max overshoot the move (178 of its 2,000 versines)."""
    from flexshape.study.sweep import evaluate as sweep_eval
    from flexshape.study.sweep.grid import GridPoint

    spec, modes, options = thesis
    v_max = spec.basis("versine").v_max
    build = lambda: sweep_eval.get_profile_for(GridPoint("versine", a_max, rho), spec.distance, v_max, modes, options)  # noqa: E731
    (fast, n_fast), (slow, n_slow) = _both(build)
    assert fast.info.cruise_velocity < v_max  # a search happened
    _assert_same_move(fast, slow)
    assert n_fast < n_slow  # solves (two a cruise velocity): about 10 against 12-34 over the sweep


def _jumped(prof, v_max):
    """A versine whose segments meet below v_max with a real coast: the smallest Gamma root jumped at its v_c."""
    below = v_max is None or prof.info.cruise_velocity < v_max * (1 - 1e-12)
    return below and prof.info.coast_time > 1e-9 * prof.duration


def _assert_valid_move(prof, v_max):
    end = prof.final
    assert float(end.position) == pytest.approx(prof.distance, rel=1e-12) and abs(float(end.velocity)) <= 1e-10
    assert v_max is None or prof.peak_velocity <= v_max * (1 + 1e-12)


@settings(max_examples=25, deadline=None)
@given(
    distance=st.floats(0.2, 8.0),
    a_max=st.floats(10.0, 80.0),
    rho=st.floats(0.2, 10.0),
    modes=st.lists(st.floats(2.0, 40.0), min_size=1, max_size=3),
    v_max=st.sampled_from([None, 3.0, 6.0]),
)
def test_any_versine_search_agrees_with_brent(distance, a_max, rho, modes, v_max):
    """Where the travel crosses the distance, both find the crossing; at a Gamma jump each a valid move of its own."""
    (fast, _), (slow, _) = _both(lambda: versine(distance, a_max, sorted(modes), v_max, rho=rho))
    _assert_valid_move(fast, v_max)
    if _jumped(fast, v_max) or _jumped(slow, v_max):
        assert fast.duration <= 1.05 * slow.duration
    else:
        _assert_same_move(fast, slow)


def test_a_gamma_jump_is_bisected_to_the_cruise_velocity_below_it():
    """No cruise velocity makes these segments travel 6.066 rad: the search settles below the jump its steps bracket.

    Brent's bisection of its first, wide bracket settled below another jump,
    at a lower v_c: 8.4319 rad/s and 1.3888 s, against 8.5612 rad/s and 1.3801 s.
    """
    (fast, _), (slow, _) = _both(
        lambda: versine(6.066014808417014, 35.08262800438766, [9.906775470177745, 38.13291482877365], rho=7.623358396041035)
    )
    _assert_valid_move(fast, None)
    assert _jumped(fast, None) and _jumped(slow, None)
    assert fast.duration < slow.duration


def test_a_jump_in_the_travel_ends_at_its_lower_side():
    """Gamma_V steps from 3 to 3.5 at v = 2: the travel passes 6 rad there without a root."""
    a, yf, jump = 1.0, 13.0, 2.0  # travel 3 v^2 = 12 just below the jump, 14 just above

    class Segment:
        def __init__(self, v):
            self.profile_time = (3.0 if v < jump else 3.5) * v / a

    v_c, seg = cruise.cruise_velocity(Segment, a, yf, None, "jump")
    assert jump * (1 - 2e-12) <= v_c < jump
    assert seg.profile_time * v_c < yf


def test_the_search_refuses_a_distance_no_velocity_reaches():
    class Flat:  # segments whose time shrinks like 1/v_c travel a fixed distance whatever v_c
        def __init__(self, v):
            self.profile_time = 1.0 / v

    with pytest.raises(cruise.ShapingError, match="no cruise velocity reaches the distance 2 rad"):
        cruise.cruise_velocity(Flat, 1.0, 2.0, None, "flat")


def test_a_quadratic_travel_is_found_in_a_few_steps():
    """Travel exactly v_c^2 / a (a constant Gamma_V): the secant from slope 2 lands on the root at once."""
    seen = []

    class Segment:
        def __init__(self, v):
            seen.append(v)
            self.profile_time = 3.0 * v / 45.0

    v_c, seg = cruise.cruise_velocity(Segment, 45.0, 6.0, None, "quadratic")
    assert v_c == pytest.approx(math.sqrt(6.0 * 45.0 / 3.0), rel=1e-13)
    assert len(seen) <= 3
    assert np.isclose(seg.profile_time * v_c, 6.0, rtol=1e-13)
