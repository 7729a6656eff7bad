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

from typing import TYPE_CHECKING

from flexshape._lazy import lazy_face

# Lazy (PEP 562): a name imports only the module that defines it.
__getattr__, __dir__ = lazy_face(
    __name__,
    [
        ("flexshape.motion.multiaxis", None),
        ("flexshape.motion.waypoints", None),
        ("flexshape.motion.blend", None),
        ("flexshape.motion.trajectory", None),
        ("flexshape.motion.jerk", None),
    ],
    submodules={
        name: f"{__name__}.{name}"
        for name in (
            "blend",
            "jerk",
            "multiaxis",
            "trajectory",
            "waypoints",
        )
    },
)

if TYPE_CHECKING:  # the eager face, for type checkers
    from flexshape.motion import blend, jerk, multiaxis, trajectory, waypoints  # noqa: F401
    from flexshape.motion.blend import *  # noqa: F403
    from flexshape.motion.jerk import *  # noqa: F403
    from flexshape.motion.multiaxis import *  # noqa: F403
    from flexshape.motion.trajectory import *  # noqa: F403
    from flexshape.motion.waypoints import *  # noqa: F403
