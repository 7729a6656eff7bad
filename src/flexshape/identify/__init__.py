"""A machine's modes from measurements: read accelerometer files, find frequencies and damping.

* :mod:`~flexshape.identify.readers` reads a generic CSV, Klipper's raw
  accelerometer capture and Klipper's resonance spectrum into a
  :class:`TimeSeries` or :class:`Spectrum`, checking the data on the way;
* :mod:`~flexshape.identify.psd` finds modes as spectral peaks with their
  half-power damping (forced and chirp tests);
* :mod:`~flexshape.identify.decay` fits damped sinusoids to a ring-down;
* :func:`identify` picks the method and returns an :class:`Identification`,
  which gives the :class:`~flexshape.plants.base.Modes` to shape for and a
  modal plant file.
"""

from typing import TYPE_CHECKING

from flexshape._lazy import lazy_face

# Lazy (PEP 562): a name imports only the module that defines it (psd and decay pull in scipy.signal).
__getattr__, __dir__ = lazy_face(
    __name__,
    [
        ("flexshape.identify.api", None),
        ("flexshape.identify.result", None),
        ("flexshape.identify.measurement", None),
        ("flexshape.identify.readers", None),
        ("flexshape.identify.psd", None),
        ("flexshape.identify.decay", None),
        ("flexshape.identify.synthetic", None),
    ],
    submodules={name: f"{__name__}.{name}" for name in ("api", "decay", "measurement", "psd", "readers", "result", "synthetic")},
)

if TYPE_CHECKING:  # the eager face, for type checkers
    from flexshape.identify import api, decay, measurement, psd, readers, result, synthetic  # noqa: F401
    from flexshape.identify.api import *  # noqa: F403
    from flexshape.identify.decay import *  # noqa: F403
    from flexshape.identify.measurement import *  # noqa: F403
    from flexshape.identify.psd import *  # noqa: F403
    from flexshape.identify.readers import *  # noqa: F403
    from flexshape.identify.result import *  # noqa: F403
    from flexshape.identify.synthetic import *  # noqa: F403
