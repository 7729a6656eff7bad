"""Shaped profiles on structured grids by angle addition: their kernel's Chebyshev nodes, and uniform sample grids.

A profile's Chebyshev kernel (:func:`flexshape.profile.chebyshev_kernel`)
fits 12 nodes on each of its equal pieces.  Evaluated there directly, every
node costs a sine and a cosine per harmonic and a dozen array operations on
``(nodes, harmonics)`` temporaries.  Here a segment's ``sum_l B_l shape_l(tau)``
is first written as (:func:`trig_form`)

    ``poly(tau) + sum_l S_l sin(w_l tau) + sum_l C_l cos(w_l tau)``

for position, velocity and acceleration, and at node ``x_k`` of the piece
centred at ``tau_j`` the angle ``w (tau_j + h x_k)`` splits by
``sin(A + B) = sin A cos B + cos A sin B``: with ``sc, cc`` the sines and
cosines at the centres ``(pieces, L)`` and ``so, co`` at the offsets
``(nodes, L)``, the sums are ``(sc S + cc C) co^T + (cc S - sc C) so^T``.
One sine and cosine per piece and per node serve every node, and the sums
are two matrix products a row.  The rearranged sums round differently from
the direct form by a few units of the largest term, far below the kernel's own
2e-14 (``tests/test_kernel_nodes.py`` compares them).  The same numpy code runs
for both profile engines, so their kernels stay bit for bit the same.

A uniform grid ``k / rate`` is the same sum in blocks of :data:`BLOCK`
samples (:func:`form_on_grid`): the block's first sample plays the centre,
``i / (rate T)`` the offsets, which every block of a segment shares.  That is
how :meth:`flexshape.profile.Profile.on_grid` and ``sample`` evaluate the
shaped families (:func:`single_segment_grid`, :func:`three_phase_grid`),
without building the Chebyshev kernel: about 25 ns a sample.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from flexshape.profile import GridEvaluator, PieceEvaluator, ProfilePoint
from flexshape.shaping.basis import Basis, KernelKind

__all__ = [
    "BLOCK",
    "ShapedSegment",
    "shaped_segment",
    "TrigForm",
    "trig_form",
    "form_at_nodes",
    "form_on_grid",
    "single_segment",
    "three_phase",
    "single_segment_grid",
    "three_phase_grid",
]

#: Samples of a uniform grid that share one sine and cosine per harmonic (their block's first sample's).
BLOCK = 64


class TrigForm(NamedTuple):
    """``sum_l B_l shape_l(tau)`` of the position, velocity and acceleration shapes (rows 0, 1, 2).

    ``poly`` (3, 4) highest power first; ``sin`` and ``cos`` (3, L) the weights of ``sin(w_l tau)``, ``cos(w_l tau)``.
    """

    poly: np.ndarray
    sin: np.ndarray
    cos: np.ndarray


def _ramped_sinusoid(a: np.ndarray, b: np.ndarray) -> TrigForm:
    # phi = (1 - 2t)/(2a) + s/a^2 - c/(2a); first = (t - t^2)/(2a) + (1 - c)/a^3 - s/(2a^2);
    # second = (t^2/2 - t^3/3)/(2a) + (t - s/a)/a^3 - (1 - c)/(2a^3)   (RampedSinusoidBasis.shapes)
    k1, k3 = float((b / (2 * a)).sum()), float((b / a**3).sum())
    poly = np.array([[-k1 / 3, k1 / 2, k3, -k3 / 2], [0.0, -k1, k1, k3], [0.0, 0.0, -2 * k1, k1]])
    sin = np.array([-b / a**4, -b / (2 * a**2), b / a**2])
    cos = np.array([b / (2 * a**3), -b / a**3, -b / (2 * a)])
    return TrigForm(poly, sin, cos)


def _versine(w: np.ndarray, b: np.ndarray) -> TrigForm:
    # phi = 1 - c; first = t - s/w; second = t^2/2 - (1 - c)/w^2   (VersineBasis.shapes)
    kb, k2 = float(b.sum()), float((b / w**2).sum())
    poly = np.array([[0.0, kb / 2, 0.0, -k2], [0.0, 0.0, kb, 0.0], [0.0, 0.0, 0.0, kb]])
    zero = np.zeros_like(b)
    return TrigForm(poly, np.array([zero, -b / w, zero]), np.array([b / w**2, zero, -b]))


_FORMS: dict[KernelKind, Callable[[np.ndarray, np.ndarray], TrigForm]] = {
    KernelKind.RAMPED_SINUSOID: _ramped_sinusoid,
    KernelKind.VERSINE: _versine,
}


def trig_form(basis: Basis, coefficients: np.ndarray) -> TrigForm:
    """The :class:`TrigForm` of ``basis.shapes(tau) @ coefficients``.

    >>> import numpy as np
    >>> from flexshape.shaping.basis import get_basis
    >>> b = get_basis("versine", 3)
    >>> form = trig_form(b, np.array([0.5, 0.3, 0.2]))
    >>> tau = np.array([0.1, 0.7])
    >>> direct = b.shapes(tau)[2] @ np.array([0.5, 0.3, 0.2])
    >>> bool(np.allclose(np.polyval(form.poly[2], tau) + np.cos(np.outer(tau, b.poles)) @ form.cos[2], direct, rtol=1e-14))
    True
    """
    return _FORMS[basis.kernel_kind](np.asarray(basis.poles, dtype=float), np.asarray(coefficients, dtype=float))


def form_at_nodes(form: TrigForm, poles: np.ndarray, tau_mid: np.ndarray, tau_half: float, x: np.ndarray) -> np.ndarray:
    """``form`` at ``tau_mid[j] + tau_half * x[k]``: shape ``(3, len(x), len(tau_mid))``."""
    centre, offset = np.outer(tau_mid, poles), np.outer(tau_half * x, poles)
    sc, cc, so, co = np.sin(centre), np.cos(centre), np.sin(offset), np.cos(offset)
    s, c = form.sin[:, None, :], form.cos[:, None, :]  # the three rows at once: (3, pieces, L)
    sums = (sc * s + cc * c) @ co.T + (cc * s - sc * c) @ so.T  # (3, pieces, nodes)
    tau = tau_mid[None, :] + tau_half * x[:, None]
    p = form.poly
    poly = ((p[:, 0, None, None] * tau + p[:, 1, None, None]) * tau + p[:, 2, None, None]) * tau + p[:, 3, None, None]
    return poly + sums.transpose(0, 2, 1)


def form_on_grid(form: TrigForm, poles: np.ndarray, tau0: float, dtau: float, count: int) -> np.ndarray:
    """``form`` at ``tau0 + k dtau`` for ``k < count``, in blocks of :data:`BLOCK`: shape ``(3, count)``.

    >>> import numpy as np
    >>> from flexshape.shaping.basis import get_basis
    >>> b, coef = get_basis("versine", 3), np.array([0.5, 0.3, 0.2])
    >>> form, poles = trig_form(b, coef), np.asarray(b.poles, dtype=float)
    >>> tau = 0.05 + 0.001 * np.arange(200)
    >>> bool(np.allclose(form_on_grid(form, poles, 0.05, 0.001, 200)[2], b.shapes(tau)[2] @ coef, rtol=0, atol=1e-14))
    True
    """
    blocks = -(-count // BLOCK)
    starts = tau0 + (dtau * BLOCK) * np.arange(blocks)
    values = form_at_nodes(form, poles, starts, dtau, np.arange(BLOCK, dtype=float))  # (3, BLOCK, blocks)
    return values.transpose(0, 2, 1).reshape(3, blocks * BLOCK)[:, :count]


class ShapedSegment(NamedTuple):
    """One shaped segment of a profile: acceleration scale ``c`` (rad/s^2), duration ``T`` (s), its :class:`TrigForm`."""

    c: float
    T: float
    form: TrigForm


def shaped_segment(basis: Basis, c: float, T: float, coefficients: np.ndarray) -> ShapedSegment:
    """The :class:`ShapedSegment` of ``basis`` with ``coefficients``: its form computed once for the kernel and the grid."""
    return ShapedSegment(float(c), float(T), trig_form(basis, coefficients))


def single_segment(poles: np.ndarray, seg: ShapedSegment) -> PieceEvaluator:
    """The kernel nodes of one shaped segment over ``[0, T]`` (the ramped sinusoid)."""
    c, t_f, form = seg

    def evaluate_pieces(mid: np.ndarray, half: float, x: np.ndarray) -> ProfilePoint:
        second, first, phi = form_at_nodes(form, poles, mid / t_f, half / t_f, x)
        return ProfilePoint(c * t_f**2 * second, c * t_f * first, c * phi)

    return evaluate_pieces


def three_phase(
    poles: np.ndarray, accelerate: ShapedSegment, decelerate: ShapedSegment, t_coast: float, v_c: float, p1: float
) -> PieceEvaluator:
    """The kernel nodes of ``accelerate`` on ``[0, t1]``, a coast at ``v_c`` (a straight line) from position ``p1``,
    ``decelerate`` on ``[t2, t3]``."""
    ca, ta, form_a = accelerate
    cd, td, form_d = decelerate
    t1, t2 = ta, ta + t_coast

    def evaluate_pieces(mid: np.ndarray, half: float, x: np.ndarray) -> ProfilePoint:
        if mid[-1] < t1:
            second, first, phi = form_at_nodes(form_a, poles, mid / ta, half / ta, x)
            return ProfilePoint(ca * ta**2 * second, ca * ta * first, ca * phi)
        if mid[0] > t2:
            tau_mid = (mid - t2) / td
            second, first, phi = form_at_nodes(form_d, poles, tau_mid, half / td, x)
            tau = tau_mid[None, :] + (half / td) * x[:, None]
            return ProfilePoint(p1 + v_c * t_coast + v_c * td * tau - cd * td**2 * second, v_c - cd * td * first, -cd * phi)
        t = mid[None, :] + half * x[:, None]
        return ProfilePoint(p1 + v_c * (t - t1), np.full_like(t, v_c), np.zeros_like(t))

    return evaluate_pieces


def single_segment_grid(poles: np.ndarray, seg: ShapedSegment, engine: str) -> GridEvaluator:
    """One shaped segment over ``[0, T]`` on the grid ``k / rate`` (the ramped sinusoid)."""
    c, t_f, form = seg

    def on_grid(rate: float, count: int) -> ProfilePoint:
        second, first, phi = form_on_grid(form, poles, 0.0, 1.0 / (rate * t_f), count)
        return ProfilePoint(c * t_f**2 * second, c * t_f * first, c * phi)

    if engine == "numpy":
        return on_grid
    from flexshape.shaping._grid_kernels import compiled_single_segment_on_grid  # numba: only compiled profiles need it

    return lambda rate, count: ProfilePoint(*compiled_single_segment_on_grid(poles, seg, rate, count))


def three_phase_grid(
    poles: np.ndarray, accelerate: ShapedSegment, decelerate: ShapedSegment, t_coast: float, v_c: float, p1: float, engine: str
) -> GridEvaluator:
    """:func:`three_phase`'s profile on the grid ``k / rate``; a sample at a join belongs where the exact evaluator puts it."""
    ca, ta, form_a = accelerate
    cd, td, form_d = decelerate
    t1, t2 = ta, ta + t_coast

    def on_grid(rate: float, count: int) -> ProfilePoint:
        t = np.arange(count) / rate
        n2 = int(np.searchsorted(t, t2, side="left"))  # t >= t2 decelerates (it wins at t1 = t2, as in the evaluator)
        n1 = min(int(np.searchsorted(t, t1, side="right")), n2)  # t <= t1 accelerates
        second, first, phi = form_on_grid(form_a, poles, 0.0, 1.0 / (rate * ta), n1)
        pos, vel, acc = np.empty(count), np.empty(count), np.empty(count)
        pos[:n1], vel[:n1], acc[:n1] = ca * ta**2 * second, ca * ta * first, ca * phi
        pos[n1:n2], vel[n1:n2], acc[n1:n2] = p1 + v_c * (t[n1:n2] - t1), v_c, 0.0
        if n2 < count:
            tau0 = (t[n2] - t2) / td
            second, first, phi = form_on_grid(form_d, poles, tau0, 1.0 / (rate * td), count - n2)
            tau = (t[n2:] - t2) / td
            pos[n2:] = p1 + v_c * t_coast + v_c * td * tau - cd * td**2 * second
            vel[n2:], acc[n2:] = v_c - cd * td * first, -cd * phi
        return ProfilePoint(pos, vel, acc)

    if engine == "numpy":
        return on_grid
    from flexshape.shaping._grid_kernels import compiled_three_phase_on_grid  # numba: only compiled profiles need it

    return lambda rate, count: ProfilePoint(*compiled_three_phase_on_grid(poles, accelerate, decelerate, t_coast, v_c, p1, rate, count))
