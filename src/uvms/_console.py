"""The ``uvms`` console script: a Ctrl-C while the command line is still loading is one line.

The commands handle Ctrl-C themselves once they run (:mod:`uvms.simulation.interrupt`, the sweep's
own handling). Before that, while Python imports the CLI and its libraries (up to a second or so
on a busy machine) or while typer parses the options, a Ctrl-C would end in a traceback; here it
ends in one line and exit code 130 (128 + SIGINT), as the commands' own interrupts do. Nothing has
been written at that point: every command takes its output folder's lock only after that.
"""

from __future__ import annotations

import sys

INTERRUPTED = 130
"""Exit code of an interrupted command (128 + SIGINT), as the commands use."""


def main() -> None:
    """Load and run the command line; a Ctrl-C that escapes it is one ``error:`` line."""
    try:
        from uvms.cli import app

        app()
    except KeyboardInterrupt:
        sys.stderr.write("error: interrupted before the command began; nothing was written\n")
        raise SystemExit(INTERRUPTED) from None
