"""The report's figures, drawn from a :class:`~flexshape.report.study.Study` and embedded as PNG.

Nothing here simulates or evaluates: each figure plots data the study holds.
"""

from __future__ import annotations

from dataclasses import dataclass

from flexshape.plots import figure_png_base64, plot_comparison, plot_optima, plot_residual_and_settling, plot_sensitivity, plot_sweep

__all__ = ["Figure", "bang_bang_figures", "basis_figures", "comparison_figures", "plant_figures", "response_figures"]

#: Where the thesis shows the responses at the optima of each basis.
_RESPONSE_FIGS = {"ramped-sinusoid": "4.14-4.23", "versine": "4.38-4.47"}
#: a_max values whose residual-and-settling figure the report shows (Figs. 4.32-4.34).
_PICKS = (30.0, 50.0, 75.0)


@dataclass(frozen=True)
class Figure:
    """A caption and its PNG, base64-encoded for a ``data:`` URL."""

    caption: str
    png_base64: str

    def __repr__(self) -> str:
        return f"Figure({self.caption!r}, {len(self.png_base64)} base64 chars)"


def _embed(fig, caption: str) -> Figure:
    return Figure(caption, figure_png_base64(fig))


def plant_figures(study) -> list[Figure]:
    """The modes over the configuration range (Fig. 3.4), when the plant has a configuration."""
    curve = study.plant.mode_curve
    if curve is None:
        return []
    return [_embed(curve.plot(), f"Configuration-dependent natural frequencies vs {curve.configuration_name} (Fig. 3.4)")]


def bang_bang_figures(study) -> list[Figure]:
    """Response and settling of the bang-bang benchmark (Figs. 4.5, 4.2)."""
    bb = study.bang_bang
    figs = _responses(study, [(bb.move, f"bang-bang, a_max = {bb.a_max:g} rad/s²", "Response to the bang-bang profile (Fig. 4.5)")])
    figs.append(_embed(bb.move.plot(), "Actuation and settling time on the vibrating output (Fig. 4.2)"))
    return figs


def _responses(study, moves) -> list[Figure]:
    """The plant's own response figure of each ``(move, title, caption)``, when the plant draws one."""
    drawer = study.plant.drawer
    if drawer is None:
        return [_embed(mv.plot(title=title), caption) for mv, title, caption in moves]
    modes = list(study.plant.modes_rad_s)
    return [_embed(drawer.plot_response(mv.response, modes_rad_s=modes, title=title), caption) for mv, title, caption in moves]


def basis_figures(study, basis_study) -> list[Figure]:
    """Optima vs a_max, sweep curves vs ρ, and residual with settling at a few a_max."""
    b = basis_study
    figs = [
        _embed(
            plot_optima(list(b.optima), list(b.thesis_rows), b.basis, study.bang_bang.metrics.total_move_time),
            "Settling, actuation and total move time at the optima vs a_max (Figs. 4.13 / 4.37)",
        )
    ]
    points = study.points_per_mode * len(study.plant.modes_rad_s)
    for fld, cap in (
        ("average_magnitude", f"Average spectral magnitude at the {points} frequency points vs ρ (Figs. 4.8-4.9 / 4.26-4.28)"),
        ("actuation_time", "Actuation time vs ρ (Figs. 4.10 / 4.29-4.31)"),
        ("total_move_time", "Total move time vs ρ (Figs. 4.11-4.12 / 4.35-4.36)"),
    ):
        figs.append(_embed(plot_sweep(study.results, b.basis, fld), cap))
    a_vals = [o.a_max for o in b.optima]
    for a in [a for a in _PICKS if a in a_vals] or a_vals[:3]:
        figs.append(
            _embed(
                plot_residual_and_settling(study.results, b.basis, a),
                f"Peak residual and settling time vs ρ at a_max = {a:g} (Figs. 4.32-4.34)",
            )
        )
    return figs


def response_figures(study, basis_study) -> tuple[str, list[Figure]]:
    """The thesis figure numbers and the ten-panel response at each optimum."""
    figs = _responses(
        study,
        [
            (
                mv,
                f"{basis_study.basis}, a_max = {o.a_max:g}, ρ = {o.rho:g}",
                f"Response at the optimum a_max = {o.a_max:g} rad/s², ρ = {o.rho:g}",
            )
            for o, mv in zip(basis_study.optima, basis_study.moves, strict=True)
        ],
    )
    return _RESPONSE_FIGS.get(basis_study.basis, ""), figs


def comparison_figures(comp) -> list[Figure]:
    """Total move time per family, and the sensitivity curves at the middle a_max."""
    figs = [_embed(plot_comparison(comp.comparison), "Total move time per family; markers: worst case over the plant variations")]
    if comp.sensitivity:
        span = max(abs(float(r) - 1.0) for c in comp.sensitivity for r in (c.ratios[0], c.ratios[-1]))
        figs.append(
            _embed(
                plot_sensitivity(list(comp.sensitivity), band=comp.matched_band),
                f"Residual vibration vs frequency error (±{span:.0%}) of every family at a_max = {comp.sensitivity_a_max:g} rad/s², "
                "% of the bang-bang's worst (sensitivity curves)",
            )
        )
    return figs
