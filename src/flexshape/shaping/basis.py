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

import enum
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property, lru_cache
from typing import Protocol, runtime_checkable

import numpy as np

from flexshape import validate as v
from flexshape.shaping._brent import brentq
from flexshape.shaping._closed_forms import removable, rs_at_pole, rs_kernel, rs_near_zero, vs_at_pole, vs_kernel, vs_near_zero

__all__ = ["Basis", "KernelKind", "ramped_sinusoid_alphas", "RampedSinusoidBasis", "VersineBasis", "get_basis", "BASES"]


class KernelKind(enum.IntEnum):
    """Which closed-form spectral kernel the compiled Gamma map evaluates."""

    RAMPED_SINUSOID = 0
    VERSINE = 1


@runtime_checkable
class Basis(Protocol):
    """What the least-squares fit, the Gamma map and the spectra need of a basis.

    Attributes
    ----------
    name : str
        The family name of the profiles built on the basis.
    harmonics : int
        Number of harmonics ``L``.
    poles : ndarray
        The characteristic numbers at which the spectral kernel has its removable poles.
    kernel_kind : KernelKind
        The compiled kernel's twin of :meth:`spectral_kernel`.
    segments : int
        Shaped segments in a move: 1 (one fit spans the move) or 2 (the fit
        accelerates, its mirror decelerates).
    """

    @property
    def name(self) -> str: ...

    @property
    def harmonics(self) -> int: ...

    @property
    def poles(self) -> np.ndarray: ...

    @property
    def kernel_kind(self) -> KernelKind: ...

    @property
    def segments(self) -> int: ...

    def phi(self, tau: np.ndarray) -> np.ndarray: ...

    def dphi(self, tau: np.ndarray) -> np.ndarray: ...

    def d2phi(self, tau: np.ndarray) -> np.ndarray: ...

    def d2phi_bound(self) -> np.ndarray: ...

    def integral(self, tau: np.ndarray) -> np.ndarray: ...

    def double_integral(self, tau: np.ndarray) -> np.ndarray: ...

    def shapes(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...

    def gram(self) -> np.ndarray: ...

    def target_projection(self) -> np.ndarray: ...

    def target_spectrum(self, omega: np.ndarray) -> np.ndarray: ...

    def end_velocity(self) -> np.ndarray: ...

    def end_position(self) -> np.ndarray: ...

    def travel_moment(self) -> np.ndarray: ...

    def gamma_from_fit(self, sf: np.ndarray, travel: np.ndarray) -> np.ndarray: ...

    def reference_time(self, distance: float, a_max: float, velocity: float | None = None) -> float: ...

    def spectral_kernel(self, omega: np.ndarray) -> np.ndarray: ...

    def fourier(self, omega: np.ndarray) -> np.ndarray: ...

    def __hash__(self) -> int: ...


def _where_forward(g: np.ndarray, travel: np.ndarray) -> np.ndarray:
    """``g`` where the fit moves forwards (``travel > 0``), NaN elsewhere."""
    return np.where(travel > 0, g, np.nan)


def ramped_sinusoid_alphas(count: int) -> np.ndarray:
    """Characteristic numbers ``alpha_l`` of the ramped sinusoid (Eq. 2.10, Table 2.1).

    Notes
    -----
    ``Phi_l`` vanishes with zero slope at both ends iff ``tan(alpha/2) = alpha/2``.
    With ``x = alpha/2`` the l-th root lies in ``(l pi, l pi + pi/2)``, where
    ``sin x - x cos x`` changes sign, so Brent's method finds it to machine
    precision.
    """
    n = v.bounded_int("harmonics", count, v.MAX_HARMONICS, "the basis is solved densely in them")
    g = lambda x: np.sin(x) - x * np.cos(x)  # noqa: E731
    return np.array([2.0 * brentq(g, l * np.pi + 1e-9, l * np.pi + 0.5 * np.pi - 1e-12, xtol=1e-15, rtol=1e-15) for l in range(1, n + 1)])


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
        v.bounded_int("harmonics", self.harmonics, v.MAX_HARMONICS, "the basis is solved densely in them")

    @cached_property
    def alphas(self) -> np.ndarray:
        return ramped_sinusoid_alphas(self.harmonics)

    @property
    def poles(self) -> np.ndarray:
        """The characteristic numbers ``alpha_l``."""
        return self.alphas

    @property
    def kernel_kind(self) -> KernelKind:
        return KernelKind.RAMPED_SINUSOID

    @property
    def segments(self) -> int:
        """One segment: the fit spans the whole move."""
        return 1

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

    def d2phi_bound(self) -> np.ndarray:
        """``max |d^2 Phi_l / dtau^2|`` over all ``tau``: the amplitude ``sqrt(1 + alpha_l^2 / 4)``."""
        return np.sqrt(1.0 + 0.25 * self.alphas**2)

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

    def target_spectrum(self, omega: np.ndarray) -> np.ndarray:
        """``|F_target(Omega)| = 4 sin^2(Omega/4) / Omega`` of the bang-bang target."""
        om = np.maximum(np.abs(omega), 1e-12)
        return 4 * np.sin(om / 4) ** 2 / om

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

    def travel_moment(self) -> np.ndarray:
        """The moment that fixes the move: the distance, :meth:`end_position`."""
        return self.end_position()

    def gamma_from_fit(self, sf: np.ndarray, travel: np.ndarray) -> np.ndarray:
        """Eq. 2.18, corrected: ``Gamma = sqrt(3 SF / sum(B_l / alpha_l)) = sqrt(SF / (4 travel))``.

        NaN where the fit moves backwards (``travel <= 0``).
        """
        with np.errstate(divide="ignore", invalid="ignore"):
            return _where_forward(np.sqrt(sf / (4.0 * travel)), travel)

    def reference_time(self, distance: float, a_max: float, velocity: float | None = None) -> float:
        """``T_s = 2 sqrt(|y_f| / a_max)``, the bang-bang duration (Eq. 2.16)."""
        return 2.0 * np.sqrt(abs(distance) / a_max)

    def spectral_kernel(self, omega: np.ndarray) -> np.ndarray:
        """Real kernel ``s_l(Omega)`` with ``Phi_hat_l(Omega) = j e^{-j Omega/2} s_l(Omega)``.

        ``s_l = alpha_l (2 sin(Omega/2) - Omega cos(Omega/2)) / (Omega^2 (alpha_l^2 - Omega^2))``

        Shape ``(len(omega), L)``.  Eq. 2.13's spectral term is
        ``Omega^2 s_r s_l`` with ``Omega = omega_i T_f`` (printed ``omega_i T_s``).
        """
        return removable(rs_kernel, rs_at_pole, rs_near_zero, np.atleast_1d(omega), self.alphas)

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
        v.bounded_int("harmonics", self.harmonics, v.MAX_HARMONICS, "the basis is solved densely in them")

    @cached_property
    def poles(self) -> np.ndarray:
        """``2 pi l``: the harmonics' own frequencies."""
        return 2 * np.pi * np.arange(1, self.harmonics + 1)

    @property
    def kernel_kind(self) -> KernelKind:
        return KernelKind.VERSINE

    @property
    def segments(self) -> int:
        """Two segments: the fit accelerates, its negated copy decelerates."""
        return 2

    def phi(self, tau: np.ndarray) -> np.ndarray:
        w, t = self.poles, np.asarray(tau, dtype=float)[..., None]
        return 1 - np.cos(w * t)

    def dphi(self, tau: np.ndarray) -> np.ndarray:
        w, t = self.poles, np.asarray(tau, dtype=float)[..., None]
        return w * np.sin(w * t)

    def d2phi(self, tau: np.ndarray) -> np.ndarray:
        w, t = self.poles, np.asarray(tau, dtype=float)[..., None]
        return w**2 * np.cos(w * t)

    def d2phi_bound(self) -> np.ndarray:
        """``max |d^2 Phi_l / dtau^2| = w_l^2``."""
        return self.poles**2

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

    def target_spectrum(self, omega: np.ndarray) -> np.ndarray:
        """``|F_target(Omega)| = 2 |sin(Omega/2)| / Omega`` of the constant target."""
        om = np.maximum(np.abs(omega), 1e-12)
        return 2 * np.abs(np.sin(om / 2)) / om

    def end_velocity(self) -> np.ndarray:
        """``int_0^1 Phi_l dtau = 1``: velocity gain of a segment is ``a T_f sum(B)/SF`` (Eq. 2.28)."""
        return np.ones(self.harmonics)

    def end_position(self) -> np.ndarray:
        """``int_0^1 (1 - tau) Phi_l dtau = 1/2``."""
        return np.full(self.harmonics, 0.5)

    def travel_moment(self) -> np.ndarray:
        """The moment that fixes the move: the velocity gain, :meth:`end_velocity`."""
        return self.end_velocity()

    def gamma_from_fit(self, sf: np.ndarray, travel: np.ndarray) -> np.ndarray:
        """Eq. 2.28: ``Gamma_V = SF / sum B_l``; NaN where ``travel <= 0``."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return _where_forward(sf / travel, travel)

    def reference_time(self, distance: float, a_max: float, velocity: float | None = None) -> float:
        """``T_s = v_c / a_max`` (Eq. 2.29): the time to reach the cruise velocity ``velocity``."""
        if velocity is None:
            raise v.InputError("the versine's reference time needs the cruise velocity")
        return velocity / a_max

    def spectral_kernel(self, omega: np.ndarray) -> np.ndarray:
        """Real kernel with ``Phi_hat_l(Omega) = e^{-j Omega/2} s_l(Omega)``.

        ``s_l = 2 sin(Omega/2) (2 pi l)^2 / (Omega ((2 pi l)^2 - Omega^2))``, so
        ``Omega^2 s_r s_l = 64 pi^4 r^2 l^2 sin^2(Omega/2) / (((2 pi r)^2 - Omega^2)((2 pi l)^2 - Omega^2))``:
        Eq. 2.24 with its last factor ``sin^2(Omega/2)/Omega^2`` and ``T_f`` for ``T_s``.
        """
        return removable(vs_kernel, vs_at_pole, vs_near_zero, np.atleast_1d(omega), self.poles)

    def fourier(self, omega: np.ndarray) -> np.ndarray:
        om = np.atleast_1d(np.asarray(omega, dtype=float))
        return np.exp(-0.5j * om)[:, None] * self.spectral_kernel(om)


BASES: dict[str, Callable[[int], Basis]] = {"ramped-sinusoid": RampedSinusoidBasis, "versine": VersineBasis}


@lru_cache(maxsize=64)
def get_basis(name: str, harmonics: int = 20) -> Basis:
    """The basis called ``name`` with ``harmonics`` harmonics (instances are shared).

    Examples
    --------
    >>> b = get_basis("versine", 3)
    >>> b.segments, [round(float(x), 4) for x in b.poles]
    (2, [6.2832, 12.5664, 18.8496])
    """
    try:
        return BASES[name](harmonics)
    except KeyError:
        raise v.InputError(f"unknown basis {name!r}; choose from {', '.join(BASES)}") from None
