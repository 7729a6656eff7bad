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

from flexshape import families, motion, plants, profile, study
from flexshape.families import *  # noqa: F403
from flexshape.motion import *  # noqa: F403
from flexshape.plants import *  # noqa: F403
from flexshape.plants.arm import ArmPlant, RobotParameters
from flexshape.profile import *  # noqa: F403
from flexshape.shaping import builders, info
from flexshape.shaping.builders import *  # noqa: F403
from flexshape.shaping.info import *  # noqa: F403
from flexshape.study import *  # noqa: F403
from flexshape.validate import InputError

__version__ = "0.2.0"

__all__ = [
    "InputError",
    *profile.__all__,
    *families.__all__,
    *builders.__all__,
    *info.__all__,
    *motion.__all__,
    *plants.__all__,
    "ArmPlant",
    "RobotParameters",
    *study.__all__,
]
