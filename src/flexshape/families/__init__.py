"""Profile families: every rest-to-rest move flexshape can build, and how robust it is.

* :mod:`~flexshape.families.table` -- the family table and :func:`get_profile`.
* :mod:`~flexshape.families.elementary` -- bang-bang and trapezoid.
* :mod:`~flexshape.families.shapers` -- impulse input shapers (ZV, ZVD, ZVDD, EI, two-hump EI).
* :mod:`~flexshape.families.scurve` -- the jerk-limited S-curve (Ruckig).
* :mod:`~flexshape.families.timeoptimal` -- the robust time-optimal LP profile.
* :mod:`~flexshape.families.sensitivity` -- residual vibration against frequency error.
* :mod:`~flexshape.families.vibrations` -- residual vibration as a % of the bang-bang's (Klipper's "vibrations").

The shaped families (ramped sinusoid, versine) are built by :mod:`flexshape.shaping`.
"""

from flexshape.families import elementary, scurve, sensitivity, shapers, table, timeoptimal, vibrations
from flexshape.families.elementary import *  # noqa: F403
from flexshape.families.scurve import *  # noqa: F403
from flexshape.families.sensitivity import *  # noqa: F403
from flexshape.families.shapers import *  # noqa: F403
from flexshape.families.table import *  # noqa: F403
from flexshape.families.timeoptimal import *  # noqa: F403
from flexshape.families.vibrations import *  # noqa: F403

__all__: list[str] = []
for _module in (table, elementary, shapers, scurve, timeoptimal, sensitivity, vibrations):
    __all__ += _module.__all__
del _module
