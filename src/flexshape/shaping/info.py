"""What a shaped profile records about its solve: :class:`ShapedInfo`."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from flexshape.profile import ProfileInfo
from flexshape.shaping.basis import Basis

__all__ = ["SegmentDesign", "SegmentKind", "SegmentTuning", "ShapedInfo"]


class SegmentTuning(str, enum.Enum):
    """How the two shaped segments of a versine move are tuned (Sec. 2.4).

    ``MIRRORED``: one segment shaped for the modes at the start configuration
    accelerates, its negated copy decelerates.  ``PER_SEGMENT``: the
    acceleration segment is shaped for the modes at the start configuration,
    the deceleration segment for the modes at the end configuration.
    """

    MIRRORED = "mirrored"
    PER_SEGMENT = "per-segment"


class SegmentKind(str, enum.Enum):
    """The part of a move a segment plays."""

    ACCELERATE = "accelerate"
    COAST = "coast"
    DECELERATE = "decelerate"


@dataclass(frozen=True)
class SegmentDesign:
    """One segment of a shaped move: what it does, how long, and what it was shaped for.

    Attributes
    ----------
    kind : SegmentKind
        Accelerate, coast or decelerate.
    duration : float
        Length of the segment, s.
    gamma : float, optional
        Its time penalty ``T_f / T_s`` (Eq. 2.27); None for a coast.
    modes_rad_s : tuple of float
        The modes the segment was shaped for, rad/s (empty for a coast).
    coefficients : tuple of float
        The segment's normalised ``B*_l = B_l / SF`` (empty for a coast): its
        acceleration is ``a_max sum B*_l Phi_l(tau)``, negated when it
        decelerates.  Not part of :meth:`to_dict` (``ShapedInfo.coefficients``
        holds the accelerating segment's).

    Examples
    --------
    >>> SegmentDesign(SegmentKind.COAST, 0.1, None, ()).to_dict()
    {'kind': 'coast', 'duration': 0.1, 'gamma': None, 'modes_rad_s': []}
    """

    kind: SegmentKind
    duration: float
    gamma: float | None
    modes_rad_s: tuple[float, ...]
    coefficients: tuple[float, ...] = field(default=(), repr=False, compare=False)

    def to_dict(self) -> dict[str, Any]:
        """``kind``, ``duration``, ``gamma``, ``modes_rad_s`` as plain values."""
        return {
            "kind": self.kind.value,
            "duration": float(self.duration),
            "gamma": None if self.gamma is None else float(self.gamma),
            "modes_rad_s": [float(w) for w in self.modes_rad_s],
        }


@dataclass(frozen=True, eq=False, repr=False)
class ShapedInfo(ProfileInfo):
    """The solve behind a ramped-sinusoid or versine profile (``Profile.info``).

    Attributes
    ----------
    basis : Basis
        The harmonics the profile is built from (``to_dict`` gives its name).
    gamma : float
        The time penalty ``Gamma = T_f / T_s`` (Eqs. 2.17, 2.27).
    gamma_solver : str
        ``"robust"`` or ``"thesis"``.
    gamma_evaluations : int
        Evaluations of the Gamma map.
    gamma_guess : float, optional
        The thesis solver's converging initial guess.
    solver_status : str
        ``"converged"``.
    coefficients : ndarray
        The normalised ``B*_l = B_l / SF`` (peak of ``f`` is 1, Eq. 2.7).
    scale_factor : float
        ``SF = max |sum B_l Phi_l|``.
    profile_time : float
        ``T_f`` in s: the length of one shaped segment.
    t_s : float
        ``T_s`` in s (Eq. 2.16 or 2.29).
    rho : float
        Spectral weighting factor.
    harmonics : int
        Number of harmonics ``L``.
    modes_rad_s : ndarray
        The modes shaped for, rad/s.
    band : float or (float, float)
        Relative half-width of each mode's band of frequency points.
    frequency_points_rad_s : ndarray
        The frequency points, rad/s.
    weights : ndarray
        Relative weight of each frequency point.
    normalize : bool
        Whether the spectral term was normalised (Sec. 5.3).
    segments : int
        1 (ramped sinusoid) or 2 (versine: accelerate and decelerate).
    cruise_velocity : float, optional
        Versine: the velocity between the segments, rad/s.
    coast_time : float, optional
        Versine: time spent at ``cruise_velocity``, s.
    segment_designs : tuple of SegmentDesign
        Versine: accelerate, coast (when there is one) and decelerate, each
        with its duration, Gamma and modes.
    tuning : SegmentTuning, optional
        Versine: mirrored or per-segment tuning.
    """

    basis: Basis
    gamma: float
    gamma_solver: str
    gamma_evaluations: int
    gamma_guess: float | None
    solver_status: str
    coefficients: np.ndarray
    scale_factor: float
    profile_time: float
    t_s: float
    rho: float
    harmonics: int
    modes_rad_s: np.ndarray
    band: Any
    frequency_points_rad_s: np.ndarray
    weights: np.ndarray
    normalize: bool
    segments: int = 1
    cruise_velocity: float | None = None
    coast_time: float | None = None
    segment_designs: tuple[SegmentDesign, ...] = ()
    tuning: SegmentTuning | None = None

    def to_dict(self) -> dict[str, Any]:
        out = super().to_dict()
        out["basis"] = self.basis.name
        out["segment_designs"] = [s.to_dict() for s in self.segment_designs]
        out["tuning"] = None if self.tuning is None else self.tuning.value
        return out
