"""Shared plumbing of the plotting modules: lazy matplotlib with the Agg backend, saving, embedding.

Every function returns the matplotlib ``Figure`` and, given ``path``, also saves it there.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from flexshape.validate import InputError

__all__ = ["PLOT_SUFFIXES", "check_plot_path", "figure_png_base64"]

#: The file kinds a plot is written as, by the name's extension.
PLOT_SUFFIXES = (".png", ".pdf", ".svg")


def check_plot_path(path: str | Path) -> Path:
    """``path`` as a plot file name, refusing a directory, a name without a known extension, or an existing non-plot file.

    Examples
    --------
    >>> check_plot_path("fig.png").name
    'fig.png'
    >>> check_plot_path("modes")
    Traceback (most recent call last):
    ...
    flexshape.validate.InputError: --plot 'modes' needs a file name ending .png, .pdf or .svg
    """
    p = Path(path)
    if p.is_dir():
        raise InputError(f"--plot {str(p)!r} is a directory; give a file name ending .png, .pdf or .svg")
    if p.suffix.lower() not in PLOT_SUFFIXES:
        raise InputError(f"--plot {str(p)!r} needs a file name ending .png, .pdf or .svg")
    if p.exists() and not p.is_file():
        raise InputError(f"--plot {str(p)!r} is not a regular file")
    return p


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _finish(fig, path: str | Path | None):
    fig.tight_layout()
    if path is not None:
        _save_atomic(fig, check_plot_path(path))
        _pyplot().close(fig)  # saved: pyplot lets it go (the returned figure still draws and saves)
    return fig


def _save_atomic(fig, path: Path) -> None:
    """Save beside ``path`` and rename, so a failed save never leaves a torn or empty file."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix, dir=path.parent)
    except OSError as exc:
        raise InputError(f"cannot write the plot {path}: {exc.strerror}") from None
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=120, format=path.suffix[1:].lower())
        os.replace(tmp, path)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise InputError(f"cannot write the plot {path}: {exc.strerror}") from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def figure_png_base64(fig, dpi: int = 100) -> str:
    """The figure as a base64 PNG for embedding in HTML; closes the figure."""
    import base64
    import io

    plt = _pyplot()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode("ascii")
