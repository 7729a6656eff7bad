"""Fourier transforms of acceleration profiles at arbitrary frequencies.

Residual vibration of a lightly damped mode at ``omega`` is proportional to
``omega |A(omega)|`` where ``A`` is the Fourier transform of the commanded
acceleration (Eq. 2.1), so these are the numbers to look at when judging how
well a profile avoids a mode.

* :func:`fourier_transform` -- ``A(omega) = int a(t) e^{-j omega t} dt`` of samples.
* :func:`profile_spectrum` -- the same for a :class:`~flexshape.profile.Profile`,
  exact for the shaped bases and to quadrature accuracy otherwise.
* :func:`dimensionless_spectrum` -- ``|F*(omega T)| = |A(omega)| / (a_peak T)`` (Eq. 2.2).
* :func:`average_magnitude` -- mean ``|A|`` over frequency points (Figs. 4.8, 4.9, 4.26-4.28).
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache

import numpy as np

from flexshape import validate as v
from flexshape.profile import Profile
from flexshape.shaping.info import SegmentTuning, ShapedInfo

__all__ = [
    "gauss_legendre",
    "fourier_transform",
    "profile_spectrum",
    "dimensionless_spectrum",
    "average_magnitude",
    "segment_average_magnitudes",
]


@lru_cache(maxsize=8)
def _leggauss(order: int) -> tuple[np.ndarray, np.ndarray]:
    return np.polynomial.legendre.leggauss(order)


def gauss_legendre(edges: np.ndarray, order: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of composite ``order``-point Gauss-Legendre quadrature on panels ``edges``.

    ``sum(w * f(t))`` integrates ``f`` over ``[edges[0], edges[-1]]``, exactly
    for polynomials of degree ``< 2 order`` on each panel.

    Examples
    --------
    >>> t, w = gauss_legendre(np.array([0.0, 1.0, 3.0]), 2)
    >>> round(float(np.sum(w * t**3)), 10)
    20.25
    """
    nodes, weights = _leggauss(order)
    edges = np.asarray(edges, dtype=float)
    half = 0.5 * np.diff(edges)
    t = ((0.5 * (edges[:-1] + edges[1:]))[:, None] + half[:, None] * nodes).ravel()
    return t, (half[:, None] * weights).ravel()


def fourier_transform(t: np.ndarray, acceleration: np.ndarray, omega_rad_s: Sequence[float] | np.ndarray) -> np.ndarray:
    """``A(omega) = int a(t) e^{-j omega t} dt`` of sampled data, by the trapezoid rule.

    Parameters
    ----------
    t : array
        Increasing sample times in s (need not be uniform).
    acceleration : array
        Samples in rad/s^2.
    omega_rad_s : array
        Frequencies in rad/s.

    Returns
    -------
    ndarray of complex, in rad/s.

    Notes
    -----
    The rest before and after the move (zero samples) adds nothing and is
    skipped.  On a uniform time grid and equally spaced frequencies (a
    simulation's record, a plotted spectrum) the sum is one chirp-z transform
    (:func:`scipy.signal.czt`, by FFTs) instead of an exponential per sample
    and frequency; it agrees with the direct sum to about 1e-13 of
    ``sum |w_k a_k|``.

    Examples
    --------
    >>> t = np.arange(2001) / 1000.0  # +1 on [0, 1), -1 on [1, 2]: a bang-bang
    >>> a = np.where(t < 1.0, 1.0, -1.0)
    >>> exact = (1 - np.exp(-1j * 2.0)) ** 2 / (2j)  # at omega = 2 rad/s
    >>> bool(abs(fourier_transform(t, a, [2.0])[0] - exact) < 2e-3)
    True
    """
    t = np.asarray(t, dtype=float)
    a = np.asarray(acceleration, dtype=float)
    om = np.atleast_1d(np.asarray(omega_rad_s, dtype=float))
    w = np.empty_like(t)
    dt = np.diff(t)
    w[0], w[-1] = dt[0] / 2, dt[-1] / 2
    w[1:-1] = (dt[:-1] + dt[1:]) / 2
    weighted = w * a
    moving = np.flatnonzero(weighted)
    if moving.size == 0:
        return np.zeros(om.size, dtype=complex)
    lo, hi = int(moving[0]), int(moving[-1]) + 1
    t, weighted = t[lo:hi], weighted[lo:hi]
    if t.size > 1 and om.size > 1 and _equally_spaced(t) and _equally_spaced(om):
        return _chirp_z_dft(om, t, weighted)
    return _weighted_dft(om, t, weighted)


def _equally_spaced(x: np.ndarray) -> bool:
    """Whether ``x`` is ``x_0 + k dx`` to 1e-12 of its span (a grid ``k / rate`` is, to rounding)."""
    step = (x[-1] - x[0]) / (x.size - 1)
    return bool(step != 0.0 and np.max(np.abs(x - (x[0] + step * np.arange(x.size)))) <= 1e-12 * abs(x[-1] - x[0]))


def _chirp_z_dft(om: np.ndarray, t: np.ndarray, weighted: np.ndarray) -> np.ndarray:
    """:func:`_weighted_dft` for ``t = t_0 + n dt`` and ``om = om_0 + k d_om``, as a chirp-z transform.

    ``sum_n x_n e^{-j om_k (t_0 + n dt)} = e^{-j om_k t_0} sum_n x_n a^{-n} w^{n k}``
    with ``a = e^{j om_0 dt}`` and ``w = e^{-j d_om dt}``: :func:`scipy.signal.czt`'s
    ``sum_n x_n z_k^{-n}``, ``z_k = a w^{-k}``.
    """
    from scipy.signal import czt  # lazy: scipy.signal is heavy, and only records and plots need it

    dt = (t[-1] - t[0]) / (t.size - 1)
    d_om = (om[-1] - om[0]) / (om.size - 1)
    sums = czt(weighted.astype(complex), om.size, np.exp(-1j * d_om * dt), np.exp(1j * om[0] * dt))
    return np.exp(-1j * om * t[0]) * sums


def _weighted_dft(om: np.ndarray, t: np.ndarray, weighted: np.ndarray) -> np.ndarray:
    """``sum_k weighted_k exp(-j om t_k)`` for each ``om``, in chunks that bound the temporary."""
    out = np.empty(om.size, dtype=complex)
    for lo in range(0, om.size, 64):
        out[lo : lo + 64] = np.exp(-1j * np.outer(om[lo : lo + 64], t)) @ weighted
    return out


def _analytic(profile: Profile, om: np.ndarray) -> np.ndarray | None:
    """Closed form for the shaped bases, via the basis transforms.

    One segment: ``A = a T_f sum B*_l Phi_hat_l(omega T_f)``.  Two segments
    (versine): the deceleration segment, of length ``T_d`` with its own
    ``B*_d`` (the acceleration segment's when mirrored), is negated and
    delayed by ``t_2 = T_f + T_coast``, so ``A`` is
    ``a (T_f sum B*_l Phi_hat_l(omega T_f) - e^{-j omega t_2} T_d sum B*_d,l Phi_hat_l(omega T_d))``.
    None (quadrature) for a per-segment versine that does not record its
    deceleration coefficients.
    """
    info = profile.info
    if not isinstance(info, ShapedInfo):
        return None
    t_f = float(info.profile_time)
    scale = np.sign(profile.distance) * profile.peak_acceleration
    segment = scale * t_f * (info.basis.fourier(om * t_f) @ np.asarray(info.coefficients))  # normalised: peak of f is 1
    if info.segments == 1:
        return segment
    delay = np.exp(-1j * om * (t_f + float(info.coast_time or 0.0)))
    if info.tuning is not SegmentTuning.PER_SEGMENT:
        return segment * (1 - delay)
    dec = info.segment_designs[-1] if info.segment_designs else None
    if dec is None or not dec.coefficients:
        return None
    t_d = float(dec.duration)
    return segment - delay * (scale * t_d * (info.basis.fourier(om * t_d) @ np.asarray(dec.coefficients)))


def profile_spectrum(profile: Profile, omega_rad_s: Sequence[float] | np.ndarray, nodes_per_second: float = 4000.0) -> np.ndarray:
    """``A(omega)`` of a profile's acceleration (complex, rad/s).

    Exact for the ramped sinusoid and the versine (mirrored or tuned per
    segment, :func:`_analytic`); otherwise composite 16-point Gauss-Legendre
    quadrature on panels of ``16 / nodes_per_second`` s, which resolves
    piecewise-smooth accelerations far beyond the frequencies of interest.
    """
    om = np.atleast_1d(np.asarray(omega_rad_s, dtype=float))
    exact = _analytic(profile, om)
    if exact is not None:
        return exact
    return _quadrature_transform(profile, 0.0, profile.duration, om, nodes_per_second)


def _quadrature_transform(profile: Profile, t0: float, t1: float, om: np.ndarray, nodes_per_second: float) -> np.ndarray:
    """``int_t0^t1 a(t) e^{-j om (t - t0)} dt`` by composite 16-point Gauss-Legendre."""
    panels = max(1, int(np.ceil((t1 - t0) * nodes_per_second / 16)))
    t, w = gauss_legendre(np.linspace(t0, t1, panels + 1), 16)
    return _weighted_dft(om, t - t0, w * profile.at(t).acceleration)


def dimensionless_spectrum(profile: Profile, omega_rad_s: Sequence[float] | np.ndarray) -> np.ndarray:
    """``|F*(omega T)| = |A(omega)| / (a_peak T)`` with ``T`` the profile duration (Eq. 2.2).

    Examples
    --------
    >>> from flexshape.families import bang_bang
    >>> round(float(dimensionless_spectrum(bang_bang(6.0, 6.0), [1e-3])[0]), 4)
    0.0005
    """
    return np.abs(profile_spectrum(profile, omega_rad_s)) / (profile.peak_acceleration * profile.duration)


def average_magnitude(profile: Profile, frequency_points_rad_s: Sequence[float] | np.ndarray) -> float:
    """Mean ``|A(omega_i)|`` in rad/s over the frequency points (Figs. 4.8, 4.9).

    The dimensional magnitude is used so that profiles of different duration
    and peak acceleration compare on the same scale.
    """
    pts = v.positive_array("frequency points", frequency_points_rad_s)
    return float(np.mean(np.abs(profile_spectrum(profile, pts))))


def segment_average_magnitudes(profile: Profile, frequency_points_rad_s: Sequence[float] | np.ndarray) -> tuple[float, float]:
    """Mean ``|A|`` over the points for the accelerating and decelerating halves (Figs. 4.26-4.28).

    The split is at the middle of the coast for a versine (or the midpoint of
    any other profile); each half is transformed on its own time axis.
    """
    pts = v.positive_array("frequency points", frequency_points_rad_s)
    mid = profile.duration / 2
    acc = np.abs(_quadrature_transform(profile, 0.0, mid, pts, 4000.0))
    dec = np.abs(_quadrature_transform(profile, mid, profile.duration, pts, 4000.0))
    return float(np.mean(acc)), float(np.mean(dec))
