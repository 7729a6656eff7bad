"""Numeric tables read from CSV files with a header row (profiles, logs)."""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from flexshape import validate as v

__all__ = ["read_columns"]


def read_columns(path: str | Path, required: Sequence[str], optional: Sequence[str] = (), *, what: str = "file") -> dict[str, np.ndarray]:
    """Read named numeric columns from a CSV with a header row.

    Lines starting with ``#`` are skipped; extra columns are ignored.  A
    missing required column, a non-numeric cell or a non-finite value in a
    required column raises :class:`InputError` naming the column and line.
    """
    path = Path(path)
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = [(n, row) for n, row in enumerate(csv.reader(fh), start=1) if row and not row[0].lstrip().startswith("#")]
    except OSError as exc:
        raise v.InputError(f"cannot read {what} {str(path)!r}: {exc.strerror}") from None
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
