"""What every machine model offers: the :class:`Plant` protocol and its result types.

Everything above the plants (sweep, compare, the study and its report, the
command line) talks to a machine only through this protocol, so it never
knows which machine it drives.  A plant

* reports its vibration :class:`Modes` at a configuration;
* simulates a move (:meth:`Plant.simulate`) and returns a :class:`Response`
  holding the time, the output that vibrates and the states;
* carries the :class:`ResidualMetric` that scores that output: threshold,
  settling time and total move time (thesis Sec. 4.1).

Plants are frozen dataclasses in SI units; variations are made with
:func:`dataclasses.replace`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Optional, Protocol, Sequence, runtime_checkable

import numpy as np

from flexshape.profile import Profile

__all__ = ["Modes", "Response", "MoveMetrics", "Plant", "BatchPlant", "PlantVariation"]


@dataclass(frozen=True)
class Modes:
    """Vibration modes at one configuration, sorted by frequency.

    Attributes
    ----------
    frequencies_rad_s : ndarray, shape (n,)
        Damped natural frequencies in rad/s.
    damping_ratios : ndarray, shape (n,)
        Damping ratio of each mode (dimensionless).

    Examples
    --------
    >>> m = Modes(np.array([3.63, 16.72]), np.array([0.03, 0.06]))
    >>> m
    Modes(frequencies_rad_s=[3.63, 16.72], damping_ratios=[0.03, 0.06])
    >>> [round(float(f), 4) for f in m.frequencies_hz]
    [0.5777, 2.6611]
    """

    frequencies_rad_s: np.ndarray
    damping_ratios: np.ndarray

    def __post_init__(self) -> None:
        w = np.atleast_1d(np.asarray(self.frequencies_rad_s, dtype=float))
        z = np.atleast_1d(np.asarray(self.damping_ratios, dtype=float))
        if w.shape != z.shape:
            raise ValueError(f"one damping ratio per mode: {w.size} frequencies, {z.size} ratios")
        object.__setattr__(self, "frequencies_rad_s", w)
        object.__setattr__(self, "damping_ratios", z)

    @property
    def frequencies_hz(self) -> np.ndarray:
        """The frequencies in Hz."""
        return self.frequencies_rad_s / (2 * np.pi)

    @property
    def natural_frequencies_rad_s(self) -> np.ndarray:
        """Undamped natural frequencies ``|lambda| = omega_d / sqrt(1 - zeta^2)`` in rad/s."""
        return self.frequencies_rad_s / np.sqrt(1.0 - np.minimum(self.damping_ratios, 1.0 - 1e-15) ** 2)

    def __len__(self) -> int:
        return int(self.frequencies_rad_s.size)

    def __repr__(self) -> str:
        w = [round(float(x), 4) for x in self.frequencies_rad_s]
        z = [round(float(x), 4) for x in self.damping_ratios]
        return f"Modes(frequencies_rad_s={w}, damping_ratios={z})"

    def to_dict(self) -> dict[str, Any]:
        return {
            "modes_rad_s": self.frequencies_rad_s.tolist(),
            "modes_hz": self.frequencies_hz.tolist(),
            "damping_ratios": self.damping_ratios.tolist(),
        }


@dataclass(frozen=True, eq=False)
class Response:
    """A simulated move.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Sample times in s, from 0.
    output : ndarray, shape (n,)
        The output that vibrates, in the plant's ``metric.unit`` (for the arm
        the endpoint acceleration magnitude ``|OB''|`` in m/s^2, Eq. 4.11).
    states : ndarray, shape (n, k)
        The plant's states; ``state_names`` names the columns.
    profile_end_s : float
        When the reference stops moving (the actuation time), s.
    state_names : tuple of str
    saturated : bool
        True when an actuator limit was reached during the move.
    final_error : float
        Largest tracking error of the driven outputs at the end of the record,
        in the plant's position unit.
    """

    t: np.ndarray
    output: np.ndarray
    states: np.ndarray
    profile_end_s: float
    state_names: tuple[str, ...] = ()
    saturated: bool = False
    final_error: float = 0.0
    extra: dict[str, Any] = field(default_factory=dict, repr=False)

    def __repr__(self) -> str:
        return (
            f"Response(samples={self.t.size}, duration={float(self.t[-1]) if self.t.size else 0.0:.4g} s, "
            f"profile_end_s={self.profile_end_s:.4g}, states={self.states.shape[1] if self.states.ndim == 2 else 0})"
        )


@dataclass(frozen=True)
class MoveMetrics:
    """The metric of one move (thesis Sec. 4.1); times in s.

    The field names are the JSON keys of ``flexshape simulate --json``.
    ``settling_time`` and ``total_move_time`` are ``inf`` when ``settled`` is
    False.  ``peak_residual_acceleration`` is the peak of the vibrating output
    after the profile ends, in the plant's ``metric.unit``;
    ``final_link_error`` is the final tracking error and ``torque_saturated``
    whether an actuator limit was reached.
    """

    actuation_time: float
    settling_time: float
    total_move_time: float
    peak_residual_acceleration: float
    final_link_error: float
    torque_saturated: bool
    settled: bool

    def to_dict(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


@runtime_checkable
class Plant(Protocol):
    """A machine model that flexshape can shape moves for and simulate.

    Attributes
    ----------
    name : str
        Short human-readable name (used in reports).
    distance : float
        The default move, in the plant's position unit.
    metric : ResidualMetric
        How the vibrating output is scored.
    """

    name: str
    distance: float

    @property
    def metric(self) -> Any:  # ResidualMetric; Any keeps the protocol free of an import cycle
        ...

    def modes(self, configuration: Optional[float] = None) -> Modes:
        """The vibration modes at ``configuration`` (the start of the move when None)."""
        ...

    def simulate(self, profile: Profile, *, hold_s: Optional[float] = None) -> Response:
        """Run ``profile`` as the reference and record ``hold_s`` s after it ends."""
        ...

    def identity(self) -> str:
        """A stable hash of everything that changes a simulated result (sweep stores key on it)."""
        ...

    def variations(self) -> Sequence["PlantVariation"]:
        """Plants that differ from this design model, for robustness checks (the first is nominal)."""
        ...


@runtime_checkable
class BatchPlant(Plant, Protocol):
    """A plant that scores many moves at once faster than one by one."""

    def evaluate_many(self, profiles: Sequence[Profile], *, hold_s: Optional[float] = None) -> list[MoveMetrics]:
        """The :class:`MoveMetrics` of each profile, in order."""
        ...


@dataclass(frozen=True)
class PlantVariation:
    """A named plant that differs from the design model."""

    name: str
    plant: Plant
