"""Content hashes: one stable SHA-256 of any JSON-like value (plant ids, sweep spec hashes)."""

from __future__ import annotations

import hashlib
import json
from typing import Any

import numpy as np

__all__ = ["content_hash"]


def content_hash(obj: Any) -> str:
    """SHA-256 of ``obj`` in canonical JSON (sorted keys, no spaces).

    Arrays and numpy scalars hash as their values, sets as sorted lists, and
    anything else JSON cannot write as its ``repr``.

    Examples
    --------
    >>> content_hash({"b": 1, "a": np.float64(2.0)}) == content_hash({"a": 2.0, "b": 1})
    True
    >>> len(content_hash([1, 2, 3]))
    64
    """
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"), default=_json_default)
    return hashlib.sha256(text.encode()).hexdigest()


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, (set, frozenset)):
        return sorted(obj)
    return repr(obj)
