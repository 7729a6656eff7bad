"""Piecewise polynomials in numpy: the few :class:`scipy.interpolate.PPoly` operations a profile is built with.

:func:`flexshape.profile.from_piecewise_acceleration` integrates a piecewise
polynomial acceleration twice, evaluates it and finds its peaks.  On the
``"numpy"`` engine it does so with :class:`NumpyPPoly` instead of scipy's
``PPoly``, whose import (``scipy.interpolate`` pulls in ``scipy.optimize``,
``scipy.linalg`` and ``scipy.special``) costs over a second, more than a
one-shot command's whole work.  The layout is scipy's: ``c`` of shape
``(k, m)``, local powers of ``t - x[i]``, highest first; outside ``[x[0], x[-1]]``
the value is NaN (``extrapolate=False``).  ``tests/test_profile_engines.py``
checks it against ``PPoly``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["NumpyPPoly"]


class NumpyPPoly:
    """A piecewise polynomial ``c`` on the breaks ``x``, as :class:`scipy.interpolate.PPoly` with ``extrapolate=False``.

    Examples
    --------
    >>> p = NumpyPPoly(np.array([[1.0, -1.0]]), np.array([0.0, 1.0, 2.0]))
    >>> v = p.antiderivative()
    >>> v(np.array([0.5, 1.0, 2.0])).tolist()
    [0.5, 1.0, 0.0]
    """

    __slots__ = ("c", "x")

    def __init__(self, c: np.ndarray, x: np.ndarray, extrapolate: bool = False) -> None:
        if extrapolate:
            raise ValueError("NumpyPPoly evaluates inside its breaks only (extrapolate=False)")
        self.c = np.asarray(c, dtype=float)
        self.x = np.asarray(x, dtype=float)

    def __call__(self, t: np.ndarray | float) -> np.ndarray:
        """Values at ``t`` (NaN outside ``[x[0], x[-1]]``); the last piece holds its right end."""
        t = np.asarray(t, dtype=float)
        x, c = self.x, self.c
        j = np.clip(np.searchsorted(x, t, side="right") - 1, 0, x.size - 2)
        s = t - x[j]
        out = c[0, j]
        for k in range(1, c.shape[0]):
            out = out * s + c[k, j]
        return np.where((t >= x[0]) & (t <= x[-1]), out, np.nan)

    def derivative(self) -> NumpyPPoly:
        """The piecewise derivative."""
        k = self.c.shape[0]
        if k == 1:
            return NumpyPPoly(np.zeros_like(self.c), self.x)
        return NumpyPPoly(self.c[:-1] * np.arange(k - 1, 0, -1, dtype=float)[:, None], self.x)

    def antiderivative(self) -> NumpyPPoly:
        """The continuous antiderivative that is 0 at ``x[0]``."""
        k, m = self.c.shape
        c = np.zeros((k + 1, m))
        c[:-1] = self.c / np.arange(k, 0, -1, dtype=float)[:, None]
        h = np.diff(self.x)
        rise = c[0] * 1.0
        for row in range(1, k):  # Horner on each piece's width: the integral over the piece without its constant
            rise = rise * h + c[row]
        rise = rise * h
        c[-1, 1:] = np.cumsum(rise[:-1])  # each piece starts where the one before ended
        return NumpyPPoly(c, self.x)

    def roots(self, discontinuity: bool = False, extrapolate: bool = False) -> np.ndarray:
        """Real roots inside each piece (pieces that vanish identically give none).

        ``discontinuity`` and ``extrapolate`` are accepted for ``PPoly``'s
        signature and must be False.
        """
        if discontinuity or extrapolate:
            raise ValueError("NumpyPPoly finds the roots inside the pieces only")
        found = []
        for j, (lo, hi) in enumerate(zip(self.x[:-1], self.x[1:], strict=True)):
            coeffs = np.trim_zeros(self.c[:, j], "f")
            if coeffs.size < 2:
                continue
            r = np.roots(coeffs)
            r = r.real[np.abs(r.imag) <= 1e-12 * np.maximum(1.0, np.abs(r.real))]
            found.append(lo + r[(r >= 0.0) & (r <= hi - lo)])
        return np.sort(np.concatenate(found)) if found else np.array([])
