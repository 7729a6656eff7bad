"""Shared plumbing of the plotting modules: lazy matplotlib with the Agg backend, saving, embedding.

Every function returns the matplotlib ``Figure`` and, given ``path``, also saves it there.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["figure_png_base64"]


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _finish(fig, path: str | Path | None):
    fig.tight_layout()
    if path is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=120)
    return fig


def figure_png_base64(fig, dpi: int = 100) -> str:
    """The figure as a base64 PNG for embedding in HTML; closes the figure."""
    import base64
    import io

    plt = _pyplot()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode("ascii")
