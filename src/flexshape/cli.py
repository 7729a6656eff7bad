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
