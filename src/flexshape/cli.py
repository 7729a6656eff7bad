"""The ``flexshape`` command line: parse, call the library, write files.

Every command takes ``--json`` and then prints exactly one JSON object on
stdout.  Bad input exits with status 2 and one line on stderr, no traceback.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated, Any, Optional, Sequence

import numpy as np
import typer

from flexshape.validate import InputError

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="Shaped reference trajectories that move flexible machines without leaving them shaking.",
)


def _emit_json(obj: Any) -> None:
    typer.echo(json.dumps(_jsonable(obj), indent=2, sort_keys=False))


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _jsonable(x) for k, x in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(x) for x in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        x = float(obj)
        return x if np.isfinite(x) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    if isinstance(obj, Path):
        return str(obj)
    return obj


def _parse_floats(name: str, text: Optional[str]) -> Optional[list[float]]:
    """Parse ``"3.6,16.7"`` into floats, naming the option on failure."""
    if text is None:
        return None
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise InputError(f"{name} must be a comma-separated list of numbers, got {text!r}") from None


def _parse_range(name: str, text: str) -> tuple[float, float, float]:
    """Parse ``"A:B:STEP"`` (or ``"A:B:N"``) into three floats."""
    parts = text.split(":")
    if len(parts) != 3:
        raise InputError(f"{name} must look like A:B:STEP, got {text!r}")
    try:
        a, b, c = (float(x) for x in parts)
    except ValueError:
        raise InputError(f"{name} must look like A:B:STEP with numbers, got {text!r}") from None
    return a, b, c


def _write_csv(path: Path, header: Sequence[str], columns: np.ndarray) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savetxt(path, columns, delimiter=",", header=",".join(header), comments="", fmt="%.10g")


@app.callback()
def _root() -> None:
    """Shaped reference trajectories that move flexible machines without leaving them shaking."""


# ---------------------------------------------------------------------------
# commands are registered below, one section each
# ---------------------------------------------------------------------------

# --- profile command (issue 2) ---

from flexshape.families.table import FAMILIES, family_names  # noqa: E402

import enum  # noqa: E402

#: ``--basis`` choices: every row of the family table.
BasisName = enum.Enum("BasisName", {name: name for name in family_names()}, type=str)


class SolverName(str, enum.Enum):
    robust = "robust"
    thesis = "thesis"


# Profile options shared by `profile` and `simulate`.
VMaxOpt = Annotated[Optional[float], typer.Option("--v-max", help="velocity limit in rad/s")]
RhoOpt = Annotated[Optional[float], typer.Option("--rho", help="spectral weight (default 0.435 ramped sinusoid, 2.5 versine)")]
ModesOpt = Annotated[Optional[str], typer.Option("--modes", help="modes W1,W2,... in rad/s (default: the robot's at its start)")]
BandOpt = Annotated[Optional[float], typer.Option("--band", help="relative half-width of each band, in (0, 1)")]
PointsOpt = Annotated[Optional[int], typer.Option("--points", help="frequency points per mode (default 11)")]
HarmonicsOpt = Annotated[Optional[int], typer.Option("--harmonics", help="number of harmonics L (default 20)")]
SolverOpt = Annotated[Optional[SolverName], typer.Option("--solver", help="Gamma solver (default robust)")]
ZetaOpt = Annotated[Optional[str], typer.Option("--zeta", help="damping ratios Z1,Z2,... for shapers and time-optimal (default: the robot's)")]
JerkOpt = Annotated[Optional[float], typer.Option("--jerk", help="jerk limit in rad/s^3 (s-curve, time-optimal)")]


def _shaping_options(rho, band, points, harmonics, solver, zeta, jerk) -> dict:
    return dict(rho=rho, band=band, points=points, harmonics=harmonics, solver=solver.value if solver else None, zeta=zeta, jerk=jerk)


_DAMPED_FAMILIES = ("zv", "zvd", "zvdd", "ei", "2hump-ei", "time-optimal")  # take a zeta option


def _robot_modes(robot=None) -> tuple[list[float], list[float]]:
    """The robot's modes (rad/s) and damping ratios at its start configuration."""
    from flexshape.plants.arm.modes import robot_modes
    from flexshape.plants.arm.model import load_robot

    rb = load_robot() if robot is None else robot
    res = robot_modes(rb, rb.start_theta2)
    return [float(x) for x in res.modes_rad_s[0]], [float(x) for x in res.damping_ratios[0]]


def build_profile_from_options(basis: str, distance: float, a_max: float, v_max: Optional[float], modes: Optional[str], *, robot=None, **options):
    """Shared by ``profile`` and ``simulate``: CLI options to a profile and the modes it used.

    Without ``--modes`` the robot's modes at its start configuration are used,
    and for the impulse shapers and the time-optimal LP its damping ratios too.
    """
    from flexshape.families.table import get_profile

    if basis not in FAMILIES:
        raise InputError(f"unknown profile family {basis!r}; choose from {', '.join(FAMILIES)}")
    family = FAMILIES[basis]
    mode_list = _parse_floats("--modes", modes)
    opts = {k: x for k, x in options.items() if x is not None}
    if "zeta" in opts:
        opts["zeta"] = _parse_floats("--zeta", opts["zeta"])
    needs_modes = family.uses_modes or (basis == "s-curve" and "jerk" not in opts)
    if mode_list is None and needs_modes:
        mode_list, zetas = _robot_modes(robot)
        if basis in _DAMPED_FAMILIES and "zeta" not in opts:
            opts["zeta"] = zetas
    prof = get_profile(basis, distance, a_max, v_max=v_max, modes_rad_s=mode_list, **opts)
    return prof, mode_list


def profile_summary(prof, modes: Optional[list[float]]) -> dict:
    """The JSON record of a profile (keys documented in the README)."""
    info = dict(prof.info)
    final = prof.final
    return {
        "basis": prof.kind,
        "actuation_time": prof.duration,
        "profile_time": info.get("profile_time", prof.duration),
        "gamma": info.get("gamma"),
        "peak_acceleration": prof.peak_acceleration,
        "peak_velocity": prof.peak_velocity,
        "distance": prof.distance,
        "final_position": float(final.position),
        "final_velocity": float(final.velocity),
        "coefficients": info.get("coefficients", []),
        "modes_rad_s": modes or [],
        "frequency_points_rad_s": info.get("frequency_points_rad_s", []),
        "rho": info.get("rho"),
        "solver": info.get("gamma_solver"),
        "coast_time": info.get("coast_time"),
        "cruise_velocity": info.get("cruise_velocity"),
    }


def _write_samples(path: Path, sampled) -> None:
    if path.suffix.lower() == ".json":
        path.parent.mkdir(parents=True, exist_ok=True)
        cols = {"t": sampled.t, "position": sampled.position, "velocity": sampled.velocity, "acceleration": sampled.acceleration}
        path.write_text(json.dumps(_jsonable(cols)))
    else:
        _write_csv(path, ["t", "position", "velocity", "acceleration"], sampled.columns())


@app.command("profile")
def profile_cmd(
    basis: BasisName = typer.Option("ramped-sinusoid", "--basis", help="profile family"),
    distance: float = typer.Option(6.0, "--distance", help="motor-side move in rad (negative: mirrored)"),
    a_max: float = typer.Option(..., "--a-max", help="peak acceleration in rad/s^2"),
    v_max: VMaxOpt = None,
    rho: RhoOpt = None,
    modes: ModesOpt = None,
    band: BandOpt = None,
    points: PointsOpt = None,
    harmonics: HarmonicsOpt = None,
    solver: SolverOpt = None,
    zeta: ZetaOpt = None,
    jerk: JerkOpt = None,
    rate: float = typer.Option(2000.0, "--rate", help="sample rate in Hz"),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="write t,position,velocity,acceleration (.csv or .json)"),
    plot: Optional[Path] = typer.Option(None, "--plot", help="write a PNG of the profile and its spectrum"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
) -> None:
    """Build a vibration-minimising move and sample it at the controller rate."""
    prof, mode_list = build_profile_from_options(
        basis.value, distance, a_max, v_max, modes, **_shaping_options(rho, band, points, harmonics, solver, zeta, jerk)
    )
    sampled = prof.sample(rate)
    if output is not None:
        _write_samples(output, sampled)
    if plot is not None:
        from flexshape.plots import plot_profiles

        plot_profiles([prof], [prof.kind], modes_rad_s=mode_list, band=_band_of(prof), path=plot)
    summary = profile_summary(prof, mode_list)
    summary.update(rate_hz=rate, samples=int(sampled.t.size), output=output, plot=plot)
    if as_json:
        _emit_json(summary)
        return
    typer.echo(f"{prof.kind}: actuation {prof.duration:.4f} s, peak a {prof.peak_acceleration:.4g} rad/s^2, peak v {prof.peak_velocity:.4g} rad/s")
    if summary["gamma"] is not None:
        typer.echo(f"  Gamma = {summary['gamma']:.6f}, profile time T_f = {summary['profile_time']:.4f} s, rho = {summary['rho']:g}")
    typer.echo(f"  final position {summary['final_position']:.10g} rad, final velocity {summary['final_velocity']:.2e} rad/s")
    for label, path in (("samples", output), ("plot", plot)):
        if path is not None:
            typer.echo(f"  wrote {label}: {path}")


def _band_of(prof) -> Optional[float]:
    pts = prof.info.get("frequency_points_rad_s")
    if not pts:
        return None
    from flexshape.shaping.solve import DEFAULT_BAND

    return DEFAULT_BAND.get(prof.kind)



# --- robot commands (issue 3) ---


def _robot_or_default(path: Optional[Path]):
    from flexshape.plants.arm.model import load_robot

    return load_robot(path)


def _theta2_values(theta2: Optional[float], theta2_range: Optional[str], start: float) -> np.ndarray:
    if theta2 is not None and theta2_range is not None:
        raise InputError("give either --theta2 or --theta2-range, not both")
    if theta2_range is not None:
        a, b, n = _parse_range("--theta2-range", theta2_range)
        if not float(n).is_integer() or n < 1:
            raise InputError(f"--theta2-range A:B:N needs a positive integer N, got {n:g}")
        return np.linspace(a, b, int(n))
    return np.array([start if theta2 is None else theta2])


@app.command("modes")
def modes_cmd(
    robot: Optional[Path] = typer.Option(None, "--robot", help="robot TOML file (default: the built-in arm)"),
    theta2: Optional[float] = typer.Option(None, "--theta2", help="link 2 angle in rad (default: the start configuration)"),
    theta2_range: Optional[str] = typer.Option(None, "--theta2-range", help="A:B:N, N angles from A to B rad"),
    plot: Optional[Path] = typer.Option(None, "--plot", help="save the modes vs theta2 (Fig. 3.4)"),
    json_out: bool = typer.Option(False, "--json", help="print one JSON object"),
) -> None:
    """Closed-loop natural frequencies and damping ratios vs link 2 angle (Sec. 3.5)."""
    from flexshape.plants.arm.modes import robot_modes

    rb = _robot_or_default(robot)
    res = robot_modes(rb, _theta2_values(theta2, theta2_range, rb.start_theta2))
    if plot is not None:
        from flexshape.plots import plot_modes

        plot_modes(res, plot)
    if json_out:
        _emit_json({"theta2": res.theta2, "modes_rad_s": res.modes_rad_s, "magnitudes_rad_s": res.magnitudes_rad_s,
                    "damping_ratios": res.damping_ratios, "plot": plot})
        return
    typer.echo("theta2_rad  w1_rad_s  w2_rad_s  zeta1   zeta2")
    for th, w, z in zip(res.theta2, res.modes_rad_s, res.damping_ratios):
        typer.echo(f"{th:10.4f}  {w[0]:8.4f}  {w[1]:8.4f}  {z[0]:.4f}  {z[1]:.4f}")


def _simulate_profile(rb, basis, profile_csv, distance, a_max, v_max, modes, options):
    from flexshape.plants.arm.metrics import read_columns
    from flexshape.profile import from_table

    if (basis is None) == (profile_csv is None):
        raise InputError("give exactly one of --basis NAME or --profile FILE.csv")
    if profile_csv is not None:
        cols = read_columns(profile_csv, ("t", "position", "velocity", "acceleration"), what="profile")
        return from_table(cols["t"], cols["position"], cols["velocity"], cols["acceleration"]), None
    if a_max is None:
        raise InputError("--a-max is required with --basis")
    dist = rb.motor_move if distance is None else distance
    return build_profile_from_options(basis, dist, a_max, v_max, modes, robot=rb, **options)


def _write_trace(path: Path, sim) -> None:
    ref = sim.reference
    names = ["t", "theta1", "theta2", "theta3", "theta4", "dtheta1", "dtheta2", "dtheta3", "dtheta4",
             "ddtheta1", "ddtheta2", "ddtheta3", "ddtheta4", "T1", "T2", "theta3_d", "theta4_d",
             "dtheta3_d", "dtheta4_d", "ddtheta3_d", "ddtheta4_d", "endpoint_acceleration"]
    cols = np.column_stack([sim.t, sim.theta, sim.dtheta, sim.ddtheta, sim.torque, ref.position, ref.velocity,
                            ref.acceleration, sim.endpoint_acceleration])
    _write_csv(path, names, cols)


@app.command("simulate")
def simulate_cmd(
    robot: Optional[Path] = typer.Option(None, "--robot", help="robot TOML file (default: the built-in arm)"),
    basis: Optional[BasisName] = typer.Option(None, "--basis", help="profile family"),
    profile_csv: Optional[Path] = typer.Option(None, "--profile", help="profile CSV with columns t,position,velocity,acceleration"),
    distance: Optional[float] = typer.Option(None, "--distance", help="motor move in rad (default: the robot's, 6 rad)"),
    a_max: Optional[float] = typer.Option(None, "--a-max", help="peak acceleration in rad/s^2 (required with --basis)"),
    v_max: VMaxOpt = None,
    rho: RhoOpt = None,
    modes: ModesOpt = None,
    band: BandOpt = None,
    points: PointsOpt = None,
    harmonics: HarmonicsOpt = None,
    solver: SolverOpt = None,
    zeta: ZetaOpt = None,
    jerk: JerkOpt = None,
    threshold: float = typer.Option(0.3, "--threshold", help="settling threshold in m/s^2"),
    duration: Optional[float] = typer.Option(None, "--duration", help="simulated time in s (default: profile + 10 s)"),
    plot: Optional[Path] = typer.Option(None, "--plot", help="save the ten-panel response; the settling plot goes beside it"),
    out: Optional[Path] = typer.Option(None, "-o", "--output", help="write the simulated trace as CSV"),
    json_out: bool = typer.Option(False, "--json", help="print one JSON object"),
) -> None:
    """Simulate one move on both motors under 2 kHz computed-torque control and score it (Sec. 4.1)."""
    from flexshape import validate
    from flexshape.plants.arm.metrics import simulate_move

    rb = _robot_or_default(robot)
    options = _shaping_options(rho, band, points, harmonics, solver, zeta, jerk)
    prof, used_modes = _simulate_profile(rb, basis.value if basis else None, profile_csv, distance, a_max, v_max, modes, options)
    hold = None
    if duration is not None:
        hold = validate.positive("--duration", duration) - prof.duration
        if hold < 0:
            raise InputError(f"--duration {duration:g} s is shorter than the profile ({prof.duration:g} s)")
    run = simulate_move(prof, rb, threshold=validate.positive("--threshold", threshold), hold_s=hold)
    m = run.metrics
    if out is not None:
        _write_trace(out, run.simulation)
    if plot is not None:
        from flexshape.plants.arm.modes import default_modes_rad_s
        from flexshape.plots import plot_response, plot_settling

        marks = used_modes if used_modes is not None else list(default_modes_rad_s(rb))
        plot_response(run.simulation, plot, gear_ratio=rb.r, modes_rad_s=marks, title=f"{prof.kind}, a_max = {prof.peak_acceleration:g} rad/s^2")
        sim = run.simulation
        plot_settling(sim.t, sim.endpoint_acceleration, m.actuation_time, m.settling_time, threshold,
                      plot.with_name(plot.stem + "-settling" + plot.suffix))
    if json_out:
        _emit_json({**m.as_dict(), "threshold": threshold, "profile": prof.kind, "distance": prof.distance,
                    "peak_acceleration": prof.peak_acceleration, "modes_rad_s": used_modes,
                    "simulated_s": float(run.simulation.t[-1]), "output": out, "plot": plot})
        return
    typer.echo(f"profile {prof.kind}: {prof.distance:g} rad, peak {prof.peak_acceleration:g} rad/s^2")
    for key, unit in (("actuation_time", "s"), ("settling_time", "s"), ("total_move_time", "s"),
                      ("peak_residual_acceleration", "m/s^2"), ("final_link_error", "rad")):
        typer.echo(f"{key:28s} {getattr(m, key):.6g} {unit}")
    typer.echo(f"{'torque_saturated':28s} {m.torque_saturated}")
    if not m.settled:
        typer.echo("not settled within the simulated window: try a longer --duration")


@app.command("analyze")
def analyze_cmd(
    log: Path = typer.Argument(..., help="CSV log: t,a1,a2,theta2,omega1,omega2[,profile_end] (see docs/robot.md)"),
    threshold: float = typer.Option(0.3, "--threshold", help="settling threshold in m/s^2"),
    profile_end: Optional[float] = typer.Option(None, "--profile-end", help="profile end time in s (else the profile_end column)"),
    robot: Optional[Path] = typer.Option(None, "--robot", help="robot TOML with the link lengths R1, R2"),
    plot: Optional[Path] = typer.Option(None, "--plot", help="save |OB''| with actuation and settling marked (Fig. 4.2)"),
    json_out: bool = typer.Option(False, "--json", help="print one JSON object"),
) -> None:
    """Endpoint-acceleration metric of a log measured on the arm (Eq. 4.10-4.11)."""
    from flexshape.plants.arm.metrics import analyze_log

    res = analyze_log(log, threshold=threshold, profile_end_s=profile_end, robot=_robot_or_default(robot))
    if plot is not None:
        from flexshape.plots import plot_settling

        plot_settling(res.t, res.endpoint_acceleration, res.profile_end_s, res.settling_time, threshold, plot)
    if json_out:
        _emit_json({**res.as_dict(), "plot": plot})
        return
    for key in ("actuation_time", "settling_time", "total_move_time", "peak_residual_acceleration"):
        typer.echo(f"{key:28s} {getattr(res, key):.6g}")
    if not res.settled:
        typer.echo("not settled within the log")


# --- sweep commands (issue 4) ---

_SWEEP_BASES = {"ramped-sinusoid": ("ramped-sinusoid",), "versine": ("versine",), "both": ("ramped-sinusoid", "versine")}


@app.command("sweep")
def sweep_command(
    robot: Optional[Path] = typer.Option(None, "--robot", help="Robot TOML file (default: the built-in robot)."),
    basis: str = typer.Option("both", "--basis", help="ramped-sinusoid, versine or both."),
    a_max: str = typer.Option("30:75:5", "--a-max", help="Peak input accelerations START:STOP:STEP in rad/s^2."),
    rho: Optional[str] = typer.Option(None, "--rho", help="rho grid START:STOP:STEP for every basis (default: each basis's thesis grid)."),
    workers: Optional[int] = typer.Option(None, "--workers", help="Local worker processes (default: all cores)."),
    store: Path = typer.Option(Path("out/sweep.sqlite"), "--store", help="SQLite store of the results."),  # sweep.DEFAULT_STORE
    resume: bool = typer.Option(False, "--resume", help="Continue the store, computing only missing points."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Dask scheduler address to run on."),
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Sweep basis x a_max x rho on the robot, store every point, print the optimal rho per a_max."""
    import os

    from flexshape.study.sweep.optima import find_optima
    from flexshape.study.sweep.store import read_results
    from flexshape.study.sweep.runner import EVALUATOR_ENV, build_spec, run_sweep
    from flexshape.study.sweep.grid import grid_values

    if basis not in _SWEEP_BASES:
        raise InputError(f"--basis must be one of {', '.join(_SWEEP_BASES)}, got {basis!r}")
    a_values = grid_values("--a-max", *_parse_range("--a-max", a_max))
    rho_values = grid_values("--rho", *_parse_range("--rho", rho)) if rho is not None else None
    spec = build_spec(_SWEEP_BASES[basis], a_values, rho_values, robot_path=robot, evaluator=os.environ.get(EVALUATOR_ENV))
    progress = not json_out and sys.stderr.isatty()
    result = run_sweep(spec, store, resume=resume, workers=workers, scheduler=scheduler, progress=progress)
    optima = find_optima(read_results(store))
    if json_out:
        _emit_json({**vars(result), "optimal": [o.record() for o in optima]})
        return
    typer.echo(
        f"{result.points_done}/{result.points_total} points stored ({result.points_failed} failed), "
        f"{result.points_computed} computed in {result.elapsed_s:.1f} s -> {result.store}"
    )
    _print_optima(optima)


def _print_optima(optima) -> None:
    """One table per basis: our optimum beside the thesis's experimental one."""
    from rich import box
    from rich.console import Console
    from rich.table import Table

    from flexshape.study.sweep.optima import compare_with_thesis

    console = Console(width=100) if not sys.stdout.isatty() else Console()
    rows = compare_with_thesis(optima)
    for name in dict.fromkeys(r.ours.basis for r in rows):
        table = Table(title=f"Optimal rho, {name}: simulation | thesis experiment (times in s)", box=box.SIMPLE_HEAD)
        for col in ("a_max", "rho", "actuation", "settling", "total", "| rho", "actuation", "settling", "total"):
            table.add_column(col, justify="right")
        for r in (r for r in rows if r.ours.basis == name):
            table.add_row(*_optimum_cells(r.ours, r.ours.at_edge), *_optimum_cells(r.thesis)[1:])
        console.print(table)
    if any(o.at_edge for o in optima):
        console.print("* optimum at the edge of the rho grid: widen --rho")


def _optimum_cells(o, at_edge: bool = False) -> list[str]:
    if o is None:
        return ["-"] * 5
    times = (f"{x:.4f}" for x in (o.actuation_time, o.settling_time, o.total_move_time))
    return [f"{o.a_max:g}", f"{o.rho:g}" + ("*" if at_edge else ""), *times]


# --- report command (issue 4) ---


@app.command("report")
def report_command(
    store: Path = typer.Option(Path("out/sweep.sqlite"), "--store", help="Sweep store to reuse; run the default study into it when missing."),
    out: Path = typer.Option(Path("out/report"), "--out", help="Directory for report.html and its CSV tables."),
    robot: Optional[Path] = typer.Option(None, "--robot", help="Robot TOML file (default: the built-in robot)."),
    workers: Optional[int] = typer.Option(None, "--workers", help="Sweep worker processes (default: all cores)."),
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """The main job: run (or reuse) the thesis study on the robot and write a self-contained HTML report."""
    from flexshape.report.page import build_report

    progress = not json_out and sys.stderr.isatty()
    if progress and not store.exists():
        typer.echo(f"running the default study into {store} (reused next time) ...", err=True)
    res = build_report(store, out, robot_path=robot, workers=workers, progress=progress, extra_sections=_report_extras())
    summary = {
        "html": res.html,
        "tables": {k: str(p) for k, p in res.tables.items()},
        "points_done": res.points_done,
        "points_total": res.points_total,
        "swept": res.swept,
        "elapsed_s": res.elapsed_s,
        "optimal": [o.record() for o in res.optima],
        "checks": [{"name": c.name, "holds": c.holds, "detail": c.detail} for c in res.checks],
    }
    if json_out:
        _emit_json(summary)
        return
    for c in res.checks:
        typer.echo(f"  [{'ok' if c.holds else 'differs'}] {c.name}: {c.detail}")
    typer.echo(f"wrote {res.html} ({res.points_done}/{res.points_total} sweep points, {res.elapsed_s:.1f} s)")


def _report_extras():
    """The report's family-comparison section (issue 5)."""
    from flexshape.report.page import comparison_section

    return (comparison_section,)


# --- compare command (issue 5) ---


@app.command("compare")
def compare_command(
    robot: Optional[Path] = typer.Option(None, "--robot", help="Robot TOML file (default: the built-in robot)."),
    a_max: str = typer.Option("30,45,60,75", "--a-max", help="Peak accelerations A,B,... in rad/s^2."),
    families: Optional[str] = typer.Option(None, "--families", help="Families NAME,... (default: all, plus time-optimal-matched)."),
    store: Path = typer.Option(Path("out/sweep.sqlite"), "--store", help="Sweep store for the thesis bases' optimal rho (searched here when absent)."),
    v_max: Optional[float] = typer.Option(None, "--v-max", help="Velocity limit in rad/s for every family that honours one (default: none; the versine uses 6)."),
    threshold: float = typer.Option(0.3, "--threshold", help="Settling threshold on |OB''| in m/s^2."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Write a PNG of total move times per family."),
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Every profile family at each a_max on the same robot and move, nominal and worst case."""
    from flexshape.study.compare import DEFAULT_FAMILIES, compare_families
    from flexshape.plants.arm.model import load_robot
    from flexshape.validate import positive

    a_values = _parse_floats("--a-max", a_max) or []
    names = [f.strip() for f in families.split(",") if f.strip()] if families else list(DEFAULT_FAMILIES)
    positive("--threshold", threshold)
    comp = compare_families(load_robot(robot), a_values, names, store=store if store.exists() else None, v_max=v_max,
                            threshold=threshold, progress=not json_out and sys.stderr.isatty())
    if plot is not None:
        from flexshape.plots import plot_comparison

        plot_comparison(comp, plot)
    if json_out:
        _emit_json({"variations": comp.variations, "v_max": comp.v_max, "results": [r.record() for r in comp.results],
                    "verdicts": comp.verdicts(), "plot": plot})
        return
    typer.echo(f"{'family':22s} {'a_max':>5s} {'actuation':>9s} {'settling':>9s} {'total':>8s} {'worst':>8s}  peak residual")
    for r in comp.results:
        typer.echo(f"{r.family:22s} {r.a_max:5g} {r.actuation_time:9.4f} {r.settling_time:9.4f} {r.total_move_time:8.4f} "
                   f"{r.worst_case_total_move_time:8.4f}  {r.peak_residual_acceleration:.3f} m/s^2")
    for vd in comp.verdicts():
        typer.echo(f"a_max {vd['a_max']:g}: thesis best {vd['thesis_family']} {vd['thesis_total_move_time']:.4f} s; "
                   f"best as robust: {vd['best_family']} {vd['best_total_move_time']:.4f} s ({vd['gain']:+.1%})")



def main(argv: Optional[Sequence[str]] = None) -> int:
    """Console entry point: exit 2 with one line for bad input, never a traceback."""
    try:
        code = app(args=list(argv) if argv is not None else None, standalone_mode=False, prog_name="flexshape")
    except InputError as exc:
        typer.echo(f"flexshape: error: {exc}", err=True)
        sys.exit(2)
    except typer.Exit as exc:
        sys.exit(exc.exit_code)
    except typer.Abort:
        typer.echo("flexshape: interrupted", err=True)
        sys.exit(130)
    except typer.TyperException as exc:  # usage errors, one line like ours
        message = exc.format_message() if hasattr(exc, "format_message") else str(exc)
        if not message.strip():  # bare `flexshape`: the help was printed
            sys.exit(0)
        typer.echo(f"flexshape: error: {' '.join(message.split())} (see --help)", err=True)
        sys.exit(getattr(exc, "exit_code", 2))
    except KeyboardInterrupt:
        typer.echo("flexshape: interrupted", err=True)
        sys.exit(130)
    if isinstance(code, int) and code != 0:  # typer.Exit(code) is returned, not raised, here
        sys.exit(code)
    return 0


if __name__ == "__main__":  # pragma: no cover
    main()
