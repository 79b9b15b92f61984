"""``uvms simulate`` and ``uvms compare``: single runs and comparisons, on any machine.

Each command checks every option first (building the scenario that ``--scenario`` and ``--model``
name, :func:`prepare`, and resolving the labels raises before any simulation starts), runs through
one code path (:func:`uvms.comparison.compare`, each run written to its folder as it finishes),
writes its table and figures last if ``--out`` is given, and prints its tables (or JSON with
``--json``) on standard output: the tables show the metrics the rows have, so they differ per
machine only through its metric set. Progress and messages go to standard error.

With ``--scenario FILE`` the scenario file (:mod:`uvms.config`) gives the scenario and the gains,
and only the options given on the command line override it (:mod:`uvms.config.overrides`).
"""

from __future__ import annotations

import json
import sys
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.markup import escape
from rich.table import Table

from uvms.cli._common import (
    CONTROLLER_CHOICES,
    PAPER_LABELS_TEXT,
    AsJson,
    ControlPeriod,
    Dt,
    Duration,
    Force,
    Interrupted,
    Labels,
    NoiseOpt,
    NoisePreset,
    Quiet,
    ScenarioFile,
    Seed,
    Uncertainty,
    UncertaintyModel,
    UserError,
    add_commands,
    announce_work,
    err,
    fail,
    gain_warnings,
    given,
    label_progress,
    metric_cell,
    metric_table,
    new_table,
    show_table,
    stdout,
    unique_labels,
)
from uvms.cli._output import Output
from uvms.cli._settings import CHOICES
from uvms.cli._source import ModelOpt, step_cost

if TYPE_CHECKING:
    from collections.abc import Callable, Iterator

    from uvms.comparison import Comparison
    from uvms.config import Config
    from uvms.scenario import GeneralScenario, Scenario
    from uvms.simulation.result import Result


@dataclass(frozen=True)
class RunOptions:
    """What ``simulate`` and ``compare`` share: the run's settings and where its results go."""

    seed: int = 0
    settings: dict[str, Any] = field(default_factory=dict)
    """The scenario settings the user gave (``Scenario`` field names; ``noise`` a preset name)."""
    scenario_file: Path | None = None
    model: str | None = None
    """``--model NAME|FILE``: the machine (:func:`uvms.cli._source.choose`)."""
    out: Path | None = None
    force: bool = False
    """Replace results already in ``out`` (written beside them, then swapped in)."""
    as_json: bool = False
    quiet: bool = False

    @classmethod
    def from_context(cls, ctx: typer.Context, **values: Any) -> RunOptions:
        """The options of a command; of the scenario settings, only those given on the command line."""
        from uvms.config.overrides import RUN_OPTIONS

        settings = {name: ctx.params[name] for name in given(ctx, RUN_OPTIONS)}
        if isinstance(settings.get("noise"), NoisePreset):
            settings["noise"] = settings["noise"].value
        return cls(settings=settings, **values)

    def noise_text(self) -> str:
        """How the run's noise is described in a title."""
        from uvms.cli._source import BUILT_IN

        if "noise" in self.settings or self.scenario_file is None or str(self.scenario_file) in BUILT_IN:
            return str(self.settings.get("noise", NoisePreset.zero_mean.value))
        return f"{self.scenario_file.name}'s"


def load_config(path: Path, quiet: bool) -> Config:
    """The scenario file ``path``, checked; a ``UserError`` with every problem (one per line)."""
    from uvms.config import ConfigError, load_file

    try:
        with gain_warnings(quiet):
            return load_file(path)
    except ConfigError as exc:
        raise UserError(str(exc)) from None


def scenario_and_config(options: RunOptions, file: Path | None) -> tuple[Scenario, Config | None]:
    """The planar run's scenario (``file``'s or the paper's, with the settings) and the file's config."""
    from uvms.cli._source import with_run_options
    from uvms.scenario import planar_paper

    config = None if file is None else load_config(file, options.quiet)
    base = planar_paper() if config is None else config.scenario
    return with_run_options(base, options.settings, options.quiet), config


@dataclass(frozen=True)
class Prepared:
    """A run's scenario and settings, checked, as :func:`uvms.comparison.compare` takes them.

    ``machine`` names the machine in the tables' titles; ``observer`` holds the observer's settings
    of the scenario's kind (``observer_gains``, a ``DOGains``; ``observer_gamma``, ``observer_gain``
    and ``observer_gains``, the other observers' settings by key and name).
    """

    scenario: Scenario | GeneralScenario
    machine: str
    gains: dict[str, Any]
    observer: dict[str, Any]


def prepare(options: RunOptions) -> Prepared:
    """The scenario ``--scenario`` and ``--model`` name (:func:`uvms.cli._source.choose`), with the options.

    The scenario file's kind decides how it is read (its settings, its gains), here at the edge;
    everything after runs one code path.
    """
    from uvms.cli._source import choose, configured

    source = choose(options.scenario_file, options.model, options.quiet)
    if source.config is None:  # the planar scenario file (or the paper's own): its general form
        planar, config = scenario_and_config(options, source.planar_file)
        observer: dict[str, Any] = {} if config is None else {"observer_gains": config.observer}
        try:
            scenario = planar.to_general()
        except ValueError as exc:  # a planar setting without a general counterpart
            raise UserError(str(exc)) from None
        return Prepared(scenario, source.machine, {} if config is None else dict(config.gains), observer)
    general = configured(source.config, options.settings, options.quiet)
    observer = {
        "observer_gamma": general.observer_gamma,
        "observer_gain": general.observer_gain,
        "observer_gains": dict(general.observer_gains),
    }
    return Prepared(general.scenario, source.machine, dict(general.gains), observer)


def _uncertainty_text(scenario: Scenario | GeneralScenario) -> str:
    """``20% uncertainty``, with the model where it is not the default ``uniform``."""
    model = scenario.uncertainty_model
    return f"{scenario.uncertainty:.0%} uncertainty" + (
        f" ({model})" if model not in (None, "uniform") else ""
    )


_fmt = metric_cell


def _axes(rows: list[dict[str, Any]], name: str) -> list[str]:
    """The task axes (of :data:`uvms.comparison.AXES`) whose ``<name>_<axis>`` the rows hold."""
    from uvms.comparison import AXES

    return [a for a in AXES if any(f"{name}_{a}" in r for r in rows)]


def tracking_table(rows: list[dict[str, Any]], title: str) -> Table:
    """Tracking per label and task axis; the published numbers beside ours and their ratio where given.

    RMS [m], L2 = sqrt(∫e² dt) [m·√s] and max|e| [m] of the true error (rad
    on a pose task's orientation axes). The paper's columns show where the rows carry its numbers
    (``paper_rms_x`` ...: Table 1 beside the paper's scenario).
    """
    paper = any(k.startswith("paper_") for r in rows for k in r)
    table = new_table(title)
    columns = ("label", "axis", "RMS [m]", *(("paper", "ratio") if paper else ()), "L2 [m·√s]")
    for name in (*columns, *(("paper",) if paper else ()), "max|e| [m]"):
        table.add_column(escape(name), justify="left" if name in ("label", "axis") else "right")
    axes = _axes(rows, "rms")
    for row in rows:
        for axis in axes:
            ours, ref = row.get(f"rms_{axis}"), row.get(f"paper_rms_{axis}")
            published = (_fmt(ref), _fmt(ours / ref if ref and ours is not None else None)) if paper else ()
            table.add_row(
                escape(row["label"]) if axis == axes[0] else "",
                axis,
                _fmt(ours),
                *published,
                _fmt(row.get(f"l2_{axis}")),
                *((_fmt(row.get(f"paper_l2_{axis}")),) if paper else ()),
                _fmt(row.get(f"max_{axis}")),
            )
    return table


MACHINE_COLUMNS: tuple[tuple[str, str, str, Callable[[dict[str, Any]], str]], ...] = (
    ("rms", "‖e‖", "RMS ‖e‖\n[mm]", lambda r: f"{1e3 * r['rms']:.2f}"),
    ("e_max", "‖e‖", "max ‖e‖\n[mm]", lambda r: f"{1e3 * r['e_max']:.1f}"),
    ("thrust_energy", "thrust", "∫ΣT²\n[N² s]", lambda r: f"{r['thrust_energy']:.4g}"),
    (
        "saturation_share",
        "saturation",
        "saturated\n[%]",
        lambda r: f"{100 * r['saturation_share']:.2f}" + (" (!)" if r.get("saturated") else ""),
    ),
    ("max_roll_pitch_deg", "attitude", "max roll/\npitch [°]", lambda r: f"{r['max_roll_pitch_deg']:.2f}"),
    (
        "max_joint_speed_ratio",
        "joint speeds",
        "max q̇/\nrated",
        lambda r: f"{r['max_joint_speed_ratio']:.2f}" + (" (!)" if r["max_joint_speed_ratio"] > 1.0 else ""),
    ),
)
"""The machine's table: the norm of the error, thrust, saturation, attitude and joint speeds, each
column where the rows have its key (the machine has the quantity, docs/metrics.md): key, what the
title calls it, header, cell."""


def machine_table(rows: list[dict[str, Any]], title: str) -> Table | None:
    """The norm of the error and what the machine has of thrust, saturation, attitude, joint ratings.

    ``title`` is followed by what the table shows (``: ‖e‖, thrust, saturation, attitude``). None
    where the rows hold nothing beyond the error's norm (the per-axis table shows the error: the
    paper's machine, whose errors are micrometres).
    """
    columns = [c for c in MACHINE_COLUMNS if any(c[0] in r for r in rows)]
    if {c[1] for c in columns} <= {"‖e‖"}:
        return None
    t = new_table(f"{title}: {', '.join(dict.fromkeys(c[1] for c in columns))}")
    t.add_column("label", justify="left")
    for _, _, header, _ in columns:
        t.add_column(escape(header), justify="right")
    for r in rows:
        t.add_row(escape(r["label"]), *(cell(r) if key in r else "" for key, _, _, cell in columns))
    return t


EFFORT_COLUMNS = (
    ("control_energy", "energy [N²s]"),
    ("peak_tau", "peak ‖τ‖ [N]"),
    ("hf_share", "HF"),
    ("chattering", "TV"),
)
"""The effort table's metrics and headers (docs/metrics.md defines them; TV: the total variation of
the commanded τ per second, on every machine)."""


def effort_table(rows: list[dict[str, Any]], title: str) -> Table:
    """Effort, chattering and the integral absolute error per task axis [m s] of each label."""
    iae = tuple((f"iae_{a}", f"IAE {a}") for a in _axes(rows, "iae"))
    return metric_table(rows, title, tuple(c for c in EFFORT_COLUMNS if any(c[0] in r for r in rows)) + iae)


OTHER_METRICS = (
    ("rms_meas", "RMS measured [m]"),
    ("l2_meas", "L2 measured [m·√s]"),
    ("max_meas", "max|e| measured [m]"),
    ("reach_time", "reaching |s| <= Φ [s]"),
    ("settle_time", "settling [s]"),
    ("observer_rms", "observer RMS error [N]"),
)
"""The per-axis metrics that neither the tracking nor the effort table shows, with their units."""


def other_metrics_table(metrics: dict[str, Any], title: str) -> Table:
    """The measured error, the reaching and settling times and the observer's error, per task axis.

    And the chattering per coordinate of ν (``chattering_axes``: N/s on a force, N m/s on a
    moment), two a line. Units and definitions: docs/metrics.md.
    """
    axes = _axes([metrics], "rms_meas")
    table = new_table(title)
    for name in ("metric", *axes):
        table.add_column(name, justify="left" if name == "metric" else "right")
    for key, header in OTHER_METRICS:
        table.add_row(escape(header), *(_fmt(metrics.get(f"{key}_{a}")) for a in axes))
    tv = list(metrics.get("chattering_axes") or [])
    for i in range(0, len(tv), 2):
        pair = tv[i : i + 2]
        names = ", ".join(f"τ{j + 1}" for j in range(i, i + len(pair)))
        table.add_row(escape(f"TV {names} [N/s, N m/s]"), *(_fmt(v) for v in pair))
    return table


def _effort_title(prepared: Prepared) -> str:
    return (
        f"Effort on {prepared.machine}: HF = power share of τ above "
        f"{prepared.scenario.high_frequency_cutoff():g} Hz"
    )


def _paper_figures(results: list[Result], folder: Path) -> list[str]:
    """Fig. 3 and Fig. 4 of ``results`` as PNG and SVG in ``folder``, marked with their run set.

    Each file carries the fingerprint of ``results`` (:func:`uvms.plots.fingerprint.run_set` of
    their ``run.json`` descriptions), so that ``uvms report`` embeds it only beside those runs.
    """
    from uvms.io import describe
    from uvms.plots import fig3, fig4, save
    from uvms.plots.fingerprint import run_set

    fingerprint = run_set(describe(result) for result in results)
    save(fig3(results), folder / "fig3", run_set=fingerprint)
    save(fig4(results), folder / "fig4", run_set=fingerprint)
    return ["fig3.png/svg", "fig4.png/svg"]


def _view(result: Result, folder: Path) -> list[str]:
    """A run's interactive view ``view.html`` (2-D or 3-D by its base) in its folder."""
    from uvms.plots.motion import motion_of  # (here: the plots' import alone takes a second or more)
    from uvms.report.view3d import write_view

    write_view(motion_of(result), folder / "view.html")
    return ["view.html"]


def _still(results: list[Result], folder: Path) -> list[str]:
    """The still ``spatial.png`` of the best run (least ``rms``), beside a comparison's views."""
    from uvms.plots.motion import motion_of
    from uvms.plots.views import still

    best = min(results, key=lambda r: r.measures()["rms"])
    still(motion_of(best), folder / "spatial.png")
    return ["spatial.png"]


@dataclass(frozen=True)
class Figures:
    """What a loop's results draw: per run (in its folder), and of a comparison or one run (in ``--out``)."""

    run: Callable[[Result, Path], list[str]] | None
    together: Callable[[list[Result], Path], list[str]] | None
    """Of a comparison, or of the one run of ``simulate``."""
    alone: bool = True
    """Whether ``together`` is drawn for ``simulate``'s one run too."""

    left_out: str = "the figures are"
    """What a Ctrl-C leaves out, for its message."""


FIGURES = {
    "table1.json": Figures(run=None, together=_paper_figures),
    "spatial.json": Figures(run=_view, together=_still, alone=False, left_out="view.html is"),
}
"""The figures of each loop's results (by :attr:`uvms.comparison.Loop.table`): the paper's Fig. 3
and Fig. 4 beside its scenario; each run's view and a still beside a general one."""


def _figures(scenario: Scenario | GeneralScenario) -> Figures:
    from uvms.comparison import loop_of

    return FIGURES[loop_of(scenario).table]


def _announce(prepared: Prepared, runs: int, quiet: bool) -> None:
    """Say how long the work will take, before it starts, when that is more than half a minute."""
    scenario = prepared.scenario
    cost = step_cost(scenario)  # from the machine's size
    announce_work(scenario.control_samples() * scenario.steps_per_control() * runs, quiet, step_cost=cost)


def _step_hint(scenario: Scenario | GeneralScenario) -> str:
    """A hint for a diverged run whose RK4 step is coarser than the paper's (1 ms)."""
    from uvms.scenario import paper

    default = paper().dt
    if scenario.dt <= default:
        return ""
    return (
        f" (the RK4 step --dt = {scenario.dt:g} s is {scenario.dt / default:g}x the default "
        f"{default:g} s: a smaller step may keep it stable)"
    )


def _check_label(controller: str, observer: str) -> str:
    from uvms.controllers import REGISTRY
    from uvms.observers import REGISTRY as OBSERVERS
    from uvms.simulation.closed_loop import make_label

    if controller not in REGISTRY:
        raise typer.BadParameter(
            f"unknown controller {controller!r}; known: {', '.join(REGISTRY)}", param_hint="--controller"
        )
    if observer not in OBSERVERS:
        raise typer.BadParameter(
            f"unknown observer {observer!r}; known: {', '.join(OBSERVERS)}", param_hint="--observer"
        )
    return make_label(controller, observer)


def _labels(text: str) -> list[str]:
    from uvms.simulation.closed_loop import parse_label

    wanted = unique_labels(text)
    for label in wanted:
        try:
            parse_label(label)
        except ValueError as exc:
            raise typer.BadParameter(str(exc), param_hint="--labels") from None
    return wanted


class Runs:
    """Where a command's runs go as they finish, and what it says of them when it stops early.

    ``single``: ``simulate``'s one run, written in ``--out`` itself; else one folder per label
    (:func:`uvms.io.run_folder`). Each finished run is written at once (:meth:`finished`), so that a
    Ctrl-C has only the interrupted one left to write (issue 25).
    """

    def __init__(self, output: Output, prepared: Prepared, single: bool) -> None:
        self.output = output
        self.prepared = prepared
        self.single = single
        self.figures = _figures(prepared.scenario)
        self.done: list[Result] = []
        if output.folder is not None:  # the store's imports (pandas, pyarrow: ~1 s) off a Ctrl-C's path
            import uvms.io  # noqa: F401

    def folder(self, result: Result) -> Path:
        """The run's folder."""
        from uvms.io import run_folder

        assert self.output.folder is not None
        return self.output.folder if self.single else self.output.folder / run_folder(result.label)

    def finished(self, result: Result) -> None:
        """Write a finished run's folder (its log and description) now."""
        from uvms.io import save_run

        self.done.append(result)
        if self.output.folder is not None:
            with self.output.saving():
                save_run(result, self.folder(result))

    def save(self, comparison: Comparison) -> list[str]:
        """The runs' figures, then the comparison's table last (``simulate``: none); the names written."""
        from uvms.comparison import loop_of
        from uvms.io import save_comparison

        folder = self.output.folder
        assert folder is not None
        results = list(comparison.results)
        names = ["run.parquet", "run.json"] if self.single else []
        with self.output.saving():
            if self.figures.run is not None:
                for result in results:
                    drawn = self.figures.run(result, self.folder(result))
                names += drawn if self.single else []
            if self.figures.together is not None and (self.figures.alone or not self.single):
                names += self.figures.together(results, folder)
            if not self.single:
                save_comparison(comparison, folder, runs=False)
                names.insert(0, loop_of(self.prepared.scenario).table)
        self.output.commit()
        return names

    def kept(self, partial: Result | None, interrupted: bool) -> str:
        """Write the stopped run (and, after a Ctrl-C, the table of those that finished); say where.

        A diverged run's own figures are drawn (no Ctrl-C waits); after a Ctrl-C the figures are
        left out, to stop at once (they take seconds for a long run).
        """
        from uvms.comparison import Comparison
        from uvms.io import save_comparison, save_run

        folder = self.output.folder
        if folder is None:
            return "; nothing is written without --out"
        left_out = ""
        with self.output.saving():
            if partial is not None and len(partial.log) > 0:
                save_run(partial, self.folder(partial))
                if self.figures.run is not None and not interrupted:
                    self.figures.run(partial, self.folder(partial))
                elif interrupted and (self.figures.run is not None or self.figures.alone):
                    left_out = f" ({self.figures.left_out} left out to stop at once)"
            elif not self.done:
                return "; it stopped before its first log row, so nothing is written"
            if interrupted and self.done and not self.single:
                save_comparison(Comparison(tuple(self.done)), folder, runs=False)
        self.output.commit()
        what = "the run up to then is" if self.single else "the runs up to then are"
        return f"; {what} written to {self.output.folder}{left_out}"


def run_all(prepared: Prepared, labels: list[str], options: RunOptions, runs: Runs) -> Comparison:
    """Run ``labels`` on the prepared scenario, each run written as it finishes (:meth:`Runs.finished`).

    A divergence or a Ctrl-C writes what was computed (:meth:`Runs.kept`) and says so in one line.
    """
    from uvms.comparison import compare
    from uvms.errors import SimulationDiverged, SimulationInterrupted
    from uvms.simulation.budget import MemoryBudgetError

    with label_progress(labels, options.quiet) as progress:
        try:
            return compare(
                prepared.scenario,
                labels,
                seed=options.seed,
                gains=prepared.gains,
                progress=progress,
                finished=runs.finished,
                **prepared.observer,
            )
        except SimulationDiverged as exc:
            text = " ".join(str(exc).split())
            raise UserError(
                f"{exc.result.label}: {text}{_step_hint(prepared.scenario)}{runs.kept(exc.result, False)}"
            ) from None
        except MemoryBudgetError as exc:
            raise UserError(str(exc)) from None
        except SimulationInterrupted as exc:
            partial = exc.result
            prefix = "" if runs.single else f"{partial.label}: "
            raise Interrupted(f"{prefix}{exc}{runs.kept(partial, True)}") from None
        except KeyboardInterrupt:  # outside a kernel's loop (resolving, compiling, measuring a run)
            if not runs.done:
                raise Interrupted("interrupted before the first run finished; nothing is written") from None
            raise Interrupted(f"interrupted between two runs{runs.kept(None, True)}") from None
        except ValueError as exc:
            raise UserError(str(exc)) from None


@contextmanager
def finishing(runs: Runs) -> Iterator[None]:
    """A Ctrl-C once every run finished (figures, table, printing): one line saying what is kept.

    Not "nothing was computed": the runs are written already (with ``--out``); the table is
    written if it was not yet, the figures left out (exit 130).
    """
    try:
        yield
    except KeyboardInterrupt:
        from uvms.comparison import Comparison
        from uvms.io import save_comparison

        output = runs.output
        if output.folder is None:
            raise Interrupted(
                "interrupted after the runs finished; nothing is written without --out"
            ) from None
        if not output.committed:
            with output.saving():
                if not runs.single and runs.done:
                    save_comparison(Comparison(tuple(runs.done)), output.folder, runs=False)
            output.commit()
            raise Interrupted(
                f"interrupted after the runs finished; they are written to {output.folder} (the figures "
                "are left out; `uvms report DIR` draws them)"
            ) from None
        raise Interrupted(
            f"interrupted after the runs finished; they are written to {output.folder}"
        ) from None


def _title(prepared: Prepared, options: RunOptions, what: str) -> str:
    scenario = prepared.scenario
    noise = f"{options.noise_text()} noise, {_uncertainty_text(scenario)}"
    return f"{what} on {prepared.machine}: seed {options.seed}, {noise}, {scenario.duration:g} s"


def _show(rows: list[dict[str, Any]], prepared: Prepared, options: RunOptions, what: str) -> None:
    """The tables of ``rows``: tracking, the machine's (where it has more), effort."""
    show_table(tracking_table(rows, _title(prepared, options, what)))
    machine = machine_table(rows, f"{what} on {prepared.machine}")
    if machine is not None:
        show_table(machine)
    show_table(effort_table(rows, _effort_title(prepared)))


def _warnings(rows: list[dict[str, Any]], prepared: Prepared, quiet: bool) -> None:
    """Warning lines: thrusters saturated beyond the scenario's share, joints past their ratings.

    One line per run whose thrusters saturated beyond ``thrusters.saturation_warning`` (the issue:
    not hidden), and one for all the runs whose arm went past its joints' rated speeds (which the
    plant does not limit).
    """
    if quiet:
        return
    for row in rows:
        if row.get("saturated"):
            limit = prepared.scenario.thrusters.saturation_warning  # type: ignore[union-attr]
            err.print(
                f"warning: {row['label']}: thrusters saturated {100 * row['saturation_share']:.1f} % of "
                f"the time (over {100 * limit:g} %)",
                highlight=False,
            )
    over = [row for row in rows if row.get("overspeed_share")]
    if not over:
        return
    worst = max(over, key=lambda row: row["max_joint_speed_ratio"])
    ratio = f"up to {worst['max_joint_speed_ratio']:.3g}x"
    if len(rows) == 1:
        share = f"{100 * worst['overspeed_share']:.1f}% of the time"
        text = f"{worst['label']}: a joint above its rated speed {share}, {ratio}"
    else:
        text = f"a joint above its rated speed in {len(over)} of {len(rows)} runs, {ratio} ({worst['label']})"
    err.print(f"warning: {escape(text)}", highlight=False)


def run_simulate(controller: str, observer: str, options: RunOptions) -> None:
    """Body of ``uvms simulate``: one run on any machine, its tables, its folder."""
    from uvms.atomic import json_safe

    label = _check_label(controller, observer)
    prepared = prepare(options)
    with Output(options.out, options.force, "uvms simulate") as output:
        _announce(prepared, 1, options.quiet)
        runs = Runs(output, prepared, single=True)
        comparison = run_all(prepared, [label], options, runs)
        with finishing(runs):
            if output.folder is not None:
                names = runs.save(comparison)
                if not options.quiet:
                    err.print(f"wrote {output.folder}/{', '.join(names)}", highlight=False)
            (result,) = comparison.results
            (row,) = comparison.rows()
            # the run's row, and its other scalar measures (the table also shows ``chattering_axes``)
            measures = result.measures()
            metrics = {**{k: v for k, v in measures.items() if not isinstance(v, list)}, **row}
            _warnings([row], prepared, options.quiet)
            if options.as_json:
                sys.stdout.write(
                    json.dumps({"label": label, "seed": options.seed, "metrics": json_safe(metrics)}) + "\n"
                )
                return
            _show([row], prepared, options, label)
            title = f"{label} on {prepared.machine}: measured error, times, observer"
            show_table(other_metrics_table({**measures, **row}, title))


def run_compare(labels: str, options: RunOptions, labels_given: bool = True) -> None:
    """Body of ``uvms compare``: every label on any machine, its tables, its folder.

    The labels: ``labels``, or (not given) the scenario's own (:attr:`uvms.comparison.Loop.labels`).
    """
    from uvms.atomic import json_safe
    from uvms.comparison import loop_of

    prepared = prepare(options)
    wanted = _labels(labels) if labels_given else list(loop_of(prepared.scenario).labels)
    with Output(options.out, options.force, "uvms compare") as output:
        _announce(prepared, len(wanted), options.quiet)
        runs = Runs(output, prepared, single=False)
        comparison = run_all(prepared, wanted, options, runs)
        with finishing(runs):
            if output.folder is not None:
                names = runs.save(comparison)
                if not options.quiet:
                    err.print(
                        f"wrote {output.folder}/{', '.join(names)} and one folder per run", highlight=False
                    )
            rows = comparison.rows()
            _warnings(rows, prepared, options.quiet)
            if options.as_json:
                sys.stdout.write(json.dumps({"rows": json_safe(rows)}) + "\n")
                return
            paper = any(k.startswith("paper_") for r in rows for k in r)
            _show(rows, prepared, options, "Table 1" if paper else "Comparison")
            notes = ["True error against the real end-effector"]
            if paper:
                notes.append(
                    "ratio = ours / paper. The paper's numbers are for its own vehicle and gains: "
                    "docs/comparison.md explains every gap"
                )
            if any("thrust_energy" in r for r in rows):
                notes.append("∫ΣT² is the thrust energy (docs/spatial.md)")
            stdout.print(escape("; ".join(notes) + "."), highlight=False)


def simulate(
    ctx: typer.Context,
    controller: Annotated[str, typer.Option(help=f"Controller: {', '.join(CONTROLLER_CHOICES)}.")] = "nftsmc",
    observer: Annotated[
        str, typer.Option(help=f"Observer: {', '.join(CHOICES['observer'])} (none: no observer).")
    ] = "do",
    seed: Seed = 0,
    uncertainty: Uncertainty = 0.2,
    uncertainty_model: UncertaintyModel = None,
    noise: NoiseOpt = NoisePreset.zero_mean,
    duration: Duration = 200.0,
    dt: Dt = 1e-3,
    control_period: ControlPeriod = None,
    out_dir: Annotated[Path | None, typer.Option("--out", help="Write the run and its figures here.")] = None,
    force: Force = False,
    as_json: AsJson = False,
    quiet: Quiet = False,
    scenario_file: ScenarioFile = None,
    model: ModelOpt = None,
) -> None:
    """Simulate one controller on the paper's uncertain working condition and print its metrics.

    With --out, writes run.parquet (the log; pandas.read_parquet opens it), run.json (settings,
    seeds, metrics, versions), fig3.png/svg and fig4.png/svg. With --scenario FILE, the file gives
    the scenario and the gains, and the options given on the command line override it.

    --scenario spatial (or a spatial scenario file) runs one label on the spatial scenario instead
    (docs/spatial.md) and prints its row, as uvms compare does; with --out, run.parquet, run.json
    and view.html (its 3-D view).

    Examples
    --------
        uvms simulate

        uvms simulate --controller csmc --observer none --noise off --out out/csmc

        uvms simulate --seed 3 --uncertainty 0.5 --json

        uvms simulate --scenario my-scenario.toml --duration 20

        uvms simulate --scenario spatial --controller ctc --observer none --out one
    """
    options = RunOptions.from_context(
        ctx,
        seed=seed,
        scenario_file=scenario_file,
        model=model,
        out=out_dir,
        force=force,
        as_json=as_json,
        quiet=quiet,
    )
    try:
        run_simulate(controller, observer, options)
    except UserError as exc:
        raise fail(str(exc), exc.code) from None
    except KeyboardInterrupt:  # before or after the kernels ran: nothing of a run to keep
        raise fail("interrupted before a run started; nothing was computed", Interrupted.code) from None


def compare(
    ctx: typer.Context,
    labels: Labels = PAPER_LABELS_TEXT,
    seed: Seed = 0,
    uncertainty: Uncertainty = 0.2,
    uncertainty_model: UncertaintyModel = None,
    noise: NoiseOpt = NoisePreset.zero_mean,
    duration: Duration = 200.0,
    dt: Dt = 1e-3,
    control_period: ControlPeriod = None,
    out_dir: Annotated[
        Path | None, typer.Option("--out", help="Write the runs, Table 1 and figures here.")
    ] = None,
    force: Force = False,
    as_json: AsJson = False,
    quiet: Quiet = False,
    scenario_file: ScenarioFile = None,
    model: ModelOpt = None,
) -> None:
    """Run the paper's comparison (CSMC, NTSMC, NFTSMC + observer) and print Table 1 beside the paper's.

    Every label runs with the same seed: the same model error and the same noise. With --out,
    writes table1.json, fig3.png/svg (positions and errors against time), fig4.png/svg (the x-y
    path with the vehicle and arm, and the zoomed inset) and one folder per run. With --scenario
    FILE, the file gives the scenario and every label's gains; options given override it.

    --scenario spatial (or a spatial scenario file) runs the spatial scenario instead (a BlueROV2
    Heavy with an arm tracking a helix at depth, docs/spatial.md): every controller and nftsmc+do
    unless --labels is given, 60 s; with --out, spatial.json, spatial.png and one folder per run
    with its 3-D view.

    Examples
    --------
        uvms compare

        uvms compare --noise off --out out

        uvms compare --scenario my-scenario.toml --json

        uvms compare --seed 2 --json | jq '.rows[] | {label, rms_x, rms_y}'

        uvms compare --scenario spatial --seed 1 --out spatial-run
    """
    options = RunOptions.from_context(
        ctx,
        seed=seed,
        scenario_file=scenario_file,
        model=model,
        out=out_dir,
        force=force,
        as_json=as_json,
        quiet=quiet,
    )
    try:
        run_compare(labels, options, labels_given=bool(given(ctx, ["labels"])))
    except UserError as exc:
        raise fail(str(exc), exc.code) from None
    except KeyboardInterrupt:  # before or after the kernels ran: nothing of a run to keep
        raise fail("interrupted before a run started; nothing was computed", Interrupted.code) from None


def register(app: typer.Typer) -> None:
    """Add ``simulate`` and ``compare`` to ``app`` (``release`` is :mod:`uvms.cli.release`'s)."""
    add_commands(app, simulate, compare)
