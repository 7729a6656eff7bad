"""The ``flexshape`` console script and ``python -m flexshape``.

A Ctrl-C while the command line is still being imported (its first few
hundred milliseconds) exits 130 with the one line ``flexshape: interrupted``,
like a Ctrl-C at any later time, instead of a traceback from the import
machinery.  Once :func:`flexshape.cli.main` runs, it handles interrupts
itself.
"""

from __future__ import annotations

import signal
import sys
from typing import Any

__all__ = ["main"]


def _interrupted_while_starting(signum: int, frame: Any) -> None:
    sys.stderr.write("flexshape: interrupted\n")
    sys.stderr.flush()
    raise SystemExit(130)


def main() -> None:
    """Run the command line, exiting 130 on a Ctrl-C during its start-up."""
    previous = signal.getsignal(signal.SIGINT)
    if previous is not signal.SIG_IGN:  # a shell's background job ignores Ctrl-C; so do we
        signal.signal(signal.SIGINT, _interrupted_while_starting)
    try:
        from flexshape.cli import main as cli_main
    finally:
        signal.signal(signal.SIGINT, previous)
    cli_main()


if __name__ == "__main__":  # pragma: no cover
    main()
