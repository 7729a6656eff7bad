"""Read accelerometer files: a generic CSV, Klipper's raw capture and Klipper's spectrum.

Every reader parses with :func:`numpy.loadtxt` (its C parser reads about two
million rows a second here) after checking the file against a stated bound, so
a wrong path never starts a long read.  The layouts, as Klipper writes them:

* raw capture (``ACCELEROMETER_MEASURE``, ``TEST_RESONANCES`` with
  ``OUTPUT=raw_data``): optional ``#``-comment lines (Klipper puts its chip
  statistics on a ``##`` line), then the header ``#time,accel_x,accel_y,accel_z``,
  then rows ``%.6f,%.6f,%.6f,%.6f`` - time in s, acceleration in mm/s^2;
* spectrum (``SHAPER_CALIBRATE`` / ``calibrate_shaper.py --csv``): the header
  ``freq,psd_x,psd_y,psd_z,psd_xyz``, optionally followed by ``shapers:`` and one
  column per fitted shaper, then rows with the frequency as ``%.1f`` Hz and
  each density as ``%.3e`` (mm/s^2)^2/Hz; the columns from ``shapers:`` on are ignored.
"""

from __future__ import annotations

import os
import re
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Union

import numpy as np

from flexshape.identify.measurement import Format, Measurement, Spectrum, TimeSeries, check_time_series
from flexshape.validate import InputError

__all__ = [
    "MAX_FILE_BYTES",
    "MAX_ROWS",
    "detect_format",
    "read_measurement",
    "read_csv",
    "read_klipper_raw",
    "read_klipper_psd",
]

MAX_FILE_BYTES = 512 * 2**20
"""Largest file a reader opens (512 MiB: about 13 million Klipper rows)."""
MAX_ROWS = 20_000_000
"""Most data rows a reader parses (an hour and three quarters at 3.2 kHz)."""
_HEADER_SCAN_LINES = 200
KLIPPER_RAW_COLUMNS = ("time", "accel_x", "accel_y", "accel_z")

PathLike = Union[str, "os.PathLike[str]"]


def _open_bounded(path: PathLike, max_bytes: int) -> Path:
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{p}: no such measurement file")
    size = p.stat().st_size
    if size == 0:
        raise InputError(f"{p}: the file is empty")
    if size > max_bytes:
        raise InputError(
            f"{p}: {size} bytes is over the {max_bytes} byte bound ({max_bytes / 2**20:.4g} MiB); split or decimate the record"
        )
    return p


def _header(p: Path) -> tuple[list[str], int, int]:
    """The column names, the header's 1-based line number and the number of ``#`` lines above the data."""
    last_comment: tuple[str, int] | None = None
    with p.open("r", encoding="utf-8", errors="replace") as fh:
        for lineno, raw in enumerate(fh, start=1):
            if lineno > _HEADER_SCAN_LINES:
                break
            line = raw.strip()
            if not line:
                continue
            if line.startswith("#"):
                last_comment = (line, lineno)
                continue
            tokens = [s.strip() for s in line.split(",")]
            if _numeric(tokens[0]):
                # data starts here: the header is the last comment line, if it names columns
                if last_comment is not None and "," in last_comment[0]:
                    return [s.strip() for s in last_comment[0].lstrip("#").split(",")], last_comment[1], lineno
                raise InputError(f"{p}: no header line naming the columns before the data at line {lineno}")
            return tokens, lineno, lineno + 1
    if last_comment is not None and "," in last_comment[0]:
        raise InputError(f"{p}: no data rows (the file holds a header only)")
    raise InputError(f"{p}: no header line naming the columns in the first {_HEADER_SCAN_LINES} lines")


def _numeric(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def detect_format(path: PathLike, *, max_bytes: int = MAX_FILE_BYTES) -> Format:
    """The layout of a measurement file, told from its header.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (d / "raw.csv").write_text("##rate=3200\\n#time,accel_x,accel_y,accel_z\\n0.0,1,2,3\\n")
    >>> detect_format(d / "raw.csv")
    <Format.KLIPPER_RAW: 'klipper_raw'>
    >>> _ = (d / "psd.csv").write_text("freq,psd_x,psd_y,psd_z,psd_xyz\\n5.0,1e-3,1e-3,1e-3,3e-3\\n")
    >>> detect_format(d / "psd.csv")
    <Format.KLIPPER_PSD: 'klipper_psd'>
    """
    names, _, _ = _header(_open_bounded(path, max_bytes))
    lowered = [n.lower() for n in names]
    if tuple(lowered[:4]) == KLIPPER_RAW_COLUMNS:
        return Format.KLIPPER_RAW
    if lowered[0] == "freq":
        return Format.KLIPPER_PSD
    return Format.CSV


def _load(p: Path, first_data_line: int, usecols: Sequence[int], max_rows: int) -> np.ndarray:
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # loadtxt's "input contained no data"; checked below
            data = np.loadtxt(
                p,
                delimiter=",",
                comments="#",
                skiprows=first_data_line - 1,
                usecols=tuple(usecols),
                ndmin=2,
                max_rows=max_rows + 1,
                dtype=float,
                encoding="utf-8",
            )
    except ValueError as exc:
        # numpy names the row it could not parse, counted from 0 at the first data row
        found = re.search(r"string '(.*)' to \w+ at row (\d+)", str(exc))
        if found is None:
            raise InputError(f"{p}: a value is not a number ({exc}); data starts at line {first_data_line}") from None
        what = "NaN or missing value" if found.group(1).strip() == "" else f"{found.group(1)!r} is not a number"
        raise InputError(f"{p}: {what} at line {first_data_line + int(found.group(2))}; drop or fill those rows") from None
    if data.shape[0] > max_rows:
        raise InputError(f"{p}: more than {max_rows} data rows, over the row bound; split or decimate the record")
    return data


def read_csv(
    path: PathLike,
    *,
    time_col: str = "t",
    columns: Sequence[str] | None = None,
    unit: str = "m/s^2",
    max_bytes: int = MAX_FILE_BYTES,
    max_rows: int = MAX_ROWS,
) -> TimeSeries:
    """Read a CSV with a time column (s) and acceleration columns.

    Parameters
    ----------
    path : path
    time_col : str
        The time column's name.
    columns : sequence of str, optional
        The acceleration columns; None takes every other numeric column.
    unit : str
        The acceleration unit, recorded on the result.
    max_bytes, max_rows : int
        Bounds checked before (size) and while (rows) reading.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "a.csv"
    >>> rows = "\\n".join(f"{i / 100:.2f},{np.sin(i / 3):.4f},ok" for i in range(100))
    >>> _ = p.write_text("t,ax,note\\n" + rows + "\\n")
    >>> read_csv(p)
    TimeSeries(samples=100, duration=0.99 s, rate=100 Hz, channels=['ax'], unit='m/s^2')
    """
    p = _open_bounded(path, max_bytes)
    names, header_line, first = _header(p)
    return _read_series(p, names, header_line, first, time_col, columns, unit, Format.CSV, max_rows)


def _read_series(
    p: Path,
    names: list[str],
    header_line: int,
    first: int,
    time_col: str,
    columns: Sequence[str] | None,
    unit: str,
    fmt: Format,
    max_rows: int,
) -> TimeSeries:
    if time_col not in names:
        raise InputError(f"{p}: wrong header at line {header_line}: no time column {time_col!r} among {names}")
    if columns is None:
        first_row = _first_data_row(p, first)
        columns = [n for i, n in enumerate(names) if n != time_col and i < len(first_row) and _numeric(first_row[i])]
        if not columns:
            raise InputError(f"{p}: wrong header at line {header_line}: no numeric acceleration column besides {time_col!r}")
    missing = [c for c in columns if c not in names]
    if missing:
        raise InputError(f"{p}: wrong header at line {header_line}: no column {missing[0]!r} among {names}")
    cols = [names.index(time_col)] + [names.index(c) for c in columns]
    data = _load(p, first, cols, max_rows)
    t = data[:, 0]
    chans = {c: data[:, i + 1] for i, c in enumerate(columns)}
    found = check_time_series(t, chans, source=str(p), first_data_line=first)
    return TimeSeries(t, chans, unit=unit, source=str(p), format=fmt, warnings=found)


def _first_data_row(p: Path, first: int) -> list[str]:
    with p.open("r", encoding="utf-8", errors="replace") as fh:
        for lineno, raw in enumerate(fh, start=1):
            if lineno >= first and raw.strip() and not raw.startswith("#"):
                return [s.strip() for s in raw.split(",")]
    raise InputError(f"{p}: no data rows (the file holds a header only)")


def read_klipper_raw(path: PathLike, *, max_bytes: int = MAX_FILE_BYTES, max_rows: int = MAX_ROWS) -> TimeSeries:
    """Read Klipper's raw accelerometer capture (``#time,accel_x,accel_y,accel_z``, mm/s^2).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "raw_data_x.csv"
    >>> rows = "\\n".join(f"{i / 3200:.6f},{np.sin(i / 5):.6f},0.000000,9810.000000" for i in range(640))
    >>> _ = p.write_text("##stats\\n#time,accel_x,accel_y,accel_z\\n" + rows + "\\n")
    >>> read_klipper_raw(p)
    TimeSeries(samples=640, duration=0.1997 s, rate=3200 Hz, channels=['accel_x', 'accel_y', 'accel_z'], unit='mm/s^2')
    """
    p = _open_bounded(path, max_bytes)
    names, header_line, first = _header(p)
    if tuple(n.lower() for n in names[:4]) != KLIPPER_RAW_COLUMNS:
        raise InputError(f"{p}: wrong header at line {header_line}: expected #time,accel_x,accel_y,accel_z, got {','.join(names)}")
    return _read_series(p, names, header_line, first, "time", list(names[1:4]), "mm/s^2", Format.KLIPPER_RAW, max_rows)


def read_klipper_psd(path: PathLike, *, max_bytes: int = MAX_FILE_BYTES, max_rows: int = MAX_ROWS) -> Spectrum:
    """Read Klipper's resonance spectrum (``freq,psd_x,psd_y,psd_z,psd_xyz``, (mm/s^2)^2/Hz).

    The columns from ``shapers:`` on (the fitted shapers' responses) are ignored.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "calibration_data_x.csv"
    >>> rows = "\\n".join(f"{f:.1f},1e-3,2e-3,3e-3,6e-3,,0.5" for f in np.arange(0, 200, 1.5625))
    >>> _ = p.write_text("freq,psd_x,psd_y,psd_z,psd_xyz,shapers:,zv(50.0)\\n" + rows + "\\n")
    >>> read_klipper_psd(p)
    Spectrum(bins=128, band=0-198.4 Hz, resolution=1.6 Hz, channels=['psd_x', 'psd_y', 'psd_z', 'psd_xyz'])
    """
    p = _open_bounded(path, max_bytes)
    names, header_line, first = _header(p)
    if not names or names[0].lower() != "freq":
        raise InputError(f"{p}: wrong header at line {header_line}: expected freq,psd_x,psd_y,psd_z,psd_xyz, got {','.join(names)}")
    stop = next((i for i, n in enumerate(names) if n.lower().startswith("shapers")), len(names))
    psd_names = names[1:stop]
    if not psd_names:
        raise InputError(f"{p}: wrong header at line {header_line}: no density column after freq")
    data = _load(p, first, list(range(stop)), max_rows)
    if data.shape[0] == 0:
        raise InputError(f"{p}: no data rows (the file holds a header only)")
    bad = ~np.isfinite(data).all(axis=1)
    if bad.any():
        raise InputError(f"{p}: NaN or missing value at line {first + int(np.flatnonzero(bad)[0])}; drop or fill those rows")
    f = data[:, 0]
    step = np.diff(f)
    if (step <= 0).any():
        i = int(np.flatnonzero(step <= 0)[0])
        raise InputError(f"{p}: frequency does not increase at line {first + i + 1} ({f[i + 1]:.6g} Hz after {f[i]:.6g} Hz)")
    return Spectrum(f, {n: data[:, i + 1] for i, n in enumerate(psd_names)}, unit="(mm/s^2)^2/Hz", source=str(p))


def read_measurement(
    path: PathLike,
    *,
    format: Format | None = None,
    time_col: str = "t",
    columns: Sequence[str] | None = None,
    max_bytes: int = MAX_FILE_BYTES,
    max_rows: int = MAX_ROWS,
) -> Measurement:
    """Read any supported file, its format told from the header unless ``format`` is given.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "psd.csv"
    >>> _ = p.write_text("freq,psd_xyz\\n" + "\\n".join(f"{f:.1f},1e-3" for f in range(100)) + "\\n")
    >>> read_measurement(p)
    Spectrum(bins=100, band=0-99 Hz, resolution=1 Hz, channels=['psd_xyz'])
    """
    fmt = format if format is not None else detect_format(path, max_bytes=max_bytes)
    if fmt is Format.KLIPPER_RAW:
        return read_klipper_raw(path, max_bytes=max_bytes, max_rows=max_rows)
    if fmt is Format.KLIPPER_PSD:
        return read_klipper_psd(path, max_bytes=max_bytes, max_rows=max_rows)
    return read_csv(path, time_col=time_col, columns=columns, max_bytes=max_bytes, max_rows=max_rows)
