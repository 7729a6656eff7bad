"""The two basis families of command shaping: ramped sinusoid and versine.

Each basis is a set of ``L`` harmonics ``Phi_l(tau)`` on dimensionless time
``tau = t / T_f`` in ``[0, 1]`` (Eq. 2.9).  Everything the least-squares fit of
Chapter 2 needs is here in closed form: the harmonics and their first and
second antiderivatives (velocity and position), the Gram matrix, the
projection on the target waveform, and the Fourier transform at any
dimensionless frequency ``Omega = omega T_f``.  ``tests/test_basis.py`` checks
every closed form against numerical quadrature.

Corrections to the thesis (see ``docs/corrections.md``)
-------------------------------------------------------
* Table 2.1 prints ``alpha_1 = 8.9688``; the root is ``8.98682``.
* The characteristic numbers are the common roots of ``Phi_l(1) = 0`` and
  ``Phi_l'(1) = 0``, i.e. ``tan(alpha/2) = alpha/2``; Eq. 2.10 alone also has
  the spurious roots ``alpha = 2 pi k``.
* Eq. 2.24's last factor is ``sin^2(Omega/2) / Omega^2`` (printed ``/ Omega``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property, lru_cache

import numpy as np
from scipy.optimize import brentq

from flexshape import validate as v

__all__ = ["ramped_sinusoid_alphas", "RampedSinusoidBasis", "VersineBasis", "get_basis", "BASES"]

# |Omega^2 - pole^2| below this fraction of pole^2 is treated as the removable singularity.
_SINGULAR_RTOL = 1e-8


def ramped_sinusoid_alphas(count: int) -> np.ndarray:
    """Characteristic numbers ``alpha_l`` of the ramped sinusoid (Eq. 2.10, Table 2.1).

    Notes
    -----
    ``Phi_l`` vanishes with zero slope at both ends iff ``tan(alpha/2) = alpha/2``.
    With ``x = alpha/2`` the l-th root lies in ``(l pi, l pi + pi/2)``, where
    ``sin x - x cos x`` changes sign, so Brent's method finds it to machine
    precision.
    """
    n = v.positive_int("harmonics", count)
    g = lambda x: np.sin(x) - x * np.cos(x)  # noqa: E731
    return np.array(
        [2.0 * brentq(g, l * np.pi + 1e-9, l * np.pi + 0.5 * np.pi - 1e-12, xtol=1e-15, rtol=1e-15) for l in range(1, n + 1)]
    )


def _removable(kernel, at_pole, near_zero, omega: np.ndarray, poles: np.ndarray) -> np.ndarray:
    """Evaluate ``kernel(omega[:, None], poles[None, :])`` through its removable singularities.

    Within ``_SINGULAR_RTOL`` of a pole the exact limit ``at_pole(pole)`` is
    used, and below ``|omega| < 1e-6`` the leading Taylor term
    ``near_zero(omega, pole)``; both error terms are below 1e-8 relative.
    """
    om = np.asarray(omega, dtype=float)[:, None]
    pl = poles[None, :]
    on_pole = np.abs(om - pl) < _SINGULAR_RTOL * pl
    small = np.abs(om) < 1e-6
    safe = np.where(on_pole | small, om + 0.5 * pl, om)
    out = kernel(safe, pl)
    out = np.where(on_pole, at_pole(pl), out)
    return np.where(small, near_zero(om, pl), out)


def _rs_kernel(om, al):
    return al * (2 * np.sin(om / 2) - om * np.cos(om / 2)) / (om**2 * (al**2 - om**2))


def _rs_at_pole(al):
    """Limit at ``Omega = alpha``: the numerator's slope is ``(Omega/2) sin(Omega/2)``."""
    return -np.sin(al / 2) / (4 * al)


def _rs_near_zero(om, al):
    """``2 sin(x/2) - x cos(x/2) = x^3/12 + O(x^5)``."""
    return om / (12 * al)


def _vs_kernel(om, w):
    return 2 * np.sin(om / 2) * w**2 / (om * (w**2 - om**2))


def _vs_at_pole(w):
    """Limit at ``Omega = 2 pi l``: ``(-1)^(l+1) / 2``."""
    return -0.5 * np.cos(w / 2)


def _vs_near_zero(om, w):
    return np.ones_like(om * w)


@dataclass(frozen=True)
class RampedSinusoidBasis:
    """Ramped sinusoid harmonics, odd about ``tau = 1/2`` (Eq. 2.8).

    ``Phi_l(tau) = (1 - 2 tau)/(2 alpha_l) + sin(alpha_l tau)/alpha_l^2 - cos(alpha_l tau)/(2 alpha_l)``

    The fit target is the bang-bang waveform, +1 on the first half and -1 on
    the second (Eq. 2.11).
    """

    harmonics: int = 20
    name: str = field(default="ramped-sinusoid", init=False)

    def __post_init__(self) -> None:
        v.positive_int("harmonics", self.harmonics)

    @cached_property
    def alphas(self) -> np.ndarray:
        return ramped_sinusoid_alphas(self.harmonics)

    def phi(self, tau: np.ndarray) -> np.ndarray:
        """Harmonics at ``tau``; shape ``(len(tau), L)``."""
        a, t = self.alphas, np.asarray(tau, dtype=float)[..., None]
        return (1 - 2 * t) / (2 * a) + np.sin(a * t) / a**2 - np.cos(a * t) / (2 * a)

    def dphi(self, tau: np.ndarray) -> np.ndarray:
        """First derivative ``dPhi_l/dtau``."""
        a, t = self.alphas, np.asarray(tau, dtype=float)[..., None]
        return (np.cos(a * t) - 1) / a + 0.5 * np.sin(a * t)

    def d2phi(self, tau: np.ndarray) -> np.ndarray:
        """Second derivative ``d^2 Phi_l / dtau^2``."""
        a, t = self.alphas, np.asarray(tau, dtype=float)[..., None]
        return -np.sin(a * t) + 0.5 * a * np.cos(a * t)

    def integral(self, tau: np.ndarray) -> np.ndarray:
        """``int_0^tau Phi_l``: the velocity shape."""
        a, t = self.alphas, np.asarray(tau, dtype=float)[..., None]
        return (t - t**2) / (2 * a) + (1 - np.cos(a * t)) / a**3 - np.sin(a * t) / (2 * a**2)

    def double_integral(self, tau: np.ndarray) -> np.ndarray:
        """``int_0^tau int_0^s Phi_l``: the position shape."""
        a, t = self.alphas, np.asarray(tau, dtype=float)[..., None]
        return (t**2 / 2 - t**3 / 3) / (2 * a) + (t - np.sin(a * t) / a) / a**3 - (1 - np.cos(a * t)) / (2 * a**3)

    def shapes(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(double_integral, integral, phi)`` at ``tau`` sharing one sine and cosine."""
        a, t = self.alphas, np.asarray(tau, dtype=float)[..., None]
        s, c = np.sin(a * t), np.cos(a * t)
        ramp = (1 - 2 * t) / (2 * a)
        phi = ramp + s / a**2 - c / (2 * a)
        first = (t - t**2) / (2 * a) + (1 - c) / a**3 - s / (2 * a**2)
        second = (t**2 / 2 - t**3 / 3) / (2 * a) + (t - s / a) / a**3 - (1 - c) / (2 * a**3)
        return second, first, phi

    def gram(self) -> np.ndarray:
        """``I*_rl = int_0^1 Phi_r Phi_l dtau`` (Eq. 2.14, verified by quadrature)."""
        a = self.alphas
        g = 1.0 / (12.0 * np.outer(a, a))
        diag = (
            1 / (4 * a**4)
            + 5 / (24 * a**2)
            + (1 / (16 * a**3) - 1 / (4 * a**5)) * np.sin(2 * a)
            + (1 / (2 * a**3) - 2 / a**5) * np.sin(a)
            + np.cos(2 * a) / (4 * a**4)
            + 2 * np.cos(a) / a**4
        )
        np.fill_diagonal(g, diag)
        return g

    def target_projection(self) -> np.ndarray:
        """``I*_l = int_0^1 f_bangbang Phi_l dtau`` (Eq. 2.15)."""
        a = self.alphas
        return (a**2 / 4 - 2 * np.cos(a / 2) - a * np.sin(a / 2) + np.cos(a) + a / 2 * np.sin(a) + 1) / a**3

    def end_velocity(self) -> np.ndarray:
        """``int_0^1 Phi_l dtau``, zero by odd symmetry."""
        return np.zeros(self.harmonics)

    def end_position(self) -> np.ndarray:
        """``int_0^1 (1 - tau) Phi_l dtau = 1 / (12 alpha_l)``.

        Notes
        -----
        This moment fixes the distance travelled, so ``Gamma`` in Eq. 2.18 is
        ``sqrt(3 SF / sum(B_l / alpha_l))``; the printed equation lacks the
        ``1/alpha_l`` inside its sum.
        """
        return 1.0 / (12.0 * self.alphas)

    def spectral_kernel(self, omega: np.ndarray) -> np.ndarray:
        """Real kernel ``s_l(Omega)`` with ``Phi_hat_l(Omega) = j e^{-j Omega/2} s_l(Omega)``.

        ``s_l = alpha_l (2 sin(Omega/2) - Omega cos(Omega/2)) / (Omega^2 (alpha_l^2 - Omega^2))``

        Shape ``(len(omega), L)``.  Eq. 2.13's spectral term is
        ``Omega^2 s_r s_l`` with ``Omega = omega_i T_f`` (printed ``omega_i T_s``).
        """
        return _removable(_rs_kernel, _rs_at_pole, _rs_near_zero, np.atleast_1d(omega), self.alphas)

    def fourier(self, omega: np.ndarray) -> np.ndarray:
        """``Phi_hat_l(Omega) = int_0^1 Phi_l(tau) e^{-j Omega tau} dtau``; shape ``(len(omega), L)``."""
        om = np.atleast_1d(np.asarray(omega, dtype=float))
        return 1j * np.exp(-0.5j * om)[:, None] * self.spectral_kernel(om)


@dataclass(frozen=True)
class VersineBasis:
    """Versine harmonics ``Phi_l(tau) = 1 - cos(2 pi l tau)`` (Eq. 2.21).

    Even about ``tau = 1/2``; the fit target is a constant +1 (one
    acceleration segment, Eq. 2.22).
    """

    harmonics: int = 20
    name: str = field(default="versine", init=False)

    def __post_init__(self) -> None:
        v.positive_int("harmonics", self.harmonics)

    @cached_property
    def poles(self) -> np.ndarray:
        """``2 pi l``: the harmonics' own frequencies."""
        return 2 * np.pi * np.arange(1, self.harmonics + 1)

    def phi(self, tau: np.ndarray) -> np.ndarray:
        w, t = self.poles, np.asarray(tau, dtype=float)[..., None]
        return 1 - np.cos(w * t)

    def dphi(self, tau: np.ndarray) -> np.ndarray:
        w, t = self.poles, np.asarray(tau, dtype=float)[..., None]
        return w * np.sin(w * t)

    def d2phi(self, tau: np.ndarray) -> np.ndarray:
        w, t = self.poles, np.asarray(tau, dtype=float)[..., None]
        return w**2 * np.cos(w * t)

    def integral(self, tau: np.ndarray) -> np.ndarray:
        w, t = self.poles, np.asarray(tau, dtype=float)[..., None]
        return t - np.sin(w * t) / w

    def double_integral(self, tau: np.ndarray) -> np.ndarray:
        w, t = self.poles, np.asarray(tau, dtype=float)[..., None]
        return t**2 / 2 - (1 - np.cos(w * t)) / w**2

    def shapes(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(double_integral, integral, phi)`` at ``tau`` sharing one sine and cosine."""
        w, t = self.poles, np.asarray(tau, dtype=float)[..., None]
        s, c = np.sin(w * t), np.cos(w * t)
        return t**2 / 2 - (1 - c) / w**2, t - s / w, 1 - c

    def gram(self) -> np.ndarray:
        """``I*_rl``: 1 off the diagonal, 1.5 on it (Eq. 2.25)."""
        return np.ones((self.harmonics, self.harmonics)) + 0.5 * np.eye(self.harmonics)

    def target_projection(self) -> np.ndarray:
        """``int_0^1 1 * Phi_l dtau = 1`` (right side of Eq. 2.23)."""
        return np.ones(self.harmonics)

    def end_velocity(self) -> np.ndarray:
        """``int_0^1 Phi_l dtau = 1``: velocity gain of a segment is ``a T_f sum(B)/SF`` (Eq. 2.28)."""
        return np.ones(self.harmonics)

    def end_position(self) -> np.ndarray:
        """``int_0^1 (1 - tau) Phi_l dtau = 1/2``."""
        return np.full(self.harmonics, 0.5)

    def spectral_kernel(self, omega: np.ndarray) -> np.ndarray:
        """Real kernel with ``Phi_hat_l(Omega) = e^{-j Omega/2} s_l(Omega)``.

        ``s_l = 2 sin(Omega/2) (2 pi l)^2 / (Omega ((2 pi l)^2 - Omega^2))``, so
        ``Omega^2 s_r s_l = 64 pi^4 r^2 l^2 sin^2(Omega/2) / (((2 pi r)^2 - Omega^2)((2 pi l)^2 - Omega^2))``:
        Eq. 2.24 with its last factor ``sin^2(Omega/2)/Omega^2`` and ``T_f`` for ``T_s``.
        """
        return _removable(_vs_kernel, _vs_at_pole, _vs_near_zero, np.atleast_1d(omega), self.poles)

    def fourier(self, omega: np.ndarray) -> np.ndarray:
        om = np.atleast_1d(np.asarray(omega, dtype=float))
        return np.exp(-0.5j * om)[:, None] * self.spectral_kernel(om)


BASES = {"ramped-sinusoid": RampedSinusoidBasis, "versine": VersineBasis}


@lru_cache(maxsize=64)
def get_basis(name: str, harmonics: int = 20) -> RampedSinusoidBasis | VersineBasis:
    """The basis called ``name`` with ``harmonics`` harmonics (instances are shared)."""
    try:
        return BASES[name](harmonics)
    except KeyError:
        raise v.InputError(f"unknown basis {name!r}; choose from {', '.join(BASES)}") from None
