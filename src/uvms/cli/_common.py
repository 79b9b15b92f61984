"""What every command shares: the consoles, the one ``fail``, the error type and the shared options.

Only typer and rich are imported here, so that ``uvms --help`` starts in a fraction of a second;
each command imports the library it calls inside its body.
"""

from __future__ import annotations

import inspect
import logging
import os
import sys
import traceback
import warnings
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager, nullcontext
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.markup import escape
from rich.measure import Measurement
from rich.table import Table
from rich.text import Text

from uvms.cli._settings import RUN
from uvms.paper import TABLE1

err = Console(stderr=True, emoji=False)
"""Messages and progress: standard error."""


stdout = Console(emoji=False)
"""Results: standard output (rich looks ``sys.stdout`` up at each print, so test runners capture it)."""


class UserError(Exception):
    """A mistake in the options or the files: reported as one line per line of it, exit code 1."""

    code = 1


class Interrupted(UserError):
    """Ctrl-C stopped the work; what was finished is kept (exit code 130, as for SIGINT)."""

    code = 130


DEBUG = "UVMS_DEBUG"
"""Environment variable that, set to anything but ``0`` (or ``uvms --debug``), shows tracebacks."""


def debugging() -> bool:
    """Whether tracebacks are wanted (``uvms --debug`` or ``UVMS_DEBUG=1``): for a bug report."""
    return os.environ.get(DEBUG, "") not in ("", "0")


def quiet_libraries() -> None:
    """Keep the libraries' loggers from printing tracebacks beside the command's one line.

    Dask's client (``distributed.client - ERROR`` with chained ``CommClosedError`` and
    ``CancelledError`` tracebacks when a scheduler dies) and the other libraries log only critical
    records: the command says what happened in its own one line, and prints nothing through
    :mod:`logging` itself. Not with :func:`debugging`.
    """
    if not debugging():
        logging.disable(logging.ERROR)


def _chain(exc: BaseException) -> list[BaseException]:
    """``exc`` and what caused it, oldest first, also where ``from None`` hid it from the user."""
    seen: list[BaseException] = []
    current: BaseException | None = exc
    while current is not None and current not in seen:
        seen.append(current)
        current = current.__cause__ or current.__context__
    return seen[::-1]


def fail(message: str, code: int = 1) -> typer.Exit:
    """Print ``message`` (one ``error:`` line per line of it) and return the exit to raise.

    With :func:`debugging`, the exception being handled (and every one it came from) is printed
    first, whole: what a bug report needs.
    """
    handled = sys.exc_info()[1]
    if debugging() and handled is not None:
        for exc in _chain(handled):
            sys.stderr.write(
                "".join(traceback.format_exception(type(exc), exc, exc.__traceback__, chain=False))
            )
    for line in message.splitlines() or [""]:
        err.print(f"[bold red]error:[/] {escape(line)}", highlight=False, soft_wrap=True)
    return typer.Exit(code=code)


def command_help(doc: str | None) -> str:
    r"""A command's help from its docstring, for click's plain formatter (no markup: units survive).

    The numpy-style ``Examples`` section becomes one block that click prints as written (``\\b``),
    one command per line; the rest is wrapped to the terminal.
    """
    text = inspect.cleandoc(doc or "")
    head, found, examples = text.partition("\nExamples\n--------\n")
    if not found:
        return text
    lines = [line.strip() for line in examples.splitlines() if line.strip()]
    return head.rstrip() + "\n\n\b\nExamples:\n" + "\n".join(f"  {line}" for line in lines)


def add_commands(app: typer.Typer, *commands: Callable[..., None]) -> None:
    """Register ``commands`` on ``app`` under their function names (``_`` as ``-``): the one way."""
    for command in commands:
        name = command.__name__.rstrip("_").replace("_", "-")  # list_ is the command list
        app.command(name=name, help=command_help(command.__doc__))(command)


def given(ctx: typer.Context, names: Iterable[str]) -> frozenset[str]:
    """The options among ``names`` that the user gave on the command line (not left at the default)."""
    sources = {name: ctx.get_parameter_source(name) for name in names}
    return frozenset(
        name for name, source in sources.items() if source is not None and source.name != "DEFAULT"
    )


@contextmanager
def gain_warnings(quiet: bool) -> Iterator[None]:
    """Turn the library's ``GainWarning``s into one-line messages on standard error."""
    from uvms.controllers import GainWarning

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", GainWarning)
        yield
    seen = set()
    for w in caught:
        if issubclass(w.category, GainWarning) and str(w.message) not in seen and not quiet:
            seen.add(str(w.message))
            err.print(f"[yellow]warning:[/] {escape(str(w.message))}", highlight=False)


def show_table(table: Table, console: Console | None = None) -> None:
    """Print ``table``; where it is wider than the terminal (or a pipe's 80 columns), stack it.

    Stacked, each row becomes one line of ``header = value`` pairs, so that no number is cut; a
    blank first cell (a row that continues the one above, as Table 1's y axis) repeats the one above.
    """
    console = console or stdout
    if Measurement.get(console, console.options.update_width(10**4), table).maximum <= console.width:
        console.print(table)
        return
    if table.title:
        console.print(table.title, highlight=False)
    headers = [_plain(column.header) for column in table.columns]
    columns = [[_plain(cell) for cell in column.cells] for column in table.columns]
    for i in range(1, table.row_count):
        columns[0][i] = columns[0][i] or columns[0][i - 1]
    for i in range(table.row_count):
        values = [column[i] for column in columns]
        line = ", ".join(f"{h} = {v}" if h else v for h, v in zip(headers, values, strict=True) if v)
        console.print(line, markup=False, highlight=False, soft_wrap=True)


def _plain(cell: object) -> str:
    return Text.from_markup(cell).plain if isinstance(cell, str) else str(getattr(cell, "plain", cell))


def write_new_file(file: Path, text: str, force: bool) -> None:
    """Write ``text`` to ``file`` for the ``new FILE`` commands, after checking where it goes.

    Refused, with one ``error:`` line (exit 1) each: a folder, an existing file unless ``force``, a
    parent that is a file or that does not exist, a file that cannot be written.
    """
    if file.is_dir():
        raise fail(f"{file}: is a directory")
    if file.exists() and not force:
        raise fail(f"{file}: exists; give --force to overwrite it")
    if file.parent.exists() and not file.parent.is_dir():
        raise fail(f"{file}: {file.parent} is a file, not a directory")
    if not file.parent.is_dir():
        raise fail(f"{file}: the directory {file.parent} does not exist")
    try:
        file.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise fail(f"{file}: cannot write it: {exc.strerror or exc}") from None


def unique_labels(text: str) -> list[str]:
    """The comma-separated labels of ``--labels``, each once; a ``BadParameter`` for none or a repeat."""
    labels = [label.strip() for label in text.split(",") if label.strip()]
    if not labels:
        raise typer.BadParameter("give at least one label", param_hint="--labels")
    repeated = sorted({label for label in labels if labels.count(label) > 1})
    if repeated:
        raise typer.BadParameter(
            f"{text!r}: {', '.join(repeated)} given twice; give each label once", param_hint="--labels"
        )
    return labels


@contextmanager
def run_failures(keep: Callable[[Any], str], prefix: str = "", hint: str = "") -> Iterator[None]:
    """One run's failures as one line each, keeping what it computed (``keep(result)`` says where).

    A diverged run is a ``UserError`` (exit 1) with ``prefix``, the divergence (its state's arrays
    on the one line), ``hint`` and ``keep``'s words; Ctrl-C an ``Interrupted`` (exit 130); a log too
    large for memory a ``UserError``.
    """
    from uvms.errors import SimulationDiverged, SimulationInterrupted
    from uvms.simulation.budget import MemoryBudgetError

    try:
        yield
    except SimulationDiverged as exc:
        text = " ".join(str(exc).split())
        raise UserError(f"{prefix}{text}{hint}{keep(exc.result)}") from None
    except MemoryBudgetError as exc:
        raise UserError(str(exc)) from None
    except SimulationInterrupted as exc:
        raise Interrupted(f"{exc}{keep(exc.result)}") from None


def status(text: str, quiet: bool) -> Any:
    """A spinner with ``text`` on standard error, or nothing when ``quiet``."""
    return nullcontext() if quiet else err.status(text, spinner="dots")


@contextmanager
def label_progress(wanted: list[str], quiet: bool) -> Iterator[Callable[[str], None]]:
    """A spinner over a comparison's runs, with the library's gain warnings as one-line messages.

    Yields ``progress(label)``, to be called after each run: the spinner lists the runs done.
    """
    done: list[str] = []
    with gain_warnings(quiet), status("", quiet) as spinner:

        def progress(label: str) -> None:
            done.append(label)
            if spinner is not None:
                spinner.update(f"ran {', '.join(done)} ...")

        if spinner is not None:
            spinner.update(f"running {', '.join(wanted)} (the first run compiles the kernels) ...")
        yield progress


class NoisePreset(StrEnum):
    """The sensor-noise presets of :meth:`uvms.scenario.Noise.preset`."""

    paper = "paper"
    zero_mean = "zero-mean"
    off = "off"


PAPER_LABELS = tuple(TABLE1)
"""The paper's comparison, by the labels of its Table 1: csmc, ntsmc, nftsmc+do."""

Seed = Annotated[int, typer.Option(min=0, help="Seed of the model error and the sensor noise.")]
Uncertainty = Annotated[float, typer.Option(help=RUN["uncertainty"])]
UncertaintyModel = Annotated[
    str | None, typer.Option(help=RUN["uncertainty_model"] + ". Default: the scenario's (uniform).")
]
NoiseOpt = Annotated[
    NoisePreset, typer.Option(help="Sensor noise: paper (as printed, mean 0.01 m), zero-mean, or off.")
]
Duration = Annotated[float, typer.Option(help=RUN["duration"])]
Dt = Annotated[float, typer.Option(help=RUN["dt"])]
ControlPeriod = Annotated[
    float | None,
    typer.Option(help=RUN["control_period"] + " Default: 1 ms, or --dt where that is coarser."),
]
ScenarioFile = Annotated[
    Path | None,
    typer.Option(
        "--scenario",
        help="Scenario file (TOML, see `uvms scenario new`): the base scenario and gains; the options "
        "given on the command line override it. Or a built-in name: paper (the default) or spatial "
        "(docs/spatial.md). A file with a model key in [scenario] is spatial (`uvms scenario new "
        "FILE --spatial`); simulate and compare run both kinds.",
    ),
]
Force = Annotated[
    bool,
    typer.Option(
        "--force", help="Replace the results already in --out (written beside them, then swapped in)."
    ),
]
AsJson = Annotated[bool, typer.Option("--json", help="Print the results as JSON only.")]
Quiet = Annotated[bool, typer.Option("--quiet", "-q", help="No progress or messages on standard error.")]
