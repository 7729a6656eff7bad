"""Input checks that fail with one clear line naming the bad value.

Every public entry point of flexshape validates its numeric inputs with these
helpers, so a bad value never becomes a silently wrong profile.  The CLI turns
:class:`InputError` into exit status 2 with the message and no traceback.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from typing import TypeVar

import numpy as np

__all__ = [
    "InputError",
    "finite",
    "positive",
    "nonnegative",
    "nonzero",
    "open_unit",
    "positive_int",
    "positive_array",
    "per_mode",
    "table_row",
]

T = TypeVar("T")


class InputError(ValueError):
    """A user-supplied value is out of its domain; the message names it."""


def finite(name: str, value: float) -> float:
    """Return ``value`` as float, or raise if it is NaN or infinite."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(x):
        raise InputError(f"{name} must be finite, got {x}")
    return x


def positive(name: str, value: float) -> float:
    """Return ``value`` if it is finite and > 0."""
    x = finite(name, value)
    if x <= 0.0:
        raise InputError(f"{name} must be > 0, got {x:g}")
    return x


def nonnegative(name: str, value: float) -> float:
    """Return ``value`` if it is finite and >= 0."""
    x = finite(name, value)
    if x < 0.0:
        raise InputError(f"{name} must be >= 0, got {x:g}")
    return x


def nonzero(name: str, value: float) -> float:
    """Return ``value`` if it is finite and not zero."""
    x = finite(name, value)
    if x == 0.0:
        raise InputError(f"{name} must be nonzero, got {x:g}")
    return x


def open_unit(name: str, value: float) -> float:
    """Return ``value`` if it lies in the open interval (0, 1)."""
    x = finite(name, value)
    if not 0.0 < x < 1.0:
        raise InputError(f"{name} must lie in (0, 1), got {x:g}")
    return x


def positive_int(name: str, value: int) -> int:
    """Return ``value`` if it is an integer >= 1."""
    if isinstance(value, bool) or not float(value).is_integer():
        raise InputError(f"{name} must be a positive integer, got {value!r}")
    n = int(value)
    if n < 1:
        raise InputError(f"{name} must be a positive integer, got {n}")
    return n


def positive_array(name: str, values: Iterable[float]) -> np.ndarray:
    """Return a 1-D float array whose entries are all finite and > 0."""
    arr = np.atleast_1d(np.asarray(values, dtype=float)).ravel()
    if arr.size == 0:
        raise InputError(f"{name} must not be empty")
    for x in arr:
        positive(name, x)
    return arr


def per_mode(
    name: str,
    value: float | Iterable[float],
    n: int,
    check: Callable[[str, float], float] | None = finite,
    *,
    broadcast: bool = True,
    noun: str = "value",
) -> np.ndarray:
    """``value`` as one checked float per mode: a scalar is repeated (when ``broadcast``).

    Parameters
    ----------
    name : str
        The option's name, for the error message.
    value : float or sequence of float
        One value for all ``n`` modes, or one per mode.
    n : int
        Number of modes.
    check : callable, optional
        Applied to each entry, e.g. :func:`positive`; None skips the check.
    broadcast : bool
        Accept a single value for several modes.
    noun : str
        What one entry is called in the message ("value", "weight").

    Examples
    --------
    >>> per_mode("zeta", 0.02, 3, nonnegative).tolist()
    [0.02, 0.02, 0.02]
    """
    arr = np.atleast_1d(np.asarray(value, dtype=float)).ravel()
    if broadcast and arr.size == 1:
        arr = np.full(n, arr[0])
    if arr.size != n:
        raise InputError(f"{name} needs one {noun} per mode ({n}), got {arr.size}")
    return arr if check is None else np.array([check(name, x) for x in arr])


def table_row(what: str, name: str, table: Mapping[str, T], options: Iterable[str] = ()) -> T:
    """The row ``name`` of a data table, refusing an unknown name, or an option the row does not list, with one line.

    Parameters
    ----------
    what : str
        What a row is, for the message ("profile family", "shaper").
    name : str
        The row's key.
    table : mapping
        The table.
    options : iterable of str
        The options given; the row lists those it takes in its ``options`` attribute.

    Examples
    --------
    >>> table_row("shape", "round", {"round": 1, "square": 4})
    1
    >>> table_row("shape", "oval", {"round": 1})
    Traceback (most recent call last):
    ...
    flexshape.validate.InputError: unknown shape 'oval'; choose from round
    """
    try:
        row = table[name]
    except (KeyError, TypeError):
        raise InputError(f"unknown {what} {name!r}; choose from {', '.join(table)}") from None
    unknown = sorted(set(options) - set(getattr(row, "options", ())))
    if unknown:
        raise InputError(f"{what} {name!r} does not take option(s) {', '.join(unknown)}")
    return row
