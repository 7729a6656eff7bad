"""The report's figures, drawn from a :class:`~flexshape.report.study.Study` and embedded as PNG.

Nothing here simulates or evaluates: each figure plots data the study holds.
Each section function returns :class:`Drawing` s, a plotting call and its
caption; :func:`draw_all` turns them into :class:`Figure` s, in worker
processes when there are several cores (matplotlib draws on one, and the
report's 39 figures took half of its time).  A figure is the same PNG either way.
"""

from __future__ import annotations

import pickle
from collections.abc import Callable, Sequence
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from typing import Any

from flexshape._processes import process_pool  # the sweep's workers: clean, Ctrl-C left to us, gone with us
from flexshape.plots import figure_png_base64, plot_comparison, plot_optima, plot_residual_and_settling, plot_sensitivity, plot_sweep
from flexshape.validate import InputError

__all__ = [
    "Drawing",
    "Figure",
    "bang_bang_figures",
    "basis_figures",
    "comparison_figures",
    "draw_all",
    "plant_figures",
    "response_figures",
]

#: Where the thesis shows the responses at the optima of each basis.
_RESPONSE_FIGS = {"ramped-sinusoid": "4.14-4.23", "versine": "4.38-4.47"}
#: a_max values whose residual-and-settling figure the report shows (Figs. 4.32-4.34).
_PICKS = (30.0, 50.0, 75.0)
#: Fewest figures worth starting worker processes for (each worker's start costs about a figure).
POOL_MIN_FIGURES = 8


@dataclass(frozen=True)
class Figure:
    """A caption and its PNG, base64-encoded for a ``data:`` URL."""

    caption: str
    png_base64: str

    def __repr__(self) -> str:
        return f"Figure({self.caption!r}, {len(self.png_base64)} base64 chars)"


@dataclass(frozen=True)
class Drawing:
    """A figure still to draw: ``draw(*args, **kwargs)`` returns a matplotlib figure; picklable for a worker."""

    draw: Callable[..., Any]
    caption: str
    args: tuple = ()
    kwargs: dict = field(default_factory=dict)

    def figure(self) -> Figure:
        """Draw it here."""
        return Figure(self.caption, figure_png_base64(self.draw(*self.args, **self.kwargs)))


def _png(drawing: Drawing) -> Figure:
    return drawing.figure()


def _picklable(drawing: Drawing) -> bool:
    try:
        pickle.dumps(drawing)
    except (pickle.PickleError, TypeError, AttributeError):  # e.g. data holding a Profile, whose evaluator is a closure
        return False
    return True


def draw_all(drawings: Sequence[Drawing], workers: int = 1) -> list[Figure]:
    """Every drawing's figure, in order: in ``workers`` processes when there are at least :data:`POOL_MIN_FIGURES`.

    A drawing that cannot be pickled is drawn here, while the workers draw the rest.

    Examples
    --------
    >>> from flexshape.families.elementary import bang_bang
    >>> [f.caption for f in draw_all([Drawing(bang_bang(6.0, 6.0).plot, "bang-bang")])]
    ['bang-bang']
    """
    if workers <= 1 or len(drawings) < POOL_MIN_FIGURES:
        return [d.figure() for d in drawings]
    away = [i for i, d in enumerate(drawings) if _picklable(d)]
    if not away:
        return [d.figure() for d in drawings]
    out: list[Figure | None] = [None] * len(drawings)
    try:
        with process_pool(min(workers, len(away))) as pool:
            futures = {pool.submit(_png, drawings[i]): i for i in away}
            for i in sorted(set(range(len(drawings))) - set(away)):
                out[i] = drawings[i].figure()  # here, while the workers draw the rest
            for future, i in futures.items():
                out[i] = future.result()
    except BrokenProcessPool:
        raise InputError("a process drawing the report's figures died (killed or out of memory); try --workers 1") from None
    return [f for f in out if f is not None]


def plant_figures(study) -> list[Drawing]:
    """The modes over the configuration range (Fig. 3.4), when the plant has a configuration."""
    curve = study.plant.mode_curve
    if curve is None:
        return []
    return [Drawing(curve.plot, f"Configuration-dependent natural frequencies vs {curve.configuration_name} (Fig. 3.4)")]


def bang_bang_figures(study) -> list[Drawing]:
    """Response and settling of the bang-bang benchmark (Figs. 4.5, 4.2)."""
    bb = study.bang_bang
    figs = _responses(study, [(bb.move, f"bang-bang, a_max = {bb.a_max:g} rad/s²", "Response to the bang-bang profile (Fig. 4.5)")])
    figs.append(Drawing(bb.move.plot, "Actuation and settling time on the vibrating output (Fig. 4.2)"))
    return figs


def _responses(study, moves) -> list[Drawing]:
    """The plant's own response figure of each ``(move, title, caption)``, when the plant draws one."""
    drawer = study.plant.drawer
    if drawer is None:
        return [Drawing(mv.plot, caption, kwargs={"title": title}) for mv, title, caption in moves]
    modes = list(study.plant.modes_rad_s)
    return [Drawing(drawer.plot_response, caption, (mv.response,), {"modes_rad_s": modes, "title": title}) for mv, title, caption in moves]


def basis_figures(study, basis_study) -> list[Drawing]:
    """Optima vs a_max, sweep curves vs ρ, and residual with settling at a few a_max."""
    b = basis_study
    figs = [
        Drawing(
            plot_optima,
            "Settling, actuation and total move time at the optima vs a_max (Figs. 4.13 / 4.37)",
            (list(b.optima), list(b.thesis_rows), b.basis, study.bang_bang.metrics.total_move_time),
        )
    ]
    points = study.points_per_mode * len(study.plant.modes_rad_s)
    for fld, cap in (
        ("average_magnitude", f"Average spectral magnitude at the {points} frequency points vs ρ (Figs. 4.8-4.9 / 4.26-4.28)"),
        ("actuation_time", "Actuation time vs ρ (Figs. 4.10 / 4.29-4.31)"),
        ("total_move_time", "Total move time vs ρ (Figs. 4.11-4.12 / 4.35-4.36)"),
    ):
        figs.append(Drawing(plot_sweep, cap, (study.results, b.basis, fld)))
    a_vals = [o.a_max for o in b.optima]
    for a in [a for a in _PICKS if a in a_vals] or a_vals[:3]:
        figs.append(
            Drawing(
                plot_residual_and_settling,
                f"Peak residual and settling time vs ρ at a_max = {a:g} (Figs. 4.32-4.34)",
                (study.results, b.basis, a),
            )
        )
    return figs


def response_figures(study, basis_study) -> tuple[str, list[Drawing]]:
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


def comparison_figures(comp) -> list[Drawing]:
    """Total move time per family, and the sensitivity curves at the middle a_max."""
    figs = [Drawing(plot_comparison, "Total move time per family; markers: worst case over the plant variations", (comp.comparison,))]
    if comp.sensitivity:
        span = max(abs(float(r) - 1.0) for c in comp.sensitivity for r in (c.ratios[0], c.ratios[-1]))
        figs.append(
            Drawing(
                plot_sensitivity,
                f"Residual vibration vs frequency error (±{span:.0%}) of every family at a_max = {comp.sensitivity_a_max:g} rad/s², "
                "% of the bang-bang's worst (sensitivity curves)",
                (list(comp.sensitivity),),
                {"band": comp.matched_band},
            )
        )
    return figs
