"""The performance metric of Sec. 4.1: residual endpoint acceleration and settling.

``|d^2 OB/dt^2|`` (Eq. 4.11) after the profile ends gives the peak residual
acceleration; the settling time is how long after the profile ends it takes
to stay below a threshold (0.3 m/s^2 in the thesis); the total move time is
actuation plus settling.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from flexshape import validate as v
from flexshape.plants.metrics import DEFAULT_QUIET_S, DEFAULT_THRESHOLD, Residual, residual
from flexshape.plants.arm.kinematics import endpoint_acceleration_from_sensors
from flexshape.profile import Profile
from flexshape.plants.arm.model import RobotParameters, default_robot
from flexshape.plants.arm.simulator import DEFAULT_HOLD_S, Reference, SimulationResult, reference_from_profiles, simulate, simulate_batch_summary

__all__ = [
    "DEFAULT_THRESHOLD",
    "DEFAULT_QUIET_S",
    "Residual",
    "MoveMetrics",
    "MoveResult",
    "LogAnalysis",
    "LOG_COLUMNS",
    "residual",
    "move_metrics",
    "simulate_move",
    "evaluate_profile",
    "evaluate_profiles",
    "analyze_log",
    "read_columns",
]

LOG_COLUMNS = ("t", "a1", "a2", "theta2", "omega1", "omega2")


@dataclass(frozen=True)
class MoveMetrics:
    """The Sec. 4.1 metric of one simulated move (times in s, accelerations in m/s^2).

    ``settling_time`` and ``total_move_time`` are ``inf`` when ``settled`` is
    False; ``final_link_error`` is the larger link error at the end (rad).
    """

    actuation_time: float
    settling_time: float
    total_move_time: float
    peak_residual_acceleration: float
    final_link_error: float
    torque_saturated: bool
    settled: bool

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


@dataclass(frozen=True)
class MoveResult:
    """A simulated move with its metric, for plotting and reports."""

    metrics: MoveMetrics
    simulation: SimulationResult
    threshold: float


def move_metrics(sim: SimulationResult, robot: RobotParameters, *, threshold: float = DEFAULT_THRESHOLD, quiet_s: float = DEFAULT_QUIET_S) -> MoveMetrics:
    """The :class:`MoveMetrics` of a simulation (Sec. 4.1, Eq. 4.11)."""
    return _metrics(sim.reference, sim.endpoint_acceleration, sim.theta[-1], sim.torque_saturated, robot, threshold, quiet_s)


def _metrics(ref: Reference, acc, final_theta, saturated, robot, threshold, quiet_s) -> MoveMetrics:
    end = ref.profile_end_s
    res = residual(ref.t, acc, end, threshold=threshold, quiet_s=quiet_s)
    target = ref.position[-1] / robot.r  # relaxed springs: link = motor / r
    err = float(np.max(np.abs(np.asarray(final_theta)[:2] - target)))
    return MoveMetrics(end, res.settling_time, end + res.settling_time, res.peak_acceleration, err, bool(saturated), res.settled)


def _reference(profile: Profile, robot: RobotParameters, hold_s: Optional[float], profile2: Optional[Profile] = None):
    hold = DEFAULT_HOLD_S if hold_s is None else hold_s
    return reference_from_profiles(profile, profile if profile2 is None else profile2, rate_hz=robot.gains.rate_hz, hold_s=hold, start=robot.start_state[2:4])


def simulate_move(
    profile: Profile,
    robot: Optional[RobotParameters] = None,
    *,
    threshold: float = DEFAULT_THRESHOLD,
    hold_s: Optional[float] = None,
    profile2: Optional[Profile] = None,
) -> MoveResult:
    """Simulate the thesis move (``profile`` on both motors) and score it.

    Parameters
    ----------
    profile : Profile
        Motor profile (rad), e.g. 6 rad for the 1.2 rad link move.
    robot : RobotParameters, optional
        Default: the shipped robot.
    threshold : float
        Settling threshold in m/s^2.
    hold_s : float, optional
        Time simulated after the profile ends; default :data:`DEFAULT_HOLD_S`.
    profile2 : Profile, optional
        A different profile for motor 2.
    """
    robot = robot if robot is not None else default_robot()
    sim = simulate(robot, _reference(profile, robot, hold_s, profile2))
    return MoveResult(move_metrics(sim, robot, threshold=threshold), sim, threshold)


def evaluate_profile(profile: Profile, robot: Optional[RobotParameters] = None, *, threshold: float = DEFAULT_THRESHOLD, hold_s: Optional[float] = None) -> MoveMetrics:
    """:class:`MoveMetrics` of ``profile`` run on both motors (the thesis move).

    Parameters
    ----------
    profile : Profile
        Motor-side profile in rad (6 rad for the thesis's 1.2 rad link move).
    robot : RobotParameters, optional
        Default: the shipped robot.
    threshold : float
        Settling threshold in m/s^2 (Sec. 4.1: 0.3).
    hold_s : float, optional
        Time simulated after the profile ends; default :data:`DEFAULT_HOLD_S` (10 s).

    Notes
    -----
    Eq. 4.11 on the exact kinematics, settling as in Sec. 4.1 (see :func:`residual`).
    """
    return simulate_move(profile, robot, threshold=threshold, hold_s=hold_s).metrics


def evaluate_profiles(
    profiles: Sequence[Profile],
    robot: Optional[RobotParameters] = None,
    *,
    threshold: float = DEFAULT_THRESHOLD,
    hold_s: Optional[float] = None,
    chunk: int = 32,
) -> list[MoveMetrics]:
    """:func:`evaluate_profile` for many profiles through the parallel batch simulator.

    Moves are simulated ``chunk`` at a time with :func:`simulate_batch_summary`;
    moves of one chunk share the longest window (the shorter ones are held at
    rest longer), so their metrics equal :func:`evaluate_profile`'s unless a
    move settles only inside that extra time.
    """
    robot = robot if robot is not None else default_robot()
    size = v.positive_int("chunk", chunk)
    v.positive("threshold", threshold)
    out: list[MoveMetrics] = []
    profiles = list(profiles)
    for i in range(0, len(profiles), size):
        refs = [_reference(p, robot, hold_s) for p in profiles[i : i + size]]
        summary = simulate_batch_summary(robot, refs)
        for ref, acc, final, sat in zip(refs, summary.endpoint_acceleration, summary.final_state, summary.torque_saturated):
            out.append(_metrics(ref, acc, final[:4], sat, robot, threshold, DEFAULT_QUIET_S))
    return out


# ---------------------------------------------------------------------------
# logs from hardware
# ---------------------------------------------------------------------------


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

    def as_dict(self) -> dict:
        keys = ("profile_end_s", "actuation_time", "settling_time", "total_move_time", "peak_residual_acceleration", "settled", "threshold")
        return {k: getattr(self, k) for k in keys}


def read_columns(path: str | Path, required: Sequence[str], optional: Sequence[str] = (), *, what: str = "file") -> dict[str, np.ndarray]:
    """Read named numeric columns from a CSV with a header row.

    Lines starting with ``#`` are skipped; extra columns are ignored.  A
    missing required column, a non-numeric cell or a non-finite value in a
    required column raises :class:`InputError` naming the column and line.
    """
    path = Path(path)
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = [(n, row) for n, row in enumerate(csv.reader(fh), start=1) if row and not row[0].lstrip().startswith("#")]
    except OSError as exc:
        raise v.InputError(f"cannot read {what} {str(path)!r}: {exc.strerror}") from None
    if len(rows) < 3:
        raise v.InputError(f"{what} {str(path)!r} needs a header row and at least two data rows")
    header = [h.strip() for h in rows[0][1]]
    missing = [c for c in required if c not in header]
    if missing:
        raise v.InputError(f"{what} is missing column {missing[0]!r}; required columns: {', '.join(required)}")
    wanted = list(required) + [c for c in optional if c in header]
    cols: dict[str, list[float]] = {c: [] for c in wanted}
    for n, row in rows[1:]:
        for c in wanted:
            j = header.index(c)
            cell = row[j].strip() if j < len(row) else ""
            try:
                x = float(cell)
            except ValueError:
                raise v.InputError(f"{what} column {c!r} has a non-numeric value {cell!r} on line {n}") from None
            if c in required and not math.isfinite(x):
                raise v.InputError(f"{what} column {c!r} has a non-finite value on line {n}")
            cols[c].append(x)
    return {c: np.array(x) for c, x in cols.items()}


def analyze_log(
    path: str | Path,
    *,
    threshold: float = DEFAULT_THRESHOLD,
    profile_end_s: Optional[float] = None,
    robot: Optional[RobotParameters] = None,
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
    robot : RobotParameters, optional
        Supplies the link lengths R1, R2; default the shipped robot.
    quiet_s : float
        See :func:`residual`.

    Notes
    -----
    Eq. 4.10-4.11 with the sensor correction of
    :func:`flexshape.kinematics.endpoint_acceleration_from_sensors`.
    """
    robot = robot if robot is not None else default_robot()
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
    acc = endpoint_acceleration_from_sensors(cols["a1"], cols["a2"], cols["theta2"], cols["omega1"], cols["omega2"], robot.R1, robot.R2)
    res = residual(t, acc, end, threshold=threshold, quiet_s=quiet_s)
    act = end - float(t[0])
    return LogAnalysis(t, acc, end, act, res.settling_time, act + res.settling_time, res.peak_acceleration, res.settled, float(threshold))
