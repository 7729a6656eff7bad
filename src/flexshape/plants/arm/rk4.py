"""The reference kernels of the arm's simulation: the full model (Eq. 3.1) and one RK4 period at a time, scalar.

These are the kernels the simulator was first written with, kept as the
reference: :mod:`flexshape.plants.arm.lanes` runs the same physics faster
(a cheaper ``exp``, moves in SIMD lanes, interruptible chunks) and its tests
check it against :func:`_run_reference` and :func:`_run_many_reference`.
"""

from __future__ import annotations

import numpy as np

from flexshape._jit import njit, prange
from flexshape.plants.arm.control import computed_torque_kernel
from flexshape.plants.arm.friction import smooth_sign
from flexshape.plants.arm.model import RobotParameters

__all__ = ["FAST_FLAGS", "plant_constants"]

FAST_FLAGS = {"contract", "arcp", "nsz", "reassoc"}  # no nnan/ninf: limits may be inf
_FAST = FAST_FLAGS


def plant_constants(robot: RobotParameters) -> tuple:
    """Constants of the full model, packed for :func:`_accel`."""
    r = robot.r
    ir = 1.0 / r
    m44 = robot.J4 + robot.J5 * ir * ir
    return (
        robot.c1 + robot.c5,
        robot.c2 + robot.c6,
        robot.c5 * ir,
        robot.c6 * ir,
        robot.c3 + robot.c5 * ir * ir,
        robot.c4 + robot.c6 * ir * ir,
        robot.d1,
        robot.d2,
        robot.d3,
        robot.d4,
        robot.k5,
        robot.k6,
        robot.k5 * ir,
        robot.k6 * ir,
        1.0 / robot.friction_velocity_scale,
        ir,
        robot.p1 - (robot.J4 + robot.J6 * ir) ** 2 / m44,
        robot.p2,
        robot.p3,
        1.0 / robot.p2,
        robot.J4 + robot.J6 * ir,
        1.0 / (robot.J3 + robot.J5 * ir * ir),
        1.0 / m44,
    )


@njit(cache=True, inline="always", fastmath=_FAST)
def _accel(P, cs, sn, q1, q2, q3, q4, w1, w2, w3, w4, u1, u2):
    """Accelerations of Eq. 3.1, ``M^{-1} (T - V - C w - K q - D)``; ``cs, sn`` = cos, sin(q2).

    M (Eq. 3.2) couples rows 2 and 4 only to row 1, so the solve is explicit.
    """
    c15, c26, c5r, c6r, c35, c46, d1, d2, d3, d4, k5, k6, k5r, k6r, iws, ir, schur, p2, p3, ip2, m14, im33, im44 = P
    e1 = q1 - q3 * ir  # spring 1 stretch (link side)
    e2 = q2 - q4 * ir
    f1 = p3 * (2.0 * w1 * w2 + w2 * w2) * sn - c15 * w1 + c5r * w3 - k5 * e1 - d1 * smooth_sign(w1 * iws)
    f2 = -p3 * w1 * w1 * sn - c26 * w2 + c6r * w4 - k6 * e2 - d2 * smooth_sign(w2 * iws)
    f3 = u1 + c5r * w1 - c35 * w3 + k5r * e1 - d3 * smooth_sign(w3 * iws)
    f4 = u2 + c6r * w2 - c46 * w4 + k6r * e2 - d4 * smooth_sign(w4 * iws)
    m12 = p2 + p3 * cs
    # Schur complement m11 - m12^2/m22 - m14^2/m44 = p1 - m14^2/m44 - p3^2 cos^2/p2
    a1 = (f1 - m12 * f2 * ip2 - m14 * f4 * im44) / (schur - p3 * p3 * ip2 * cs * cs)
    return a1, (f2 - m12 * a1) * ip2, f3 * im33, (f4 - m14 * a1) * im44


@njit(cache=True, inline="always", fastmath=_FAST)
def _endpoint(R1, R2, cs, sn, w1, w2, a1, a2):
    """|d^2 OB/dt^2| (Eq. 4.11); same formula as :func:`flexshape.kinematics.endpoint_acceleration_vector`."""
    w12, a12 = w1 + w2, a1 + a2
    ai = -R1 * w1 * w1 * cs + R1 * a1 * sn - R2 * w12 * w12
    aj = R1 * w1 * w1 * sn + R1 * a1 * cs + R2 * a12
    return np.sqrt(ai * ai + aj * aj)


@njit(cache=True, inline="always", fastmath=_FAST)
def _rotate(cs, sn, d):
    """cos and sin of ``q2 + d`` from those of ``q2`` (series in ``d`` when it is small)."""
    if abs(d) > 0.05:
        return np.cos(np.arctan2(sn, cs) + d), np.sin(np.arctan2(sn, cs) + d)
    d2 = d * d
    cd = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0 - d2 / 40320.0)))
    sd = d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0 - d2 * (1.0 / 5040.0 - d2 / 362880.0))))
    return cs * cd - sn * sd, sn * cd + cs * sd


@njit(cache=True, inline="always", fastmath=_FAST)
def _rk4(P, h, q1, q2, q3, q4, w1, w2, w3, w4, u1, u2, a11, a12, a13, a14, cs, sn):
    """One classical RK4 step with the torque held; ``a1*`` = f at the start."""
    hh = 0.5 * h
    v21, v22, v23, v24 = w1 + hh * a11, w2 + hh * a12, w3 + hh * a13, w4 + hh * a14
    c2, s2 = _rotate(cs, sn, hh * w2)
    a21, a22, a23, a24 = _accel(P, c2, s2, q1 + hh * w1, q2 + hh * w2, q3 + hh * w3, q4 + hh * w4, v21, v22, v23, v24, u1, u2)
    v31, v32, v33, v34 = w1 + hh * a21, w2 + hh * a22, w3 + hh * a23, w4 + hh * a24
    c3, s3 = _rotate(cs, sn, hh * v22)
    a31, a32, a33, a34 = _accel(P, c3, s3, q1 + hh * v21, q2 + hh * v22, q3 + hh * v23, q4 + hh * v24, v31, v32, v33, v34, u1, u2)
    v41, v42, v43, v44 = w1 + h * a31, w2 + h * a32, w3 + h * a33, w4 + h * a34
    c4, s4 = _rotate(cs, sn, h * v32)
    a41, a42, a43, a44 = _accel(P, c4, s4, q1 + h * v31, q2 + h * v32, q3 + h * v33, q4 + h * v34, v41, v42, v43, v44, u1, u2)
    s = h / 6.0
    return (
        q1 + s * (w1 + 2.0 * (v21 + v31) + v41),
        q2 + s * (w2 + 2.0 * (v22 + v32) + v42),
        q3 + s * (w3 + 2.0 * (v23 + v33) + v43),
        q4 + s * (w4 + 2.0 * (v24 + v34) + v44),
        w1 + s * (a11 + 2.0 * (a21 + a31) + a41),
        w2 + s * (a12 + 2.0 * (a22 + a32) + a42),
        w3 + s * (a13 + 2.0 * (a23 + a33) + a43),
        w4 + s * (a14 + 2.0 * (a24 + a34) + a44),
    )


@njit(cache=True, fastmath=_FAST)
def _run_reference(P, C, x0, refp, refv, refa, tl1, tl2, period, substeps, R1, R2, X, A, U, E):
    """Simulate one move; fill E (n,) and X (n,8), A (n,4), U (n,2); return the saturation flag.

    If X, A, U have a single row they receive only the latest sample (the final state at the end).
    """
    q1, q2, q3, q4, w1, w2, w3, w4 = x0[0], x0[1], x0[2], x0[3], x0[4], x0[5], x0[6], x0[7]
    n = refp.shape[0]
    full = X.shape[0] == n
    h = period / substeps
    saturated = False
    cs, sn, q2_cs = np.cos(q2), np.sin(q2), q2
    for k in range(n):
        if k % 1024 == 0:  # exact now and then; rotated forward in between
            cs, sn = np.cos(q2), np.sin(q2)
        else:
            cs, sn = _rotate(cs, sn, q2 - q2_cs)
        q2_cs = q2
        u1, u2 = computed_torque_kernel(
            C, q1, q2, q3, q4, w1, w2, w3, w4, refp[k, 0], refp[k, 1], refv[k, 0], refv[k, 1], refa[k, 0], refa[k, 1]
        )
        if abs(u1) > tl1:
            u1 = tl1 if u1 > 0.0 else -tl1
            saturated = True
        if abs(u2) > tl2:
            u2 = tl2 if u2 > 0.0 else -tl2
            saturated = True
        a1, a2, a3, a4 = _accel(P, cs, sn, q1, q2, q3, q4, w1, w2, w3, w4, u1, u2)
        j = k if full else 0
        X[j, 0], X[j, 1], X[j, 2], X[j, 3] = q1, q2, q3, q4
        X[j, 4], X[j, 5], X[j, 6], X[j, 7] = w1, w2, w3, w4
        A[j, 0], A[j, 1], A[j, 2], A[j, 3] = a1, a2, a3, a4
        U[j, 0], U[j, 1] = u1, u2
        E[k] = _endpoint(R1, R2, cs, sn, w1, w2, a1, a2)
        if k + 1 == n:
            break
        for j in range(substeps):
            if j > 0:
                cs, sn = _rotate(cs, sn, q2 - q2_cs)
                q2_cs = q2
                a1, a2, a3, a4 = _accel(P, cs, sn, q1, q2, q3, q4, w1, w2, w3, w4, u1, u2)
            q1, q2, q3, q4, w1, w2, w3, w4 = _rk4(P, h, q1, q2, q3, q4, w1, w2, w3, w4, u1, u2, a1, a2, a3, a4, cs, sn)
    return saturated


@njit(cache=True, parallel=True)
def _run_many_reference(P, C, x0, refp, refv, refa, tl1, tl2, period, substeps, R1, R2, X, A, U, E, sat):
    for b in prange(refp.shape[0]):
        sat[b] = _run_reference(P, C, x0, refp[b], refv[b], refa[b], tl1, tl2, period, substeps, R1, R2, X[b], A[b], U[b], E[b])


@njit(cache=True)
def _accel_py(P, x, u1, u2):
    return _accel(P, np.cos(x[1]), np.sin(x[1]), x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], u1, u2)
