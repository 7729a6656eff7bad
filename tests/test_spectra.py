"""Fourier transforms of profiles (thesis Eqs. 2.1, 2.2) against closed forms."""

import itertools

import numpy as np
import pytest

from flexshape.families.elementary import bang_bang
from flexshape.shaping import frequency_points, ramped_sinusoid
from flexshape.shaping.spectra import (
    average_magnitude,
    dimensionless_spectrum,
    fourier_transform,
    profile_spectrum,
    segment_average_magnitudes,
)

MODES = (3.629, 16.726)


def _bang_bang_transform(a, t_total, om):
    """A(w) = a (1 - e^{-j w T/2})^2 / (j w) for +a on [0, T/2], -a on [T/2, T]."""
    return a * (1 - np.exp(-0.5j * om * t_total)) ** 2 / (1j * om)


def test_profile_spectrum_of_bang_bang_matches_closed_form():
    prof = bang_bang(6.0, 6.0)
    om = np.linspace(0.5, 40, 57)
    np.testing.assert_allclose(profile_spectrum(prof, om), _bang_bang_transform(6.0, 2.0, om), rtol=1e-9, atol=1e-12)


def test_sampled_transform_converges_to_closed_form():
    """The trapezoid rule errs by O(a dt) at each of the three jumps of a bang-bang."""
    prof = bang_bang(6.0, 45.0)
    for rate in (2000.0, 20000.0):
        s = prof.sample(rate)
        om = np.array([3.6, 16.7])
        exact = _bang_bang_transform(45.0, prof.duration, om)
        np.testing.assert_allclose(fourier_transform(s.t, s.acceleration, om), exact, rtol=0, atol=3 * 45.0 / rate)


def test_ramped_sinusoid_analytic_spectrum_matches_quadrature():
    prof = ramped_sinusoid(6.0, 45.0, MODES, rho=0.435)
    om = np.linspace(0.3, 50, 41)
    analytic = profile_spectrum(prof, om)
    t = np.linspace(0, prof.duration, 200001)
    numeric = fourier_transform(t, prof.at(t).acceleration, om)
    np.testing.assert_allclose(analytic, numeric, rtol=1e-6, atol=1e-7)


def test_versine_analytic_spectrum_matches_quadrature():
    """Two segments: the closed form (basis transform times 1 - e^{-j w t2}) against direct quadrature."""
    from flexshape.shaping import versine
    from flexshape.shaping.spectra import _quadrature_transform

    for v_max in (6.0, None):
        prof = versine(-6.0, 45.0, MODES, v_max, rho=2.5)
        om = np.linspace(0.3, 50, 41)
        t_f, t_c = prof.info.profile_time, prof.info.coast_time
        edges = [0.0, t_f, t_f + t_c, prof.duration]  # quadrature piece by piece: the jerk jumps at the joins
        numeric = sum(np.exp(-1j * om * a) * _quadrature_transform(prof, a, b, om, 8000.0) for a, b in itertools.pairwise(edges) if b > a)
        np.testing.assert_allclose(profile_spectrum(prof, om), numeric, rtol=1e-9, atol=1e-10)


def test_dimensionless_spectrum_is_eq_2_2():
    prof = bang_bang(6.0, 6.0)
    om = np.array([1.0, 3.0])
    np.testing.assert_allclose(dimensionless_spectrum(prof, om), np.abs(_bang_bang_transform(6, 2, om)) / (6 * 2), rtol=1e-9)


def test_shaping_attenuates_the_average_magnitude_at_the_points():
    """Figs. 4.7-4.9: higher rho lowers the spectrum at the selected frequencies."""
    pts = frequency_points(MODES, 0.1, 11)
    lo = ramped_sinusoid(6.0, 45.0, MODES, rho=0.1)
    hi = ramped_sinusoid(6.0, 45.0, MODES, rho=1.0)
    bb = bang_bang(6.0, 45.0)
    assert average_magnitude(hi, pts) < average_magnitude(lo, pts) < average_magnitude(bb, pts)


def test_segment_magnitudes_of_a_symmetric_profile_are_equal():
    prof = bang_bang(6.0, 45.0)
    acc, dec = segment_average_magnitudes(prof, [3.6, 16.7])
    assert acc == pytest.approx(dec, rel=1e-9)


@pytest.mark.parametrize(("distance", "a_max", "rho", "v_max"), [(6.0, 45.0, 2.5, 6.0), (6.0, 75.0, 9.0, 6.0), (-6.0, 30.0, 0.5, None)])
def test_per_segment_versine_closed_form_matches_quadrature(distance, a_max, rho, v_max):
    """Each segment's own coefficients: the closed form against quadrature piece by piece, and the default quadrature it replaces."""
    from flexshape.shaping.segments import versine_per_segment
    from flexshape.shaping.spectra import _quadrature_transform

    prof = versine_per_segment(distance, a_max, MODES, (3.96, 13.91), v_max, rho=rho)
    om = frequency_points(MODES, 0.05, 11)
    exact = profile_spectrum(prof, om)
    edges = np.cumsum([0.0, *(s.duration for s in prof.info.segment_designs)])
    edges[-1] = prof.duration
    pieces = sum(np.exp(-1j * om * a) * _quadrature_transform(prof, a, b, om, 8000.0) for a, b in itertools.pairwise(edges) if b > a)
    np.testing.assert_allclose(exact, pieces, rtol=1e-12, atol=1e-13)
    # the previous default: panels across the joins, where the jerk jumps, err by up to ~1e-7 of |A|
    default = _quadrature_transform(prof, 0.0, prof.duration, om, 4000.0)
    np.testing.assert_allclose(exact, default, rtol=5e-7)
    assert average_magnitude(prof, om) == pytest.approx(float(np.mean(np.abs(default))), rel=1e-8)


def test_per_segment_versine_records_both_segments_coefficients():
    from flexshape.shaping.segments import versine_per_segment

    prof = versine_per_segment(6.0, 45.0, MODES, (3.96, 13.91), 6.0, rho=2.5)
    acc, dec = prof.info.segment_designs[0], prof.info.segment_designs[-1]
    assert acc.coefficients == tuple(float(c) for c in prof.info.coefficients)
    assert len(dec.coefficients) == prof.info.harmonics and dec.coefficients != acc.coefficients


def _trapezoid_weights(t):
    w = np.empty_like(t)
    dt = np.diff(t)
    w[0], w[-1] = dt[0] / 2, dt[-1] / 2
    w[1:-1] = (dt[:-1] + dt[1:]) / 2
    return w


@pytest.mark.parametrize("t0, om0", [(0.0, 0.0), (3.7, 2.5)])
def test_a_uniform_record_takes_the_chirp_z_transform_and_agrees_with_the_direct_sum(t0, om0):
    """A move with rest before and after, on a controller grid, at equally spaced frequencies: the two sums agree."""
    from flexshape.shaping import spectra

    rng = np.random.default_rng(3)
    t = t0 + np.arange(12001) / 2000.0
    a = np.zeros_like(t)
    a[150:4150] = rng.normal(size=4000)
    om = np.linspace(om0, om0 + 250.0, 333)
    direct = spectra._weighted_dft(om, t, _trapezoid_weights(t) * a)
    scale = np.sum(np.abs(_trapezoid_weights(t) * a))
    assert spectra._equally_spaced(t) and spectra._equally_spaced(om)
    np.testing.assert_allclose(fourier_transform(t, a, om), direct, rtol=0, atol=1e-12 * scale)


def test_uneven_samples_or_frequencies_take_the_direct_sum():
    from flexshape.shaping import spectra

    rng = np.random.default_rng(4)
    t = np.sort(rng.uniform(0.0, 2.0, 3001))
    a = np.sin(7.0 * t)
    om = np.geomspace(0.5, 80.0, 50)
    want = spectra._weighted_dft(om, t, _trapezoid_weights(t) * a)
    np.testing.assert_array_equal(fourier_transform(t, a, om), want)
    assert not spectra._equally_spaced(t) and not spectra._equally_spaced(om)
    np.testing.assert_array_equal(fourier_transform(t, np.zeros_like(t), om), np.zeros(om.size))  # all at rest
