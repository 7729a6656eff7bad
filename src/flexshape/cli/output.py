"""What the command line writes: one JSON object on stdout, atomic CSV and JSON files."""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

import numpy as np
import typer

from flexshape.motion.jerk import profile_jerk

__all__ = ["emit_json", "jsonable", "result_dict", "write_csv", "write_json", "write_samples", "write_text", "write_trajectory"]

SAMPLE_COLUMNS = ("t", "position", "velocity", "acceleration", "jerk")


def jsonable(obj: Any) -> Any:
    """``obj`` with numpy types, paths and tuples made JSON-ready; non-finite floats become None.

    Examples
    --------
    >>> jsonable({"a": np.float64(1.5), "b": float("inf"), "c": (np.int64(2), Path("x"))})
    {'a': 1.5, 'b': None, 'c': [2, 'x']}
    """
    if isinstance(obj, dict):
        return {str(k): jsonable(x) for k, x in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(x) for x in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, (np.floating, float)):
        x = float(obj)
        return x if np.isfinite(x) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, Path):
        return str(obj)
    return obj


def emit_json(obj: Any) -> None:
    """Print ``obj`` as exactly one JSON object on stdout (``--json``)."""
    typer.echo(json.dumps(jsonable(obj), indent=2, sort_keys=False, allow_nan=False))


def result_dict(result: Any) -> dict[str, Any]:
    """A result object's record: its ``to_dict()``, else its ``as_dict()``."""
    for method in ("to_dict", "as_dict"):
        if hasattr(result, method):
            return dict(getattr(result, method)())
    return dict(vars(result))


@contextmanager
def _atomic(path: Path) -> Iterator[IO[str]]:
    """Open a temporary file beside ``path``; it replaces ``path`` only when the block succeeds."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", newline="") as fh:
            yield fh
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_csv(path: Path, header: Sequence[str], columns: np.ndarray) -> None:
    """Write ``columns`` (one row per sample) under a ``header`` line, atomically."""
    with _atomic(path) as fh:
        np.savetxt(fh, columns, delimiter=",", header=",".join(header), comments="", fmt="%.10g")


def write_json(path: Path, obj: Any) -> None:
    """Write ``obj`` as JSON, atomically."""
    with _atomic(path) as fh:
        fh.write(json.dumps(jsonable(obj)))


def write_samples(path: Path, sampled: Any) -> None:
    """Write a sampled profile's t, position, velocity, acceleration and jerk to ``.json`` or else CSV.

    The jerk is the derivative of the profile's acceleration inside its pieces
    (:func:`flexshape.motion.profile_jerk`).
    """
    jerk = profile_jerk(sampled.profile, sampled.t)
    if path.suffix.lower() == ".json":
        record = {name: getattr(sampled, name) for name in SAMPLE_COLUMNS[:-1]}
        write_json(path, {**record, "jerk": jerk})
    else:
        write_csv(path, SAMPLE_COLUMNS, np.column_stack([sampled.columns(), jerk]))


def write_trajectory(path: Path, sampled: Any) -> None:
    """Write a sampled multi-axis trajectory: the JointTrajectory-style record for ``.json``, else the wide CSV."""
    if path.suffix.lower() == ".json":
        write_json(path, sampled.joint_trajectory())
    else:
        write_csv(path, sampled.header(), sampled.columns())


def write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path``, atomically."""
    with _atomic(path) as fh:
        fh.write(text)
