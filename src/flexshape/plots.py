"""All plotting lives here; matplotlib is imported lazily with the Agg backend.

Every function returns the matplotlib ``Figure`` and, given ``path``, also
saves it there (PNG by default, any format matplotlib knows by extension).
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional, Sequence

import numpy as np

__all__ = ["plot_profiles", "plot_basis"]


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


# --- profiles (issue 2) ---


def _mark_modes(ax, modes_rad_s: Sequence[float], band: Optional[float]) -> None:
    for k, w in enumerate(modes_rad_s):
        ax.axvline(w, color="tab:red", lw=0.8, ls="--", label="mode" if k == 0 else None)
        if band:
            ax.axvspan(w * (1 - band), w * (1 + band), color="tab:red", alpha=0.12, label="band" if k == 0 else None)


def plot_profiles(
    profiles: Sequence,
    labels: Optional[Sequence[str]] = None,
    modes_rad_s: Optional[Sequence[float]] = None,
    band: Optional[float] = None,
    omega_max_rad_s: Optional[float] = None,
    path: Optional[str | Path] = None,
):
    """Acceleration, velocity, position and spectrum of one or more profiles overlaid.

    Follows Figs. 2.2-2.3 / 4.6-4.7 / 4.24-4.25: the time histories on the
    left, ``|A(omega)|`` on a log scale on the right with the modes and their
    bands marked, so two values of ``rho`` can be compared at a glance.
    """
    from .spectra import profile_spectrum

    plt = _pyplot()
    labels = list(labels) if labels is not None else [p.kind for p in profiles]
    fig = plt.figure(figsize=(11, 7))
    grid = fig.add_gridspec(3, 2)
    ax_a, ax_v, ax_p = (fig.add_subplot(grid[i, 0]) for i in range(3))
    ax_s = fig.add_subplot(grid[:, 1])
    top = omega_max_rad_s or (2.5 * max(modes_rad_s) if modes_rad_s else 60.0)
    omega = np.linspace(top / 2000, top, 2000)
    for prof, label in zip(profiles, labels):
        t = np.linspace(0.0, prof.duration, 2000)
        pt = prof.at(t)
        ax_a.plot(t, pt.acceleration, label=label)
        ax_v.plot(t, pt.velocity)
        ax_p.plot(t, pt.position)
        ax_s.semilogy(omega, np.abs(profile_spectrum(prof, omega)) + 1e-12, label=label)
    ax_a.set_ylabel("acceleration (rad/s²)")
    ax_v.set_ylabel("velocity (rad/s)")
    ax_p.set_ylabel("position (rad)")
    ax_p.set_xlabel("time (s)")
    ax_a.legend(fontsize=8)
    if modes_rad_s:
        _mark_modes(ax_s, modes_rad_s, band)
    ax_s.set_xlabel("ω (rad/s)")
    ax_s.set_ylabel("|A(ω)| (rad/s)")
    ax_s.set_title("spectrum of the acceleration")
    ax_s.legend(fontsize=8)
    for ax in (ax_a, ax_v, ax_p, ax_s):
        ax.grid(alpha=0.3)
    return _finish(fig, path)


def plot_basis(basis, count: int = 4, path: Optional[str | Path] = None):
    """The first ``count`` harmonics, each normalised to unit peak (Figs. 2.2, 2.3)."""
    plt = _pyplot()
    tau = np.linspace(0.0, 1.0, 1001)
    phi = basis.phi(tau)[:, :count]
    fig, ax = plt.subplots(figsize=(6, 4))
    for l in range(phi.shape[1]):
        ax.plot(tau, phi[:, l] / np.max(np.abs(phi[:, l])), label=f"l = {l + 1}")
    ax.set_xlabel("τ = t / T_f")
    ax.set_ylabel("Φ_l / max|Φ_l|")
    ax.set_title(f"first {phi.shape[1]} {basis.name} harmonics")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _finish(fig, path)
