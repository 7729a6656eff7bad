"""The study: sweep metrics vs ρ, the optima vs a_max, and the family comparison.

Every function returns the matplotlib ``Figure`` and, given ``path``, also saves it there.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from flexshape.plots._base import _finish, _pyplot

__all__ = ["plot_comparison", "plot_optima", "plot_residual_and_settling", "plot_sweep"]


_SWEEP_FIELDS = {
    "average_magnitude": "average |A(ω)| at the points (rad/s)",
    "actuation_time": "actuation time (s)",
    "total_move_time": "total move time (s)",
    "settling_time": "settling time (s)",
    "peak_residual_acceleration": "peak residual |OB''| (m/s²)",
}


def plot_sweep(
    results, basis: str, field: str, a_max_values: Sequence[float] | None = None, path: str | Path | None = None, title: str = ""
):
    """One stored sweep metric against ρ, a curve per a_max (Figs. 4.8-4.12, 4.26-4.31, 4.35-4.36).

    Parameters
    ----------
    results : structured ndarray
        From :func:`flexshape.study.sweep.optima.load_results`.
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


def plot_residual_and_settling(results, basis: str, a_max: float, path: str | Path | None = None):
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


def plot_optima(optima, thesis=None, basis: str = "", bang_bang_total: float | None = None, path: str | Path | None = None):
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
            ax.plot(
                [t.a_max for t in rows],
                [getattr(t, attr) for t in rows],
                "s--",
                color=color,
                alpha=0.6,
                label=f"{attr.replace('_', ' ')} (thesis)",
            )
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


def plot_comparison(comparison, path: str | Path | None = None):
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
        ax.bar(x, np.where(np.isfinite(nominal), nominal, top), width, color=color, label=f"a_max {a:g}", hatch=None, edgecolor="none")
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
