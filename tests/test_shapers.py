"""Impulse shapers against their published closed forms, and shaped profiles.

References: Singer & Seering 1990 (ZV, ZVD, V(omega));
Singhose, Seering & Singer 1994 (EI and its damped curve fits);
Singhose, Derezinski & Singer 1996 (two-hump EI).
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import check_rest_to_rest
from flexshape.families import shapers
from flexshape.families.sensitivity import residual_acceleration
from flexshape.families.table import get_profile
from flexshape.validate import InputError

MODES = (3.63, 16.72)
ZETAS = (0.0, 0.028, 0.065, 0.15)


def _K(zeta):
    return np.exp(-zeta * np.pi / np.sqrt(1 - zeta**2))


@pytest.mark.parametrize("zeta", ZETAS)
def test_zv_closed_form(zeta):
    """ZV: A1 = 1/(1+K), A2 = K/(1+K), t2 = pi/omega_d (Singer & Seering 1990)."""
    w = 3.63
    s = shapers.get_shaper("zv", w, zeta)
    K = _K(zeta)
    np.testing.assert_allclose(s.amplitudes, [1 / (1 + K), K / (1 + K)], rtol=1e-14)
    np.testing.assert_allclose(s.times, [0.0, np.pi / (w * np.sqrt(1 - zeta**2))], rtol=1e-14)


@pytest.mark.parametrize("zeta", ZETAS)
def test_zvd_zvdd_closed_forms(zeta):
    """ZVD [1, 2K, K^2]/(1+K)^2 and ZVDD [1, 3K, 3K^2, K^3]/(1+K)^3 at multiples of pi/omega_d."""
    w, K = 16.72, _K(zeta)
    half = np.pi / (w * np.sqrt(1 - zeta**2))
    zvd = shapers.get_shaper("zvd", w, zeta)
    np.testing.assert_allclose(zvd.amplitudes, np.array([1, 2 * K, K**2]) / (1 + K) ** 2, rtol=1e-14)
    np.testing.assert_allclose(zvd.times, half * np.arange(3), rtol=1e-14)
    zvdd = shapers.get_shaper("zvdd", w, zeta)
    np.testing.assert_allclose(zvdd.amplitudes, np.array([1, 3 * K, 3 * K**2, K**3]) / (1 + K) ** 3, rtol=1e-14)
    np.testing.assert_allclose(zvdd.times, half * np.arange(4), rtol=1e-14)


@pytest.mark.parametrize("name", ["zv", "zvd", "zvdd", "2hump-ei"])
@pytest.mark.parametrize("zeta", ZETAS)
def test_zero_residual_at_design(name, zeta):
    """V(omega_design) = 0 for the zero-vibration shapers and the two-hump EI."""
    s = shapers.get_shaper(name, 3.63, zeta)
    assert shapers.residual_vibration(s, 3.63, zeta) <= 1e-10


@pytest.mark.parametrize("name", shapers.shaper_names())
@pytest.mark.parametrize("zeta", ZETAS)
def test_impulses_positive_unit_sum(name, zeta):
    """Every shaper: positive amplitudes summing to 1, increasing times from 0."""
    s = shapers.get_shaper(name, 16.72, zeta)
    assert np.all(s.amplitudes > 0)
    np.testing.assert_allclose(np.sum(s.amplitudes), 1.0, rtol=1e-13)
    assert s.times[0] == 0.0 and np.all(np.diff(s.times) > 0)


def _slope(s, w, zeta, h=1e-5):
    return (shapers.residual_vibration(s, w * (1 + h), zeta) - shapers.residual_vibration(s, w * (1 - h), zeta)) / (2 * h)


@pytest.mark.parametrize("zeta", ZETAS)
def test_zvd_flat_at_design(zeta):
    """ZVD's derivative constraint: V grows like h^2 off the design frequency, ZV's like h (corner)."""
    w, h = 3.63, 1e-4
    zvd, zv = shapers.get_shaper("zvd", w, zeta), shapers.get_shaper("zv", w, zeta)
    for r in (1 - h, 1 + h):
        assert shapers.residual_vibration(zvd, w * r, zeta) <= 5 * h**2
        assert shapers.residual_vibration(zv, w * r, zeta) / h > 0.5  # undamped: |cos(pi r / 2)| ~ pi h / 2


@pytest.mark.parametrize("zeta", ZETAS)
@pytest.mark.parametrize("v_tol", [0.02, 0.05, 0.10])
def test_ei_hump_at_v_tol(zeta, v_tol):
    """EI: V = V_tol with zero slope at the design frequency, and zeros on either side (Singhose 1994)."""
    w = 3.63
    s = shapers.get_shaper("ei", w, zeta, v_tol=v_tol)
    np.testing.assert_allclose(shapers.residual_vibration(s, w, zeta), v_tol, rtol=1e-9)
    assert abs(_slope(s, w, zeta)) <= 1e-6
    r = np.linspace(0.6, 1.4, 8001)
    V = shapers.residual_vibration(s, w * r, zeta)
    below, above = V[r < 1], V[r > 1]
    assert below.min() <= 2e-4 and above.min() <= 2e-4  # zeros bracket the hump (grid step 1e-4)
    np.testing.assert_allclose(V[(r > r[np.argmin(below)]) & (r < r[np.argmin(above) + np.sum(r <= 1)])].max(), v_tol, rtol=1e-6)


def test_ei_undamped_closed_form():
    """Undamped EI: [(1+V)/4, (1-V)/2, (1+V)/4] at 0, T/2, T (Singhose, Seering & Singer 1994)."""
    V, w = 0.05, 16.72
    s = shapers.get_shaper("ei", w, 0.0, v_tol=V)
    np.testing.assert_allclose(s.amplitudes, [(1 + V) / 4, (1 - V) / 2, (1 + V) / 4], rtol=1e-14)
    np.testing.assert_allclose(s.times, [0, np.pi / w, 2 * np.pi / w], rtol=1e-14)


@pytest.mark.parametrize("zeta", [0.0, 0.028, 0.065, 0.1])
def test_damped_ei_matches_published_fit(zeta):
    """The damped EI solved from its constraints agrees with Singhose et al.'s curve fits (V = 5 %).

    A1 = 0.24968 + 0.24961 V + 0.80008 z + 1.23328 V z + 0.49599 z^2 + 3.17316 V z^2,
    A3 = 0.25149 + 0.21474 V - 0.83249 z + 1.41718 V z + 0.83249 z^2 - 4.90564 V z^2.
    The fits are accurate to about 1e-3 over 0 <= z <= 0.3.
    """
    V = 0.05
    s = shapers.get_shaper("ei", 3.63, zeta, v_tol=V)
    a1 = 0.24968 + 0.24961 * V + 0.80008 * zeta + 1.23328 * V * zeta + 0.49599 * zeta**2 + 3.17316 * V * zeta**2
    a3 = 0.25149 + 0.21474 * V - 0.83249 * zeta + 1.41718 * V * zeta + 0.83249 * zeta**2 - 4.90564 * V * zeta**2
    np.testing.assert_allclose([s.amplitudes[0], s.amplitudes[2]], [a1, a3], atol=1e-3)


@pytest.mark.parametrize("zeta", [0.0, 0.028, 0.065])
def test_two_hump_ei(zeta):
    """Two-hump EI: zero at design, two humps of height V_tol, undamped closed form (Singhose 1996)."""
    V, w = 0.05, 3.63
    s = shapers.get_shaper("2hump-ei", w, zeta, v_tol=V)
    r = np.linspace(0.5, 1.5, 20001)
    curve = shapers.residual_vibration(s, w * r, zeta)
    inner = curve[1:-1]
    humps = inner[(inner > curve[:-2]) & (inner > curve[2:])]
    assert humps.size == 2
    np.testing.assert_allclose(humps, V, rtol=1e-5)
    if zeta == 0.0:
        X = (V**2 * (np.sqrt(1 - V**2) + 1)) ** (1 / 3)
        a1 = (3 * X**2 + 2 * X + 3 * V**2) / (16 * X)
        np.testing.assert_allclose(s.amplitudes, [a1, 0.5 - a1, 0.5 - a1, a1], rtol=1e-14)


def test_convolution_multiplies_residuals():
    """V of a convolved shaper is the product of the factors' V (same damping): both modes vanish."""
    z = 0.03
    a, b = shapers.get_shaper("zvd", MODES[0], z), shapers.get_shaper("zv", MODES[1], z)
    ab = shapers.convolve(a, b)
    w = np.linspace(2.0, 20.0, 301)
    np.testing.assert_allclose(
        shapers.residual_vibration(ab, w, z),
        shapers.residual_vibration(a, w, z) * shapers.residual_vibration(b, w, z),
        rtol=1e-10,
        atol=1e-14,
    )
    np.testing.assert_allclose(np.sum(ab.amplitudes), 1.0, rtol=1e-14)
    np.testing.assert_allclose(ab.duration, a.duration + b.duration, rtol=1e-14)


@pytest.mark.parametrize("name", ["zv", "zvd", "zvdd", "ei", "2hump-ei"])
@pytest.mark.parametrize("v_max", [None, 6.0])
def test_shaped_profile_residual_is_shaper_times_reference(name, v_max):
    """Convolution theorem: residual(shaped) = V_shaper(omega) * residual(reference), exactly."""
    zeta = (0.028, 0.065)
    shaped = get_profile(name, 6.0, 30.0, v_max=v_max, modes_rad_s=MODES, zeta=zeta)
    ref = get_profile("trapezoid" if v_max else "bang-bang", 6.0, 30.0, v_max=v_max)
    shaper = shapers.Shaper(shaped.info.shaper_amplitudes, shaped.info.shaper_times)
    w = np.linspace(0.7, 1.3, 13) * MODES[0]
    expect = shapers.residual_vibration(shaper, w, 0.028) * residual_acceleration(ref, w, 0.028)
    np.testing.assert_allclose(residual_acceleration(shaped, w, 0.028), expect, rtol=1e-6, atol=1e-9)
    check_rest_to_rest(shaped, 6.0, 30.0, v_max)
    np.testing.assert_allclose(shaped.duration, ref.duration + shaper.duration, rtol=1e-12)


@settings(max_examples=40, deadline=None)
@given(
    name=st.sampled_from(["zv", "zvd", "zvdd", "ei", "2hump-ei"]),
    distance=st.floats(0.05, 20.0).flatmap(lambda d: st.sampled_from([d, -d])),
    a_max=st.floats(1.0, 100.0),
    v_max=st.one_of(st.none(), st.floats(0.5, 10.0)),
    modes=st.lists(st.floats(1.0, 60.0), min_size=1, max_size=2),
    zeta=st.floats(0.0, 0.2),
)
def test_shaped_families_invariants(name, distance, a_max, v_max, modes, zeta):
    """Shaped bang-bang/trapezoid: rest to rest, same travel, |a| <= a_max, |v| <= v_max."""
    p = get_profile(name, distance, a_max, v_max=v_max, modes_rad_s=modes, zeta=zeta)
    check_rest_to_rest(p, distance, a_max, v_max)


@pytest.mark.parametrize(
    "call, word",
    [
        (lambda: shapers.get_shaper("zz", 3.0), "'zz'"),
        (lambda: shapers.get_shaper("zv", -3.0), "omega_rad_s"),
        (lambda: shapers.get_shaper("zv", 3.0, 1.0), "zeta"),
        (lambda: shapers.get_shaper("zv", 3.0, -0.1), "zeta"),
        (lambda: shapers.residual_vibration(shapers.get_shaper("zv", 3.0), 3.0, 1.0), "zeta"),
        (lambda: shapers.get_shaper("ei", 3.0, v_tol=1.5), "v_tol"),
        (lambda: shapers.get_shaper("zv", 3.0, v_tol=0.1), "v_tol"),
        (lambda: shapers.multi_mode_shaper("zv", [3.0, 16.0], [0.1, 0.1, 0.1]), "zeta"),
        (lambda: get_profile("zvd", 6.0, 30.0), "modes_rad_s"),
        (lambda: get_profile("zvd", 6.0, 30.0, modes_rad_s=[3.6], rho=1), "rho"),
        (lambda: get_profile("zvd", 0.0, 30.0, modes_rad_s=[3.6]), "distance"),
        (lambda: get_profile("ei", 6.0, 30.0, modes_rad_s=[float("nan")]), "modes_rad_s"),
    ],
)
def test_bad_input_names_the_value(call, word):
    with pytest.raises(InputError, match=word):
        call()


def test_plot_shaper_writes_png(tmp_path):
    """plot_shaper: impulse stems plus the V(omega) panel when the design frequency is given."""
    from flexshape.plots import plot_shaper

    fig = plot_shaper(shapers.get_shaper("ei", 3.63, 0.028), tmp_path / "ei.png", omega_rad_s=3.63, zeta=0.028)
    assert len(fig.axes) == 2 and (tmp_path / "ei.png").stat().st_size > 0


@pytest.mark.parametrize("zeta", [0.0, 0.05, 0.1, 0.2])
def test_mzv_is_klippers_closed_form(zeta):
    """MZV (Klipper's shaper_defs): 1 - 1/sqrt2, (sqrt2 - 1) K, (1 - 1/sqrt2) K^2 at 0, 3/8, 3/4 damped period."""
    w = 2 * np.pi * 45.0
    df = np.sqrt(1 - zeta**2)
    K = np.exp(-0.75 * zeta * np.pi / df)
    t_d = 1.0 / (45.0 * df)  # Klipper's t_d: the damped period for a shaper frequency of 45 Hz
    a1 = 1 - 1 / np.sqrt(2)
    amps = np.array([a1, (np.sqrt(2) - 1) * K, a1 * K**2])
    s = shapers.get_shaper("mzv", w, zeta)
    np.testing.assert_allclose(s.amplitudes, amps / amps.sum(), rtol=1e-14)
    np.testing.assert_allclose(s.times, [0.0, 0.375 * t_d, 0.75 * t_d], rtol=1e-14)
    assert shapers.residual_vibration(s, w, zeta) <= 1e-12
    assert s.duration < shapers.get_shaper("zvd", w, zeta).duration


def _klipper_3hump(zeta):
    """Klipper's damped three-hump EI (shaper_defs.get_3hump_ei_shaper): cubic fits in zeta, V_tol = 0.05.

    Times in undamped periods, amplitudes unnormalized (they sum to 1 to the fits' accuracy).
    """
    t = [
        [0.0, 0.0, 0.0, 0.0],
        [0.49974, 0.23834, 0.44559, 12.4720],
        [0.99849, 0.29808, -2.36460, 23.3990],
        [1.49870, 0.10306, -2.01390, 17.0320],
        [1.99960, -0.28231, 0.61536, 5.40450],
    ]
    a = [
        [0.11275, 0.76632, 3.29160, -1.44380],
        [0.23698, 0.61164, -2.57850, 4.85220],
        [0.30008, -0.19062, -2.14560, 0.13744],
        [0.23775, -0.73297, 0.46885, -2.08650],
        [0.11244, -0.45439, 0.96382, -1.46000],
    ]
    powers = zeta ** np.arange(4)
    return np.array(a) @ powers, np.array(t) @ powers


@pytest.mark.parametrize("zeta", [0.0, 0.05, 0.1, 0.15])
def test_three_hump_ei(zeta):
    """Three-hump EI: three humps of height V_tol, Singhose's undamped closed form and Klipper's damped fits."""
    V, f = 0.05, 40.0
    w = 2 * np.pi * f
    s = shapers.get_shaper("3hump-ei", w, zeta, v_tol=V)
    r = np.linspace(0.3, 1.7, 28001)
    curve = shapers.residual_vibration(s, w * r, zeta)
    inner = curve[1:-1]
    humps = inner[(inner > curve[:-2]) & (inner > curve[2:])]
    assert humps.size == 3
    np.testing.assert_allclose(humps, V, rtol=1e-4)
    assert shapers.residual_vibration(s, w, zeta) == pytest.approx(V, rel=1e-8)
    if zeta == 0.0:
        a1 = (1 + 3 * V + 2 * np.sqrt(2 * V * (V + 1))) / 16
        a2 = (1 - V) / 4
        np.testing.assert_allclose(s.amplitudes, [a1, a2, 1 - 2 * (a1 + a2), a2, a1], rtol=1e-13)
        np.testing.assert_allclose(s.times, np.arange(5) * np.pi / w, rtol=1e-13)
    # Klipper's fits of the same design: amplitudes to 1e-3, the first four times to 2e-3 period; the
    # fitted last time drifts with damping (0.03 period at zeta = 0.15), its humps from 0.044 to 0.056
    amps, periods = _klipper_3hump(zeta)
    np.testing.assert_allclose(s.amplitudes, amps, atol=1e-3)
    np.testing.assert_allclose(s.times[:4] * f, periods[:4], atol=2e-3)
    fitted = shapers.Shaper(amps / amps.sum(), periods / f)
    gap = np.abs(shapers.residual_vibration(fitted, w * r, zeta) - curve).max()
    assert gap <= 0.02


@pytest.mark.parametrize("name", ["mzv", "3hump-ei"])
def test_new_shaped_families_are_rest_to_rest(name):
    p = get_profile(name, 6.0, 30.0, modes_rad_s=MODES, zeta=(0.028, 0.065))
    check_rest_to_rest(p, 6.0, 30.0)
    assert p.kind == name


@pytest.mark.parametrize(
    "omega,match",
    [([0.0, []], "flat list of numbers"), (-1.0, "finite and >= 0"), ([np.inf], "finite and >= 0"), ("x", "a number")],
)
def test_residual_vibration_refuses_bad_frequencies_in_one_line(omega, match):
    s = shapers.get_shaper("zv", 10.0, 0.05)
    with pytest.raises(InputError, match=match):
        shapers.residual_vibration(s, omega, 0.05)
