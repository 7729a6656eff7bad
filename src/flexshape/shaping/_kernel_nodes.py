"""Shaped profiles at the Chebyshev nodes of their kernel's pieces: a polynomial and two small matrix products.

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
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from flexshape.profile import PieceEvaluator, ProfilePoint
from flexshape.shaping.basis import Basis, KernelKind

__all__ = ["TrigForm", "trig_form", "form_at_nodes", "single_segment", "three_phase"]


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
    k1, k3 = float(np.sum(b / (2 * a))), float(np.sum(b / a**3))
    poly = np.array([[-k1 / 3, k1 / 2, k3, -k3 / 2], [0.0, -k1, k1, k3], [0.0, 0.0, -2 * k1, k1]])
    sin = np.stack([-b / a**4, -b / (2 * a**2), b / a**2])
    cos = np.stack([b / (2 * a**3), -b / a**3, -b / (2 * a)])
    return TrigForm(poly, sin, cos)


def _versine(w: np.ndarray, b: np.ndarray) -> TrigForm:
    # phi = 1 - c; first = t - s/w; second = t^2/2 - (1 - c)/w^2   (VersineBasis.shapes)
    kb, k2 = float(np.sum(b)), float(np.sum(b / w**2))
    poly = np.array([[0.0, kb / 2, 0.0, -k2], [0.0, 0.0, kb, 0.0], [0.0, 0.0, 0.0, kb]])
    zero = np.zeros_like(b)
    return TrigForm(poly, np.stack([zero, -b / w, zero]), np.stack([b / w**2, zero, -b]))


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


def single_segment(basis: Basis, coefficients: np.ndarray, c: float, t_f: float) -> PieceEvaluator:
    """The kernel nodes of one shaped segment over ``[0, t_f]`` at acceleration scale ``c`` (the ramped sinusoid)."""
    form, poles = trig_form(basis, coefficients), np.asarray(basis.poles, dtype=float)

    def evaluate_pieces(mid: np.ndarray, half: float, x: np.ndarray) -> ProfilePoint:
        second, first, phi = form_at_nodes(form, poles, mid / t_f, half / t_f, x)
        return ProfilePoint(c * t_f**2 * second, c * t_f * first, c * phi)

    return evaluate_pieces


def three_phase(
    basis: Basis,
    accelerate: tuple[float, float, np.ndarray],
    decelerate: tuple[float, float, np.ndarray],
    t_coast: float,
    v_c: float,
    p1: float,
) -> PieceEvaluator:
    """The kernel nodes of accelerate ``(c, T, B)`` on ``[0, t1]``, a coast at ``v_c`` (a straight line) from position
    ``p1``, decelerate on ``[t2, t3]``."""
    ca, ta, ka = accelerate
    cd, td, kd = decelerate
    t1, t2 = ta, ta + t_coast
    poles, form_a, form_d = np.asarray(basis.poles, dtype=float), trig_form(basis, ka), trig_form(basis, kd)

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
