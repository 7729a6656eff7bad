"""Many closed-loop moves of one robot at once, in parallel (numba ``prange``).

The same lane kernels as :func:`flexshape.plants.arm.simulator.simulate`,
run over a batch of references in groups of lanes; shorter references are
held at their final rest state (without copying the rest samples).  :func:`simulate_batch_summary` keeps only what the metric needs.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from flexshape.plants.arm.model import RobotParameters
from flexshape.plants.arm.simulator import Reference, SimulationResult, _check, _result
from flexshape.plants.arm.stepping import run_lanes

__all__ = ["BatchSummary", "simulate_batch", "simulate_batch_summary"]


def _batch(robot, refs, x0, substeps, full):
    x, n_sub = _check(robot, refs[0], x0, substeps)
    for ref in refs[1:]:
        _check(robot, ref, x0, substeps)
    n = max(ref.n for ref in refs)
    tracks = [(r.position, r.velocity, r.acceleration) for r in refs]
    return run_lanes(robot, x, n_sub, tracks, n, full, [r.rests_from for r in refs])


def simulate_batch(
    robot: RobotParameters, references: Sequence[Reference], *, x0=None, substeps: int | None = None
) -> list[SimulationResult]:
    """Simulate many references of the same robot in parallel (numba ``prange``).

    Each result has the length of its own reference; shorter references are
    padded with their final rest state while simulating, then truncated.
    See :func:`simulate` for the parameters.
    """
    refs = list(references)
    if not refs:
        return []
    X, A, U, E, _, sat = _batch(robot, refs, x0, substeps, True)
    return [_result(ref, X[i, : ref.n], A[i, : ref.n], U[i, : ref.n], E[i, : ref.n], sat[i]) for i, ref in enumerate(refs)]


@dataclass(frozen=True, eq=False)
class BatchSummary:
    """What the metric needs from many moves, without the full traces.

    Attributes
    ----------
    endpoint_acceleration : list of ndarray
        ``|OB''|`` (m/s^2) of each move, on its reference's time grid.
    final_state : ndarray, shape (b, 8)
        State at the end of the (padded) window.
    torque_saturated : ndarray of bool, shape (b,)
    """

    endpoint_acceleration: list
    final_state: np.ndarray
    torque_saturated: np.ndarray


def simulate_batch_summary(
    robot: RobotParameters, references: Sequence[Reference], *, x0=None, substeps: int | None = None
) -> BatchSummary:
    """Like :func:`simulate_batch`, keeping only ``|OB''|``, the final state and the saturation flags.

    Memory is ``8 n`` bytes a move instead of ``120 n``: the form sweeps use.
    The final state is at the end of the longest reference.
    """
    refs = list(references)
    if not refs:
        return BatchSummary([], np.empty((0, 8)), np.empty(0, dtype=bool))
    _, _, _, E, final, sat = _batch(robot, refs, x0, substeps, False)
    return BatchSummary([E[i, : ref.n] for i, ref in enumerate(refs)], final, sat)
