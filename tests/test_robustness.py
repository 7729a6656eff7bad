"""Residual vibration against frequency error (sensitivity curves).

The residual is omega^2 |R| / omega_d with R = int a(tau) exp(lambda (T - tau)) dtau
(module docstring of flexshape.families.sensitivity); for zeta = 0 it is the thesis's
A* (Eq. 2.1) times the peak acceleration.
"""

import itertools

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from flexshape import profile as profiles
from flexshape.families import elementary
from flexshape.families.sensitivity import reference_level, residual_acceleration, sensitivity_curve
from flexshape.families.table import get_profile
from flexshape.validate import InputError


def test_bang_bang_closed_form():
    """Undamped bang-bang: residual = a_max |1 - 2 e^{j w T/2} + e^{j w T}| = 4 a_max sin^2(w T / 4)."""
    a, d = 6.0, 6.0
    p = elementary.bang_bang(d, a)
    w = np.linspace(0.5, 40.0, 200)
    np.testing.assert_allclose(residual_acceleration(p, w), 4 * a * np.sin(w * p.duration / 4) ** 2, rtol=1e-9, atol=1e-9 * a)


@pytest.mark.parametrize("zeta", [0.0, 0.028, 0.065])
@pytest.mark.parametrize("family", ["trapezoid", "s-curve", "zvd"])
def test_matches_simulated_oscillator(zeta, family):
    """The residual equals omega^2 times the free-vibration envelope of x'' + 2 z w x' + w^2 x = -a(t)."""
    w = 3.63
    p = (
        get_profile(family, 6.0, 30.0, v_max=6.0, modes_rad_s=[w], zeta=zeta)
        if family == "zvd"
        else get_profile(family, 6.0, 30.0, v_max=6.0, modes_rad_s=[w])
    )

    def rhs(t, s):
        return [s[1], -2 * zeta * w * s[1] - w**2 * s[0] - p.at(t).acceleration]

    has_breaks = isinstance(p.info, profiles.PiecewiseInfo)
    br = np.asarray(p.info.breaks if has_breaks else [0.0, p.duration])
    state = [0.0, 0.0]
    for t0, t1 in itertools.pairwise(br) if has_breaks else [(0.0, p.duration)]:
        state = solve_ivp(rhs, (t0, t1), state, rtol=1e-11, atol=1e-13, max_step=(t1 - t0) / 20).y[:, -1]
    x, xd = state
    wd = w * np.sqrt(1 - zeta**2)
    envelope = np.hypot(x, (xd + zeta * w * x) / wd)
    np.testing.assert_allclose(residual_acceleration(p, w, zeta), w**2 * envelope, rtol=1e-6, atol=1e-8 * 30.0)


def test_vectorized_over_any_shape():
    """omega of any shape gives a residual of that shape, equal to the scalar calls."""
    p = get_profile("zvd", 6.0, 30.0, modes_rad_s=[3.63])
    w = np.array([[3.0, 3.63], [10.0, 16.72]])
    got = residual_acceleration(p, w, 0.02)
    assert got.shape == (2, 2)
    np.testing.assert_allclose(got.ravel(), [residual_acceleration(p, x, 0.02) for x in w.ravel()], rtol=1e-12)


def test_jumps_located_without_breaks():
    """A profile without recorded breaks (trapezoid) gets its jumps located: exact quadrature."""
    p = elementary.trapezoid(6.0, 30.0, 6.0)
    t_acc = 6.0 / 30.0
    with_breaks = profiles.Profile(
        p.kind,
        p.duration,
        p.distance,
        p.peak_acceleration,
        p.peak_velocity,
        p.evaluate,
        profiles.PiecewiseInfo(np.array([0, t_acc, p.duration - t_acc, p.duration])),
    )
    w = np.linspace(2.0, 30.0, 57)
    np.testing.assert_allclose(residual_acceleration(p, w, 0.03), residual_acceleration(with_breaks, w, 0.03), rtol=1e-10)


def test_curve_normalization_and_shape():
    """Bang-bang's own curve peaks at exactly 1; arrays align with the ratios."""
    p = elementary.bang_bang(6.0, 30.0)
    ratios = np.linspace(0.7, 1.3, 31)
    c = sensitivity_curve(p, 3.63, ratios, zeta=0.028)
    assert c.residual.shape == c.normalized.shape == ratios.shape
    np.testing.assert_allclose(c.omega_rad_s, 3.63 * ratios, rtol=1e-15)
    np.testing.assert_allclose(c.peak_normalized, 1.0, rtol=1e-12)
    np.testing.assert_allclose(c.reference_level, reference_level(6.0, 30.0, c.omega_rad_s, 0.028), rtol=1e-12)


def test_a_max_reference_scales_linearly():
    """a_max= normalizes by the bang-bang at that acceleration, not at the profile's own peak."""
    p = get_profile("zvd", 6.0, 30.0, modes_rad_s=[3.63])
    c = sensitivity_curve(p, 3.63, a_max=30.0)
    np.testing.assert_allclose(c.reference_level, reference_level(6.0, 30.0, c.omega_rad_s), rtol=1e-12)
    assert p.peak_acceleration < 30.0 and c.reference_level != sensitivity_curve(p, 3.63).reference_level


def test_peak_within_band():
    """peak_within(0.1) is the maximum over ratios 0.9..1.1 only."""
    c = sensitivity_curve(get_profile("zv", 6.0, 30.0, modes_rad_s=[3.63]), 3.63, np.linspace(0.7, 1.3, 61))
    inside = (c.ratios > 0.9 - 1e-9) & (c.ratios < 1.1 + 1e-9)
    np.testing.assert_allclose(c.peak_within(0.1), c.normalized[inside].max(), rtol=1e-15)
    np.testing.assert_allclose(c.peak_within(0.3), c.peak_normalized, rtol=1e-15)
    with pytest.raises(InputError, match="band"):
        c.peak_within(-0.1)


def test_reference_option_and_mirror_symmetry():
    """A custom reference normalizes by its own band maximum; a mirrored move has the same residual."""
    zvd = get_profile("zvd", 6.0, 30.0, modes_rad_s=[3.63])
    zvd_neg = get_profile("zvd", -6.0, 30.0, modes_rad_s=[3.63])
    ref = elementary.trapezoid(6.0, 30.0, 3.0)
    c = sensitivity_curve(zvd, 3.63, reference=ref)
    np.testing.assert_allclose(c.reference_level, np.max(residual_acceleration(ref, c.omega_rad_s)), rtol=1e-12)
    np.testing.assert_allclose(sensitivity_curve(zvd_neg, 3.63).residual, sensitivity_curve(zvd, 3.63).residual, rtol=1e-12)
    assert c.normalized[30] < 1e-9  # ZVD: zero at the design frequency


@pytest.mark.parametrize(
    "call, word",
    [
        (lambda: residual_acceleration(elementary.bang_bang(1, 1), -1.0), "omega_rad_s"),
        (lambda: residual_acceleration(elementary.bang_bang(1, 1), 1.0, zeta=1.0), "zeta"),
        (lambda: sensitivity_curve(elementary.bang_bang(1, 1), 0.0), "omega_design"),
        (lambda: sensitivity_curve(elementary.bang_bang(1, 1), 3.0, zeta=float("nan")), "zeta"),
    ],
)
def test_bad_input_names_the_value(call, word):
    with pytest.raises(InputError, match=word):
        call()


def test_plot_sensitivity_writes_png(tmp_path):
    """plot_sensitivity: one panel per design frequency, saved as PNG."""
    from flexshape.plots import plot_sensitivity

    p = get_profile("zvd", 6.0, 30.0, modes_rad_s=[3.63, 16.72])
    curves = [sensitivity_curve(p, w) for w in (3.63, 16.72)] + [sensitivity_curve(elementary.bang_bang(6.0, 30.0), 3.63)]
    fig = plot_sensitivity(curves, tmp_path / "s.png")
    assert len(fig.axes) == 2 and (tmp_path / "s.png").stat().st_size > 0


def test_smooth_profile_without_breaks_matches_quad():
    """A smooth profile (cycloidal a = A sin(2 pi t / T)) without recorded breaks: residual equals quad's."""
    from scipy.integrate import quad

    T, d = 1.7, 2.0
    A = 2 * np.pi * d / T**2

    def evaluate(t):
        t = np.asarray(t, dtype=float)
        s = 2 * np.pi * t / T
        return profiles.ProfilePoint(d * (s - np.sin(s)) / (2 * np.pi), A * T * (1 - np.cos(s)) / (2 * np.pi), A * np.sin(s))

    p = profiles.Profile("cycloidal", T, d, A, A * T / np.pi, evaluate, {})
    w, z = 5.0, 0.04
    wd = w * np.sqrt(1 - z**2)
    lam = complex(-z * w, wd)
    re = quad(lambda tau: A * np.sin(2 * np.pi * tau / T) * (np.exp(lam * (T - tau))).real, 0, T, epsabs=1e-13, epsrel=1e-13)[0]
    im = quad(lambda tau: A * np.sin(2 * np.pi * tau / T) * (np.exp(lam * (T - tau))).imag, 0, T, epsabs=1e-13, epsrel=1e-13)[0]
    np.testing.assert_allclose(residual_acceleration(p, w, z), w**2 * abs(complex(re, im)) / wd, rtol=1e-10)


def test_sensitivity_curves_one_per_mode():
    """sensitivity_curves: one curve per mode, each equal to the single-mode call."""
    from flexshape.families.sensitivity import sensitivity_curves

    p = get_profile("ei", 6.0, 30.0, modes_rad_s=[3.63, 16.72], zeta=[0.028, 0.065])
    curves = sensitivity_curves(p, [3.63, 16.72], [0.028, 0.065], a_max=30.0)
    assert [c.omega_design_rad_s for c in curves] == [3.63, 16.72]
    np.testing.assert_allclose(curves[1].normalized, sensitivity_curve(p, 16.72, zeta=0.065, a_max=30.0).normalized, rtol=1e-15)
    with pytest.raises(InputError, match="zeta"):
        sensitivity_curves(p, [3.63, 16.72], [0.1, 0.1, 0.1])


def test_transfer_sums_by_blocks_equal_the_whole_matrix():
    """The residual's sums, a block of frequencies at a time, equal the one-matrix product they replace."""
    from flexshape.families.sensitivity import _transfer_sums

    rng = np.random.default_rng(3)
    lam = -0.02 * np.linspace(1.0, 90.0, 13) + 1j * np.linspace(1.0, 90.0, 13)
    lag, acc = np.sort(rng.uniform(0.0, 2.0, 500)), rng.normal(size=500)
    dense = np.exp(np.outer(lam, lag)) @ acc
    for block in (1, 499, 500, 1501, 10**9):
        np.testing.assert_allclose(_transfer_sums(lam, lag, acc, block), dense, rtol=1e-13, atol=1e-13 * np.max(np.abs(dense)))


def test_a_residual_above_its_term_bound_is_refused_before_allocating():
    """A fast mode times the 61 default ratios would hold gigabytes of exponentials: refused with the bound."""
    import time

    start = time.perf_counter()
    with pytest.raises(InputError, match=r"residual terms \(frequencies x quadrature nodes\) would be 8.35e\+07, above the bound 50000000"):
        sensitivity_curve(elementary.bang_bang(6.0, 45.0), 94324.0)
    assert time.perf_counter() - start < 2.0
