"""Responses of the linear plants (modal, state-space): their signals stacked over time."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from flexshape.plots._base import _finish, _pyplot

__all__ = ["plot_signals"]


def plot_signals(
    t,
    signals: Mapping[str, np.ndarray],
    profile_end_s: float,
    path: str | Path | None = None,
    *,
    threshold: float | None = None,
    title: str = "",
):
    """One panel per signal against time, the end of the move marked; the last panel shows ``threshold``.

    Parameters
    ----------
    t : array_like
        Time, s.
    signals : mapping of str to array_like
        Panel label (with its unit) to the signal at ``t``.
    profile_end_s : float
        When the reference stops, s.
    threshold : float, optional
        Settling level drawn (at +-threshold) on the last panel.
    """
    plt = _pyplot()
    t = np.asarray(t)
    fig, axes = plt.subplots(len(signals), 1, figsize=(8, 1.0 + 1.9 * len(signals)), sharex=True, squeeze=False)
    for ax, (label, y) in zip(axes[:, 0], signals.items(), strict=True):
        ax.plot(t, np.asarray(y), lw=1)
        ax.axvline(profile_end_s, color="k", lw=0.8)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(True, alpha=0.3)
        ax.tick_params(labelsize=7)
    if threshold is not None:
        last = axes[-1, 0]
        for sign in (1, -1):
            last.axhline(sign * threshold, color="tab:purple", ls="--", lw=1)
    axes[-1, 0].set_xlabel("t (s)")
    if title:
        fig.suptitle(title)
    return _finish(fig, path)
