"""All plotting lives here; matplotlib is imported lazily with the Agg backend.

Every function returns the matplotlib ``Figure`` and, given ``path``, also
saves it there (PNG by default, any format matplotlib knows by extension).
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional, Sequence

import numpy as np

__all__ = [
    "plot_profiles",
    "plot_modes",
    "plot_response",
    "plot_settling",
    "plot_sweep",
    "plot_residual_and_settling",
    "plot_optima",
    "figure_png_base64",
    "plot_sensitivity",
    "plot_shaper",
    "plot_comparison",
]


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
    from flexshape.shaping.spectra import profile_spectrum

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


# --- robot (issue 3) ---


def plot_modes(result, path: Optional[str | Path] = None):
    """Closed-loop natural frequencies vs link 2 angle, like Fig. 3.4.

    Parameters
    ----------
    result : ModeResult
        From :func:`flexshape.modes.robot_modes` over a range of ``theta2``.
    path : str or Path, optional
        Where to save the figure.
    """
    plt = _pyplot()
    fig, axes = plt.subplots(2, 1, figsize=(6.5, 5.5), sharex=True)
    for k, ax in enumerate(axes):
        ax.plot(result.theta2, result.modes_rad_s[:, k], "-", lw=1.5, label=r"Im $\lambda$")
        ax.plot(result.theta2, result.magnitudes_rad_s[:, k], "--", lw=1.0, label=r"$|\lambda|$")
        ax.set_ylabel(rf"$\omega_{k + 1}$ (rad/s)")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    axes[-1].set_xlabel(r"$\theta_2$ (rad)")
    axes[0].set_title("Configuration-dependent natural frequencies (Fig. 3.4)")
    return _finish(fig, path)


def plot_response(sim, path: Optional[str | Path] = None, *, gear_ratio: float = 5.0, modes_rad_s: Optional[Sequence[float]] = None, title: str = ""):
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
        (r"$\ddot\theta_{3,4,d}$ (rad/s$^2$)", "t (s)"), (r"$|F(\ddot\theta_{3,4,d})|$ (rad/s)", r"$\omega$ (rad/s)"),
        (r"$T_1$ (N m)", "t (s)"), (r"$T_2$ (N m)", "t (s)"),
        (r"$\theta_1$ (rad)", "t (s)"), (r"$\theta_2$ (rad)", "t (s)"),
        (r"$\theta_3$ (rad)", "t (s)"), (r"$\theta_4$ (rad)", "t (s)"),
        (r"$\ddot\theta_1$ (rad/s$^2$)", "t (s)"), (r"$\ddot\theta_2$ (rad/s$^2$)", "t (s)"),
    ]
    for k, (a, (yl, xl)) in enumerate(zip(ax, labels)):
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


def plot_settling(t, endpoint_acceleration, profile_end_s: float, settling_time: float, threshold: float = 0.3,
                  path: Optional[str | Path] = None, *, title: str = ""):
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
    ax.annotate("", xy=(profile_end_s, 0.9 * a.max()), xytext=(t0, 0.9 * a.max()), arrowprops=dict(arrowstyle="<->"))
    ax.text(0.5 * (t0 + profile_end_s), 0.92 * a.max(), f"actuation {profile_end_s - t0:.4f} s", ha="center", va="bottom", fontsize=8)
    if np.isfinite(settling_time):
        end = profile_end_s + settling_time
        ax.axvline(end, color="tab:green", lw=0.8)
        ax.annotate("", xy=(end, 0.7 * a.max()), xytext=(profile_end_s, 0.7 * a.max()), arrowprops=dict(arrowstyle="<->", color="tab:green"))
        ax.text(0.5 * (profile_end_s + end), 0.72 * a.max(), f"settling {settling_time:.4f} s", ha="center", va="bottom", fontsize=8, color="tab:green")
    else:
        ax.text(0.98, 0.6, "not settled in the record", transform=ax.transAxes, ha="right", color="tab:red")
    ax.set_xlabel("t (s)")
    ax.set_ylabel(r"$|\ddot{OB}|$ (m/s$^2$)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(title or "Actuation and settling time (Fig. 4.2)")
    return _finish(fig, path)


# --- sweeps and report (issue 4) ---

_SWEEP_FIELDS = {
    "average_magnitude": "average |A(ω)| at the points (rad/s)",
    "actuation_time": "actuation time (s)",
    "total_move_time": "total move time (s)",
    "settling_time": "settling time (s)",
    "peak_residual_acceleration": "peak residual |OB''| (m/s²)",
}


def plot_sweep(results, basis: str, field: str, a_max_values: Optional[Sequence[float]] = None, path: Optional[str | Path] = None, title: str = ""):
    """One stored sweep metric against ρ, a curve per a_max (Figs. 4.8-4.12, 4.26-4.31, 4.35-4.36).

    Parameters
    ----------
    results : structured ndarray
        From :func:`flexshape.optimum.load_results`.
    basis : str
    field : str
        A key of ``_SWEEP_FIELDS``.
    a_max_values : sequence of float, optional
        Which curves to draw (default: all).
    """
    plt = _pyplot()
    rows = results[(results["basis"] == basis) & (results["status"] == "ok")]
    a_all = np.unique(rows["a_max"])
    chosen = a_all if a_max_values is None else [a for a in a_all if np.any(np.isclose(a, a_max_values))]
    fig, ax = plt.subplots(figsize=(7, 4.2))
    cmap = plt.get_cmap("viridis")
    for k, a in enumerate(chosen):
        sel = rows[rows["a_max"] == a]
        order = np.argsort(sel["rho"])
        y = np.where(np.isfinite(sel[field][order]), sel[field][order], np.nan)
        ax.plot(sel["rho"][order], y, lw=1.2, color=cmap(k / max(1, len(chosen) - 1)), label=f"{a:g} rad/s²")
    ax.set_xlabel("ρ")
    ax.set_ylabel(_SWEEP_FIELDS.get(field, field))
    ax.set_title(title or f"{basis}: {_SWEEP_FIELDS.get(field, field)} vs ρ")
    if field == "average_magnitude":
        ax.set_yscale("log")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2, title="a_max", title_fontsize=7)
    return _finish(fig, path)


def plot_residual_and_settling(results, basis: str, a_max: float, path: Optional[str | Path] = None):
    """Peak residual acceleration and settling time vs ρ at one a_max (Figs. 4.32-4.34)."""
    plt = _pyplot()
    rows = results[(results["basis"] == basis) & (results["status"] == "ok") & np.isclose(results["a_max"], a_max)]
    rows = rows[np.argsort(rows["rho"])]
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(rows["rho"], rows["peak_residual_acceleration"], color="tab:blue", label="peak residual")
    ax.set_xlabel("ρ")
    ax.set_ylabel("peak residual |OB''| (m/s²)", color="tab:blue")
    ax2 = ax.twinx()
    settling = np.where(np.isfinite(rows["settling_time"]), rows["settling_time"], np.nan)
    ax2.plot(rows["rho"], settling, color="tab:orange", label="settling time")
    ax2.set_ylabel("settling time (s)", color="tab:orange")
    ax.set_title(f"{basis}, a_max = {a_max:g} rad/s²")
    ax.grid(alpha=0.3)
    return _finish(fig, path)


def plot_optima(optima, thesis=None, basis: str = "", bang_bang_total: Optional[float] = None, path: Optional[str | Path] = None):
    """Actuation, settling and total move time at the optimal ρ vs a_max (Figs. 4.13, 4.37).

    ``thesis`` rows (Tables 4.1/4.2) are drawn dashed beside the simulation.
    """
    plt = _pyplot()
    ours = sorted((o for o in optima if o.basis == basis), key=lambda o: o.a_max)
    fig, ax = plt.subplots(figsize=(7, 4.2))
    a = [o.a_max for o in ours]
    for attr, color in (("total_move_time", "k"), ("actuation_time", "tab:blue"), ("settling_time", "tab:orange")):
        ax.plot(a, [getattr(o, attr) for o in ours], "o-", color=color, label=f"{attr.replace('_', ' ')} (simulation)")
        if thesis:
            rows = sorted(thesis, key=lambda t: t.a_max)
            ax.plot([t.a_max for t in rows], [getattr(t, attr) for t in rows], "s--", color=color, alpha=0.6, label=f"{attr.replace('_', ' ')} (thesis)")
    title = f"{basis}: times at the optimal ρ"
    if bang_bang_total is not None:
        top = max([o.total_move_time for o in ours] + [t.total_move_time for t in (thesis or [])])
        if bang_bang_total <= 2 * top:
            ax.axhline(bang_bang_total, color="tab:red", ls=":", label=f"bang-bang total {bang_bang_total:.2f} s")
        else:  # off scale: say it rather than squash the curves
            title += f" (bang-bang total {bang_bang_total:.2f} s, off scale)"
    ax.set_xlabel("a_max (rad/s²)")
    ax.set_ylabel("time (s)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return _finish(fig, path)


def figure_png_base64(fig, dpi: int = 100) -> str:
    """The figure as a base64 PNG for embedding in HTML; closes the figure."""
    import base64
    import io

    plt = _pyplot()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode("ascii")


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
    from flexshape.families.shapers import residual_vibration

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


# --- family comparison (issue 5) ---


def plot_comparison(comparison, path: Optional[str | Path] = None):
    """Total move time of every family at each a_max, nominal (bars) and worst case (markers).

    Unsettled moves (infinite total) are drawn as hatched bars at the top of the axis.
    """
    plt = _pyplot()
    families = list(dict.fromkeys(r.family for r in comparison.results))
    a_vals = sorted({r.a_max for r in comparison.results})
    width = 0.8 / len(a_vals)
    finite = [x for r in comparison.results for x in (r.total_move_time, r.worst_case_total_move_time) if np.isfinite(x)]
    top = 1.15 * max(finite) if finite else 1.0
    fig, ax = plt.subplots(figsize=(max(8, 0.9 * len(families)), 4.5))
    cmap = plt.get_cmap("viridis")
    for j, a in enumerate(a_vals):
        rows = {r.family: r for r in comparison.at(a)}
        x = np.arange(len(families)) + (j - (len(a_vals) - 1) / 2) * width
        nominal = np.array([rows[f].total_move_time if f in rows else np.nan for f in families])
        worst = np.array([rows[f].worst_case_total_move_time if f in rows else np.nan for f in families])
        color = cmap(j / max(1, len(a_vals) - 1))
        ax.bar(x, np.where(np.isfinite(nominal), nominal, top), width, color=color, label=f"a_max {a:g}",
               hatch=None, edgecolor="none")
        unsettled = ~np.isfinite(nominal)
        if np.any(unsettled):
            ax.bar(x[unsettled], np.full(unsettled.sum(), top), width, color="none", edgecolor="tab:red", hatch="//")
        ax.plot(x, np.where(np.isfinite(worst), worst, top), "v", color="k", ms=4, label="worst case" if j == 0 else None)
    ax.set_xticks(np.arange(len(families)))
    ax.set_xticklabels(families, rotation=30, ha="right")
    ax.set_ylim(0, top)
    ax.set_ylabel("total move time (s)")
    ax.set_title("every family on the same robot and move (hatched: not settled in the window)")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    return _finish(fig, path)
