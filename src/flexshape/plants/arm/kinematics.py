"""Endpoint kinematics of the two-link arm (thesis Sec. 4.1, Fig. 4.1).

``OB = R1 i1 + R2 i2`` with ``i1`` at angle ``theta1`` and ``i2`` at
``theta1 + theta2`` (``theta2`` is relative to link 1).  The position of B and
its inverse (the link angles that put B at a point of the plane) are here
too, for paths planned in the plane.
"""

from __future__ import annotations

import numpy as np

from flexshape.validate import InputError

__all__ = [
    "forward_kinematics",
    "inverse_kinematics",
    "jacobian",
    "endpoint_acceleration_vector",
    "endpoint_acceleration",
    "accelerometer_signals",
    "endpoint_acceleration_from_sensors",
    "endpoint_acceleration_eq410",
]


def endpoint_acceleration_vector(theta2, dtheta1, dtheta2, ddtheta1, ddtheta2, R1: float, R2: float) -> tuple[np.ndarray, np.ndarray]:
    """Components of ``d^2 OB / dt^2`` along ``i2`` and ``j2`` (m/s^2), exact.

    Notes
    -----
    Eq. 4.7 with ``w1 = dtheta1`` and the absolute rate of link 2
    ``w2 = dtheta1 + dtheta2``, projected on the link-2 frame with Eq. 4.8:
    ``i2: -R1 w1^2 cos(theta2) + R1 dw1 sin(theta2) - R2 w2^2``,
    ``j2:  R1 w1^2 sin(theta2) + R1 dw1 cos(theta2) + R2 dw2``.
    """
    th2 = np.asarray(theta2, dtype=float)
    w1, dw1 = np.asarray(dtheta1, dtype=float), np.asarray(ddtheta1, dtype=float)
    w2 = w1 + np.asarray(dtheta2, dtype=float)
    dw2 = dw1 + np.asarray(ddtheta2, dtype=float)
    c, s = np.cos(th2), np.sin(th2)
    ai = -R1 * w1**2 * c + R1 * dw1 * s - R2 * w2**2
    aj = R1 * w1**2 * s + R1 * dw1 * c + R2 * dw2
    return ai, aj


def endpoint_acceleration(theta2, dtheta1, dtheta2, ddtheta1, ddtheta2, R1: float, R2: float) -> np.ndarray:
    """``|d^2 OB / dt^2|`` in m/s^2 from the link states (Eq. 4.11), exact."""
    ai, aj = endpoint_acceleration_vector(theta2, dtheta1, dtheta2, ddtheta1, ddtheta2, R1, R2)
    return np.hypot(ai, aj)


def accelerometer_signals(theta2, dtheta1, dtheta2, ddtheta1, ddtheta2, R1: float, R2: float) -> tuple[np.ndarray, np.ndarray]:
    """What single-axis accelerometers at A (along ``j1``) and B (along ``j2``) read, m/s^2.

    ``a1 = R1 ddtheta1`` (A moves on a circle about the fixed joint O);
    ``a2`` is the full ``j2`` component of B's inertial acceleration, which
    includes the acceleration of A, not only ``R2 (ddtheta1 + ddtheta2)``.
    """
    _, aj = endpoint_acceleration_vector(theta2, dtheta1, dtheta2, ddtheta1, ddtheta2, R1, R2)
    return R1 * np.asarray(ddtheta1, dtype=float), aj


def endpoint_acceleration_from_sensors(a1, a2, theta2, omega1, omega2, R1: float, R2: float) -> np.ndarray:
    """``|d^2 OB / dt^2|`` (m/s^2) from measured signals, corrected Eq. 4.10.

    Parameters
    ----------
    a1, a2 : array_like
        Accelerometer readings at A (normal to link 1) and B (normal to link 2), m/s^2.
    theta2 : array_like
        Link 2 encoder angle, relative to link 1 (rad).
    omega1, omega2 : array_like
        Encoder rates: link 1 (inertial) and link 2 (relative to link 1), rad/s.
    R1, R2 : float
        Link lengths (m).

    Notes
    -----
    Eq. 4.7 substitutes ``a2`` for ``R2 dw2``, but a real accelerometer at B
    reads the whole ``j2`` component, ``R1 w1^2 sin(theta2) + a1 cos(theta2) +
    R2 dw2``.  With the sensor reading the ``j2`` component of Eq. 4.10 is just
    ``a2``; the ``i2`` component is unchanged, with the absolute rate
    ``omega1 + omega2`` of link 2.  See docs/robot.md.
    """
    th2 = np.asarray(theta2, dtype=float)
    w1 = np.asarray(omega1, dtype=float)
    w2 = w1 + np.asarray(omega2, dtype=float)
    ai = -R1 * w1**2 * np.cos(th2) - R2 * w2**2 + np.asarray(a1, dtype=float) * np.sin(th2)
    return np.hypot(ai, np.asarray(a2, dtype=float))


def endpoint_acceleration_eq410(a1, a2, theta2, omega1, omega2, R1: float, R2: float) -> np.ndarray:
    """Eq. 4.10-4.11 exactly as printed, in m/s^2.

    Here, as in the derivation (Eq. 4.6-4.7), ``omega2`` is the absolute
    angular velocity of link 2 and ``a2 = R2 domega2/dt`` is the tangential
    acceleration of B relative to A; with those inputs it equals the exact
    kinematics.
    """
    th2 = np.asarray(theta2, dtype=float)
    w1, w2 = np.asarray(omega1, dtype=float), np.asarray(omega2, dtype=float)
    a1, a2 = np.asarray(a1, dtype=float), np.asarray(a2, dtype=float)
    ai = -R1 * w1**2 * np.cos(th2) - R2 * w2**2 + a1 * np.sin(th2)
    aj = R1 * w1**2 * np.sin(th2) + a2 + a1 * np.cos(th2)
    return np.hypot(ai, aj)


def forward_kinematics(theta1, theta2, R1: float, R2: float) -> tuple[np.ndarray, np.ndarray]:
    """The endpoint ``B = (x, y)`` in m from the link angles (``theta2`` relative to link 1).

    Examples
    --------
    >>> [round(float(c), 4) for c in forward_kinematics(0.0, np.pi / 2, 0.273, 0.343)]
    [0.273, 0.343]
    """
    t1 = np.asarray(theta1, dtype=float)
    t12 = t1 + np.asarray(theta2, dtype=float)
    return R1 * np.cos(t1) + R2 * np.cos(t12), R1 * np.sin(t1) + R2 * np.sin(t12)


def inverse_kinematics(x, y, R1: float, R2: float, elbow: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """The link angles ``(theta1, theta2)`` in rad that put the endpoint at ``(x, y)`` m.

    Parameters
    ----------
    x, y : float or array_like
        Endpoint positions in m.
    R1, R2 : float
        Link lengths in m.
    elbow : {1, -1}
        The branch: ``theta2 >= 0`` (1) or ``theta2 <= 0`` (-1).

    Raises
    ------
    InputError
        For a point outside the annulus ``|R1 - R2| <= |OB| <= R1 + R2`` the
        arm can reach (within 1e-12 of its radii, where the arm is straight or folded).

    Notes
    -----
    ``cos theta2 = (|OB|^2 - R1^2 - R2^2) / (2 R1 R2)``; ``sin theta2`` is
    taken from ``(1 - cos)(1 + cos)``, each factor formed from the radii
    directly, so it keeps its precision near the straight and folded arm;
    ``theta1 = atan2(y, x) - atan2(R2 sin theta2, R1 + R2 cos theta2)``.

    Examples
    --------
    >>> t1, t2 = inverse_kinematics(0.273, 0.343, 0.273, 0.343)
    >>> round(float(t1), 6), round(float(t2), 6)
    (0.0, 1.570796)
    """
    if elbow not in (1, -1):
        raise InputError(f"elbow must be 1 or -1, got {elbow!r}")
    xx, yy = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    r2 = xx * xx + yy * yy
    outer, inner = (R1 + R2) ** 2, (R1 - R2) ** 2
    tol = 1e-12 * outer
    bad = ~np.isfinite(r2) | (r2 > outer + tol) | (r2 < inner - tol)
    if np.any(bad):
        i = int(np.argmax(np.ravel(bad)))
        px, py = float(np.ravel(xx * np.ones_like(r2))[i]), float(np.ravel(yy * np.ones_like(r2))[i])
        raise InputError(
            f"point ({px:g}, {py:g}) m is unreachable: |OB| = {np.hypot(px, py):.6g} m lies outside [{abs(R1 - R2):g}, {R1 + R2:g}] m"
        )
    two = 2.0 * R1 * R2
    one_minus = np.clip((outer - r2) / two, 0.0, 2.0)  # 1 - cos(theta2)
    one_plus = np.clip((r2 - inner) / two, 0.0, 2.0)  # 1 + cos(theta2)
    c = 0.5 * (one_plus - one_minus)
    s = elbow * np.sqrt(one_minus * one_plus)
    theta2 = np.arctan2(s, c)
    theta1 = np.arctan2(yy, xx) - np.arctan2(R2 * s, R1 + R2 * c)
    theta1 = (theta1 + np.pi) % (2 * np.pi) - np.pi
    return theta1, theta2


def jacobian(theta1, theta2, R1: float, R2: float) -> np.ndarray:
    """``d(x, y) / d(theta1, theta2)`` in m/rad, shape ``(..., 2, 2)``."""
    t1 = np.asarray(theta1, dtype=float)
    t12 = t1 + np.asarray(theta2, dtype=float)
    s1, c1, s12, c12 = np.sin(t1), np.cos(t1), np.sin(t12), np.cos(t12)
    row_x = np.stack([-R1 * s1 - R2 * s12, -R2 * s12], axis=-1)
    row_y = np.stack([R1 * c1 + R2 * c12, R2 * c12], axis=-1)
    return np.stack([row_x, row_y], axis=-2)
