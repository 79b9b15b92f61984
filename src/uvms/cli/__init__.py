"""The ``uvms`` command line. Each command: check the options, make one library call, report.

Messages and progress go to standard error; results to standard output. A user's mistake gets a
one-line message and exit code 1 (2 for usage errors, as typer/click give them), never a traceback.

One module per command group, each with a ``register(app)`` that adds its commands:

- :mod:`uvms.cli.release`: ``release``;
- :mod:`uvms.cli.runs`: ``simulate``, ``compare``;
- :mod:`uvms.cli.sweep`: ``sweep``, ``plot``;
- :mod:`uvms.cli.tune`: ``tune``;
- :mod:`uvms.cli.benchmark`: ``benchmark``;
- :mod:`uvms.cli.identify`: ``identify``;
- :mod:`uvms.cli.scenario`: ``scenario show|new``;
- :mod:`uvms.cli.model`: ``model list|show|new|plot|animate|view``;
- :mod:`uvms.cli.report`: ``report``;
- :mod:`uvms.cli.animate`: ``animate``;
- :mod:`uvms.cli.replay`: ``replay``.

What they share (the consoles, :func:`~uvms.cli._common.fail`, the error type, the common options)
is in :mod:`uvms.cli._common`. The modules import only typer and rich at the top, so ``uvms --help``
starts at once; each command imports the library it calls when it runs.
"""

from __future__ import annotations

import os
from typing import Annotated

import typer

from uvms.cli import animate, benchmark, identify, model, release, replay, report, runs, scenario, sweep, tune
from uvms.cli._common import DEBUG, quiet_libraries

__all__ = ["app", "main"]

app = typer.Typer(
    help="Simulate underwater vehicle-manipulator systems and their robust controllers.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


def _show_version(value: bool) -> None:
    """Print ``uvms VERSION`` and stop (from the installed package's metadata: no library import)."""
    if value:
        from importlib.metadata import version

        typer.echo(f"uvms {version('uvms')}")
        raise typer.Exit


@app.callback()
def _main(
    show_version: Annotated[
        bool,
        typer.Option(
            "--version", callback=_show_version, is_eager=True, help="Print the version of uvms and exit."
        ),
    ] = False,
    debug: Annotated[
        bool,
        typer.Option(
            "--debug",
            help="Show the whole traceback behind an error, and the libraries' logs (for a bug "
            "report); the same as UVMS_DEBUG=1.",
        ),
    ] = False,
) -> None:
    """Simulate underwater vehicle-manipulator systems and their robust controllers."""
    if debug:
        os.environ[DEBUG] = "1"
    quiet_libraries()


for _group in (release, runs, sweep, tune, benchmark, identify, scenario, model, report, animate, replay):
    _group.register(app)


def main() -> None:  # pragma: no cover - the console-script entry point
    """Run the command line."""
    app()
