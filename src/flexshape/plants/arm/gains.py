"""The computed-torque controller's gains and rate (thesis Sec. 3.4), apart from its numba kernels.

:mod:`flexshape.plants.arm.model` holds them in every :class:`RobotParameters`,
so they load without numba; :mod:`flexshape.plants.arm.control` re-exports them
beside the control law.
"""

from __future__ import annotations

from dataclasses import dataclass

from flexshape import validate as v

__all__ = ["ControlGains"]


@dataclass(frozen=True)
class ControlGains:
    """Servo gains of the computed-torque controller.

    Attributes
    ----------
    kp : tuple of float
        Position gains ``K_p`` in 1/s^2, motor 1 then motor 2.
    kv : tuple of float
        Velocity gains ``K_v`` in 1/s.
    rate_hz : float
        Controller sample rate in Hz (2 kHz on the lab arm, Sec. 3.1.1).
    """

    kp: tuple[float, float] = (3600.0, 3600.0)
    kv: tuple[float, float] = (120.0, 120.0)
    rate_hz: float = 2000.0

    def __post_init__(self) -> None:
        for name in ("kp", "kv"):
            vals = tuple(getattr(self, name))
            if len(vals) != 2:
                raise v.InputError(f"{name} must have two entries (motor 1, motor 2), got {len(vals)}")
            object.__setattr__(self, name, tuple(v.positive(f"{name}[{i}]", x) for i, x in enumerate(vals)))
        object.__setattr__(self, "rate_hz", v.positive("rate_hz", self.rate_hz))

    @property
    def period_s(self) -> float:
        """Sample period in s."""
        return 1.0 / self.rate_hz
