"""``uvms report``: one self-contained HTML page of a comparison (and a sweep).

:func:`register` adds the command to the ``uvms`` application. A directory with nothing to
report, or a sweep that has not finished, gets a one-line message on standard error and exit
code 1; the page's path goes to standard output.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape

from uvms.cli._common import Quiet, add_commands, err, fail


def report(
    out_dir: Annotated[
        Path,
        typer.Argument(
            metavar="OUT_DIR",
            help="A directory written by `uvms compare --out` (any --scenario), `uvms simulate --out`, or "
            "a finished sweep's (`uvms sweep --out`).",
        ),
    ],
    sweep: Annotated[
        Path | None,
        typer.Option(
            metavar="PATH",
            help="A finished sweep directory (`uvms sweep --out`) to include. Without it the page has no "
            "sweep: none is looked for beside OUT_DIR.",
        ),
    ] = None,
    no_sweep: Annotated[
        bool, typer.Option("--no-sweep", help="Include no sweep (the default, said explicitly).")
    ] = False,
    tune: Annotated[
        Path | None,
        typer.Option(
            metavar="PATH",
            help="A tuning study's directory (`uvms tune --out`) to include: its fair Table 1 and "
            "Pareto figure.",
        ),
    ] = None,
    page: Annotated[
        Path | None, typer.Option("--out", help="Where to write the page (default: OUT_DIR/report.html).")
    ] = None,
    old_output: Annotated[Path | None, typer.Option("--output", hidden=True)] = None,  # the old spelling
    quiet: Quiet = False,
) -> None:
    """Write one self-contained HTML page of a comparison of any machine, a run or a sweep.

    One page for every machine: its sections come from what the results hold. Table 1 with
    the paper's numbers, ours and their ratio where the runs have them; the metrics every run
    has (tracking; effort, thrust, attitude and joint speeds); the figures of the folder; the
    interactive 3-D view of each run of a free- or fixed-base machine; every run's seed and
    gains; the scenario; the package versions; and, with --sweep PATH, that sweep's summary
    (the one `uvms sweep` prints) and figures. A sweep's folder alone gets a page of the sweep.
    Everything is embedded: the page opens offline as one file. A figure drawn from other runs
    than its table's (its run-set fingerprint differs), or a sweep of another machine than the
    runs', is noted on the page and warned of here.

    Examples
    --------
        uvms compare --out out && uvms report out

        uvms sweep --uncertainty 0.2:0.8:7 --seeds 10 --out sweep-u && uvms plot sweep-u

        uvms report out --sweep sweep-u --out results.html

        uvms tune --labels csmc,nftsmc+do --out tune-out && uvms report out --tune tune-out

        uvms compare --scenario spatial --out sp && uvms report sp --sweep sweep-sp
    """
    from uvms.report.page import publish

    if sweep is not None and no_sweep:
        raise typer.BadParameter(
            f"--sweep {sweep} and --no-sweep contradict each other; give one",
            param_hint="--sweep / --no-sweep",
        )
    if page is not None and old_output is not None:
        raise fail("--output is the old spelling of --out: give one of them")
    try:
        path, notes = publish(out_dir, sweep, page or old_output, tune)
    except ValueError as exc:
        raise fail(str(exc)) from None
    except OSError as exc:
        raise fail(f"cannot write the report: {exc}") from None
    for note in [] if quiet else notes:
        err.print(f"[bold yellow]warning:[/] {escape(note)}", highlight=False, soft_wrap=True)
    sys.stdout.write(f"{path}\n")


def register(app: typer.Typer) -> None:
    """Add ``uvms report`` to ``app``."""
    add_commands(app, report)


__all__ = ["register", "report"]
