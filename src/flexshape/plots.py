"""All plotting lives here; matplotlib is imported lazily with the Agg backend.

Every function returns the matplotlib ``Figure`` and, given ``path``, also
saves it there (PNG by default, any format matplotlib knows by extension).
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional, Sequence

import numpy as np

__all__ = ["plot_sensitivity", "plot_shaper"]


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _finish(fig, path: Optional[str | Path]):
    fig.tight_layout()
    if path is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=120)
    return fig


# --- peers (issue 5) ---


def plot_sensitivity(curves: Sequence, path: Optional[str | Path] = None, *, percent: bool = True, band: Optional[float] = 0.10, title: str = ""):
    """Classical sensitivity plot: residual vs ``omega / omega_design``, one line per curve.

    Parameters
    ----------
    curves : sequence of SensitivityCurve
        From :func:`flexshape.robustness.sensitivity_curve`; curves for
        different modes go in separate panels (grouped by design frequency).
    path : path, optional
        Where to save the figure.
    percent : bool
        Plot ``100 * normalized`` (% of the worst bang-bang residual) rather
        than the residual in rad/s^2.
    band : float, optional
        Shade ``1 +- band`` (the robustness band); ``None`` for no shading.
    """
    plt = _pyplot()
    designs = sorted({c.omega_design_rad_s for c in curves})
    fig, axes = plt.subplots(1, len(designs), figsize=(5.2 * len(designs), 3.8), squeeze=False)
    for ax, w0 in zip(axes[0], designs):
        for c in (c for c in curves if c.omega_design_rad_s == w0):
            ax.plot(c.ratios, 100 * c.normalized if percent else c.residual, label=c.label)
        if band:
            ax.axvspan(1 - band, 1 + band, color="0.9", zorder=0)
        ax.set_xlabel(f"omega / omega_design  (omega_design = {w0:.3g} rad/s)")
        ax.set_ylabel("residual, % of worst bang-bang" if percent else "residual acceleration, rad/s^2")
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8)
    if title:
        fig.suptitle(title)
    return _finish(fig, path)


def plot_shaper(shaper, path: Optional[str | Path] = None, *, omega_rad_s: Optional[float] = None, zeta: float = 0.0):
    """Impulse train (stems) and, given the design frequency, its V(omega) curve.

    Parameters
    ----------
    shaper : Shaper
        From :func:`flexshape.shapers.get_shaper` or :func:`~flexshape.shapers.convolve`.
    omega_rad_s : float, optional
        Design frequency; adds the percentage-vibration panel over 0 to 2 omega.
    zeta : float
        Damping ratio for the V(omega) panel.
    """
    from .shapers import residual_vibration

    plt = _pyplot()
    ncols = 1 if omega_rad_s is None else 2
    fig, axes = plt.subplots(1, ncols, figsize=(5.0 * ncols, 3.6), squeeze=False)
    ax = axes[0][0]
    ax.stem(shaper.times, shaper.amplitudes, basefmt=" ")
    ax.set_xlabel("time, s")
    ax.set_ylabel("impulse amplitude")
    ax.set_title(shaper.name)
    if omega_rad_s is not None:
        r = np.linspace(0.0, 2.0, 401)[1:]
        ax = axes[0][1]
        ax.plot(r, 100 * residual_vibration(shaper, r * omega_rad_s, zeta))
        ax.set_xlabel("omega / omega_design")
        ax.set_ylabel("residual vibration V, %")
        ax.grid(alpha=0.3)
    return _finish(fig, path)


# --- end peers (issue 5) ---
