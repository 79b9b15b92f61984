"""``uvms simulate`` and ``uvms compare``: single runs and the paper's comparison.

Each command checks every option first (building the :class:`~uvms.scenario.Scenario` and
resolving the labels raises before any simulation starts), runs, writes its files if ``--out`` is
given, and prints a summary (or JSON with ``--json``) on standard output. Progress and messages go
to standard error.

With ``--scenario FILE`` the scenario file (:mod:`uvms.config`) gives the scenario and the gains,
and only the options given on the command line override it (:mod:`uvms.config.overrides`).
"""

from __future__ import annotations

import json
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.markup import escape
from rich.table import Table

from uvms.cli._common import (
    PAPER_LABELS_TEXT,
    PLANAR_MODEL,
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
    run_failures,
    show_table,
    status,
    stdout,
    unique_labels,
    warn,
)
from uvms.cli._output import Output
from uvms.cli._settings import CHOICES
from uvms.cli._source import ModelOpt

if TYPE_CHECKING:
    from uvms.comparison import Comparison
    from uvms.config import Config
    from uvms.scenario import Scenario
    from uvms.simulation.closed_loop import Result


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
        if "noise" in self.settings or self.scenario_file is None or str(self.scenario_file) == "paper":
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
    from uvms.config.overrides import timing_notes, with_options
    from uvms.scenario import paper

    config = None if file is None else load_config(file, options.quiet)
    base = paper() if config is None else config.scenario
    try:
        scenario = with_options(base, options.settings)
    except ValueError as exc:
        raise UserError(str(exc).replace("Scenario.", "--").replace("_", "-")) from None
    warn(timing_notes(base, scenario), options.quiet)
    return scenario, config


def _uncertainty_text(scenario: Scenario) -> str:
    """``20% uncertainty``, with the model where it is not the default ``uniform``."""
    model = scenario.uncertainty_model
    return f"{scenario.uncertainty:.0%} uncertainty" + (
        f" ({model})" if model not in (None, "uniform") else ""
    )


_fmt = metric_cell


def _json_clean(row: dict[str, Any]) -> dict[str, Any]:
    return {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in row.items()}


def table1(rows: list[dict[str, Any]], title: str) -> Table:
    """Table 1 with the paper's numbers beside ours and their ratio, one row per label and axis."""
    table = new_table(title)
    for name in ("label", "axis", "RMS [m]", "paper", "ratio", "L2 [m·√s]", "paper", "max|e| [m]"):
        table.add_column(escape(name), justify="left" if name in ("label", "axis") else "right")
    for row in rows:
        for axis in ("x", "y"):
            ours = row[f"rms_{axis}"]
            ref = row.get(f"paper_rms_{axis}")
            table.add_row(
                row["label"] if axis == "x" else "",
                axis,
                _fmt(ours),
                _fmt(ref),
                _fmt(ours / ref if ref else None),
                _fmt(row[f"l2_{axis}"]),
                _fmt(row.get(f"paper_l2_{axis}")),
                _fmt(row[f"max_{axis}"]),
            )
    return table


EFFORT_COLUMNS = (
    ("control_energy", "energy [N²s]"),
    ("peak_tau", "peak ‖τ‖ [N]"),
    ("hf_share", "HF"),
    ("chattering", "TV [N/s]"),
    ("iae_x", "IAE x"),
    ("iae_y", "IAE y"),
)
"""The effort table's metrics and headers (docs/metrics.md defines them)."""


def effort_table(rows: list[dict[str, Any]], title: str) -> Table:
    """Effort, chattering and integral absolute error of each label, one row per label."""
    return metric_table(rows, title, EFFORT_COLUMNS)


def write_figures(results: list[Result], folder: Path) -> list[Path]:
    """Fig. 3 and Fig. 4 of ``results`` as PNG and SVG in ``folder``, marked with their run set.

    Each file carries the fingerprint of ``results`` (:func:`uvms.plots.fingerprint.run_set` of
    their ``run.json`` descriptions), so that ``uvms report`` embeds it only beside those runs.
    """
    from uvms.io import describe
    from uvms.plots import fig3, fig4, save
    from uvms.plots.fingerprint import run_set

    fingerprint = run_set(describe(result) for result in results)
    paths = save(fig3(results), folder / "fig3", run_set=fingerprint)
    paths += save(fig4(results), folder / "fig4", run_set=fingerprint)
    return paths


def _announce(scenario: Scenario, runs: int, quiet: bool) -> None:
    """Say how long the work will take, before it starts, when that is more than half a minute."""
    announce_work(scenario.control_samples() * scenario.steps_per_control() * runs, quiet)


def _step_hint(scenario: Scenario) -> str:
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
    from uvms.observers import OBSERVERS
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


def run_simulate(controller: str, observer: str, options: RunOptions) -> None:
    """Body of ``uvms simulate``."""
    from uvms.cli._source import choose
    from uvms.cli.spatial import run_simulate_spatial
    from uvms.io import save_run
    from uvms.simulation.closed_loop import simulate

    label = _check_label(controller, observer)
    source = choose(options.scenario_file, options.model, options.quiet)
    if source.config is not None:
        run_simulate_spatial(label, options, source.config)
        return
    scenario, config = scenario_and_config(options, source.planar_file)
    gains = None if config is None else config.gains[controller]
    observer_gains = None if config is None or observer != "do" else config.observer
    with Output(options.out, options.force, "uvms simulate") as output:
        _announce(scenario, 1, options.quiet)
        with (
            gain_warnings(options.quiet),
            status(f"simulating {label} ...", options.quiet),
            run_failures(lambda partial: _kept(output, partial), hint=_step_hint(scenario)),
        ):
            result = simulate(scenario, label, seed=options.seed, gains=gains, observer_gains=observer_gains)
        if output.folder is not None:
            with output.saving():
                save_run(result, output.folder)
                write_figures([result], output.folder)
            output.commit()
            if not options.quiet:
                err.print(
                    f"wrote {output.folder}/run.parquet, run.json, fig3.png/svg, fig4.png/svg",
                    highlight=False,
                )
    metrics = result.metrics.to_dict()
    if options.as_json:
        sys.stdout.write(
            json.dumps({"label": label, "seed": options.seed, "metrics": _json_clean(metrics)}) + "\n"
        )
        return
    from uvms.comparison import Comparison

    (row,) = Comparison((result,)).rows()
    noise = f"{options.noise_text()} noise, {_uncertainty_text(scenario)}"
    show_table(
        table1([row], f"{label} on {PLANAR_MODEL}: seed {options.seed}, {noise}, {scenario.duration:g} s")
    )
    show_table(effort_table([row], _effort_title(scenario)))
    show_table(other_metrics_table(metrics, f"{label} on {PLANAR_MODEL}: measured error, times, observer"))


OTHER_METRICS = (
    ("rms_meas", "RMS measured [m]"),
    ("l2_meas", "L2 measured [m·√s]"),
    ("max_meas", "max|e| measured [m]"),
    ("reach_time", "reaching |s| <= Φ [s]"),
    ("settle_time", "settling [s]"),
    ("observer_rms", "observer RMS error [N]"),
)
"""The per-axis metrics that neither Table 1 nor the effort table shows, with their units."""


def other_metrics_table(metrics: dict[str, Any], title: str) -> Table:
    """The measured error, the reaching and settling times and the observer's error, per axis.

    And the chattering of each actuator (N/s; N m/s for ψ and the joints), the effort table showing
    only their sum. Units and definitions: docs/metrics.md.
    """
    table = new_table(title)
    for name in ("metric", "x", "y"):
        table.add_column(name, justify="left" if name == "metric" else "right")
    for key, header in OTHER_METRICS:
        table.add_row(escape(header), _fmt(metrics[f"{key}_x"]), _fmt(metrics[f"{key}_y"]))
    tv = [_fmt(metrics[f"chattering_tau_{axis}"]) for axis in ("x", "y", "psi", "1", "2")]
    table.add_row("TV τx, τy [N/s]", *tv[:2])
    table.add_row("TV τψ, τ1 [N m/s]", *tv[2:4])
    table.add_row("TV τ2 [N m/s]", tv[4], "")
    return table


def _effort_title(scenario: Scenario) -> str:
    return (
        f"Effort on {PLANAR_MODEL}: HF = power share above {scenario.high_frequency_cutoff():g} Hz, IAE [m s]"
    )


def _kept(output: Output, *results: Result, per_label: bool = False) -> str:
    """Write ``results`` (finished and partial runs) where the command writes; say where, or that not.

    ``per_label``: one folder per run, as a comparison writes them.
    """
    from uvms.io import run_folder, save_run

    if output.folder is None:
        return "; nothing is written without --out"
    with output.saving():
        for result in results:
            save_run(result, output.folder / run_folder(result.label) if per_label else output.folder)
    output.commit()
    what = "the runs up to then are" if len(results) > 1 else "the run up to then is"
    return f"; {what} written to {output.folder}"


def _labels(text: str) -> list[str]:
    from uvms.simulation.closed_loop import parse_label

    wanted = unique_labels(text)
    for label in wanted:
        try:
            parse_label(label)
        except ValueError as exc:
            raise typer.BadParameter(str(exc), param_hint="--labels") from None
    return wanted


def _run_comparison(
    scenario: Scenario, config: Config | None, wanted: list[str], options: RunOptions, output: Output
) -> Comparison:
    """Run the comparison; a divergence or Ctrl-C writes what finished (:func:`_kept`) and says so."""
    from uvms.comparison import compare
    from uvms.errors import SimulationDiverged, SimulationInterrupted
    from uvms.simulation.budget import MemoryBudgetError

    with label_progress(wanted, options.quiet) as progress:
        try:
            comparison = compare(
                scenario,
                wanted,
                seed=options.seed,
                gains=None if config is None else dict(config.gains),
                observer_gains=None if config is None else config.observer,
                progress=progress,
            )
        except SimulationDiverged as exc:
            raise UserError(
                f"{exc.result.label}: {exc}{_step_hint(scenario)}{_kept(output, exc.result, per_label=True)}"
            ) from None
        except MemoryBudgetError as exc:
            raise UserError(str(exc)) from None
        except SimulationInterrupted as exc:
            kept = _kept(output, *exc.finished, exc.result, per_label=True)
            raise Interrupted(f"{exc.result.label}: {exc}{kept}") from None
    return comparison


def run_compare(labels: str, options: RunOptions, labels_given: bool = True) -> None:
    """Body of ``uvms compare``; a general scenario goes to :mod:`uvms.cli.spatial`."""
    from uvms.cli._source import choose
    from uvms.cli.spatial import run_compare_spatial
    from uvms.io import save_comparison

    source = choose(options.scenario_file, options.model, options.quiet)
    if source.config is not None:
        run_compare_spatial(labels, labels_given, options, source.config)
        return
    wanted = _labels(labels)
    scenario, config = scenario_and_config(options, source.planar_file)
    with Output(options.out, options.force, "uvms compare") as output:
        _announce(scenario, len(wanted), options.quiet)
        comparison = _run_comparison(scenario, config, wanted, options, output)
        rows = comparison.rows()
        if output.folder is not None:
            with output.saving():
                save_comparison(comparison, output.folder)
                write_figures(list(comparison.results), output.folder)
            output.commit()
            if not options.quiet:
                err.print(
                    f"wrote {output.folder}/table1.json, fig3.png/svg, fig4.png/svg and one folder per run",
                    highlight=False,
                )
    if options.as_json:
        sys.stdout.write(json.dumps({"rows": [_json_clean(r) for r in rows]}) + "\n")
        return
    title = (
        f"Table 1 on {PLANAR_MODEL}: seed {options.seed}, {options.noise_text()} noise, "
        f"{_uncertainty_text(scenario)}, {scenario.duration:g} s"
    )
    show_table(table1(rows, title))
    show_table(effort_table(rows, _effort_title(scenario)))
    stdout.print(
        escape(
            "True error against the real end-effector; ratio = ours / paper. The paper's numbers are for "
            "its own vehicle and gains: docs/comparison.md explains every gap."
        ),
        highlight=False,
    )


def simulate(
    ctx: typer.Context,
    controller: Annotated[
        str, typer.Option(help=f"Controller: {', '.join(CHOICES['controller'])}.")
    ] = "nftsmc",
    observer: Annotated[
        str, typer.Option(help=f"Disturbance observer: {' or '.join(reversed(CHOICES['observer']))}.")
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
