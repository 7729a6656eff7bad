"""The smoothed Coulomb friction law shared by the plant and the controller.

``d sign(w)`` (Eq. 3.12) is replaced by ``d tanh(w / w_s)`` with the velocity
scale ``w_s`` of :attr:`RobotParameters.friction_velocity_scale`.  A fixed-step
integrator with a discontinuous ``sign`` chatters around ``w = 0`` and shows
the chatter as residual acceleration; the smooth law does not.
"""

from __future__ import annotations

import numpy as np

from flexshape._jit import njit

__all__ = ["smooth_sign"]


@njit(cache=True, inline="always")
def smooth_sign(y):
    """``tanh(y)`` through one ``exp`` (faster than libm ``tanh``; exact to ~1e-16 absolute)."""
    if y > 19.5:  # tanh(19.5) rounds to 1.0 in double precision
        return 1.0
    if y < -19.5:
        return -1.0
    return 1.0 - 2.0 / (np.exp(2.0 * y) + 1.0)
