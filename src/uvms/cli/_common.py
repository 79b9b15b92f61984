"""What every command shares: the consoles, the one ``fail``, the error type and the shared options.

Only typer and rich are imported here, so that ``uvms --help`` starts in a fraction of a second;
each command imports the library it calls inside its body.
"""

from __future__ import annotations

import inspect
import logging
import math
import os
import re
import sys
import textwrap
import traceback
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any

import typer
from rich import box
from rich.console import Console
from rich.markup import escape
from rich.measure import Measurement
from rich.table import Table
from rich.text import Text

from uvms.cli._settings import CHOICES, DEFAULTS, RUN
from uvms.paper import TABLE1
from uvms.plugins import entry_point_names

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
    one command per line, a command too long for 80 columns continued on the next with `` \\``
    (it still pastes into a shell); the rest is wrapped to the terminal.
    """
    text = inspect.cleandoc(doc or "")
    head, found, examples = text.partition("\nExamples\n--------\n")
    if not found:
        return text
    lines = [line.strip() for line in examples.splitlines() if line.strip()]
    shown = [f"  {part}" for line in lines for part in _shell_lines(line, EXAMPLE_WIDTH)]
    return head.rstrip() + "\n\n\b\nExamples:\n" + "\n".join(shown)


EXAMPLE_WIDTH = 76
"""The widest example line of a help screen: 80 columns less click's indent and the block's (2 + 2)."""


def _shell_lines(command: str, width: int) -> list[str]:
    """``command`` in lines of at most ``width``, each but the last ending in a backslash, the rest indented.

    A line breaks before an option, not between an option and its value.
    """
    words: list[str] = []
    for word in command.split(" "):  # an option and its value stay on one line
        if words and words[-1].startswith("-") and " " not in words[-1] and not word.startswith("-"):
            words[-1] += f" {word}"
        else:
            words.append(word)
    lines: list[str] = []
    line = ""
    for word in words:
        if line and len(line) + 1 + len(word) + 2 > width:
            lines.append(f"{line} \\")
            line = f"    {word}"
        else:
            line = f"{line} {word}" if line else word
    return [*lines, line]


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
    """Turn the library's ``GainWarning``s into one-line messages on standard error.

    Also when the block raises (a run that diverges): the warning that foretold it comes first.
    """
    from uvms.controllers import gain_messages

    try:
        with gain_messages() as said:
            yield
    finally:
        if not quiet:
            for message in said:
                err.print(f"[yellow]warning:[/] {escape(message)}", highlight=False)


def say_default_gain_warnings(labels: Iterable[str], quiet: bool, swept: Iterable[str] = ()) -> None:
    """Say once, a line each, what the labels' default gains warn of (NFTSMC's γ ≤ p/q).

    ``sweep``, ``tune`` and ``benchmark`` build the gains of their runs in worker processes, where a
    warning is lost or would be said once per run; the defaults' warnings are the same on every
    run, so the command says them here, before any work. A controller with a gain in ``swept`` (a
    grid field) is left out: which values run is the grid's, not the defaults'.
    """
    from dataclasses import fields

    from uvms.controllers import controller_spec
    from uvms.simulation.closed_loop import parse_label

    swept = set(swept)
    keys = sorted({parse_label(label)[0] for label in labels})
    with gain_warnings(quiet):
        for key in keys:
            gains = controller_spec(key).gains
            if not swept & {f.name for f in fields(gains)}:
                gains()


def new_table(title: str) -> Table:
    """An empty table in the commands' one style: a rule under the header, no frame, two spaces apart.

    ``title`` is plain text (escaped here: ``[m]`` stays). A header may hold a line break (``RMS⏎[m]``)
    to take two short lines rather than one wide one; stacked, it is read as one line.
    """
    return Table(
        title=escape(title),
        box=box.SIMPLE_HEAD,
        show_edge=False,
        pad_edge=False,
        collapse_padding=True,
        title_justify="left",
    )


def metric_cell(value: Any) -> str:
    """A metric as a table cell: 3 significant digits, ``-`` for None or NaN (not measured).

    From 1,000 to 100,000 without an exponent (``19500``, not ``1.95e+04``: the chattering per
    second of a run, which would otherwise widen the effort table past 80 columns).
    """
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    if not isinstance(value, float):
        return str(value)
    text = f"{value:.3g}"
    return f"{float(text):.0f}" if 1e3 <= abs(value) < 1e5 else text


def metric_table(rows: list[dict[str, Any]], title: str, columns: tuple[tuple[str, str], ...]) -> Table:
    """One row per label: its ``label`` and the metrics of ``columns``, (key, header) pairs.

    A metric a row lacks shows ``-``.
    """
    table = new_table(title)
    table.add_column("label", justify="left")
    for _, header in columns:
        table.add_column(escape(header), justify="right")
    for row in rows:
        table.add_row(escape(row["label"]), *(metric_cell(row.get(name)) for name, _ in columns))
    return table


def show_table(table: Table, console: Console | None = None) -> None:
    """Print ``table`` where it fits the terminal (or a pipe's 80 columns), else stack it.

    Only a column made with ``overflow="fold"`` (free text, such as a description) may wrap inside
    the table; the others keep each cell on one line, so no number is cut. Where the table does not
    fit even so, it is stacked: the title, then for each row its first cell as ``header: value`` and
    every other cell below it as ``  header: value``, one line per field, folded to the terminal's
    width; a blank first cell (a row that continues the one above, as Table 1's y axis) repeats the
    one above.
    """
    console = console or stdout
    wide = console.options.update_width(10**4)
    for col in table.columns:
        col.no_wrap = col.overflow != "fold"
        if col.no_wrap:  # rich would shrink it below its widest cell: keep that width as the least
            cells = [col.header, *col.cells]
            col.min_width = max(Measurement.get(console, wide, _renderable(c)).maximum for c in cells)
    if Measurement.get(console, wide, table).minimum <= console.width:
        console.print(table)
        return
    width = max(console.width, 20)
    if table.title:
        for line in textwrap.wrap(_plain(table.title), width) or [""]:
            console.print(line, markup=False, highlight=False)
    headers = [
        " ".join(re.sub(r"([_/])\n", r"\1", _plain(column.header)).split()) for column in table.columns
    ]
    columns = [[_plain(cell) for cell in column.cells] for column in table.columns]
    for i in range(1, table.row_count):
        columns[0][i] = columns[0][i] or columns[0][i - 1]
    for i in range(table.row_count):
        for j, (header, column) in enumerate(zip(headers, columns, strict=True)):
            if not column[i]:
                continue
            indent = "" if j == 0 else "  "
            lead = f"{indent}{header}: " if header else indent
            for line in textwrap.wrap(
                " ".join(column[i].split()),
                width,
                initial_indent=lead,
                subsequent_indent=indent + "    ",
                break_on_hyphens=False,
            ):
                console.print(line, markup=False, highlight=False, soft_wrap=True)


def _renderable(cell: object) -> Text:
    return (
        Text.from_markup(cell)
        if isinstance(cell, str)
        else cell
        if isinstance(cell, Text)
        else Text(str(cell))
    )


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


def check_target(file: Path, option: str) -> None:
    """Refuse a file to be written (its missing folders made) that cannot be, before any work.

    One ``error:`` line (exit 1) naming ``option`` and the path as given: a folder, a folder on
    the way that is a file, a folder that cannot be written into.
    """
    if file.is_dir():
        raise fail(f"{option} {file}: is a directory; give a file's path")
    folder = file.parent
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    if not folder.is_dir():
        raise fail(f"{option} {file}: {folder} is a file, not a directory")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise fail(f"{option} {file}: cannot write into {folder} (permission denied)")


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


def check_budget_setting() -> None:
    """Refuse a ``UVMS_MEMORY_BUDGET`` that is not a size before any work: a ``UserError`` naming it.

    For the commands whose runs do not all pass :func:`uvms.simulation.budget.check_memory`
    (tune, benchmark), which would otherwise run as if it were unset.
    """
    from uvms.simulation.budget import MemoryBudgetError, memory_budget

    try:
        memory_budget()
    except MemoryBudgetError as exc:
        raise UserError(str(exc)) from None


def warn(notes: Iterable[str], quiet: bool) -> None:
    """Each of ``notes`` as a ``warning:`` on standard error (folded to the terminal), unless ``quiet``."""
    for note in notes:
        if not quiet:
            err.print(f"[yellow]warning:[/] {escape(note)}", highlight=False)


STEP_COST = 2e-6
"""About what one closed-loop step of the paper's machine costs on a laptop core [s], for ETAs; a
command on another machine gives ``uvms.cli._source.step_cost`` of its scenario (by its size)."""


def cores() -> int:
    """The cores this process may run on: what a batch of runs spreads over."""
    affinity = getattr(os, "sched_getaffinity", None)
    return len(affinity(0)) if affinity is not None else os.cpu_count() or 1


RUN_BYTES = 1024
"""About what one run's row of a results table takes in memory while a sweep merges it [bytes]."""


def check_run_memory(runs: int, duration: float, what: str, remedy: str) -> None:
    """Refuse ``runs`` runs of ``duration`` [s] whose tables would not fit the memory budget, before work.

    Each run keeps a row (:data:`RUN_BYTES`) and its error-norm trace, one point a second; a
    ``UserError`` names ``what``, the estimate and ``remedy``.
    """
    from uvms.simulation.budget import MemoryBudgetError, check_memory

    trace = 8.0 * (duration + 2.0)
    try:
        check_memory(runs * (RUN_BYTES + 2 * trace), what, remedy)
    except MemoryBudgetError as exc:
        raise UserError(str(exc)) from None


@dataclass(frozen=True)
class WorkPart:
    """One part of a command's work, for :func:`announce_work`: ``tuning: 96 trial runs, 2.1e+07 steps``."""

    name: str
    """What the part is (``tuning``, ``benchmark``)."""
    runs: int
    """Its runs."""
    steps: float
    """Their integration steps in all."""
    seconds: float
    """About what they cost on one core [s]: each machine's steps at its cost a step."""
    unit: str = "runs"
    """What its runs are called (``trial runs``)."""


def announce_work(
    steps: float | Sequence[WorkPart],
    quiet: bool,
    *,
    runs: int | None = None,
    spread: int = 1,
    stop: str = "Ctrl-C stops it and keeps what is done",
    step_cost: float = STEP_COST,
) -> None:
    """Say how long the work will take, before it starts, when that is more than half a minute.

    ``steps`` integration steps in all, ``runs`` runs (said when given), spread over ``spread``
    cores; ``stop`` says what Ctrl-C keeps. The estimate is ``step_cost`` a step
    (:data:`STEP_COST`, or ``uvms.cli._source.step_cost`` of the machine). Work of several parts
    (``steps`` a sequence of :class:`WorkPart`, each with its own machines' cost) is said part by
    part, then its total: ``tuning: N trial runs, S steps; benchmark: M runs, S' steps: about ...``
    (one part alone as one number of steps, at its mean cost a step).
    """
    if isinstance(steps, int | float) or len([p for p in steps if p.runs]) == 1:
        digits = "g"
        if not isinstance(steps, int | float):  # one part: said as one, at its mean cost a step
            (one,) = [p for p in steps if p.runs]
            steps, runs, step_cost = one.steps, one.runs, one.seconds / max(one.steps, 1.0)
            digits = ".3g"
        parts = [WorkPart("", runs or 0, float(steps), steps * step_cost)]
        said = f"{runs:,} runs, " if runs is not None else ""
        said += f"{steps:.3g} integration steps"
        cost = f" at ~{step_cost * 1e6:{digits}} µs a step"
    else:
        parts = [part for part in steps if part.runs]
        said = "; ".join(f"{p.name}: {p.runs:,} {p.unit}, {p.steps:.3g} integration steps" for p in parts)
        cost = " at each machine's cost a step"
    seconds = sum(part.seconds for part in parts) / max(spread, 1)
    if quiet or seconds < 30:
        return
    units = (
        ("years", 365.25 * 86400.0),
        ("days", 86400.0),
        ("hours", 3600.0),
        ("minutes", 60.0),
        ("seconds", 1.0),
    )
    unit, size = next((u, s) for u, s in units if seconds >= s)
    where = f" on {spread} cores" if spread > 1 else ""
    err.print(
        f"{said}: about {seconds / size:.3g} {unit} of work{where}{cost}; {stop}",
        highlight=False,
    )


class WorkProgress:
    """Progress of a long job on standard error: a bar with an ETA on a terminal, else a line a minute.

    Use as a context manager; call :meth:`update` with ``(done, total)``. Where standard error is
    no terminal (a log file, CI), a bar would print nothing until the end, so a plain line is
    printed at most every ``every`` seconds (and when the work is done): ``NAME: 120 of 3,500 runs
    (3 %), 61 s, about 28 min left``. Nothing with ``quiet``.
    """

    def __init__(
        self,
        name: str,
        unit: str,
        quiet: bool,
        *,
        every: float = 60.0,
        console: Console | None = None,
        clock: Callable[[], float] | None = None,
    ) -> None:
        import time

        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

        self.name, self.unit, self.quiet, self.every = name, unit, quiet, every
        self.console = console or err
        self.clock = clock or time.monotonic
        self.terminal = self.console.is_terminal
        self.bar = Progress(
            TextColumn(f"[bold]{escape(name)}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn(escape(unit)),
            TimeRemainingColumn(),
            console=self.console,
            disable=quiet or not self.terminal,
        )
        self.task = self.bar.add_task(name, total=None)
        self.started: tuple[float, int] | None = None
        self.last = -math.inf
        self.completed = 0

    def __enter__(self) -> WorkProgress:
        return self

    def __exit__(self, *exc: object) -> None:
        if self.started is not None and self.terminal:
            self.bar.stop()

    def update(self, done: int, total: int) -> None:
        """Record that ``done`` of ``total`` are finished (the first call starts the clock)."""
        now = self.clock()
        if self.started is None:
            self.started = (now, done)
            if self.terminal:
                self.bar.start()
        self.completed = done
        if self.terminal:
            self.bar.update(self.task, completed=done, total=total)
            return
        if self.quiet or (now - self.last < self.every and done < total):
            return
        self.last = now
        elapsed = now - self.started[0]
        rate = (done - self.started[1]) / elapsed if elapsed > 0 else 0.0
        left = f", about {_duration((total - done) / rate)} left" if rate > 0 and done < total else ""
        share = f" ({100 * done / total:.0f} %)" if total else ""
        self.console.print(
            f"{self.name}: {done:,} of {total:,} {self.unit}{share}, {_duration(elapsed)}{left}",
            highlight=False,
            markup=False,
        )


def _duration(seconds: float) -> str:
    """``75`` → ``'75 s'``, ``4000`` → ``'67 min'``, ``90000`` → ``'25 h'``."""
    if seconds < 100:
        return f"{seconds:.0f} s"
    if seconds < 6000:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.3g} h"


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
    """The sensor-noise presets (:meth:`uvms.scenario.GeneralScenario.noise_preset`: the machine's)."""

    paper = "paper"
    zero_mean = "zero-mean"
    off = "off"


PLANAR_MODEL = "paper-planar"
"""The machine of the planar closed loop, by its preset's name (``uvms model show paper-planar``),
for the tables' titles: with a scenario file, its parameters are the file's."""

PAPER_LABELS = tuple(TABLE1)
"""The paper's comparison, by the labels of its Table 1: csmc, ntsmc, nftsmc+do."""

CONTROLLER_CHOICES = (
    *CHOICES["controller"],
    *(name for name in entry_point_names("uvms.controllers") if name not in CHOICES["controller"]),
)
"""The controllers the help lists: the shipped ones (:mod:`uvms.cli._settings`), then the installed
plug-ins by their entry points' names (:mod:`uvms.plugins`; read, not imported: ``--help`` stays quick)."""

Labels = Annotated[
    str,
    typer.Option(
        help="Comma-separated labels, each a controller or controller+observer (controllers: "
        f"{', '.join(CONTROLLER_CHOICES)}; observers: "
        f"{', '.join(o for o in CHOICES['observer'] if o != 'none')}). Default: the paper's Table 1 "
        f"({','.join(TABLE1)}); with --scenario spatial, every controller and nftsmc+do.",
        show_default=False,
    ),
]
"""``--labels`` of compare and sweep: what to run, from the registries."""

PAPER_LABELS_TEXT = ",".join(TABLE1)
"""``--labels``'s default: the paper's Table 1, comma-separated."""

Seed = Annotated[int, typer.Option(min=0, help="Seed of the model error and the sensor noise.")]
Uncertainty = Annotated[float, typer.Option(help=RUN["uncertainty"])]
UncertaintyModel = Annotated[
    str | None, typer.Option(help=RUN["uncertainty_model"] + ". Default: the scenario's (uniform).")
]
NoiseOpt = Annotated[
    NoisePreset,
    typer.Option(
        help="Sensor noise: paper (as printed, mean 0.01 m), zero-mean, or off; on a free or fixed base "
        "zero-mean (the documented sensor levels) or off."
    ),
]
Duration = Annotated[
    float,
    typer.Option(
        help=RUN["duration"] + f" Default: {DEFAULTS['paper_duration']:g} s on the paper's scenario, "
        f"{DEFAULTS['spatial_duration']:g} s on the spatial one, or a scenario file's.",
        show_default=False,
    ),
]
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
