"""Figures of multi-axis trajectories: each axis's position, velocity and acceleration, and a path in the plane."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from flexshape.plots._base import _finish, _pyplot

__all__ = ["plot_trajectory"]


def plot_trajectory(
    trajectory: Any,
    path: str | Path | None = None,
    *,
    waypoints: Any = None,
    plane: tuple[np.ndarray, np.ndarray] | None = None,
    plane_waypoints: np.ndarray | None = None,
    rate_hz: float | None = None,
    title: str = "",
):
    """Position, velocity and acceleration of every axis against time; the path in the plane when given.

    Parameters
    ----------
    trajectory : trajectory
        Anything with ``duration``, ``names`` and ``sample(rate_hz)``.
    path : str or Path, optional
        Where to save the figure.
    waypoints : WaypointPath, optional
        Marks each waypoint at its pass time on the position panel.
    plane : (x, y) arrays, optional
        The endpoint's path in the plane (m), drawn in a fourth panel.
    plane_waypoints : ndarray, shape (K, 2), optional
        The waypoints in the plane (m).
    rate_hz : float, optional
        Sample rate of the curves (default: about 2000 points over the move).
    """
    plt = _pyplot()
    rate = rate_hz if rate_hz is not None else 2000.0 / max(trajectory.duration, 1e-3)
    s = trajectory.sample(rate)
    panels = 4 if plane is not None else 3
    fig, axes = plt.subplots(panels, 1, figsize=(8, 2.4 * panels))
    for ax, data, label in zip(axes[:3], (s.position, s.velocity, s.acceleration), ("position", "velocity", "acceleration"), strict=True):
        for i, name in enumerate(s.names):
            ax.plot(s.t, data[:, i], label=name, lw=1.2)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    if waypoints is not None:
        for i in range(waypoints.waypoints.shape[1]):
            axes[0].plot(waypoints.pass_times, waypoints.waypoints[:, i], "k.", ms=6)
    axes[0].legend(loc="best", fontsize=8)
    axes[2].set_xlabel("time (s)")
    if title:
        axes[0].set_title(title)
    if plane is not None:
        ax = axes[3]
        ax.plot(plane[0], plane[1], lw=1.5, label="endpoint path")
        if plane_waypoints is not None:
            ax.plot(plane_waypoints[:, 0], plane_waypoints[:, 1], "ko", ms=5, label="waypoints")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.legend(loc="best", fontsize=8)
        ax.grid(alpha=0.3)
    return _finish(fig, path)
