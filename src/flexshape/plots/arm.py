"""The arm: its modes over the configuration, the ten-panel response, and the settling on |OB''|.

Every function returns the matplotlib ``Figure`` and, given ``path``, also saves it there.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from flexshape.plots._base import _finish, _pyplot

__all__ = ["plot_modes", "plot_response", "plot_settling"]


def plot_modes(curve, path: str | Path | None = None):
    """Natural frequencies against the plant's configuration, like Fig. 3.4.

    Parameters
    ----------
    curve : ModeCurve
        From :func:`flexshape.plants.base.mode_curve` (for the arm: over ``theta2``).
    path : str or Path, optional
        Where to save the figure.
    """
    plt = _pyplot()
    fig, axes = plt.subplots(2, 1, figsize=(6.5, 5.5), sharex=True)
    x = curve.configurations
    for k, ax in enumerate(axes):
        ax.plot(x, curve.frequencies_rad_s[:, k], "-", lw=1.5, label=r"Im $\lambda$")
        ax.plot(x, curve.natural_frequencies_rad_s[:, k], "--", lw=1.0, label=r"$|\lambda|$")
        ax.set_ylabel(rf"$\omega_{k + 1}$ (rad/s)")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    axes[-1].set_xlabel(curve.configuration_name)
    axes[0].set_title("Configuration-dependent natural frequencies (Fig. 3.4)")
    return _finish(fig, path)


def plot_response(
    sim, path: str | Path | None = None, *, gear_ratio: float = 5.0, modes_rad_s: Sequence[float] | None = None, title: str = ""
):
    """Ten-panel response figure of Figs. 4.5 / 4.14.

    [a] desired motor accelerations, [b] their spectrum (modes marked),
    [c, d] motor torques, [e, f] link positions desired (motor reference / r)
    vs actual, [g, h] motor positions desired vs actual, [i, j] link
    accelerations.

    Parameters
    ----------
    sim : SimulationResult
    path : str or Path, optional
    gear_ratio : float
        ``r``, to draw the desired link positions.
    modes_rad_s : sequence of float, optional
        Modes to mark on the spectrum.
    title : str
        Figure title.
    """
    from flexshape.shaping.spectra import fourier_transform

    plt = _pyplot()
    ref, t = sim.reference, sim.t
    fig, ax = plt.subplots(5, 2, figsize=(10, 11), sharex=False)
    ax = ax.ravel()
    for j, style in ((0, "-"), (1, "--")):
        ax[0].plot(t, ref.acceleration[:, j], style, lw=1, label=f"motor {j + 1}")
    w_top = 3.0 * max(modes_rad_s) if modes_rad_s is not None else 60.0
    omega = np.linspace(0.0, w_top, 600)
    for j, style in ((0, "-"), (1, "--")):
        ax[1].plot(omega, np.abs(fourier_transform(t, ref.acceleration[:, j], omega)), style, lw=1, label=f"motor {j + 1}")
    for w in modes_rad_s or ():
        ax[1].axvline(w, color="tab:red", lw=0.8, ls=":")
    for j in range(2):
        ax[2 + j].plot(t, sim.torque[:, j], lw=1)
        ax[4 + j].plot(t, ref.position[:, j] / gear_ratio, "k--", lw=1, label="desired")
        ax[4 + j].plot(t, sim.theta[:, j], lw=1, label="actual")
        ax[6 + j].plot(t, ref.position[:, j], "k--", lw=1, label="desired")
        ax[6 + j].plot(t, sim.theta[:, 2 + j], lw=1, label="actual")
        ax[8 + j].plot(t, sim.ddtheta[:, j], lw=1)
    labels = [
        (r"$\ddot\theta_{3,4,d}$ (rad/s$^2$)", "t (s)"),
        (r"$|F(\ddot\theta_{3,4,d})|$ (rad/s)", r"$\omega$ (rad/s)"),
        (r"$T_1$ (N m)", "t (s)"),
        (r"$T_2$ (N m)", "t (s)"),
        (r"$\theta_1$ (rad)", "t (s)"),
        (r"$\theta_2$ (rad)", "t (s)"),
        (r"$\theta_3$ (rad)", "t (s)"),
        (r"$\theta_4$ (rad)", "t (s)"),
        (r"$\ddot\theta_1$ (rad/s$^2$)", "t (s)"),
        (r"$\ddot\theta_2$ (rad/s$^2$)", "t (s)"),
    ]
    for k, (a, (yl, xl)) in enumerate(zip(ax, labels, strict=True)):
        a.set_ylabel(yl, fontsize=8)
        a.set_xlabel(xl, fontsize=8)
        a.set_title(f"[{'abcdefghij'[k]}]", fontsize=9, loc="left")
        a.grid(True, alpha=0.3)
        a.tick_params(labelsize=7)
        if k in (0, 1, 4, 5, 6, 7):
            a.legend(fontsize=7, loc="best")
    if title:
        fig.suptitle(title)
    return _finish(fig, path)


def plot_settling(
    t,
    endpoint_acceleration,
    profile_end_s: float,
    settling_time: float,
    threshold: float = 0.3,
    path: str | Path | None = None,
    *,
    title: str = "",
):
    """``|OB''|`` with the threshold, actuation and settling time marked (Fig. 4.2).

    Parameters
    ----------
    t, endpoint_acceleration : array_like
        Time (s) and ``|OB''|`` (m/s^2).
    profile_end_s : float
        End of actuation (s).
    settling_time : float
        s after ``profile_end_s``; ``inf`` if it did not settle.
    threshold : float
        m/s^2.
    """
    plt = _pyplot()
    t, a = np.asarray(t), np.asarray(endpoint_acceleration)
    fig, ax = plt.subplots(figsize=(8, 3.8))
    ax.plot(t, a, lw=1, label=r"$|\ddot{OB}|$")
    ax.axhline(threshold, color="tab:purple", ls="--", lw=1, label=f"threshold {threshold:g} m/s$^2$")
    t0 = float(t[0])
    ax.axvline(profile_end_s, color="k", lw=0.8)
    ax.annotate("", xy=(profile_end_s, 0.9 * a.max()), xytext=(t0, 0.9 * a.max()), arrowprops={"arrowstyle": "<->"})
    ax.text(0.5 * (t0 + profile_end_s), 0.92 * a.max(), f"actuation {profile_end_s - t0:.4f} s", ha="center", va="bottom", fontsize=8)
    if np.isfinite(settling_time):
        end = profile_end_s + settling_time
        ax.axvline(end, color="tab:green", lw=0.8)
        ax.annotate(
            "", xy=(end, 0.7 * a.max()), xytext=(profile_end_s, 0.7 * a.max()), arrowprops={"arrowstyle": "<->", "color": "tab:green"}
        )
        ax.text(
            0.5 * (profile_end_s + end),
            0.72 * a.max(),
            f"settling {settling_time:.4f} s",
            ha="center",
            va="bottom",
            fontsize=8,
            color="tab:green",
        )
    else:
        ax.text(0.98, 0.6, "not settled in the record", transform=ax.transAxes, ha="right", color="tab:red")
    ax.set_xlabel("t (s)")
    ax.set_ylabel(r"$|\ddot{OB}|$ (m/s$^2$)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(title or "Actuation and settling time (Fig. 4.2)")
    return _finish(fig, path)
