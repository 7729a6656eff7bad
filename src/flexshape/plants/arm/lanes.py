"""The arm's simulation kernels in lanes: several moves stepped in lockstep by one thread.

The physics is that of :mod:`flexshape.plants.arm.rk4` (the reference):
per controller period the computed-torque law (Eq. 3.29-3.31), clipping,
the full-model accelerations (Eq. 3.1), the endpoint metric (Eq. 4.11) and
RK4 steps with the torque held.  What differs is only how it is computed:

* the friction ``tanh`` uses :func:`~flexshape.plants.arm.friction.smooth_sign_poly`
  (an inlined polynomial ``exp`` instead of a libm call, skipped where
  ``tanh`` saturates) and is evaluated once per velocity and stage (the
  controller shares the plant's first-stage values);
* the Schur denominator of the mass-matrix solve is inverted once per stage,
  from ``cos q2`` alone, off the dependency chain;
* the angle rotation is always the series; a lane whose step rotates by more
  than 0.05 rad is recomputed with the reference kernel's exact rotation;
* the state lives in arrays ``(state, lane)``, the references in
  ``(step, channel, lane)`` and only while a move moves; the kernels take a
  step range and keep their state, so a long run can be cut into chunks
  with identical results.

LLVM (through numba 0.68) does not vectorise the lane loop: the period's
body is too large for its loop vectoriser, so the lanes buy instruction-level
parallelism and fewer kernel calls, not SIMD.

The trajectory equals the reference to rounding (``exp`` differs by 2 ulp at
most); ``tests/test_lanes.py`` checks it.
"""

from __future__ import annotations

import numpy as np

from flexshape._jit import njit, prange
from flexshape.plants.arm.friction import smooth_sign_poly
from flexshape.plants.arm.rk4 import FAST_FLAGS, _rk4, _rotate
from flexshape.plants.arm.rk4 import _accel as _accel_reference

__all__ = ["LANES", "STATE_ROWS", "ROTATION_BOUND"]

#: Moves stepped together by one thread.
LANES = 8
#: Rows of a lane state: q1..q4, w1..w4, cos q2, sin q2, the q2 those are of.
STATE_ROWS = 11
#: Largest rotation the series handles (as in the reference ``_rotate``), rad.
ROTATION_BOUND = 0.05
_FAST = FAST_FLAGS


@njit(cache=True, inline="always", fastmath=_FAST)
def _series(cs, sn, d):
    """cos and sin of ``q2 + d`` from those of ``q2`` by the reference's series (valid for ``|d| <= 0.05``)."""
    d2 = d * d
    cd = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0 - d2 / 40320.0)))
    sd = d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0 - d2 * (1.0 / 5040.0 - d2 / 362880.0))))
    return cs * cd - sn * sd, sn * cd + cs * sd


@njit(cache=True, inline="always", fastmath=_FAST)
def _accel(P, cs, sn, q1, q2, q3, q4, w1, w2, w3, w4, u1, u2, s1, s2, s3, s4):
    """The reference ``_accel`` with the friction signs ``s`` given and the Schur denominator inverted."""
    c15, c26, c5r, c6r, c35, c46, d1, d2, d3, d4, k5, k6, k5r, k6r, _iws, ir, schur, p2, p3, ip2, m14, im33, im44 = P
    inv = 1.0 / (schur - p3 * p3 * ip2 * cs * cs)
    e1 = q1 - q3 * ir
    e2 = q2 - q4 * ir
    f1 = p3 * (2.0 * w1 * w2 + w2 * w2) * sn - c15 * w1 + c5r * w3 - k5 * e1 - d1 * s1
    f2 = -p3 * w1 * w1 * sn - c26 * w2 + c6r * w4 - k6 * e2 - d2 * s2
    f3 = u1 + c5r * w1 - c35 * w3 + k5r * e1 - d3 * s3
    f4 = u2 + c6r * w2 - c46 * w4 + k6r * e2 - d4 * s4
    m12 = p2 + p3 * cs
    a1 = (f1 - m12 * f2 * ip2 - m14 * f4 * im44) * inv
    return a1, (f2 - m12 * a1) * ip2, f3 * im33, (f4 - m14 * a1) * im44


@njit(cache=True, inline="always", fastmath=_FAST)
def _accel_at(P, cs, sn, q1, q2, q3, q4, w1, w2, w3, w4, u1, u2):
    iws = P[14]
    s1, s2 = smooth_sign_poly(w1 * iws), smooth_sign_poly(w2 * iws)
    s3, s4 = smooth_sign_poly(w3 * iws), smooth_sign_poly(w4 * iws)
    return _accel(P, cs, sn, q1, q2, q3, q4, w1, w2, w3, w4, u1, u2, s1, s2, s3, s4)


@njit(cache=True, inline="always", fastmath=_FAST)
def _rk4_series(P, h, q1, q2, q3, q4, w1, w2, w3, w4, u1, u2, a11, a12, a13, a14, cs, sn):
    """The reference ``_rk4`` with series rotations; also returns the largest rotation's size."""
    hh = 0.5 * h
    v21, v22, v23, v24 = w1 + hh * a11, w2 + hh * a12, w3 + hh * a13, w4 + hh * a14
    c2, s2 = _series(cs, sn, hh * w2)
    a21, a22, a23, a24 = _accel_at(P, c2, s2, q1 + hh * w1, q2 + hh * w2, q3 + hh * w3, q4 + hh * w4, v21, v22, v23, v24, u1, u2)
    v31, v32, v33, v34 = w1 + hh * a21, w2 + hh * a22, w3 + hh * a23, w4 + hh * a24
    c3, s3 = _series(cs, sn, hh * v22)
    a31, a32, a33, a34 = _accel_at(P, c3, s3, q1 + hh * v21, q2 + hh * v22, q3 + hh * v23, q4 + hh * v24, v31, v32, v33, v34, u1, u2)
    v41, v42, v43, v44 = w1 + h * a31, w2 + h * a32, w3 + h * a33, w4 + h * a34
    c4, s4 = _series(cs, sn, h * v32)
    a41, a42, a43, a44 = _accel_at(P, c4, s4, q1 + h * v31, q2 + h * v32, q3 + h * v33, q4 + h * v34, v41, v42, v43, v44, u1, u2)
    s = h / 6.0
    big = max(abs(hh * w2), abs(hh * v22), abs(h * v32))
    return (
        q1 + s * (w1 + 2.0 * (v21 + v31) + v41),
        q2 + s * (w2 + 2.0 * (v22 + v32) + v42),
        q3 + s * (w3 + 2.0 * (v23 + v33) + v43),
        q4 + s * (w4 + 2.0 * (v24 + v34) + v44),
        w1 + s * (a11 + 2.0 * (a21 + a31) + a41),
        w2 + s * (a12 + 2.0 * (a22 + a32) + a42),
        w3 + s * (a13 + 2.0 * (a23 + a33) + a43),
        w4 + s * (a14 + 2.0 * (a24 + a34) + a44),
        big,
    )


@njit(cache=True, inline="always", fastmath=_FAST)
def _torque(C, q1, q2, q3, q4, w1, w2, w3, w4, pd1, pd2, vd1, vd2, ad1, ad2, s3, s4):
    """``computed_torque_kernel`` (Eq. 3.29-3.31) with the motor friction signs given."""
    c5r, c6r, c35, c46, d3, d4, k5r, k6r, ir, _iws, m33, m44, kp1, kp2, kv1, kv2 = C
    mb1 = -c5r * w1 + c35 * w3 + d3 * s3 + k5r * (q3 * ir - q1)
    mb2 = -c6r * w2 + c46 * w4 + d4 * s4 + k6r * (q4 * ir - q2)
    sb1 = m33 * (ad1 + kv1 * (vd1 - w3) + kp1 * (pd1 - q3))
    sb2 = m44 * (ad2 + kv2 * (vd2 - w4) + kp2 * (pd2 - q4))
    return mb1 + sb1, mb2 + sb2


@njit(cache=True, inline="always", fastmath=_FAST)
def _sample(P, C, S, l, pd1, pd2, vd1, vd2, ad1, ad2, tl1, tl2):
    """Lane ``l`` at a controller instant: rotate cos/sin to ``q2``, the clipped torques and the accelerations."""
    q1, q2, q3, q4, w1, w2, w3, w4 = S[0, l], S[1, l], S[2, l], S[3, l], S[4, l], S[5, l], S[6, l], S[7, l]
    d = q2 - S[10, l]
    cs, sn = _series(S[8, l], S[9, l], d)
    iws = P[14]
    s1, s2 = smooth_sign_poly(w1 * iws), smooth_sign_poly(w2 * iws)
    s3, s4 = smooth_sign_poly(w3 * iws), smooth_sign_poly(w4 * iws)
    u1, u2 = _torque(C, q1, q2, q3, q4, w1, w2, w3, w4, pd1, pd2, vd1, vd2, ad1, ad2, s3, s4)
    sat = abs(u1) > tl1 or abs(u2) > tl2
    u1 = (tl1 if u1 > 0.0 else -tl1) if abs(u1) > tl1 else u1
    u2 = (tl2 if u2 > 0.0 else -tl2) if abs(u2) > tl2 else u2
    a1, a2, a3, a4 = _accel(P, cs, sn, q1, q2, q3, q4, w1, w2, w3, w4, u1, u2, s1, s2, s3, s4)
    return cs, sn, u1, u2, sat, a1, a2, a3, a4, abs(d)


@njit(cache=True, inline="always", fastmath=_FAST)
def _endpoint(R1, R2, cs, sn, w1, w2, a1, a2):
    """|d^2 OB/dt^2| (Eq. 4.11), as the reference."""
    w12, a12 = w1 + w2, a1 + a2
    ai = -R1 * w1 * w1 * cs + R1 * a1 * sn - R2 * w12 * w12
    aj = R1 * w1 * w1 * sn + R1 * a1 * cs + R2 * a12
    return np.sqrt(ai * ai + aj * aj)


@njit(cache=True, fastmath=_FAST)
def _exact_period(P, h, S, T, l, u1, u2, a1, a2, a3, a4, cs, sn):
    """Recompute lane ``l``'s RK4 step with the reference kernel (exact rotation beyond the series' range)."""
    out = _rk4(P, h, S[0, l], S[1, l], S[2, l], S[3, l], S[4, l], S[5, l], S[6, l], S[7, l], u1, u2, a1, a2, a3, a4, cs, sn)
    for i in range(8):
        T[i, l] = out[i]


@njit(cache=True, fastmath=_FAST)
def _group(P, C, RF, REST, tl1, tl2, h, substeps, R1, R2, S, SAT, E, X, A, U, k0, k1, n, full):
    """Step the lanes of one group from controller instant ``k0`` to ``k1`` (``k1 <= n``).

    ``S (STATE_ROWS, lanes)`` holds the state at ``k0`` and receives the state
    at ``k1`` (at the last instant ``n - 1`` no step follows); ``SAT`` is or-ed
    with the clipping flags.  ``RF (m, 6, lanes)``: references (positions,
    rates, accelerations of motor 1 and 2) while any lane moves; from ``m`` on
    every lane rests at ``REST (2, lanes)``.  ``E (n, lanes)`` receives
    ``|OB''|``; with ``full`` also ``X (n, 8, lanes)``, ``A (n, 4, lanes)``,
    ``U (n, 2, lanes)``.
    """
    lanes = S.shape[1]
    m = RF.shape[0]
    T = np.empty((STATE_ROWS, lanes))
    B = np.empty((STATE_ROWS, lanes))
    Q = np.empty((10, lanes))  # u1, u2, a1..a4, cs, sn per lane: for the exact recomputation
    big = np.empty(lanes)
    for k in range(k0, k1):
        if k % 1024 == 0:  # exact now and then; rotated forward in between (as the reference)
            for l in range(lanes):
                S[8, l], S[9, l], S[10, l] = np.cos(S[1, l]), np.sin(S[1, l]), S[1, l]
        step = k + 1 < n
        moving = k < m
        for l in range(lanes):
            if moving:
                pd1, pd2, vd1, vd2, ad1, ad2 = RF[k, 0, l], RF[k, 1, l], RF[k, 2, l], RF[k, 3, l], RF[k, 4, l], RF[k, 5, l]
            else:
                pd1, pd2, vd1, vd2, ad1, ad2 = REST[0, l], REST[1, l], 0.0, 0.0, 0.0, 0.0
            cs, sn, u1, u2, sat, a1, a2, a3, a4, d0 = _sample(P, C, S, l, pd1, pd2, vd1, vd2, ad1, ad2, tl1, tl2)
            SAT[l] |= sat
            E[k, l] = _endpoint(R1, R2, cs, sn, S[4, l], S[5, l], a1, a2)
            if full:
                for i in range(8):
                    X[k, i, l] = S[i, l]
                A[k, 0, l], A[k, 1, l], A[k, 2, l], A[k, 3, l] = a1, a2, a3, a4
                U[k, 0, l], U[k, 1, l] = u1, u2
            Q[0, l], Q[1, l], Q[2, l], Q[3, l], Q[4, l], Q[5, l], Q[6, l], Q[7, l] = u1, u2, a1, a2, a3, a4, cs, sn
            T[8, l], T[9, l], T[10, l] = cs, sn, S[1, l]
            big[l] = d0
        if not step:
            for l in range(lanes):
                S[8, l], S[9, l], S[10, l] = T[8, l], T[9, l], T[10, l]
            break
        for j in range(substeps):
            if j > 0:
                for i in range(STATE_ROWS):
                    for l in range(lanes):
                        S[i, l] = T[i, l]
                for l in range(lanes):
                    d0 = S[1, l] - S[10, l]
                    cs, sn = _series(S[8, l], S[9, l], d0)
                    a1, a2, a3, a4 = _accel_at(
                        P, cs, sn, S[0, l], S[1, l], S[2, l], S[3, l], S[4, l], S[5, l], S[6, l], S[7, l], Q[0, l], Q[1, l]
                    )
                    Q[2, l], Q[3, l], Q[4, l], Q[5, l], Q[6, l], Q[7, l] = a1, a2, a3, a4, cs, sn
                    T[8, l], T[9, l], T[10, l] = cs, sn, S[1, l]
                    big[l] = abs(d0)
            nbad = 0
            for l in range(lanes):
                out = _rk4_series(P, h, S[0, l], S[1, l], S[2, l], S[3, l], S[4, l], S[5, l], S[6, l], S[7, l],
                                  Q[0, l], Q[1, l], Q[2, l], Q[3, l], Q[4, l], Q[5, l], Q[6, l], Q[7, l])  # fmt: skip
                for i in range(8):
                    T[i, l] = out[i]
                b = max(big[l], out[8]) > ROTATION_BOUND
                B[0, l] = 1.0 if b else 0.0
                nbad += 1 if b else 0
            if nbad:
                _fix_lanes(P, C, RF, REST, tl1, tl2, h, R1, R2, S, SAT, E, X, A, U, T, B, Q, k, j, full)
        for i in range(STATE_ROWS):
            for l in range(lanes):
                S[i, l] = T[i, l]


@njit(cache=True, fastmath=_FAST)
def _fix_lanes(P, C, RF, REST, tl1, tl2, h, R1, R2, S, SAT, E, X, A, U, T, B, Q, k, j, full):
    """Redo the marked lanes of one (sub)step with the reference's exact rotation."""
    for l in range(S.shape[1]):
        if B[0, l] == 0.0:
            continue
        q2 = S[1, l]
        cs, sn = _rotate(S[8, l], S[9, l], q2 - S[10, l])
        u1, u2 = Q[0, l], Q[1, l]
        a1, a2, a3, a4 = _accel_reference(P, cs, sn, S[0, l], q2, S[2, l], S[3, l], S[4, l], S[5, l], S[6, l], S[7, l], u1, u2)
        if j == 0:
            E[k, l] = _endpoint(R1, R2, cs, sn, S[4, l], S[5, l], a1, a2)
            if full:
                A[k, 0, l], A[k, 1, l], A[k, 2, l], A[k, 3, l] = a1, a2, a3, a4
        T[8, l], T[9, l], T[10, l] = cs, sn, q2
        _exact_period(P, h, S, T, l, u1, u2, a1, a2, a3, a4, cs, sn)


@njit(cache=True, parallel=True, fastmath=_FAST)
def _run_groups(P, C, RF, REST, tl1, tl2, h, substeps, R1, R2, S, SAT, E, X, A, U, k0, k1, n, full):
    """:func:`_group` over the first axis of every array, in parallel."""
    for g in prange(S.shape[0]):
        _group(P, C, RF[g], REST[g], tl1, tl2, h, substeps, R1, R2, S[g], SAT[g], E[g], X[g], A[g], U[g], k0, k1, n, full)
