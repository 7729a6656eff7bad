"""The metric of Sec. 4.1 computed from a log measured on the arm.

The log holds the two accelerometers and the link rates; the endpoint
acceleration ``|OB''|`` is rebuilt from them (Eq. 4.10, corrected) and
scored like a simulated move.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flexshape import thesis
from flexshape import validate as v
from flexshape.plants.arm.kinematics import endpoint_acceleration_from_sensors
from flexshape.plants.arm.model import default_robot
from flexshape.plants.arm.plant import ArmPlant
from flexshape.plants.base import Plant
from flexshape.plants.metrics import DEFAULT_QUIET_S, residual
from flexshape.tables import read_columns

__all__ = ["LOG_COLUMNS", "LogAnalysis", "analyze_log", "read_columns"]

LOG_COLUMNS = ("t", "a1", "a2", "theta2", "omega1", "omega2")


@dataclass(frozen=True)
class LogAnalysis:
    """The Sec. 4.1 metric computed from a measured log.

    Attributes
    ----------
    t : ndarray
        Time (s).
    endpoint_acceleration : ndarray
        ``|OB''|`` (m/s^2) from the sensors, corrected Eq. 4.10.
    profile_end_s : float
        When the profile ended (s, on the log's clock).
    actuation_time, settling_time, total_move_time : float
        s; actuation counts from the first log sample.
    peak_residual_acceleration : float
        m/s^2.
    settled : bool
    threshold : float
    """

    t: np.ndarray
    endpoint_acceleration: np.ndarray
    profile_end_s: float
    actuation_time: float
    settling_time: float
    total_move_time: float
    peak_residual_acceleration: float
    settled: bool
    threshold: float

    def __repr__(self) -> str:
        return (
            f"LogAnalysis(samples={self.t.size}, actuation_time={self.actuation_time:.4f} s, "
            f"settling_time={self.settling_time:.4f} s, settled={self.settled})"
        )

    def to_dict(self) -> dict:
        """The scalar fields (the keys of ``flexshape analyze --json``)."""
        keys = ("profile_end_s", "actuation_time", "settling_time", "total_move_time", "peak_residual_acceleration", "settled", "threshold")
        return {k: getattr(self, k) for k in keys}


def analyze_log(
    path: str | Path,
    *,
    threshold: float = thesis.THRESHOLD_M_S2,
    profile_end_s: float | None = None,
    plant: Plant | None = None,
    quiet_s: float = DEFAULT_QUIET_S,
) -> LogAnalysis:
    """Compute the metric from a CSV log measured on the arm.

    Parameters
    ----------
    path : str or Path
        CSV with a header row and the columns (any order, extra columns ignored):
        ``t`` time in s, strictly increasing; ``a1`` accelerometer at the end of
        link 1 (normal to link 1), m/s^2; ``a2`` accelerometer at the end of
        link 2 (normal to link 2), m/s^2; ``theta2`` link 2 angle relative to
        link 1, rad; ``omega1`` link 1 rate, rad/s; ``omega2`` link 2 rate
        relative to link 1, rad/s; optional ``profile_end`` the time the
        command profile ended, s (first finite value used).
        Lines starting with ``#`` are skipped.
    threshold : float
        Settling level in m/s^2.
    profile_end_s : float, optional
        Profile end time; overrides the ``profile_end`` column.  One of the two
        is required.
    plant : ArmPlant, optional
        Supplies the link lengths R1, R2; default the built-in arm.
    quiet_s : float
        See :func:`residual`.

    Notes
    -----
    Eq. 4.10-4.11 with the sensor correction of
    :func:`flexshape.plants.arm.kinematics.endpoint_acceleration_from_sensors`.
    """
    if plant is not None and not isinstance(plant, ArmPlant):
        raise v.InputError(f"the log analysis reads the arm's accelerometers; {getattr(plant, 'name', plant)!s} is not the arm")
    robot = plant.robot if plant is not None else default_robot()
    cols = read_columns(path, LOG_COLUMNS, ("profile_end",), what="log")
    t = cols["t"]
    bad = np.nonzero(np.diff(t) <= 0)[0]
    if bad.size:
        k = int(bad[0]) + 1
        raise v.InputError(f"log column 't' must be strictly increasing, but data row {k + 1} has t = {t[k]:g} after {t[k - 1]:g}")
    if profile_end_s is None:
        ends = cols.get("profile_end", np.array([]))
        ends = ends[np.isfinite(ends)]
        if ends.size == 0:
            raise v.InputError("the profile end time is unknown: add a 'profile_end' column or pass --profile-end")
        profile_end_s = float(ends[0])
    end = v.finite("profile_end", profile_end_s)
    if not t[0] <= end <= t[-1]:
        raise v.InputError(
            f"profile_end {end:g} s lies outside the log's time span [{t[0]:g}, {t[-1]:g}] s; "
            "give it on the log's own clock (a log on an absolute clock needs an absolute profile end)"
        )
    acc = endpoint_acceleration_from_sensors(cols["a1"], cols["a2"], cols["theta2"], cols["omega1"], cols["omega2"], robot.R1, robot.R2)
    res = residual(t, acc, end, threshold=threshold, quiet_s=quiet_s)
    act = end - float(t[0])
    return LogAnalysis(t, acc, end, act, res.settling_time, act + res.settling_time, res.peak_acceleration, res.settled, float(threshold))
