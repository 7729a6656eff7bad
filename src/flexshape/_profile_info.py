"""What a family records about a profile it built: :class:`ProfileInfo` and its piecewise form.

Re-exported by :mod:`flexshape.profile`; families subclass :class:`ProfileInfo`
with their own fields (all in SI units).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import numpy as np

__all__ = ["ProfileInfo", "PiecewiseInfo"]


def _plain(value: Any) -> Any:
    """``value`` with arrays as lists and numpy scalars as Python numbers (for JSON)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, tuple):
        return [_plain(x) for x in value]
    return value


@dataclass(frozen=True, eq=False)
class ProfileInfo:
    """What a family records about a profile it built; empty for bang-bang and trapezoid.

    Families subclass it with their own fields (all in SI units).

    Examples
    --------
    >>> ProfileInfo().to_dict()
    {}
    """

    def to_dict(self) -> dict[str, Any]:
        """The fields as plain Python values (arrays become lists)."""
        return {f.name: _plain(getattr(self, f.name)) for f in fields(self)}

    def __repr__(self) -> str:
        parts = []
        for f in fields(self):
            x = getattr(self, f.name)
            if isinstance(x, np.ndarray) or (isinstance(x, (list, tuple)) and len(x) > 4):
                x = f"<{np.size(x)} values>"
            elif isinstance(x, (float, np.floating)):
                x = f"{float(x):.6g}"
            parts.append(f"{f.name}={x}")
        return f"{type(self).__name__}({', '.join(parts)})"


@dataclass(frozen=True, eq=False, repr=False)
class PiecewiseInfo(ProfileInfo):
    """Info of a piecewise-polynomial profile that records its acceleration breaks.

    Attributes
    ----------
    breaks : ndarray
        Times in s where the acceleration's polynomial piece changes.
    """

    breaks: np.ndarray
