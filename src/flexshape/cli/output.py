"""What the command line writes: one JSON object on stdout, atomic CSV and JSON files."""

from __future__ import annotations

import json
import os
import sys
import tempfile
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

import numpy as np
import typer

from flexshape.motion.jerk import profile_jerk
from flexshape.validate import InputError

__all__ = [
    "check_output",
    "emit_json",
    "failure_line",
    "jsonable",
    "result_dict",
    "write_csv",
    "write_json",
    "write_samples",
    "write_text",
    "write_trajectory",
]

_SQLITE_MAGIC = b"SQLite format 3\x00"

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


def show_progress(as_json: bool) -> bool:
    """Whether a command draws a progress bar: on a terminal only, and never with ``--json``."""
    return not as_json and sys.stderr.isatty()


def emit_json(obj: Any) -> None:
    """Print ``obj`` as exactly one JSON object on stdout (``--json``)."""
    typer.echo(json.dumps(jsonable(obj), indent=2, sort_keys=False, allow_nan=False))


def result_dict(result: Any) -> dict[str, Any]:
    """A result object's record: its ``to_dict()``, else its ``as_dict()``."""
    for method in ("to_dict", "as_dict"):
        if hasattr(result, method):
            return dict(getattr(result, method)())
    return dict(vars(result))


def check_output(path: Path, keep: Sequence[Path | None] = (), *, option: str = "-o") -> Path:
    """``path`` as a file to (over)write, refusing anything the user did not mean to destroy.

    Refused with one line: a directory, a path whose parent is a file, one of
    the run's inputs ``keep`` (e.g. ``--profile``), an SQLite file (a sweep
    store), or anything that is not a regular file.

    Examples
    --------
    >>> import tempfile
    >>> d = Path(tempfile.mkdtemp())
    >>> check_output(d)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    flexshape.validate.InputError: -o ... is a directory; give a file name
    """
    path = Path(path)
    if path.is_dir():
        raise InputError(f"{option} {path} is a directory; give a file name")
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise InputError(f"{option} {path}: {parent} is not a directory")
            break
    if not path.exists():
        return path
    if not path.is_file():
        raise InputError(f"{option} {path} is not a regular file; refusing to replace it")
    for other in keep:
        if other is not None and Path(other).exists() and path.samefile(other):
            raise InputError(f"{option} {path} is an input of this run; refusing to overwrite it")
    try:
        with path.open("rb") as fh:
            head = fh.read(len(_SQLITE_MAGIC))
    except OSError:
        head = b""
    if head == _SQLITE_MAGIC:
        raise InputError(f"{option} {path} is an SQLite file (a sweep store?); refusing to overwrite it")
    return path


def failure_line(exc: BaseException) -> str | None:
    """One line for an error of the file system, SQLite or a dependency, naming the file or the input.

    None for any other exception: that one is a bug in flexshape.

    Examples
    --------
    >>> failure_line(PermissionError(13, "Permission denied", "out/x.csv"))
    'out/x.csv: Permission denied'
    """
    import sqlite3

    if isinstance(exc, OSError) and exc.strerror:
        names = [str(n) for n in (exc.filename, exc.filename2) if n]
        return f"{' -> '.join(names) + ': ' if names else ''}{exc.strerror}"
    if isinstance(exc, sqlite3.Error):
        return f"SQLite: {exc}"
    if isinstance(exc, OverflowError):
        return f"a value is too large for the numerics ({exc})"
    if isinstance(exc, MemoryError):
        return "out of memory; use smaller inputs"
    if isinstance(exc, RecursionError):
        return "input nested too deeply"
    module = type(exc).__module__.split(".")[0]
    if module in {"ruckig", "highspy", "scipy", "numpy", "matplotlib", "distributed", "dask", "numba", "tomllib"}:
        return f"{module} failed: {' '.join(str(exc).split()) or type(exc).__name__}"
    return None


@contextmanager
def _atomic(path: Path, keep: Sequence[Path | None] = ()) -> Iterator[IO[str]]:
    """Open a temporary file beside ``path``; it replaces ``path`` only when the block succeeds."""
    check_output(path, keep)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise InputError(f"cannot write {path}: {exc.strerror}") from None
    try:
        with os.fdopen(fd, "w", newline="") as fh:
            yield fh
        os.replace(tmp, path)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise InputError(f"cannot write {path}: {exc.strerror}") from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_csv(path: Path, header: Sequence[str], columns: np.ndarray, *, keep: Sequence[Path | None] = ()) -> None:
    """Write ``columns`` (one row per sample) under a ``header`` line, atomically (never over one of ``keep``)."""
    with _atomic(path, keep) as fh:
        np.savetxt(fh, columns, delimiter=",", header=",".join(header), comments="", fmt="%.10g")


def write_json(path: Path, obj: Any, *, keep: Sequence[Path | None] = ()) -> None:
    """Write ``obj`` as JSON, atomically (never over one of ``keep``)."""
    with _atomic(path, keep) as fh:
        fh.write(json.dumps(jsonable(obj)))


def write_samples(path: Path, sampled: Any, *, keep: Sequence[Path | None] = ()) -> None:
    """Write a sampled profile's t, position, velocity, acceleration and jerk to ``.json`` or else CSV.

    The jerk is the derivative of the profile's acceleration inside its pieces
    (:func:`flexshape.motion.profile_jerk`).
    """
    jerk = profile_jerk(sampled.profile, sampled.t)
    if path.suffix.lower() == ".json":
        record = {name: getattr(sampled, name) for name in SAMPLE_COLUMNS[:-1]}
        write_json(path, {**record, "jerk": jerk}, keep=keep)
    else:
        write_csv(path, SAMPLE_COLUMNS, np.column_stack([sampled.columns(), jerk]), keep=keep)


def write_trajectory(path: Path, sampled: Any, *, keep: Sequence[Path | None] = ()) -> None:
    """Write a sampled multi-axis trajectory: the JointTrajectory-style record for ``.json``, else the wide CSV."""
    if path.suffix.lower() == ".json":
        write_json(path, sampled.joint_trajectory(), keep=keep)
    else:
        write_csv(path, sampled.header(), sampled.columns(), keep=keep)


def write_text(path: Path, text: str, *, keep: Sequence[Path | None] = ()) -> None:
    """Write ``text`` to ``path``, atomically (never over one of ``keep``)."""
    with _atomic(path, keep) as fh:
        fh.write(text)
