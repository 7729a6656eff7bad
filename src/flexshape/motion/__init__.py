"""Trajectories of several axes: synchronized shaped moves, paths through waypoints, controller output.

* :mod:`~flexshape.motion.multiaxis` -- :func:`get_multiaxis_profile`, the
  synchronized rest-to-rest move of ``k`` axes (:class:`MultiAxisProfile`).
* :mod:`~flexshape.motion.waypoints` -- paths through waypoints, stop-and-go
  or blended and shaped (:class:`WaypointPath`).
* :mod:`~flexshape.motion.blend` -- the chained Ruckig path with intermediate velocities.
* :mod:`~flexshape.motion.trajectory` -- the state type, sampling, the
  JointTrajectory-style record, constant-jerk pieces and exact shaping.
* :mod:`~flexshape.motion.jerk` -- the jerk of a single-axis profile.
"""

from flexshape.motion import blend, jerk, multiaxis, trajectory, waypoints
from flexshape.motion.blend import *  # noqa: F403
from flexshape.motion.jerk import *  # noqa: F403
from flexshape.motion.multiaxis import *  # noqa: F403
from flexshape.motion.trajectory import *  # noqa: F403
from flexshape.motion.waypoints import *  # noqa: F403

__all__: list[str] = []
for _module in (multiaxis, waypoints, blend, trajectory, jerk):
    __all__ += _module.__all__
del _module
