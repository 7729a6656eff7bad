"""Residual vibration of a profile against frequency error (sensitivity curves).

A flexible mode driven by the commanded acceleration ``a(t)`` is modelled as
the relative coordinate of a damped oscillator::

    x'' + 2 zeta omega x' + omega^2 x = -a(t).

After the move ends at ``T`` it rings freely.  With ``lambda = -zeta omega +
j omega_d`` and ``omega_d = omega sqrt(1 - zeta^2)``, the free response is
``x(t) = -Im[R e^{lambda (t - T)}] / omega_d`` where::

    R(omega) = integral_0^T a(tau) exp(lambda (T - tau)) d tau.

The **residual** used throughout flexshape is ``omega^2 |R| / omega_d``, in
rad/s^2: ``omega^2`` times the envelope of ``x`` at ``T``, i.e. the amplitude of
the modal acceleration the move leaves behind.  For ``zeta = 0`` it equals
``omega |F(omega)|``, the thesis's dimensionless ``A*`` of Eq. (2.1) times the
peak acceleration.

**Normalization.**  A sensitivity curve is reported relative to a reference
level: the largest residual of the bang-bang move with the same distance and
peak acceleration (or a given ``a_max``) over the same frequencies.  So the bang-bang's own curve
peaks at 1 (100 %), and a curve at 0.05 leaves 5 % of the worst bang-bang
vibration in that band.  The band maximum (rather than the pointwise ratio)
is used because the bang-bang residual has exact zeros.

References
----------
.. [1] N. C. Singer and W. P. Seering, "Preshaping command inputs to reduce
   system vibration," J. Dyn. Sys., Meas., Control 112(1), 76-82, 1990.
.. [2] P. H. Meckl and W. P. Seering, "Minimizing residual vibration for
   point-to-point motion," J. Vib. Acoust. Stress Reliab. 107(4), 1985
   (the thesis's Eq. 2.1).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from flexshape import validate as v
from flexshape.families.elementary import bang_bang
from flexshape.profile import PiecewiseInfo, Profile
from flexshape.shaping.spectra import gauss_legendre

__all__ = ["SensitivityCurve", "residual_acceleration", "reference_level", "sensitivity_curve", "sensitivity_curves"]

_GAUSS_ORDER = 6
#: Most quadrature panels of one residual (a one-second move at a 1 kHz mode needs ~10^5).
_MAX_PANELS = 400_000
#: Complex exponentials held at once (a block of frequencies x every quadrature node): 2^20 of them are 16 MB.
_BLOCK = 1 << 20
#: Most complex exponentials of one residual evaluation (frequencies x quadrature nodes): each costs 50-100 ns, so
#: one call stays under ~5 s; 61 frequencies of a one-second move at a 1 kHz mode need 4e7.
MAX_TERMS = 50_000_000


@dataclass(frozen=True, eq=False)
class SensitivityCurve:
    """Residual vibration of one profile over a range of frequencies.

    Attributes
    ----------
    label : str
        The profile's family name.
    omega_design_rad_s : float
        The frequency the ratios refer to, rad/s.
    ratios : ndarray
        ``omega / omega_design``.
    omega_rad_s : ndarray
        The frequencies, rad/s.
    zeta : float
        Damping ratio of the modelled mode.
    residual : ndarray
        Residual modal acceleration amplitude in rad/s^2 (module docstring).
    normalized : ndarray
        ``residual / reference_level`` (1 = worst bang-bang residual here).
    reference_level : float
        The normalizing residual in rad/s^2.
    """

    label: str
    omega_design_rad_s: float
    ratios: np.ndarray
    omega_rad_s: np.ndarray
    zeta: float
    residual: np.ndarray
    normalized: np.ndarray
    reference_level: float

    def __repr__(self) -> str:
        return (
            f"SensitivityCurve({self.label!r}, omega_design={self.omega_design_rad_s:.6g} rad/s, zeta={self.zeta:g}, "
            f"{self.ratios.size} points, peak_normalized={self.peak_normalized:.4g})"
        )

    def to_dict(self) -> dict:
        """The curve as plain lists (ratios, frequencies, residuals) and its scalars."""
        return {
            "label": self.label,
            "omega_design_rad_s": self.omega_design_rad_s,
            "zeta": self.zeta,
            "reference_level": self.reference_level,
            "ratios": np.asarray(self.ratios).tolist(),
            "omega_rad_s": np.asarray(self.omega_rad_s).tolist(),
            "residual": np.asarray(self.residual).tolist(),
            "normalized": np.asarray(self.normalized).tolist(),
        }

    def plot(self, path=None, **kwargs):
        """Draw the curve (:func:`flexshape.plots.plot_sensitivity`)."""
        from flexshape.plots import plot_sensitivity  # matplotlib is heavy: import on demand

        return plot_sensitivity([self], path, **kwargs)

    @property
    def peak_normalized(self) -> float:
        """Largest normalized residual over the curve."""
        return float(np.max(self.normalized))

    def peak_within(self, band: float) -> float:
        """Largest normalized residual for ``|omega / omega_design - 1| <= band``."""
        inside = np.abs(self.ratios - 1.0) <= v.nonnegative("band", band) + 1e-12
        if not inside.any():
            raise v.InputError(f"no curve point lies within band = {band:g} of the design frequency")
        return float(np.max(self.normalized[inside]))


def _panels(profile: Profile, omega_max: float) -> np.ndarray:
    """Panel edges: a grid of <= 1/16 period, plus the acceleration's breaks.

    The breaks come from ``profile.info.breaks`` when the family records
    them; otherwise every panel whose end values differ is bisected to
    rounding towards its largest change (:func:`_locate_jumps`), so a jump in
    the acceleration always falls on a panel edge.
    """
    T = profile.duration
    h = min(T / 64.0, 2.0 * np.pi / omega_max / 16.0, 2e-3)
    n = v.bounded_count(
        "quadrature panels (duration over 1/16 period)", np.ceil(T / h), _MAX_PANELS, "the residual is integrated in memory"
    )
    grid = np.linspace(0.0, T, n + 1)
    info = profile.info
    own = np.asarray(info.breaks if isinstance(info, PiecewiseInfo) else [], dtype=float)
    if own.size == 0:
        own = _locate_jumps(profile, grid)
    return np.unique(np.concatenate([grid, own[(own > 0) & (own < T)]]))


def _locate_jumps(profile: Profile, grid: np.ndarray, iterations: int = 60) -> np.ndarray:
    """Bisect every grid panel with changing acceleration towards its largest change."""
    acc = profile.at(grid).acceleration
    scale = max(float(np.max(np.abs(acc))), 1e-300)
    k = np.flatnonzero(np.abs(np.diff(acc)) > 1e-12 * scale)
    lo, hi = grid[k], grid[k + 1]
    a_lo, a_hi = acc[k], acc[k + 1]
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        a_mid = profile.at(mid).acceleration
        left = np.abs(a_mid - a_lo) >= np.abs(a_hi - a_mid)
        hi, a_hi = np.where(left, mid, hi), np.where(left, a_mid, a_hi)
        lo, a_lo = np.where(left, lo, mid), np.where(left, a_lo, a_mid)
    return np.concatenate([lo, hi])


def residual_acceleration(profile: Profile, omega_rad_s: np.ndarray | float, zeta: float = 0.0) -> np.ndarray:
    """Residual modal acceleration amplitude (rad/s^2) left by ``profile`` at each frequency.

    Parameters
    ----------
    profile : Profile
        Any profile.  If ``profile.info.breaks`` lists its acceleration
        break times, the quadrature is exact to rounding for piecewise
        polynomial accelerations; otherwise it is accurate to the panel size.
    omega_rad_s : float or array
        Undamped natural frequencies, rad/s.
    zeta : float
        Damping ratio in ``[0, 1)``.

    Returns
    -------
    ndarray
        ``omega^2 |R(omega)| / omega_d`` (module docstring), shaped like ``omega_rad_s``.
    """
    v.instance("profile", profile, Profile, "a Profile")
    z = v.nonnegative("zeta", zeta)
    if z >= 1.0:
        raise v.InputError(f"zeta must be < 1, got {z:g}")
    if isinstance(omega_rad_s, np.ndarray) and omega_rad_s.dtype.kind in "fiu":
        w = omega_rad_s.astype(float)
    elif isinstance(omega_rad_s, (int, float, np.integer, np.floating)) and not isinstance(omega_rad_s, bool):
        w = np.asarray(v.finite("omega_rad_s", omega_rad_s))
    else:
        w = v.as_float_array("omega_rad_s", omega_rad_s)
    if w.size == 0:
        raise v.InputError("omega_rad_s must not be empty")
    for x in w.ravel():
        v.positive("omega_rad_s", x)
    edges = _panels(profile, float(np.max(w)))
    v.bounded_count(
        "residual terms (frequencies x quadrature nodes)",
        float(w.size) * (edges.size - 1) * _GAUSS_ORDER,
        MAX_TERMS,
        "each is one complex exponential",
    )
    tau, weights = gauss_legendre(edges, _GAUSS_ORDER)
    acc = profile.at(tau).acceleration * weights
    wd = w.ravel() * np.sqrt(1.0 - z**2)
    lam = -z * w.ravel() + 1j * wd
    R = _transfer_sums(lam, profile.duration - tau, acc)
    return (w.ravel() ** 2 * np.abs(R) / wd).reshape(w.shape)


def _transfer_sums(lam: np.ndarray, lag: np.ndarray, acc: np.ndarray, block: int = _BLOCK) -> np.ndarray:
    """``exp(outer(lam, lag)) @ acc`` a block of frequencies at a time, so memory stays ``block`` exponentials."""
    out = np.empty(lam.size, dtype=complex)
    rows = max(1, block // max(lag.size, 1))
    for s in range(0, lam.size, rows):
        out[s : s + rows] = np.exp(np.outer(lam[s : s + rows], lag)) @ acc
    return out


def reference_level(distance: float, a_max: float, omega_rad_s: np.ndarray, zeta: float = 0.0) -> float:
    """Largest residual of the bang-bang move (``distance``, ``a_max``) over ``omega_rad_s``, rad/s^2."""
    ref = bang_bang(abs(v.nonzero("distance", distance)), v.positive("a_max", a_max))
    ref = replace(ref, info=PiecewiseInfo(np.array([0.0, ref.duration / 2, ref.duration])))
    return float(np.max(residual_acceleration(ref, omega_rad_s, zeta)))


def sensitivity_curve(
    profile: Profile,
    omega_design: float,
    ratios: np.ndarray | None = None,
    zeta: float = 0.0,
    reference: Profile | None = None,
    a_max: float | None = None,
) -> SensitivityCurve:
    """Residual vibration of ``profile`` against frequency error.

    Parameters
    ----------
    profile : Profile
        The profile to assess.
    omega_design : float
        The modelled natural frequency, rad/s.
    ratios : array, optional
        ``omega / omega_design`` to evaluate; default 0.7 to 1.3 in 61 steps.
    zeta : float
        Damping ratio of the mode.
    reference : Profile, optional
        Normalize by this profile's largest residual over the same
        frequencies instead of the bang-bang's.
    a_max : float, optional
        Acceleration of the normalizing bang-bang, rad/s^2; default
        ``profile.peak_acceleration``.  Pass the move's limit to compare
        profiles that do not all reach it (e.g. shaped commands).

    Returns
    -------
    SensitivityCurve

    Examples
    --------
    >>> from flexshape.families import bang_bang, get_profile
    >>> c = sensitivity_curve(bang_bang(6.0, 30.0), 3.63)
    >>> round(c.peak_normalized, 4)
    1.0
    >>> zvd = get_profile("zvd", 6.0, 30.0, modes_rad_s=[3.63])
    >>> round(sensitivity_curve(zvd, 3.63, ratios=[1.0], a_max=30.0).peak_normalized, 6)
    0.0
    """
    v.instance("profile", profile, Profile, "a Profile")
    w0 = v.positive("omega_design", omega_design)
    r = np.linspace(0.7, 1.3, 61) if ratios is None else v.positive_array("ratios", ratios)
    if reference is not None:
        v.instance("reference", reference, Profile, "a Profile")
    omega = w0 * r
    res = residual_acceleration(profile, omega, zeta)
    if reference is None:
        a_ref = profile.peak_acceleration if a_max is None else v.positive("a_max", a_max)
        level = reference_level(profile.distance, a_ref, omega, zeta)
    else:
        level = float(np.max(residual_acceleration(reference, omega, zeta)))
    return SensitivityCurve(profile.kind, w0, r, omega, float(zeta), res, res / level, level)


def sensitivity_curves(
    profile: Profile,
    modes_rad_s,
    zeta=0.0,
    ratios: np.ndarray | None = None,
    a_max: float | None = None,
) -> list[SensitivityCurve]:
    """One :func:`sensitivity_curve` per mode (``zeta`` scalar or one per mode)."""
    v.instance("profile", profile, Profile, "a Profile")
    modes = v.positive_array("modes_rad_s", modes_rad_s)
    z = v.per_mode("zeta", zeta, modes.size, None)
    if ratios is not None:
        v.positive_array("ratios", ratios)
    return [sensitivity_curve(profile, w, ratios, float(zz), a_max=a_max) for w, zz in zip(modes, z, strict=True)]
