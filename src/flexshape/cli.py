"""The ``flexshape`` command line: parse, call the library, write files.

Every command takes ``--json`` and then prints exactly one JSON object on
stdout.  Bad input exits with status 2 and one line on stderr, no traceback.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any, Optional, Sequence

import click
import numpy as np
import typer

from .validate import InputError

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


# ---------------------------------------------------------------------------
# commands are registered below, one section each
# ---------------------------------------------------------------------------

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

    from .optimum import find_optima
    from .store import read_results
    from .sweep import EVALUATOR_ENV, build_spec, run_sweep
    from .sweep_grid import grid_values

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

    from .thesis_tables import compare_with_thesis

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


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Console entry point: exit 2 with one line for bad input, never a traceback."""
    try:
        app(args=list(argv) if argv is not None else None, standalone_mode=False, prog_name="flexshape")
    except InputError as exc:
        typer.echo(f"flexshape: error: {exc}", err=True)
        sys.exit(2)
    except click.exceptions.Exit as exc:
        sys.exit(exc.exit_code)
    except click.ClickException as exc:
        exc.show()
        sys.exit(exc.exit_code)
    except click.exceptions.Abort:
        typer.echo("flexshape: interrupted", err=True)
        sys.exit(130)
    except KeyboardInterrupt:
        typer.echo("flexshape: interrupted", err=True)
        sys.exit(130)
    return 0


if __name__ == "__main__":  # pragma: no cover
    main()
