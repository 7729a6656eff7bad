"""flexshape: command-shaped trajectories that move flexible machines without leaving them shaking.

The public face, assembled from each subpackage's ``__all__``:

* profiles and their families -- :class:`Profile`, :func:`get_profile`,
  :func:`family_names`, the elementary moves, impulse shapers, S-curves and the
  robust time-optimal profile (:mod:`flexshape.families`), and the thesis's
  shaped profiles :func:`ramped_sinusoid` and :func:`versine`
  (:mod:`flexshape.shaping`);
* plants -- the :class:`Plant` protocol, :class:`Modes`, the residual metric,
  :func:`load_plant`, the thesis's arm :class:`ArmPlant`, a rigid axis with
  damped modes :class:`ModalPlant`, any linear model :class:`StateSpacePlant`, and
  :func:`simulate_move` / :func:`evaluate_profile` / :func:`evaluate_profiles`
  (:mod:`flexshape.plants`);
* several axes -- :func:`get_multiaxis_profile` (a synchronized move of
  every axis), :func:`stop_and_go` and :func:`blended` (paths through
  waypoints), :func:`profile_jerk` (:mod:`flexshape.motion`);
* the study on any plant -- :func:`run_sweep`, :func:`compare_families`,
  :func:`compare_arm_paths` (:mod:`flexshape.study`);
* :class:`InputError`, raised for every bad input.

The report (:mod:`flexshape.report`) and the figures (:mod:`flexshape.plots`)
import matplotlib and are not loaded here.

Examples
--------
>>> import flexshape as fs
>>> prof = fs.get_profile("ramped-sinusoid", 6.0, 45.0, modes_rad_s=[3.63, 16.72], rho=0.435)
>>> round(prof.duration, 4)
1.9799
>>> fs.evaluate_profile(fs.load_plant(), prof).settled
True
"""

from typing import TYPE_CHECKING

from flexshape._lazy import lazy_face

__version__ = "0.2.0"

# The face is assembled lazily (PEP 562): ``import flexshape`` loads no numerical code.
__getattr__, __dir__ = lazy_face(
    __name__,
    [
        ("flexshape.validate", ("InputError",)),
        ("flexshape.profile", None),
        ("flexshape.families", None),
        ("flexshape.shaping.builders", None),
        ("flexshape.shaping.info", None),
        ("flexshape.motion", None),
        ("flexshape.plants", None),
        ("flexshape.plants.arm", ("ArmPlant", "RobotParameters")),
        ("flexshape.study", None),
    ],
    submodules={
        **{name: f"flexshape.{name}" for name in ("families", "motion", "plants", "profile", "study", "shaping", "validate", "thesis")},
        "builders": "flexshape.shaping.builders",
        "info": "flexshape.shaping.info",
    },
)

if TYPE_CHECKING:  # the eager face, for type checkers
    from flexshape import families, motion, plants, profile, study  # noqa: F401
    from flexshape.families import *  # noqa: F403
    from flexshape.motion import *  # noqa: F403
    from flexshape.plants import *  # noqa: F403
    from flexshape.plants.arm import ArmPlant, RobotParameters  # noqa: F401
    from flexshape.profile import *  # noqa: F403
    from flexshape.shaping import builders, info  # noqa: F401
    from flexshape.shaping.builders import *  # noqa: F403
    from flexshape.shaping.info import *  # noqa: F403
    from flexshape.study import *  # noqa: F403
    from flexshape.validate import InputError  # noqa: F401
