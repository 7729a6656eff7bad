"""Shaped profiles on uniform grids: the numpy and compiled angle-addition sums against the closed form.

``Profile.sample`` of the shaped families evaluates their closed form on the
grid ``k / rate`` by angle addition (``shaping/_kernel_nodes.form_on_grid``,
compiled in ``shaping/_grid_kernels``) instead of the Chebyshev kernel.  The
rearranged sums round to a few units of the largest term: the tolerances
below are in units of each row's sum of term magnitudes (:func:`_term_scale`), and
for whole profiles in units of the profile's own
scale (distance, peak velocity, a_max), where the kernel it replaces is
within 2e-14.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flexshape.shaping import ramped_sinusoid, versine
from flexshape.shaping._grid_kernels import BLOCK, FINE, compiled_form_on_grid
from flexshape.shaping._kernel_nodes import form_on_grid, trig_form
from flexshape.shaping.basis import get_basis
from flexshape.shaping.segments import versine_per_segment

#: Rounding of the rearranged sums, in units of :func:`_term_scale` (measured: at most 1.0e-15).
TERM_REL = 4e-15
#: A sampled profile against its exact evaluator, in units of the profile's scale (measured: at most 1.2e-14).
PROFILE_REL = 4e-14


def _direct(basis, coefficients, tau):
    return np.stack([s @ coefficients for s in basis.shapes(tau)])


def _term_scale(form, poles):
    """What rounding scales with, per row: the sum of its terms' magnitudes, each trigonometric one times ``1 + w_l``.

    Either evaluation rounds each term to a few units and each angle ``w_l tau``
    (``tau <= 1``) to about ``w_l`` units of the last place.
    """
    trig = (np.abs(form.sin) + np.abs(form.cos)) @ (1.0 + np.asarray(poles))
    return (np.sum(np.abs(form.poly), axis=1) + trig)[:, None]


@pytest.mark.parametrize("name", ["ramped-sinusoid", "versine"])
@pytest.mark.parametrize("harmonics", [1, 3, 20])
@pytest.mark.parametrize("count", [1, 2, FINE + 1, BLOCK - 1, BLOCK, BLOCK + 1, 3 * BLOCK + 17])
def test_both_grid_sums_are_the_closed_form(name, harmonics, count):
    basis = get_basis(name, harmonics)
    coefficients = np.random.default_rng(harmonics + count).normal(size=harmonics)
    form, poles = trig_form(basis, coefficients), np.asarray(basis.poles, dtype=float)
    tau0, dtau = 0.0371, 0.93 / max(count, 1)
    exact = _direct(basis, coefficients, tau0 + dtau * np.arange(count))
    scale = _term_scale(form, poles)
    plain, fast = form_on_grid(form, poles, tau0, dtau, count), compiled_form_on_grid(form, poles, tau0, dtau, count)
    assert plain.shape == fast.shape == (3, count)
    assert np.all(np.abs(plain - exact) <= TERM_REL * scale)
    assert np.all(np.abs(fast - exact) <= TERM_REL * scale)


@settings(max_examples=40, deadline=None)
@given(
    tau0=st.floats(0.0, 0.5),
    span=st.floats(1e-3, 0.5),
    count=st.integers(1, 1200),
    seed=st.integers(0, 2**31),
)
def test_compiled_grid_matches_numpy_anywhere_in_a_segment(tau0, span, count, seed):
    dtau = span / count  # the samples stay in the segment, tau <= 1
    basis = get_basis("ramped-sinusoid", 7)
    coefficients = np.random.default_rng(seed).normal(size=7)
    form, poles = trig_form(basis, coefficients), np.asarray(basis.poles, dtype=float)
    scale = _term_scale(form, poles)
    plain, fast = form_on_grid(form, poles, tau0, dtau, count), compiled_form_on_grid(form, poles, tau0, dtau, count)
    assert np.all(np.abs(fast - plain) <= 2 * TERM_REL * scale)


PROFILES = {
    "ramped": lambda: ramped_sinusoid(6.0, 45.0, [3.63, 16.72]),
    "ramped, reversed, three modes": lambda: ramped_sinusoid(-2.0, 75.0, [3.63, 16.72, 40.0]),
    "versine with a coast": lambda: versine(6.0, 45.0, [3.63, 16.72], 6.0, rho=2.5),
    "versine, short, no coast": lambda: versine(-0.3, 45.0, [3.63, 16.72], rho=2.5),
    "per-segment versine": lambda: versine_per_segment(6.0, 45.0, [3.63, 16.72], [3.96, 13.91], 6.0, rho=2.5),
}


@pytest.mark.parametrize("engine", ["compiled", "numpy"])
@pytest.mark.parametrize("case", list(PROFILES))
def test_sampled_shaped_profiles_are_the_exact_profile(case, engine):
    prof = PROFILES[case]().with_engine(engine)
    assert prof.grid is not None
    for rate in (2000.0, 1000.0 / 3.0, 16000.0):
        s = prof.sample(rate, hold_s=0.01)
        exact = prof.exact_at(s.t)
        for got, want, scale in zip(
            (s.position, s.velocity, s.acceleration),
            exact,
            (abs(prof.distance), prof.peak_velocity, prof.peak_acceleration),
            strict=True,
        ):
            assert np.max(np.abs(got - want)) <= PROFILE_REL * scale
        rest = s.t > prof.duration
        assert np.all(s.position[rest] == prof.distance) and np.all(s.velocity[rest] == 0.0) and np.all(s.acceleration[rest] == 0.0)


def test_the_grid_and_the_kernel_sample_the_same_profile():
    prof = PROFILES["per-segment versine"]()
    via_kernel = dataclasses.replace(prof, grid=None).sample(2000.0)
    via_grid = prof.sample(2000.0)
    assert np.array_equal(via_grid.t, via_kernel.t)
    np.testing.assert_allclose(via_grid.acceleration, via_kernel.acceleration, rtol=0, atol=2 * PROFILE_REL * prof.peak_acceleration)
    np.testing.assert_allclose(via_grid.position, via_kernel.position, rtol=0, atol=2 * PROFILE_REL * abs(prof.distance))


def test_a_sample_on_a_join_belongs_where_the_exact_evaluator_puts_it():
    """At rates that put a sample exactly on the end of the acceleration or the start of the deceleration."""
    prof = PROFILES["versine with a coast"]()
    t1 = prof.info.segment_designs[0].duration
    t2 = t1 + prof.info.segment_designs[1].duration
    hits = 0
    for join in (t1, t2):
        for k in range(400, 4000, 7):
            rate = k / join
            if k / rate != join:
                continue
            hits += 1
            s = prof.sample(rate)
            exact = prof.exact_at(s.t[k - 1 : k + 2])
            np.testing.assert_allclose(s.velocity[k - 1 : k + 2], exact.velocity, rtol=0, atol=PROFILE_REL * prof.peak_velocity)
            np.testing.assert_allclose(s.acceleration[k - 1 : k + 2], exact.acceleration, rtol=0, atol=PROFILE_REL * prof.peak_acceleration)
    assert hits >= 10


def test_a_mirrored_profile_samples_mirrored():
    prof = ramped_sinusoid(-6.0, 45.0, [3.63, 16.72])
    ahead = ramped_sinusoid(6.0, 45.0, [3.63, 16.72]).sample(2000.0)
    back = prof.sample(2000.0)
    for a, b in zip((ahead.position, ahead.velocity, ahead.acceleration), (back.position, back.velocity, back.acceleration), strict=True):
        assert np.array_equal(-a, b)
