"""A shaped segment's :class:`~flexshape.shaping._kernel_nodes.TrigForm` on a uniform grid, compiled.

The same sum as :func:`flexshape.shaping._kernel_nodes.form_on_grid` (the
numpy path, which the numba-free ``"numpy"`` profiles keep), computed block
by block without temporaries:

* blocks are :data:`BLOCK` samples long (the numpy path's are shorter: its
  offsets cost a sine and cosine each).  The offsets ``w_l i dtau`` of a
  block's samples from its first one are shared by every block; their sines and cosines come from one more angle
  addition, ``i = FINE a + b``, so each harmonic takes ``BLOCK / FINE + FINE``
  sines and cosines instead of ``BLOCK``;
* each block takes one sine and cosine per harmonic at its first sample and
  folds them into the weights, ``A = S sin + C cos`` and ``B = S cos - C sin``;
* a sample is then ``poly(tau) + sum_l A_l cos(offset) + B_l sin(offset)``,
  summed harmonic by harmonic for the three rows at once, so that the loop
  over a block's samples vectorises (fused multiply-adds; no reassociation,
  so no sum is reordered).

A shaped profile's samples come from one call: :func:`compiled_single_segment_on_grid`
(the ramped sinusoid) or :func:`compiled_three_phase_on_grid` (accelerate,
coast, decelerate; the mirrored versine's two segments share one table of
offsets), each row written as ``base + lin tau + scale form(tau)`` straight
into the output.  Every term is rounded as in the numpy path to a few units
of the largest term; ``tests/test_grid_kernels.py`` compares the two and both
with the exact evaluator.
"""

from __future__ import annotations

import math

import numpy as np

from flexshape._jit import njit
from flexshape.shaping._kernel_nodes import ShapedSegment, TrigForm

__all__ = ["BLOCK", "FINE", "compiled_form_on_grid", "compiled_single_segment_on_grid", "compiled_three_phase_on_grid"]

#: Samples sharing one sine and cosine per harmonic: longer blocks than the numpy path's, whose offsets cost nothing
#: here, so the passes over a block's samples are long.
BLOCK = 256

#: Offsets within a block as ``FINE a + b``: sines and cosines of ``BLOCK / FINE`` coarse and ``FINE`` fine angles.
FINE = 16


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def _offsets(poles, dtau, co, so):  # pragma: no cover - compiled
    fs, fc = np.empty(FINE), np.empty(FINE)
    for k in range(poles.size):
        w = poles[k] * dtau
        for b in range(FINE):
            fs[b], fc[b] = math.sin(w * b), math.cos(w * b)
        for a in range(BLOCK // FINE):
            ang = w * (FINE * a)
            sa, ca = math.sin(ang), math.cos(ang)
            for b in range(FINE):
                so[k, FINE * a + b] = sa * fc[b] + ca * fs[b]
                co[k, FINE * a + b] = ca * fc[b] - sa * fs[b]


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def _segment(poly, s, c, poles, co, so, tau0, dtau, count, base, lin, scale, out, first):  # pragma: no cover - compiled
    """``out[r, first + i] = base_r + lin_r tau_i + scale_r form_r(tau_i)``, ``tau_i = tau0 + i dtau``, ``i < count``."""
    L = poles.size
    sums = np.empty((3, BLOCK))
    for j0 in range(0, count, BLOCK):
        ts = tau0 + dtau * j0
        sums[:] = 0.0
        for k in range(L):  # the three rows share each offset's sine and cosine: one load for six products
            th = poles[k] * ts
            sk, ck = math.sin(th), math.cos(th)
            a0, a1, a2 = sk * s[0, k] + ck * c[0, k], sk * s[1, k] + ck * c[1, k], sk * s[2, k] + ck * c[2, k]
            b0, b1, b2 = ck * s[0, k] - sk * c[0, k], ck * s[1, k] - sk * c[1, k], ck * s[2, k] - sk * c[2, k]
            cos_k, sin_k = co[k], so[k]
            for i in range(BLOCK):
                ci, si = cos_k[i], sin_k[i]
                sums[0, i] += a0 * ci + b0 * si
                sums[1, i] += a1 * ci + b1 * si
                sums[2, i] += a2 * ci + b2 * si
        for r in range(3):
            p0, p1, p2, p3 = poly[r, 0], poly[r, 1], poly[r, 2], poly[r, 3]
            b, m, g = base[r], lin[r], scale[r]
            for i in range(min(BLOCK, count - j0)):
                tau = ts + dtau * i
                out[r, first + j0 + i] = b + m * tau + g * ((((p0 * tau + p1) * tau + p2) * tau + p3) + sums[r, i])


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def _form_on_grid(poly, s, c, poles, tau0, dtau, count, out):  # pragma: no cover - compiled
    co, so = np.empty((poles.size, BLOCK)), np.empty((poles.size, BLOCK))
    _offsets(poles, dtau, co, so)
    zero, one = np.zeros(3), np.ones(3)
    _segment(poly, s, c, poles, co, so, tau0, dtau, count, zero, zero, one, out, 0)


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def _single(f, poles, c, t_f, rate, count, out):  # pragma: no cover - compiled
    co, so = np.empty((poles.size, BLOCK)), np.empty((poles.size, BLOCK))
    dtau = 1.0 / (rate * t_f)
    _offsets(poles, dtau, co, so)
    zero = np.zeros(3)
    _segment(f[0], f[1], f[2], poles, co, so, 0.0, dtau, count, zero, zero, np.array([c * t_f**2, c * t_f, c]), out, 0)


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def _three_phase(fa, fd, poles, ca, ta, cd, td, t_coast, v_c, p1, rate, count, out):  # pragma: no cover - compiled
    """The accelerate / coast / decelerate profile at ``k / rate``, ``k < count``, into ``out (3, count)``."""
    t1, t2 = ta, ta + t_coast
    n2 = 0
    while n2 < count and n2 / rate < t2:  # t >= t2 decelerates (it wins at t1 = t2, as in the evaluator)
        n2 += 1
    n1 = 0
    while n1 < n2 and n1 / rate <= t1:  # t <= t1 accelerates
        n1 += 1
    L = poles.size
    co, so = np.empty((L, BLOCK)), np.empty((L, BLOCK))
    da, dd = 1.0 / (rate * ta), 1.0 / (rate * td)
    _offsets(poles, da, co, so)
    zero = np.zeros(3)
    scale = np.array([ca * ta**2, ca * ta, ca])
    _segment(fa[0], fa[1], fa[2], poles, co, so, 0.0, da, n1, zero, zero, scale, out, 0)
    for k in range(n1, n2):
        out[0, k], out[1, k], out[2, k] = p1 + v_c * (k / rate - t1), v_c, 0.0
    if n2 < count:
        if dd != da:  # the mirrored form's segments share their offsets
            _offsets(poles, dd, co, so)
        base = np.array([p1 + v_c * t_coast, v_c, 0.0])
        lin = np.array([v_c * td, 0.0, 0.0])
        scale = np.array([-cd * td**2, -cd * td, -cd])
        _segment(fd[0], fd[1], fd[2], poles, co, so, (n2 / rate - t2) / td, dd, count - n2, base, lin, scale, out, n2)


def compiled_form_on_grid(form: TrigForm, poles: np.ndarray, tau0: float, dtau: float, count: int) -> np.ndarray:
    """:func:`~flexshape.shaping._kernel_nodes.form_on_grid`, compiled: shape ``(3, count)``.

    >>> import numpy as np
    >>> from flexshape.shaping._kernel_nodes import form_on_grid, trig_form
    >>> from flexshape.shaping.basis import get_basis
    >>> b = get_basis("ramped-sinusoid", 4)
    >>> form, poles = trig_form(b, np.array([0.4, 0.3, 0.2, 0.1])), np.asarray(b.poles, dtype=float)
    >>> fast, plain = compiled_form_on_grid(form, poles, 0.0, 1e-3, 1001), form_on_grid(form, poles, 0.0, 1e-3, 1001)
    >>> bool(np.allclose(fast, plain, rtol=0, atol=1e-14 * np.max(np.abs(plain))))
    True
    """
    out = np.empty((3, count))
    _form_on_grid(form.poly, form.sin, form.cos, poles, float(tau0), float(dtau), count, out)
    return out


def compiled_single_segment_on_grid(poles: np.ndarray, seg: ShapedSegment, rate: float, count: int) -> np.ndarray:
    """:func:`~flexshape.shaping._kernel_nodes.single_segment_grid`'s samples in one compiled pass: shape ``(3, count)``."""
    out = np.empty((3, count))
    _single(tuple(seg.form), poles, seg.c, seg.T, float(rate), count, out)
    return out


def compiled_three_phase_on_grid(
    poles: np.ndarray, accelerate: ShapedSegment, decelerate: ShapedSegment, t_coast: float, v_c: float, p1: float, rate: float, count: int
) -> np.ndarray:
    """:func:`~flexshape.shaping._kernel_nodes.three_phase_grid`'s samples in one compiled pass: shape ``(3, count)``."""
    out = np.empty((3, count))
    (ca, ta, fa), (cd, td, fd) = accelerate, decelerate
    _three_phase(tuple(fa), tuple(fd), poles, ca, ta, cd, td, float(t_coast), float(v_c), float(p1), float(rate), count, out)
    return out
