"""``flexshape modes / simulate / analyze``: the machine's modes, one simulated move, a measured log."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import typer

from flexshape import validate
from flexshape.cli.options import (
    VALUES_METAVAR,
    BandOpt,
    BasisName,
    HarmonicsOpt,
    JerkOpt,
    JsonOpt,
    ModesOpt,
    PointsOpt,
    RhoOpt,
    RobotOpt,
    SolverOpt,
    ThresholdOpt,
    VMaxOpt,
    ZetaOpt,
    parse_values,
)
from flexshape.cli.output import emit_json, result_dict, write_csv
from flexshape.cli.profile import ProfileOptions, build_profile
from flexshape.plants.arm.metrics import analyze_log, read_columns, simulate_move
from flexshape.plants.arm.model import load_robot
from flexshape.plants.arm.modes import default_modes_rad_s, robot_modes
from flexshape.profile import Profile, from_table
from flexshape.validate import InputError

__all__ = [
    "analyze_cmd",
    "load_machine",
    "machine_distance",
    "machine_modes",
    "mode_table",
    "modes_cmd",
    "simulate_cmd",
    "trace_table",
]


# To move into the library: trace_table -> the arm's Response (its state
# names and columns); mode_table -> ModeResult.to_dict(); machine_distance
# and machine_modes -> the plant's ``distance`` and ``modes()``.

TRACE_COLUMNS = (
    "t", "theta1", "theta2", "theta3", "theta4", "dtheta1", "dtheta2", "dtheta3", "dtheta4",
    "ddtheta1", "ddtheta2", "ddtheta3", "ddtheta4", "T1", "T2", "theta3_d", "theta4_d",
    "dtheta3_d", "dtheta4_d", "ddtheta3_d", "ddtheta4_d", "endpoint_acceleration",
)  # fmt: skip


def trace_table(sim: Any) -> tuple[tuple[str, ...], np.ndarray]:
    """The simulated trace as CSV column names and one row per sample."""
    ref = sim.reference
    cols = np.column_stack(
        [sim.t, sim.theta, sim.dtheta, sim.ddtheta, sim.torque, ref.position, ref.velocity, ref.acceleration,
         sim.endpoint_acceleration]
    )  # fmt: skip
    return TRACE_COLUMNS, cols


def mode_table(res: Any) -> dict[str, Any]:
    """The JSON record of the modes over link 2 angles."""
    return {
        "theta2": res.theta2,
        "modes_rad_s": res.modes_rad_s,
        "magnitudes_rad_s": res.magnitudes_rad_s,
        "damping_ratios": res.damping_ratios,
    }


def load_machine(path: Path | None) -> Any:
    """The machine of ``--robot``: the file's, or the built-in arm."""
    return load_robot(path)


def machine_distance(machine: Any) -> float:
    """The machine's default move, in its position unit (rad on the motor side for the arm)."""
    return float(machine.motor_move)


def machine_modes(machine: Any) -> list[float]:
    """The machine's modes in rad/s at its start configuration."""
    return [float(w) for w in default_modes_rad_s(machine)]


def _theta2_values(theta2: float | None, theta2_range: str | None, start: float) -> np.ndarray:
    if theta2 is not None and theta2_range is not None:
        raise InputError("give either --theta2 or --theta2-range, not both")
    if theta2_range is not None:
        return np.array(parse_values("--theta2-range", theta2_range))
    return np.array([start if theta2 is None else theta2])


def modes_cmd(
    robot: RobotOpt = None,
    theta2: float | None = typer.Option(
        None, "--theta2", help="Link 2 angle in rad (default: the start configuration)."
    ),
    theta2_range: str | None = typer.Option(
        None, "--theta2-range", metavar=VALUES_METAVAR, help="Link 2 angles in rad, e.g. -1.57:1.57:0.05."
    ),
    plot: Path | None = typer.Option(None, "--plot", help="Save the modes vs theta2 (Fig. 3.4)."),
    json_out: JsonOpt = False,
) -> None:
    """Closed-loop natural frequencies and damping ratios vs link 2 angle (Sec. 3.5)."""
    rb = load_machine(robot)
    res = robot_modes(rb, _theta2_values(theta2, theta2_range, rb.start_theta2))
    if plot is not None:
        from flexshape.plots import (
            plot_modes,  # matplotlib: only when a plot is asked for
        )

        plot_modes(res, plot)
    if json_out:
        emit_json({**mode_table(res), "plot": plot})
        return
    typer.echo("theta2_rad  w1_rad_s  w2_rad_s  zeta1   zeta2")
    for th, w, z in zip(res.theta2, res.modes_rad_s, res.damping_ratios):
        typer.echo(f"{th:10.4f}  {w[0]:8.4f}  {w[1]:8.4f}  {z[0]:.4f}  {z[1]:.4f}")


def _simulated_profile(
    rb: Any, basis: str | None, profile_csv: Path | None, distance: float | None,
    a_max: float | None, options: ProfileOptions,
) -> tuple[Profile, list[float] | None]:  # fmt: skip
    if (basis is None) == (profile_csv is None):
        raise InputError("give exactly one of --basis NAME or --profile FILE.csv")
    if profile_csv is not None:
        cols = read_columns(profile_csv, ("t", "position", "velocity", "acceleration"), what="profile")
        return from_table(cols["t"], cols["position"], cols["velocity"], cols["acceleration"]), None
    if a_max is None:
        raise InputError("--a-max is required with --basis")
    dist = machine_distance(rb) if distance is None else distance
    return build_profile(basis, dist, a_max, options, robot=rb)


def _hold_after(prof: Profile, duration: float | None) -> float | None:
    if duration is None:
        return None
    hold = validate.positive("--duration", duration) - prof.duration
    if hold < 0:
        raise InputError(f"--duration {duration:g} s is shorter than the profile ({prof.duration:g} s)")
    return hold


def simulate_cmd(
    robot: RobotOpt = None,
    basis: BasisName | None = typer.Option(None, "--basis", help="Profile family."),
    profile_csv: Path | None = typer.Option(
        None, "--profile", help="Profile CSV with columns t,position,velocity,acceleration."
    ),
    distance: float | None = typer.Option(None, "--distance", help="Motor move in rad (default: the robot's, 6 rad)."),
    a_max: float | None = typer.Option(
        None, "--a-max", help="Peak acceleration in rad/s^2 (required with --basis)."
    ),
    v_max: VMaxOpt = None,
    rho: RhoOpt = None,
    modes: ModesOpt = None,
    band: BandOpt = None,
    points: PointsOpt = None,
    harmonics: HarmonicsOpt = None,
    solver: SolverOpt = None,
    zeta: ZetaOpt = None,
    jerk: JerkOpt = None,
    threshold: ThresholdOpt = 0.3,
    duration: float | None = typer.Option(None, "--duration", help="Simulated time in s (default: profile + 10 s)."),
    plot: Path | None = typer.Option(
        None, "--plot", help="Save the ten-panel response; the settling plot goes beside it."
    ),
    out: Path | None = typer.Option(None, "-o", "--output", help="Write the simulated trace as CSV."),
    json_out: JsonOpt = False,
) -> None:
    """Simulate one move on both motors under 2 kHz computed-torque control and score it (Sec. 4.1)."""
    rb = load_machine(robot)
    options = ProfileOptions(v_max, rho, modes, band, points, harmonics, solver, zeta, jerk)
    prof, used_modes = _simulated_profile(rb, basis.value if basis else None, profile_csv, distance, a_max, options)
    hold = _hold_after(prof, duration)
    run = simulate_move(prof, rb, threshold=validate.positive("--threshold", threshold), hold_s=hold)
    m, sim = run.metrics, run.simulation
    if out is not None:
        write_csv(out, *trace_table(sim))
    if plot is not None:
        from flexshape.plots import (  # matplotlib: only when a plot is asked for
            plot_response,
            plot_settling,
        )

        marks = used_modes if used_modes is not None else machine_modes(rb)
        title = f"{prof.kind}, a_max = {prof.peak_acceleration:g} rad/s^2"
        plot_response(sim, plot, gear_ratio=rb.r, modes_rad_s=marks, title=title)
        settling_png = plot.with_name(plot.stem + "-settling" + plot.suffix)
        plot_settling(sim.t, sim.endpoint_acceleration, m.actuation_time, m.settling_time, threshold, settling_png)
    if json_out:
        emit_json(
            {**result_dict(m), "threshold": threshold, "profile": prof.kind, "distance": prof.distance,
             "peak_acceleration": prof.peak_acceleration, "modes_rad_s": used_modes,
             "simulated_s": float(sim.t[-1]), "output": out, "plot": plot}
        )  # fmt: skip
        return
    typer.echo(f"profile {prof.kind}: {prof.distance:g} rad, peak {prof.peak_acceleration:g} rad/s^2")
    for key, unit in (("actuation_time", "s"), ("settling_time", "s"), ("total_move_time", "s"),
                      ("peak_residual_acceleration", "m/s^2"), ("final_link_error", "rad")):  # fmt: skip
        typer.echo(f"{key:28s} {getattr(m, key):.6g} {unit}")
    typer.echo(f"{'torque_saturated':28s} {m.torque_saturated}")
    if not m.settled:
        typer.echo("not settled within the simulated window: try a longer --duration")


def analyze_cmd(
    log: Path = typer.Argument(..., help="CSV log: t,a1,a2,theta2,omega1,omega2[,profile_end] (see docs/robot.md)."),
    threshold: ThresholdOpt = 0.3,
    profile_end: float | None = typer.Option(
        None, "--profile-end", help="Profile end time in s (else the profile_end column)."
    ),
    robot: Path | None = typer.Option(None, "--robot", help="Robot TOML with the link lengths R1, R2."),
    plot: Path | None = typer.Option(
        None, "--plot", help="Save |OB''| with actuation and settling marked (Fig. 4.2)."
    ),
    json_out: JsonOpt = False,
) -> None:
    """Endpoint-acceleration metric of a log measured on the arm (Eq. 4.10-4.11)."""
    res = analyze_log(log, threshold=threshold, profile_end_s=profile_end, robot=load_machine(robot))
    if plot is not None:
        from flexshape.plots import (
            plot_settling,  # matplotlib: only when a plot is asked for
        )

        plot_settling(res.t, res.endpoint_acceleration, res.profile_end_s, res.settling_time, threshold, plot)
    if json_out:
        emit_json({**result_dict(res), "plot": plot})
        return
    for key in ("actuation_time", "settling_time", "total_move_time", "peak_residual_acceleration"):
        typer.echo(f"{key:28s} {getattr(res, key):.6g}")
    if not res.settled:
        typer.echo("not settled within the log")
