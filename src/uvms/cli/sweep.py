"""``uvms sweep`` and ``uvms plot``: sweeps from the command line, and their figures."""

from __future__ import annotations

import json
import math
import re
import sys
import time
from collections.abc import Collection
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.markup import escape
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

from uvms.cli._common import (
    PAPER_LABELS_TEXT,
    AsJson,
    Duration,
    Interrupted,
    Labels,
    NoiseOpt,
    NoisePreset,
    Quiet,
    ScenarioFile,
    UncertaintyModel,
    UserError,
    add_commands,
    announce_work,
    check_run_memory,
    cores,
    err,
    fail,
    given,
    new_table,
    say_default_gain_warnings,
    show_table,
    warn,
)
from uvms.cli._settings import SWEEP
from uvms.cli._source import ModelOpt

if TYPE_CHECKING:
    from uvms.sweeps import SweepSpec


def _stored_runs(out: Path) -> int:
    """Runs in the chunk files of ``out`` (0 if they cannot be listed): what a resume starts from."""
    from uvms.sweeps.store import SweepStore

    try:
        return sum(stop - start for start, stop, _ in SweepStore(out).chunk_files())
    except (OSError, ValueError):
        return 0


def build_spec(
    ranges: dict[str, str | None],
    grid: list[str],
    labels: str,
    seeds: int,
    base_seed: int,
    duration: float,
    noise: str,
    scenario_file: Path | None = None,
    given: Collection[str] = (),
    uncertainty_model: str | None = None,
    model: str | None = None,
) -> SweepSpec:
    """The sweep's specification from the options, checked.

    With ``scenario_file``, the file's scenario and gains are the base of every grid point; of
    ``duration`` and ``noise`` only those named in ``given`` (given on the command line) override it.
    ``scenario_file`` may name a built-in scenario instead (:data:`uvms.cli._source.BUILT_IN`):
    ``paper`` is the default, ``spatial`` sweeps the general loop's built-in scenario, as do a
    general file and ``model`` (``--model``; :func:`uvms.cli._source.choose` decides, and
    :meth:`~uvms.cli._source.Source.sweep_base` reads the base). The fields and the default labels
    are the loop's. ``uncertainty_model`` (given) sets the base scenario's model of the
    controller's parameters. The memory the sweep's tables will take is checked against the
    budget before anything is made.
    """
    from uvms.cli._source import choose
    from uvms.sweeps import SweepSpec

    source = choose(scenario_file, model, quiet=True)
    given_as: dict[str, str] = {}
    try:
        config, duration, noise_preset = source.sweep_base(duration, noise, given, uncertainty_model)
        wanted = source.labels(labels, "labels" in given)
        values = _grid_values(ranges, grid, source.kind, given_as)
        _check_size(values, len(wanted), seeds, max([duration, *values.get("duration", ())]))
        return SweepSpec(
            grid=values,
            labels=tuple(wanted),
            seeds=seeds,
            base_seed=base_seed,
            duration=duration,
            noise=noise_preset,
            config=config,
            scenario=source.kind,
        )
    except ValueError as exc:
        raise UserError(_as_given(str(exc), given_as)) from None


def _as_given(message: str, given_as: dict[str, str]) -> str:
    """The specification's ``grid.FIELD = [values]: ...`` as the user gave it (``--Gamma 1,5: ...``)."""
    for name, shown in given_as.items():
        head = f"grid.{name} = "
        if message.startswith(head) and ": " in message:
            return f"{shown}:{message.split(':', 1)[1]}"
    return message


def _grid_values(
    ranges: dict[str, str | None],
    grid: list[str],
    scenario: str,
    given_as: dict[str, str] | None = None,
) -> dict[str, tuple[float, ...]]:
    """The swept fields' values from their options and ``--grid FIELD=...``.

    A ``ValueError`` names the option, the value and the fields ``scenario`` (a sweep's kind) has;
    a field given twice (its option and a ``--grid``, or two ``--grid``) is one. ``given_as``, if
    given, is filled with how each field was given (``--K 1,2``, ``--grid K=1,2``).
    """
    from uvms.sweeps import SWEEP_FIELDS, parse_values
    from uvms.sweeps.spec import unknown_field

    known = SWEEP_FIELDS
    values: dict[str, tuple[float, ...]] = {}
    given_as = {} if given_as is None else given_as  # field → how it was given: refuse a second

    def add(name: str, shown: str, option: str, text: str) -> None:
        if name in given_as:
            raise ValueError(
                f"{shown}: the field {name} is already given by {given_as[name]}; give each field "
                "once (its option or one --grid FIELD=...)"
            )
        given_as[name] = shown
        values[name] = parse_values(option, text)

    for name, text in ranges.items():
        if text is not None:
            option = f"--{name.replace('_', '-')}"
            if name not in known:
                raise ValueError(f"{option} {text}: {unknown_field(name)}")
            add(name, f"{option} {text}", option, text)
    for item in grid:
        name, sep, text = item.partition("=")
        if not sep:
            raise ValueError(f"--grid {item!r}: give FIELD=A:B:N; fields: {', '.join(known)}")
        if name not in known:
            raise ValueError(f"--grid {item!r}: {unknown_field(name)}")
        add(name, f"--grid {item}", f"--grid {name}", text)
    if not values:
        values["uncertainty"] = (0.2,)
    return values


def sweep_notes(spec: SweepSpec) -> list[str]:
    """What the sweep will do that the options may not lead one to expect, one line each, before work.

    Today: a swept observer setting (Γ, ω_o) on labels whose observer has no such setting, whose
    runs are then the same at every value (a sweep where no label has it is refused by
    :class:`~uvms.sweeps.SweepSpec`).
    """
    from uvms.sweeps import SWEEP_FIELDS
    from uvms.sweeps.fields import observer_changes

    notes = []
    for name in spec.grid:
        if not SWEEP_FIELDS[name].observer:
            continue
        without = [label for label in spec.labels if not observer_changes({name: 1.0}, label)]
        if without:
            one = len(without) == 1
            notes.append(
                f"the observer setting {name} is swept, but {', '.join(without)} "
                f"{'has' if one else 'have'} no observer with it: "
                f"{'its' if one else 'their'} runs are the same at every value"
            )
    return notes


def _announce(spec: SweepSpec, quiet: bool) -> None:
    """Say how long a long sweep takes before it starts: its runs, steps and time on every core."""
    from uvms.cli._source import step_cost

    steps = 0
    for point in spec.points():
        scenario = spec.scenario_at(point)
        steps += scenario.control_samples() * scenario.steps_per_control()
    steps *= len(spec.labels) * spec.seeds
    cost = step_cost(spec.scenario_at(spec.points()[0]))
    announce_work(steps, quiet, runs=spec.n_runs, spread=cores(), step_cost=cost)


def _check_size(values: dict[str, tuple[float, ...]], labels: int, seeds: int, duration: float) -> None:
    """Refuse a sweep whose tables would not fit the memory budget, before any run is made."""
    runs = math.prod(len(v) for v in values.values()) * labels * max(seeds, 0)
    check_run_memory(
        runs,
        duration,
        f"a sweep of {runs:,} runs",
        "give fewer --seeds, labels or grid values, or split it into several sweeps",
    )


def run(
    spec: SweepSpec,
    out: Path | None,
    backend: str,
    scheduler: str | None,
    workers: int | None,
    resume: bool,
    as_json: bool,
    quiet: bool,
    allow_version_change: bool = False,
    worker_timeout: float | None = None,
) -> None:
    """Body of ``uvms sweep``.

    Every fault of the environment (a full disk, a read-only or locked ``--out``, a damaged
    store, a missing worker) ends in one line that names it (a :class:`UserError`); repairs the
    sweep makes on its own (a chunk rejected and recomputed, a stale lock taken over) are one
    ``warning:`` line each.
    """
    from uvms.sweeps import SweepError
    from uvms.sweeps.runner import run_sweep
    from uvms.sweeps.summary import summary as summarise

    t0 = time.perf_counter()
    # The bar starts with the first report, i.e. once the directory and the backend are checked.
    bar = Progress(
        TextColumn("[bold]sweep"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("runs"),
        TextColumn("{task.fields[rate]}"),
        TimeRemainingColumn(),
        console=err,
        disable=quiet,
    )
    task = bar.add_task("sweep", total=spec.n_runs, rate="")
    first: list[float] = []

    def progress(done: int, total: int) -> None:
        if not first:
            first.extend([time.perf_counter(), float(done)])
            bar.start()
        elapsed = time.perf_counter() - first[0]
        rate = f"{(done - first[1]) / elapsed:.2f} runs/s" if elapsed > 0 and done > first[1] else ""
        bar.update(task, completed=done, total=total, rate=rate)

    def notice(message: str) -> None:
        err.print(f"[yellow]warning:[/] {escape(message)}", highlight=False, soft_wrap=True)

    try:
        result = run_sweep(
            spec,
            out,
            backend=backend,
            scheduler=scheduler,
            workers=workers,
            resume=resume,
            progress=progress,
            worker_timeout=worker_timeout,
            allow_version_change=allow_version_change,
            notice=notice,
        )
    except SweepError as exc:
        raise UserError(str(exc)) from None
    except OSError as exc:  # an environmental fault the store did not name: name the folder
        where = exc.filename or out or "the sweep"
        raise UserError(f"{where}: {exc.strerror or exc}") from None
    except KeyboardInterrupt:
        finished = int(first[1]) if first else 0
        if out is None:
            raise Interrupted("interrupted; nothing is kept without --out") from None
        done = max(int(bar.tasks[0].completed), _stored_runs(out))  # a chunk may land before its tick
        if done <= finished:
            raise Interrupted(
                f"interrupted before any new run finished; resume with --resume --out {out}"
            ) from None
        raise Interrupted(
            f"interrupted; the {done} finished runs are kept; resume with the same command and "
            f"--resume --out {out}"
        ) from None
    finally:
        if first:  # started: a bar never shown would still print a newline where stderr is no terminal
            bar.stop()
    wall = time.perf_counter() - t0
    summary = summarise(result.table, list(spec.grid), spec.scenario)
    if as_json:
        clean = [
            {k: None if isinstance(v, float) and math.isnan(v) else v for k, v in r.items()} for r in summary
        ]
        sys.stdout.write(json.dumps({"runs": spec.n_runs, "wall_s": wall, "summary": clean}) + "\n")
        return
    if not quiet:
        where = f" into {out}" if out is not None else ""
        err.print(f"{spec.n_runs} runs in {wall:.1f} s{where}", highlight=False)
    show_summary(spec, summary, quiet)


def _field_header(name: str) -> str:
    """A grid field's column header: a long name on two lines, broken after an ``_`` (stacked: one)."""
    if len(name) <= 11 or "_" not in name:
        return name
    cut = min((i for i, c in enumerate(name) if c == "_"), key=lambda i: abs(2 * i - len(name)))
    return f"{name[: cut + 1]}\n{name[cut + 1 :]}"


def _band(row: dict[str, Any], metric: str, scale: float = 1.0) -> str:
    """``median (p05-p95)`` of ``metric`` times ``scale``, with the digits that tell the three apart.

    The median has 3 significant digits, the band's ends 2; more (up to 6) where fewer would print
    two different values alike, so that a narrow band never reads as ``(11-11)``.
    """
    if not row["completed"]:
        return "all diverged"
    mid, low, high = (scale * row[f"{metric}_{q}"] for q in ("median", "p05", "p95"))
    for digits in range(2, 7):
        m, lo, hi = _significant(mid, max(digits, 3)), _significant(low, digits), _significant(high, digits)
        pairs = ((lo, low, hi, high), (lo, low, m, mid), (m, mid, hi, high))
        if all(a != b or x == y for a, x, b, y in pairs):
            break
    return f"{m} ({lo}-{hi})"


def _significant(value: float, digits: int) -> str:
    """``value`` to ``digits`` significant digits, fixed from from 0.001 to 10⁶ (``260``, not ``2.6e+02``)."""
    size = abs(value)
    if not math.isfinite(value) or size == 0 or not 1e-3 <= size < 1e6:
        return f"{value:.{digits}g}"
    return f"{value:.{max(digits - 1 - math.floor(math.log10(size)), 0)}f}"


@dataclass(frozen=True)
class SummaryTable:
    """How ``uvms sweep`` prints a summary: its title and its columns, those the machine's runs have.

    Each column is a choice of ``(header, metric, scale)``: the first whose metric the summary holds
    (the thrust energy with thrusters, else the generalized forces' energy); a column none of whose
    metrics the summary holds (the attitude off a free base) is left out.
    """

    what: str
    """The title after ``Sweep on MACHINE: ``."""
    columns: tuple[tuple[tuple[str, str, float], ...], ...]
    """Per column, its choices ``(header, metric, scale)``: each metric's median and band, times ``scale``."""

    def shown(self, row: dict[str, Any]) -> list[tuple[str, str, float]]:
        """The columns of a summary whose rows are like ``row``: each column's first choice it holds."""
        chosen = (next((c for c in choices if f"{c[1]}_median" in row), None) for choices in self.columns)
        return [c for c in chosen if c is not None]


SUMMARY_TABLES: dict[str, SummaryTable] = {
    "paper": SummaryTable(
        "median RMS error and its 5-95 % band over the completed runs (diverged runs counted apart)",
        ((("RMS x\n[µm]", "rms_x", 1e6),), (("RMS y\n[µm]", "rms_y", 1e6),)),
    ),
    "spatial": SummaryTable(
        "median and 5-95 % band over the completed runs (diverged runs counted apart)",
        (
            (("RMS ‖e‖\n[mm]", "rms", 1e3),),
            (("∫ΣT²\n[N² s]", "thrust_energy", 1.0), ("∫‖τ‖²\n[N² s]", "control_energy", 1.0)),
            (("max roll/\npitch [°]", "max_roll_pitch_deg", 1.0),),
        ),
    ),
}
"""The table of each sweep kind's summary (:func:`uvms.sweeps.summary.summary`, the one set): the
paper's tracking error per axis; on the general loop the error norm, the thrust energy with thrusters
(else the generalized forces' energy, docs/metrics.md), and the attitude on a free base."""


def show_summary(spec: SweepSpec, summary: list[dict[str, Any]], quiet: bool) -> None:
    """The summary of a sweep as a table: its kind's columns that its rows hold, the counted runs.

    The last column counts the flagged runs (``saturated``, with thrusters) and the diverged ones.
    """
    from uvms.cli._source import machine_name
    from uvms.sweeps.summary import METRIC_SETS

    layout = SUMMARY_TABLES[spec.scenario]
    first = summary[0] if summary else {}
    columns = layout.shown(first)
    counts = tuple(c for c in METRIC_SETS[spec.scenario].counts if c in first)
    fields = list(spec.grid)
    base = spec.scenario_at(spec.points()[0])
    table = new_table(f"Sweep on {machine_name(base)}: {layout.what}")
    counted = "/\n".join([*counts, "diverged"])
    for name in [*map(_field_header, fields), "label", *(c[0] for c in columns), counted]:
        table.add_column(escape(name), justify="right")
    for row in summary:
        table.add_row(
            *(f"{row[f]:g}" for f in fields),
            escape(row["label"]),
            *(_band(row, metric, scale) for _, metric, scale in columns),
            _counted(row, counts),
        )
    show_table(table)
    if not quiet and any(row.get("saturated") for row in summary):
        err.print(
            f"warning: runs marked saturated spent more than {100 * base.thrusters.saturation_warning:g} % "
            "of their time at a thrust limit (thrusters.saturation_warning)",
            highlight=False,
        )


def _counted(row: dict[str, Any], counts: tuple[str, ...]) -> str:
    """The last cell: each count (``(!)`` if any), then the diverged runs, ``of`` the runs (``0``: none)."""
    if not counts and not row["diverged"]:
        return "0"
    shown = [f"{row[c]}{' (!)' if row[c] else ''}" for c in counts]
    return f"{'/'.join([*shown, str(row['diverged'])])} of {row['runs']}"


SCHEDULER_ADDRESS = re.compile(r"(tcp|tls|inproc|ucx|ws|wss)://[^\s:/]+(:\d+)?")
"""A Dask scheduler address as ``distributed`` takes it (``tcp://HOST:PORT``)."""

BackendOpt = Annotated[str, typer.Option(help="local (all cores) or dask.")]
SchedulerOpt = Annotated[str | None, typer.Option(help="Dask scheduler address, tcp://HOST:PORT.")]
WorkersOpt = Annotated[int | None, typer.Option(help="Worker processes of a local Dask cluster.")]
"""``--backend``, ``--scheduler`` and ``--workers``: where the runs of ``uvms sweep`` and ``uvms
benchmark`` go (:func:`check_backend_options` checks them)."""


def check_backend_options(backend: str, scheduler: str | None, workers: int | None) -> None:
    """Refuse ``--backend``, ``--scheduler`` and ``--workers`` that do not go together, before any work.

    An unknown backend or a malformed address is a usage error of its option; a scheduler or
    workers without ``--backend dask``, or workers < 1, a ``UserError``
    (:func:`uvms.sweeps.runner.check_backend`, the rule the runner itself holds).
    """
    from uvms.sweeps import SweepError
    from uvms.sweeps.runner import check_backend

    if backend not in ("local", "dask"):
        raise typer.BadParameter(f"unknown backend {backend!r}; known: local, dask", param_hint="--backend")
    if scheduler is not None and not SCHEDULER_ADDRESS.fullmatch(scheduler):
        raise typer.BadParameter(
            f"{scheduler!r}: give the scheduler's address as PROTOCOL://HOST:PORT, e.g. tcp://10.0.0.5:8786",
            param_hint="--scheduler",
        )
    try:
        check_backend(backend, scheduler, workers)
    except SweepError as exc:
        raise UserError(str(exc)) from None


RangeOpt = Annotated[str | None, typer.Option(help="A:B:N (N values from A to B) or a,b,c.")]


def sweep(
    ctx: typer.Context,
    uncertainty: Annotated[str | None, typer.Option(help=SWEEP["uncertainty"])] = None,
    current_speed: Annotated[str | None, typer.Option(help=SWEEP["current_speed"])] = None,
    disturbance_scale: Annotated[str | None, typer.Option(help=SWEEP["disturbance_scale"])] = None,
    noise_std: Annotated[str | None, typer.Option(help=SWEEP["noise_std"])] = None,
    K: Annotated[str | None, typer.Option("--K", help=SWEEP["K"])] = None,
    Phi: Annotated[str | None, typer.Option("--Phi", help=SWEEP["Phi"])] = None,
    Gamma: Annotated[str | None, typer.Option("--Gamma", help=SWEEP["Gamma"])] = None,
    uncertainty_model: UncertaintyModel = None,
    grid: Annotated[
        list[str] | None, typer.Option(help="Any sweep field: FIELD=A:B:N (repeatable), e.g. lam=0.5:2:4.")
    ] = None,
    seeds: Annotated[int, typer.Option(help="Monte Carlo samples per grid point and label.")] = 10,
    base_seed: Annotated[int, typer.Option(help="Seed of the sweep; each run's seed derives from it.")] = 0,
    labels: Labels = PAPER_LABELS_TEXT,
    duration: Duration = 200.0,
    noise: NoiseOpt = NoisePreset.zero_mean,
    out_dir: Annotated[Path | None, typer.Option("--out", help="The sweep's result directory.")] = None,
    backend: BackendOpt = "local",
    scheduler: SchedulerOpt = None,
    workers: WorkersOpt = None,
    resume: Annotated[bool, typer.Option(help="Go on with the sweep stored in --out.")] = False,
    allow_version_change: Annotated[
        bool,
        typer.Option(
            help="With --resume: go on under other versions of uvms, numba or numpy than the sweep "
            "started with (each chunk records its own)."
        ),
    ] = False,
    worker_timeout: Annotated[
        float,
        typer.Option(
            help="Seconds to wait for a Dask worker: the first to join, a silent one to answer (its "
            "runs then go to the others; with none answering, the sweep stops).",
            min=0.001,
        ),
    ] = 60.0,
    as_json: AsJson = False,
    quiet: Quiet = False,
    scenario_file: ScenarioFile = None,
    model: ModelOpt = None,
) -> None:
    """Sweep scenario and gain fields × labels × seeds (Monte Carlo): the paper's Fig. 5 and more.

    Each run is a 200 s run of the paper's scenario with the grid point's values; each seed draws
    the model error and the noise afresh (the same for every label and point). With --out, writes
    runs.parquet (one row per run), traces.parquet (the error norm over time), sweep.json, and
    keeps finished chunks so that --resume goes on after an interrupt; every kept chunk is checked
    (a damaged or foreign one is moved to chunks/rejected/ and computed again), and one sweep at
    a time writes a directory (a lock). With --scenario FILE, every
    grid point starts from the file's scenario and gains (--duration and --noise override it only
    when given); the file is part of the sweep, so --resume with another file is refused.

    With --scenario spatial, each run is a run of the spatial scenario (60 s unless --duration;
    docs/spatial.md); its store is a spatial one: --resume with the other scenario is refused.
    Every scenario has the same fields (as options or --grid FIELD=...): uncertainty,
    current_speed, current_direction, current_elevation, disturbance_scale, noise_std,
    path_period, path_radius, duration, K, Phi, Gamma, lam. A field that does not apply to the
    machine or scenario (current_elevation without a z axis, path_radius on a path without a
    radius, noise_std on sensors that each have their own level) is refused in one line that
    names it, its values and the rule, before any work.

    Examples
    --------
        uvms sweep --uncertainty 0.2:0.8:7 --seeds 10 --out sweep-u

        uvms sweep --K 1,2,5 --Phi 0.02:0.2:4 --seeds 5 --labels csmc,nftsmc+do --out sweep-gains

        uvms sweep --uncertainty 0.2:0.8:7 --backend dask --scheduler tcp://10.0.0.5:8786 --out sweep-u

        uvms sweep --scenario my-scenario.toml --K 1,2,5 --seeds 5 --out sweep-file

        uvms sweep --scenario spatial --grid current_direction=0:315:8 --current-speed 0.2,0.5 --out sp

        uvms sweep --grid omega=5:40:8 --labels csmc+eso,stsmc+eso --seeds 3 --out sweep-eso

        uvms plot sweep-u
    """
    ranges = {name: ctx.params[name] for name in SWEEP}  # the shortcuts of --grid, as FIELDS lists them
    try:
        check_backend_options(backend, scheduler, workers)
        try:
            spec = build_spec(
                ranges,
                grid or [],
                labels,
                seeds,
                base_seed,
                duration,
                noise.value,
                scenario_file,
                given(ctx, ("duration", "noise", "labels")),
                uncertainty_model,
                model,
            )
        except KeyboardInterrupt:  # while the library loads: run() takes it from here on
            raise Interrupted("interrupted before the sweep began; nothing was written") from None
        warn(sweep_notes(spec), quiet)
        if spec.scenario == "paper" and spec.config is None:  # a file's gains were checked as it loaded
            say_default_gain_warnings(spec.labels, quiet, swept=spec.grid)
        _announce(spec, quiet)
        run(
            spec,
            out_dir,
            backend,
            scheduler,
            workers,
            resume,
            as_json,
            quiet,
            allow_version_change,
            worker_timeout,
        )
    except UserError as exc:
        raise fail(str(exc), exc.code) from None


def plot(
    sweep_dir: Annotated[Path, typer.Argument(help="A directory written by `uvms sweep --out`.")],
) -> None:
    """Draw a sweep's figures (PNG and SVG, into the sweep's directory).

    Fig. 5 (the error norm over time against the parameter change) and the median RMS with its
    5-95 % band against every swept field. For a spatial sweep: the error-norm traces, the RMS,
    thrust energy and largest roll/pitch against every swept field, and the RMS by the current's
    direction on a compass when it is swept (docs/spatial.md).

    Examples
    --------
        uvms plot sweep-u
    """
    from uvms.plots.sweep import write_sweep_figures

    try:  # a sweep of either loop: the figures of the measures it has
        paths = write_sweep_figures(sweep_dir)
    except ValueError as exc:
        raise fail(str(exc)) from None
    except OSError as exc:  # a read-only folder, a full disk: the figure that could not be written
        raise fail(f"cannot write {exc.filename or sweep_dir}: {exc.strerror or exc}") from None
    for path in paths:
        sys.stdout.write(f"{path}\n")


def register(app: typer.Typer) -> None:
    """Add ``sweep`` and ``plot`` to ``app``."""
    add_commands(app, sweep, plot)
