"""How a machine's rigid axis follows the reference: the servo types of :class:`~flexshape.plants.modal.ModalPlant`.

A servo sets the carriage acceleration ``a_b`` from the carriage state
``(x_b, v_b)`` and the reference ``(r, r', r'')``, linearly:
``a_b = rows[0] @ (x_b, v_b) + rows[1] @ (r, r', r'')``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flexshape import validate as v

__all__ = ["IdealServo", "PDServo", "Servo"]


@dataclass(frozen=True)
class IdealServo:
    """The carriage follows the reference exactly: its acceleration is the profile's.

    >>> IdealServo().rows()[1].tolist()
    [0.0, 0.0, 1.0]
    """

    def rows(self) -> tuple[np.ndarray, np.ndarray]:
        """Carriage acceleration as ``rows[0] @ (x_b, v_b) + rows[1] @ (r, r', r'')``."""
        return np.zeros(2), np.array([0.0, 0.0, 1.0])

    @property
    def fastest_rad_s(self) -> float:
        """The fastest pole the servo adds, rad/s (none)."""
        return 0.0

    @property
    def slowest_decay_s(self) -> float:
        """The slowest decay time constant the servo adds, s (none)."""
        return 0.0


@dataclass(frozen=True)
class PDServo:
    """A position-velocity servo, ``a_b = w^2 (r - x_b) + 2 zeta w (r' - v_b)``, without feedforward.

    Attributes
    ----------
    bandwidth_rad_s : float
        Closed-loop natural frequency ``w`` of the carriage, rad/s.
    zeta : float
        Damping ratio of the carriage loop (> 0).

    Examples
    --------
    >>> [round(float(x), 1) for x in PDServo(100.0, 0.7).rows()[0]]
    [-10000.0, -140.0]
    """

    bandwidth_rad_s: float
    zeta: float = 0.7

    def __post_init__(self) -> None:
        object.__setattr__(self, "bandwidth_rad_s", v.positive("servo bandwidth_rad_s", self.bandwidth_rad_s))
        object.__setattr__(self, "zeta", v.positive("servo zeta", self.zeta))
        if self.zeta > 10.0:
            raise v.InputError(f"servo zeta must lie in (0, 10], got {self.zeta:g}")

    def rows(self) -> tuple[np.ndarray, np.ndarray]:
        """Carriage acceleration as ``rows[0] @ (x_b, v_b) + rows[1] @ (r, r', r'')``."""
        w, z = self.bandwidth_rad_s, self.zeta
        return np.array([-(w**2), -2 * z * w]), np.array([w**2, 2 * z * w, 0.0])

    @property
    def fastest_rad_s(self) -> float:
        """The magnitude of the servo's fastest pole, rad/s."""
        return self.bandwidth_rad_s * (self.zeta + math.sqrt(self.zeta**2 + 1.0))

    @property
    def slowest_decay_s(self) -> float:
        """The time constant of the servo's slowest pole, s."""
        w, z = self.bandwidth_rad_s, self.zeta
        slow = z * w if z < 1.0 else w * (z - math.sqrt(z * z - 1.0))
        return 1.0 / slow


#: The servo types a modal plant takes.
Servo = IdealServo | PDServo
