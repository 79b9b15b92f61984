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
            help="A directory written by `uvms compare --out` (or `uvms simulate --out`), by `uvms compare "
            "--scenario spatial --out`, or a spatial sweep's (`uvms sweep --scenario spatial --out`).",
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
    """Write one self-contained HTML page of a comparison: Table 1, figures, scenario, seeds, gains.

    Table 1 with the paper's numbers, ours and their ratio; Fig. 3 and Fig. 4; every run's seed
    and gains; the scenario; the package versions; and, with --sweep PATH, that sweep's figures
    and its summary (the one `uvms sweep` prints). Everything is embedded: the page opens offline
    as one file. A figure drawn from other runs than its table's (its run-set fingerprint differs)
    is left out, with a note on the page and a warning here.

    A spatial comparison's folder (`uvms compare --scenario spatial --out`) gets the spatial page:
    every run's RMS, thrust energy and attitude (a run whose thrusters sat at a limit for more
    than the scenario's share of the time is marked saturated), the figure, each run's
    interactive 3-D view and the scenario; with --sweep, a spatial sweep's summary and figures.
    A spatial sweep's folder alone gets a page of the sweep.

    Examples
    --------
        uvms compare --out out && uvms report out

        uvms sweep --uncertainty 0.2:0.8:7 --seeds 10 --out sweep-u && uvms plot sweep-u

        uvms report out --sweep sweep-u --out results.html

        uvms tune --labels csmc,nftsmc+do --out tune-out && uvms report out --tune tune-out

        uvms compare --scenario spatial --out sp && uvms report sp --sweep sweep-sp
    """
    from uvms.report import left_out, write_report

    if sweep is not None and no_sweep:
        raise typer.BadParameter(
            f"--sweep {sweep} and --no-sweep contradict each other; give one",
            param_hint="--sweep / --no-sweep",
        )
    if page is not None and old_output is not None:
        raise fail("--output is the old spelling of --out: give one of them")
    output = page or old_output
    try:
        spatial = _spatial(out_dir, sweep, tune)
        if spatial is not None:
            from uvms.report.spatial import write_spatial_report

            path = write_spatial_report(*spatial, output)
            notes: list[str] = []
        else:
            path = write_report(out_dir, sweep, output, tune)
            notes = [] if quiet else left_out(out_dir, sweep, tune)
    except ValueError as exc:
        raise fail(str(exc)) from None
    except OSError as exc:
        raise fail(f"cannot write the report: {exc}") from None
    for note in notes:
        err.print(f"[bold yellow]warning:[/] {escape(note)}", highlight=False, soft_wrap=True)
    sys.stdout.write(f"{path}\n")


def _spatial(out_dir: Path, sweep: Path | None, tune: Path | None) -> tuple[Path | None, Path | None] | None:
    """``(spatial comparison, spatial sweep)`` for the spatial page, None for the planar one.

    A ``ValueError`` for a mix: a spatial folder with a planar sweep or a tuning study, or the
    other way round.
    """
    from uvms.io import is_spatial_sweep
    from uvms.report.spatial import is_spatial_comparison

    comparison = is_spatial_comparison(out_dir)
    alone = not comparison and is_spatial_sweep(out_dir)
    spatial_sweep = sweep is not None and is_spatial_sweep(sweep)
    if not (comparison or alone or spatial_sweep):
        return None
    if tune is not None:
        raise ValueError(f"--tune {tune}: a tuning study is of the planar scenario; {out_dir} is spatial")
    if alone:
        if sweep is not None:
            raise ValueError(f"{out_dir} is a sweep; give a spatial comparison's folder with --sweep {sweep}")
        return None, out_dir
    if not comparison:
        raise ValueError(
            f"--sweep {sweep} is a sweep of the spatial scenario; give it with a spatial comparison's "
            "folder (uvms compare --scenario spatial --out DIR)"
        )
    if sweep is not None and not spatial_sweep:
        raise ValueError(
            f"--sweep {sweep}: not a finished sweep of the spatial scenario; {out_dir} is a spatial "
            "comparison (uvms sweep --scenario spatial --out DIR)"
        )
    return out_dir, sweep


def register(app: typer.Typer) -> None:
    """Add ``uvms report`` to ``app``."""
    add_commands(app, report)


__all__ = ["register", "report"]
