"""Closed forms of the two bases (thesis Sec. 2.3-2.4) against numerical quadrature."""

import numpy as np
import pytest
from scipy.integrate import quad

from flexshape.shaping.basis import RampedSinusoidBasis, VersineBasis, get_basis, ramped_sinusoid_alphas
from flexshape.validate import InputError

RS = RampedSinusoidBasis(10)
VS = VersineBasis(10)
TABLE_2_1 = [8.9688, 15.4505, 21.8082, 28.1324, 34.4415, 40.7426, 47.0389, 53.3321, 59.6232, 65.9128]


def _quad(f, a=0.0, b=1.0):
    return quad(f, a, b, limit=400, epsabs=1e-14, epsrel=1e-12)[0]


def test_alpha_1_corrects_table_2_1_misprint():
    """Table 2.1 prints alpha_1 = 8.9688; the root of tan(a/2) = a/2 is 8.98682."""
    alphas = ramped_sinusoid_alphas(10)
    assert alphas[0] == pytest.approx(8.986818916, abs=1e-8)
    assert abs(alphas[0] - TABLE_2_1[0]) > 0.01
    np.testing.assert_allclose(alphas[1:], TABLE_2_1[1:], atol=6e-5)


def test_alphas_satisfy_eq_2_10_and_both_end_conditions():
    """Eq. 2.10 (zero end slope) and Phi(1) = 0 hold; alpha = 2 pi solves 2.10 only."""
    a = ramped_sinusoid_alphas(20)
    np.testing.assert_allclose(a * np.sin(a) + 2 * np.cos(a) - 2, 0.0, atol=1e-11)
    np.testing.assert_allclose(np.tan(a / 2), a / 2, rtol=1e-10)
    basis = RampedSinusoidBasis(20)
    for tau in (0.0, 1.0):
        np.testing.assert_allclose(basis.phi(np.array([tau]))[0], 0.0, atol=1e-15)
        np.testing.assert_allclose(basis.dphi(np.array([tau]))[0], 0.0, atol=1e-13)
    spurious = 2 * np.pi
    assert spurious * np.sin(spurious) + 2 * np.cos(spurious) - 2 == pytest.approx(0.0, abs=1e-12)
    phi_end = -1 / (2 * spurious) + np.sin(spurious) / spurious**2 - np.cos(spurious) / (2 * spurious)
    assert abs(phi_end) > 0.1


def test_ramped_sinusoid_is_odd_about_half():
    """Sec. 2.3: the ramped sinusoid harmonics are odd about tau = 1/2."""
    tau = np.linspace(0, 0.5, 101)
    np.testing.assert_allclose(RS.phi(0.5 + tau), -RS.phi(0.5 - tau), atol=1e-15)


@pytest.mark.parametrize("basis", [RS, VS], ids=["ramped-sinusoid", "versine"])
def test_gram_matrix_matches_quadrature(basis):
    """Eq. 2.14 (ramped sinusoid) and Eq. 2.25 (versine) against quadrature."""
    g = basis.gram()
    for r in range(0, basis.harmonics, 3):
        for l in range(r, basis.harmonics, 2):
            q = _quad(lambda t: basis.phi(np.array([t]))[0, r] * basis.phi(np.array([t]))[0, l])
            assert g[r, l] == pytest.approx(q, rel=1e-9, abs=1e-15)
    np.testing.assert_allclose(g, g.T, rtol=0, atol=0)


def test_ramped_sinusoid_projection_on_bang_bang_matches_eq_2_15():
    """Eq. 2.15: I*_l = int (+1 on [0, 1/2], -1 after) Phi_l."""
    proj = RS.target_projection()
    for l in range(RS.harmonics):
        f = lambda t: RS.phi(np.array([t]))[0, l]  # noqa: E731
        assert proj[l] == pytest.approx(_quad(f, 0, 0.5) - _quad(f, 0.5, 1), rel=1e-10)


def test_end_position_moment_is_one_over_12_alpha():
    """The moment behind Eq. 2.18 is 1/(12 alpha_l): the printed equation lacks 1/alpha_l."""
    for l in range(RS.harmonics):
        q = _quad(lambda t: (1 - t) * RS.phi(np.array([t]))[0, l])
        assert RS.end_position()[l] == pytest.approx(q, rel=1e-10)
        assert q == pytest.approx(1 / (12 * RS.alphas[l]), rel=1e-10)


@pytest.mark.parametrize("basis", [RS, VS], ids=["ramped-sinusoid", "versine"])
def test_integrals_match_quadrature(basis):
    """Velocity and position shapes are the first and second antiderivatives."""
    for tau in (0.13, 0.5, 0.77, 1.0):
        for l in (0, 4, 9):
            f = lambda t: basis.phi(np.array([t]))[0, l]  # noqa: E731
            assert basis.integral(np.array([tau]))[0, l] == pytest.approx(_quad(f, 0, tau), rel=1e-9, abs=1e-15)
            second = _quad(lambda s: (tau - s) * f(s), 0, tau)
            assert basis.double_integral(np.array([tau]))[0, l] == pytest.approx(second, rel=1e-9, abs=1e-15)


@pytest.mark.parametrize("basis", [RS, VS], ids=["ramped-sinusoid", "versine"])
def test_derivatives_match_finite_differences(basis):
    tau = np.linspace(0.05, 0.95, 7)
    h = 1e-6
    np.testing.assert_allclose(basis.dphi(tau), (basis.phi(tau + h) - basis.phi(tau - h)) / (2 * h), rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(basis.d2phi(tau), (basis.dphi(tau + h) - basis.dphi(tau - h)) / (2 * h), rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("basis", [RS, VS], ids=["ramped-sinusoid", "versine"])
def test_fourier_transform_matches_quadrature_including_removable_poles(basis):
    """Eq. 2.13 / 2.24 kernels: the transform at ordinary points, on the poles and at zero."""
    poles = basis.alphas if basis.name == "ramped-sinusoid" else basis.poles
    omegas = np.array([0.0, 1e-8, 3.3, 7.26, 33.45, poles[0], poles[3], poles[3] * (1 + 1e-9), poles[2] * (1 + 2e-8)])
    ft = basis.fourier(omegas)
    for i, om in enumerate(omegas):
        for l in (0, 3, 7):
            re = _quad(lambda t: basis.phi(np.array([t]))[0, l] * np.cos(om * t))
            im = -_quad(lambda t: basis.phi(np.array([t]))[0, l] * np.sin(om * t))
            assert ft[i, l].real == pytest.approx(re, abs=1e-9 * max(1.0, abs(re)))
            assert ft[i, l].imag == pytest.approx(im, abs=1e-9 * max(1.0, abs(im)))


def test_versine_spectral_term_is_eq_2_24_with_corrected_last_factor():
    """Omega^2 s_r s_l = 64 pi^4 r^2 l^2 sin^2(Omega/2) / ((2 pi r)^2 - Omega^2)((2 pi l)^2 - Omega^2)."""
    om = np.array([2.1, 9.7, 40.0])
    s = VS.spectral_kernel(om)
    r, l = 2, 5
    expected = 64 * np.pi**4 * r**2 * l**2 * np.sin(om / 2) ** 2 / (((2 * np.pi * r) ** 2 - om**2) * ((2 * np.pi * l) ** 2 - om**2))
    np.testing.assert_allclose(om**2 * s[:, r - 1] * s[:, l - 1], expected, rtol=1e-12)


def test_get_basis_rejects_unknown_names_and_bad_harmonics():
    with pytest.raises(InputError, match="unknown basis 'sine'"):
        get_basis("sine")
    with pytest.raises(InputError, match="harmonics"):
        RampedSinusoidBasis(0)


@pytest.mark.parametrize("name", ["ramped-sinusoid", "versine"])
def test_bases_implement_the_basis_protocol(name):
    from flexshape.shaping.basis import Basis

    b = get_basis(name, 5)
    assert isinstance(b, Basis)
    assert b.poles.shape == (5,) and b.travel_moment().shape == (5,)
    om = np.array([0.5, 3.0, 11.0])
    # the target spectrum is |FT| of the target waveform: bang-bang +-1 or constant 1
    tau = np.linspace(0.0, 1.0, 20001)
    target = np.where(tau < 0.5, 1.0, -1.0) if b.segments == 1 else np.ones_like(tau)
    ft = [abs(np.sum(np.diff(tau) * 0.5 * (f[1:] + f[:-1]))) for f in (target * np.exp(-1j * w * tau) for w in om)]
    np.testing.assert_allclose(b.target_spectrum(om), ft, rtol=1e-3)
    assert np.isnan(b.gamma_from_fit(np.array([1.0]), np.array([-1.0]))[0])


def test_reference_times():
    assert get_basis("ramped-sinusoid").reference_time(6.0, 6.0) == pytest.approx(2.0, rel=1e-15)
    assert get_basis("versine").reference_time(6.0, 45.0, 6.0) == pytest.approx(6.0 / 45.0, rel=1e-15)
    with pytest.raises(InputError, match="cruise velocity"):
        get_basis("versine").reference_time(6.0, 45.0, None)
