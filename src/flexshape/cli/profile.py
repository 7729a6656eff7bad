"""``flexshape profile``: build one move from the profile options, sample it, write it."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import typer

from flexshape.cli.options import (
    BandOpt,
    BasisName,
    HarmonicsOpt,
    JerkOpt,
    JsonOpt,
    ModesOpt,
    PointsOpt,
    RhoOpt,
    SolverName,
    SolverOpt,
    VMaxOpt,
    ZetaOpt,
    parse_values,
)
from flexshape.cli.output import emit_json, write_samples
from flexshape.families.table import FAMILIES, get_profile
from flexshape.plants.base import Plant
from flexshape.plants.loading import default_plant
from flexshape.plants.path import with_end_modes
from flexshape.profile import Profile
from flexshape.validate import InputError

__all__ = ["ProfileOptions", "build_profile", "profile_cmd", "profile_summary"]


@dataclass(frozen=True)
class ProfileOptions:
    """The profile options shared by ``profile`` and ``simulate``, as given on the command line."""

    v_max: float | None = None
    rho: float | None = None
    modes: str | None = None
    band: float | None = None
    points: int | None = None
    harmonics: int | None = None
    solver: SolverName | None = None
    zeta: str | None = None
    jerk: float | None = None

    def family_options(self) -> dict[str, Any]:
        """The options given, as ``get_profile`` keywords (``--zeta`` parsed)."""
        opts: dict[str, Any] = {
            "rho": self.rho,
            "band": self.band,
            "points": self.points,
            "harmonics": self.harmonics,
            "solver": self.solver.value if self.solver else None,
            "zeta": list(parse_values("--zeta", self.zeta)) if self.zeta is not None else None,
            "jerk": self.jerk,
        }
        return {k: x for k, x in opts.items() if x is not None}

    def mode_list(self) -> list[float] | None:
        """``--modes`` parsed, or None when not given."""
        return list(parse_values("--modes", self.modes)) if self.modes is not None else None


def build_profile(
    basis: str, distance: float, a_max: float, options: ProfileOptions, *, plant: Plant | None = None
) -> tuple[Profile, list[float] | None]:
    """A profile of family ``basis`` from the CLI options, and the modes it was shaped for.

    Without ``--modes`` the plant's modes at its start configuration are used,
    and for the families that take damping its damping ratios too.

    Parameters
    ----------
    basis : str
        A family name of the family table.
    distance : float
        Signed move in rad (motor side).
    a_max : float
        Peak acceleration in rad/s^2.
    options : ProfileOptions
        The profile options as given on the command line.
    plant : Plant, optional
        The machine whose modes are the default (the built-in arm when None).

    Returns
    -------
    profile : Profile
    modes : list of float or None
        The modes in rad/s the profile was shaped for, None for an unshaped family.

    Examples
    --------
    >>> prof, modes = build_profile("bang-bang", 6.0, 6.0, ProfileOptions())
    >>> round(prof.duration, 4), modes
    (2.0, None)
    """
    if basis not in FAMILIES:
        raise InputError(f"unknown profile family {basis!r}; choose from {', '.join(FAMILIES)}")
    modes = options.mode_list()
    opts = options.family_options()
    family = FAMILIES[basis]
    if modes is None and family.needs_modes(tuple(opts)):
        design = (plant if plant is not None else default_plant()).modes()
        modes, zetas = [float(w) for w in design.frequencies_rad_s], [float(z) for z in design.damping_ratios]
        if family.takes_damping and "zeta" not in opts:
            opts["zeta"] = zetas
        if "segment_tuning" in family.options:  # per-segment on a plant whose modes drift along the move
            opts = with_end_modes(plant if plant is not None else default_plant(), {"segment_tuning": "per-segment", **opts})
    prof = get_profile(basis, distance, a_max, v_max=options.v_max, modes_rad_s=modes, **opts)
    return prof, modes


def profile_summary(prof: Profile, modes: list[float] | None) -> dict[str, Any]:
    """The JSON record of a profile (keys documented in the README).

    Examples
    --------
    >>> prof, _ = build_profile("bang-bang", 6.0, 6.0, ProfileOptions())
    >>> rec = profile_summary(prof, None)
    >>> rec["basis"], round(rec["actuation_time"], 4), rec["modes_rad_s"]
    ('bang-bang', 2.0, [])
    """
    return prof.to_dict(modes or [])


def profile_cmd(
    basis: BasisName = typer.Option("ramped-sinusoid", "--basis", help="Profile family."),
    distance: float | None = typer.Option(
        None, "--distance", help="Move in the plant's position unit, negative mirrored (default: the built-in arm's, 6 rad)."
    ),
    a_max: float = typer.Option(..., "--a-max", help="Peak acceleration in rad/s^2."),
    v_max: VMaxOpt = None,
    rho: RhoOpt = None,
    modes: ModesOpt = None,
    band: BandOpt = None,
    points: PointsOpt = None,
    harmonics: HarmonicsOpt = None,
    solver: SolverOpt = None,
    zeta: ZetaOpt = None,
    jerk: JerkOpt = None,
    rate: float = typer.Option(2000.0, "--rate", help="Sample rate in Hz."),
    output: Path | None = typer.Option(None, "-o", "--output", help="Write t,position,velocity,acceleration (.csv or .json)."),
    plot: Path | None = typer.Option(None, "--plot", help="Write a PNG of the profile and its spectrum."),
    as_json: JsonOpt = False,
) -> None:
    """Build a vibration-minimising move and sample it at the controller rate."""
    options = ProfileOptions(v_max, rho, modes, band, points, harmonics, solver, zeta, jerk)
    move = default_plant().distance if distance is None else distance
    prof, mode_list = build_profile(basis.value, move, a_max, options)
    sampled = prof.sample(rate)
    if output is not None:
        write_samples(output, sampled)
    if plot is not None:
        from flexshape.plots import (
            plot_profiles,  # matplotlib: only when a plot is asked for
            profile_band,
        )

        plot_profiles([prof], [prof.kind], modes_rad_s=mode_list, band=profile_band(prof), path=plot)
    summary = profile_summary(prof, mode_list)
    summary.update(rate_hz=rate, samples=int(sampled.t.size), output=output, plot=plot)
    if as_json:
        emit_json(summary)
        return
    typer.echo(
        f"{prof.kind}: actuation {prof.duration:.4f} s, peak a {prof.peak_acceleration:.4g} rad/s^2, peak v {prof.peak_velocity:.4g} rad/s"
    )
    if summary["gamma"] is not None:
        typer.echo(f"  Gamma = {summary['gamma']:.6f}, profile time T_f = {summary['profile_time']:.4f} s, rho = {summary['rho']:g}")
    typer.echo(f"  final position {summary['final_position']:.10g} rad, final velocity {summary['final_velocity']:.2e} rad/s")
    for label, path in (("samples", output), ("plot", plot)):
        if path is not None:
            typer.echo(f"  wrote {label}: {path}")
