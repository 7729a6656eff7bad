"""The smoothed Coulomb friction law shared by the plant and the controller.

``d sign(w)`` (Eq. 3.12) is replaced by ``d tanh(w / w_s)`` with the velocity
scale ``w_s`` of :attr:`RobotParameters.friction_velocity_scale`.  A fixed-step
integrator with a discontinuous ``sign`` chatters around ``w = 0`` and shows
the chatter as residual acceleration; the smooth law does not.

:func:`smooth_sign` is the reference (libm ``exp``); :func:`smooth_sign_poly`
is the same formula with :func:`exp_poly`, an inlined polynomial ``exp``
without a call (equal to within ~4e-16 absolute), and
:func:`smooth_sign_branchless` the same values without a branch (for SIMD lanes).
"""

from __future__ import annotations

import numpy as np
from llvmlite import ir  # type: ignore[import-untyped]
from numba import types
from numba.extending import intrinsic

from flexshape._jit import njit

__all__ = ["exp_poly", "smooth_sign", "smooth_sign_branchless", "smooth_sign_poly"]

_LOG2E = 1.4426950408889634
_LN2_HI = 6.93147180369123816490e-01  # ln 2 split so that k * _LN2_HI is exact for |k| < 2^20
_LN2_LO = 1.90821492927058770002e-10


@njit(cache=True, inline="always")
def smooth_sign(y):
    """``tanh(y)`` through one ``exp`` (faster than libm ``tanh``; exact to ~1e-16 absolute)."""
    if y > 19.5:  # tanh(19.5) rounds to 1.0 in double precision
        return 1.0
    if y < -19.5:
        return -1.0
    return 1.0 - 2.0 / (np.exp(2.0 * y) + 1.0)


_EXP_BIAS = 4503599627371519.0  # 2^52 + 1023: adding it puts k + 1023 in the low mantissa bits of an integral k


@intrinsic
def _pow2(typingctx, k):
    """``2.0 ** k`` for an integral float ``k`` in [-1022, 1023], exact, from the IEEE bits of ``k + 2^52 + 1023``.

    A float add, a bit cast and a shift: no float-to-integer conversion, so
    a loop over lanes of it vectorises without AVX-512.
    """

    def codegen(context, builder, signature, args):
        biased = builder.fadd(args[0], ir.Constant(ir.DoubleType(), _EXP_BIAS))
        bits = builder.shl(builder.bitcast(biased, ir.IntType(64)), ir.Constant(ir.IntType(64), 52))
        return builder.bitcast(bits, ir.DoubleType())

    return types.float64(types.float64), codegen


@njit(cache=True, inline="always", fastmath={"contract", "nsz"})
def exp_poly(x):
    """``exp(x)`` for ``|x| <= 700`` without a call or branch (within 2 ulp of libm over ``|x| <= 40``).

    ``x = k ln 2 + r`` with ``|r| <= ln 2 / 2`` (Cody-Waite), ``e^r`` by its
    Taylor series to ``r^13`` in Estrin form, ``2^k`` from the exponent bits (:func:`_pow2`).
    ``exp_poly(0.0) == 1.0`` exactly.
    """
    kf = np.floor(x * _LOG2E + 0.5)
    r = (x - kf * _LN2_HI) - kf * _LN2_LO
    r2 = r * r
    r4 = r2 * r2
    q0 = (1.0 + r) + r2 * (0.5 + r * (1.0 / 6.0))
    q1 = (1.0 / 24.0 + r * (1.0 / 120.0)) + r2 * (1.0 / 720.0 + r * (1.0 / 5040.0))
    q2 = (1.0 / 40320.0 + r * (1.0 / 362880.0)) + r2 * (1.0 / 3628800.0 + r * (1.0 / 39916800.0))
    q3 = 1.0 / 479001600.0 + r * (1.0 / 6227020800.0)
    p = (q0 + r4 * q1) + (r4 * r4) * (q2 + r4 * q3)
    return p * _pow2(kf)


@njit(cache=True, inline="always")
def smooth_sign_poly(y):
    """:func:`smooth_sign` with :func:`exp_poly`: equal to it within ~4e-16 absolute, ``0.0`` exactly at 0.

    The ``exp`` is skipped where ``tanh`` saturates (the cheaper form for scalar code).

    >>> from flexshape.plants.arm.friction import smooth_sign
    >>> [smooth_sign_poly(y) for y in (0.0, 25.0, -25.0)], abs(smooth_sign_poly(0.3) - smooth_sign(0.3)) < 1e-15
    ([0.0, 1.0, -1.0], True)
    """
    if y > 19.5:
        return 1.0
    if y < -19.5:
        return -1.0
    return 1.0 - 2.0 / (exp_poly(2.0 * y) + 1.0)


@njit(cache=True, inline="always")
def smooth_sign_branchless(y):
    """:func:`smooth_sign_poly` without a branch, for loops over SIMD lanes: the same value for every ``y``.

    ``y`` is clamped to ``[-19.5, 19.5]``, where the formula already rounds
    to exactly ``-1.0`` and ``1.0``, so the result equals that of the branches.

    Examples
    --------
    >>> [smooth_sign_branchless(y) == smooth_sign_poly(y) for y in (0.0, 0.3, -7.0, 19.5, 25.0, -25.0)]
    [True, True, True, True, True, True]
    """
    y = min(max(y, -19.5), 19.5)
    return 1.0 - 2.0 / (exp_poly(2.0 * y) + 1.0)
