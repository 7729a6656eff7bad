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

from flexshape.identify import api, decay, measurement, psd, readers, result, synthetic
from flexshape.identify.api import *  # noqa: F403
from flexshape.identify.decay import *  # noqa: F403
from flexshape.identify.measurement import *  # noqa: F403
from flexshape.identify.psd import *  # noqa: F403
from flexshape.identify.readers import *  # noqa: F403
from flexshape.identify.result import *  # noqa: F403
from flexshape.identify.synthetic import *  # noqa: F403

__all__ = [*api.__all__, *result.__all__, *measurement.__all__, *readers.__all__, *psd.__all__, *decay.__all__, *synthetic.__all__]
