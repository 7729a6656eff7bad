"""Spectral kernels of the two bases, through their removable singularities.

:mod:`flexshape.shaping.basis` uses them for ``spectral_kernel``;
:mod:`flexshape.shaping._kernels` compiles the same formulas.
"""

from __future__ import annotations

import numpy as np

__all__ = ["SINGULAR_RTOL", "removable", "rs_kernel", "rs_at_pole", "rs_near_zero", "vs_kernel", "vs_at_pole", "vs_near_zero"]

# |Omega^2 - pole^2| below this fraction of pole^2 is treated as the removable singularity.
SINGULAR_RTOL = 1e-8


def removable(kernel, at_pole, near_zero, omega: np.ndarray, poles: np.ndarray) -> np.ndarray:
    """Evaluate ``kernel(omega[:, None], poles[None, :])`` through its removable singularities.

    Within ``SINGULAR_RTOL`` of a pole the exact limit ``at_pole(pole)`` is
    used, and below ``|omega| < 1e-6`` the leading Taylor term
    ``near_zero(omega, pole)``; both error terms are below 1e-8 relative.
    """
    om = np.asarray(omega, dtype=float)[:, None]
    pl = poles[None, :]
    on_pole = np.abs(om - pl) < SINGULAR_RTOL * pl
    small = np.abs(om) < 1e-6
    safe = np.where(on_pole | small, om + 0.5 * pl, om)
    out = kernel(safe, pl)
    out = np.where(on_pole, at_pole(pl), out)
    return np.where(small, near_zero(om, pl), out)


def rs_kernel(om, al):
    return al * (2 * np.sin(om / 2) - om * np.cos(om / 2)) / (om**2 * (al**2 - om**2))


def rs_at_pole(al):
    """Limit at ``Omega = alpha``: the numerator's slope is ``(Omega/2) sin(Omega/2)``."""
    return -np.sin(al / 2) / (4 * al)


def rs_near_zero(om, al):
    """``2 sin(x/2) - x cos(x/2) = x^3/12 + O(x^5)``."""
    return om / (12 * al)


def vs_kernel(om, w):
    return 2 * np.sin(om / 2) * w**2 / (om * (w**2 - om**2))


def vs_at_pole(w):
    """Limit at ``Omega = 2 pi l``: ``(-1)^(l+1) / 2``."""
    return -0.5 * np.cos(w / 2)


def vs_near_zero(om, w):
    return np.ones_like(om * w)
