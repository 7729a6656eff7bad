"""Numeric tables read from CSV files with a header row (profiles, logs)."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from flexshape import validate as v

__all__ = ["MAX_TABLE_BYTES", "read_columns", "read_text"]

#: Largest table or log read, bytes (about 30 minutes of a 3-axis log at 3.2 kHz is 50 MB).
MAX_TABLE_BYTES = 256 * 2**20


def read_text(path: str | Path, what: str = "file", max_bytes: int = MAX_TABLE_BYTES) -> str:
    """The UTF-8 text of ``path``, refusing with one line naming it: a missing or special file, a file above
    ``max_bytes``, a binary or UTF-16 file.  A UTF-8 byte-order mark (Excel's) is accepted and dropped.

    Examples
    --------
    >>> import tempfile
    >>> p = Path(tempfile.mkdtemp()) / "x.csv"
    >>> _ = p.write_bytes(b"\\xef\\xbb\\xbft,x\\n")
    >>> read_text(p)
    't,x\\n'
    """
    p = Path(path)
    try:
        if p.is_dir():
            raise v.InputError(f"{what} {str(p)!r} is a directory, not a file")
        if p.exists() and not p.is_file():
            raise v.InputError(f"{what} {str(p)!r} is not a regular file")
        size = p.stat().st_size
        if size > max_bytes:
            raise v.InputError(f"{what} {str(p)!r} is {size / 2**20:.0f} MB, above the bound {max_bytes / 2**20:.0f} MB read into memory")
        raw = p.read_bytes()
    except OSError as exc:
        raise v.InputError(f"cannot read {what} {str(p)!r}: {exc.strerror}") from None
    if raw[:2] in (b"\xff\xfe", b"\xfe\xff"):
        raise v.InputError(f"{what} {str(p)!r} is UTF-16 text; save it as UTF-8")
    if b"\x00" in raw[:65536]:
        raise v.InputError(f"{what} {str(p)!r} is a binary file, not text")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise v.InputError(f"{what} {str(p)!r} is not UTF-8 text (byte {exc.start})") from None
    return text[1:] if text.startswith("\ufeff") else text


def read_columns(path: str | Path, required: Sequence[str], optional: Sequence[str] = (), *, what: str = "file") -> dict[str, np.ndarray]:
    """Read named numeric columns from a CSV with a header row.

    Lines starting with ``#`` are skipped; extra columns are ignored.  A
    missing required column, a non-numeric cell or a non-finite value in a
    required column raises :class:`InputError` naming the column and line.
    """
    path = Path(path)
    text = read_text(path, what)
    fast = _fast_columns(text, required, optional)
    if fast is not None:
        return fast
    try:
        rows = [
            (n, row)
            for n, row in enumerate(csv.reader(io.StringIO(text, newline="")), start=1)
            if row and not row[0].lstrip().startswith("#")
        ]
    except csv.Error as exc:
        raise v.InputError(f"{what} {str(path)!r} is not a valid CSV ({exc})") from None
    if len(rows) < 3:
        raise v.InputError(f"{what} {str(path)!r} needs a header row and at least two data rows")
    header = [h.strip() for h in rows[0][1]]
    missing = [c for c in required if c not in header]
    if missing:
        raise v.InputError(f"{what} is missing column {missing[0]!r}; required columns: {', '.join(required)}")
    wanted = list(required) + [c for c in optional if c in header]
    cols: dict[str, list[float]] = {c: [] for c in wanted}
    for n, row in rows[1:]:
        for c in wanted:
            j = header.index(c)
            cell = row[j].strip() if j < len(row) else ""
            try:
                x = float(cell)
            except ValueError:
                raise v.InputError(f"{what} column {c!r} has a non-numeric value {cell!r} on line {n}") from None
            if c in required and not math.isfinite(x):
                raise v.InputError(f"{what} column {c!r} has a non-finite value on line {n}")
            cols[c].append(x)
    return {c: np.array(x) for c, x in cols.items()}


def _fast_columns(text: str, required: Sequence[str], optional: Sequence[str]) -> dict[str, np.ndarray] | None:
    """The columns by numpy's compiled reader (8 bytes a value), or None to take the checking path for its message."""
    lines = text.splitlines()
    k = next((i for i, line in enumerate(lines) if line.strip() and not line.lstrip().startswith("#")), None)
    if k is None or '"' in text:
        return None
    header = [h.strip() for h in lines[k].split(",")]
    wanted = list(required) + [c for c in optional if c in header]
    if any(c not in header for c in required) or len(set(header)) != len(header):
        return None
    try:
        data = np.loadtxt(
            io.StringIO(text), delimiter=",", comments="#", skiprows=k + 1, usecols=[header.index(c) for c in wanted], ndmin=2
        )
    except ValueError:
        return None
    if data.shape[0] < 2 or not np.isfinite(data[:, : len(required)]).all():
        return None
    return {c: np.ascontiguousarray(data[:, j]) for j, c in enumerate(wanted)}
