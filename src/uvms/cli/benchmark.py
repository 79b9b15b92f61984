"""``uvms benchmark``: every label on the benchmark's fixed suite, and its leaderboard page."""

from __future__ import annotations

import json
import math
import sys
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.markup import escape
from rich.table import Table

from uvms.cli._common import (
    AsJson,
    Force,
    Interrupted,
    Quiet,
    UserError,
    WorkPart,
    WorkProgress,
    add_commands,
    announce_work,
    check_budget_setting,
    check_run_memory,
    err,
    fail,
    new_table,
    say_default_gain_warnings,
    show_table,
    stdout,
    unique_labels,
    warn,
)
from uvms.cli._output import Output
from uvms.cli._source import ModelOpt
from uvms.cli.sweep import BackendOpt, SchedulerOpt, WorkersOpt, check_backend_options

if TYPE_CHECKING:
    from uvms.benchmark import BenchmarkSpec


def _suite_and_base(
    suite: str | None, scenario_file: Path | None, model: str | None = None
) -> tuple[str, dict[str, Any] | None]:
    """The suite version and a general suite's base (None: its own) that the options name.

    ``--scenario spatial``, a general scenario file or ``--model NAME|FILE`` (any machine) runs the
    general suite (:data:`~uvms.benchmark.suite.GENERAL_VERSION`), on that scenario and its gains;
    no ``--scenario`` (or ``paper``) the paper's. Which one is :func:`uvms.cli._source.choose`'s.
    """
    from uvms.benchmark import GENERAL_VERSION, VERSION
    from uvms.benchmark.suite import OWN_MACHINES, SUITES, is_general
    from uvms.cli._source import choose

    if suite is not None and suite not in SUITES:
        raise UserError(f"--suite = {suite!r}: unknown benchmark suite; known: {', '.join(SUITES)}")
    source = choose(scenario_file, model, quiet=True)
    if source.config is None:
        if source.planar_file is not None:
            raise UserError(
                f"--scenario {scenario_file}: a planar scenario file; the planar benchmark runs its fixed "
                "suite of the paper's conditions (no --scenario), a general one --scenario spatial or a "
                "general scenario file (a model key in [scenario])"
            )
        if scenario_file is not None and suite is not None and is_general(suite):
            raise UserError(f"--suite {suite}: a general suite; --scenario paper runs suite {VERSION}")
        return (VERSION if suite is None else suite), None
    if suite is not None and not is_general(suite):
        given_as = f"--model {model}" if scenario_file is None else f"--scenario {scenario_file}"
        raise UserError(
            f"--suite {suite}: the paper's condition, on its own scenario; {given_as} runs a general one "
            f"({', '.join(v for v in SUITES if is_general(v))})"
        )
    version = GENERAL_VERSION if suite is None else suite
    if source.built_in == "spatial":
        return version, None
    if version in OWN_MACHINES:
        given_as = f"--model {model}" if scenario_file is None else f"--scenario {scenario_file}"
        raise UserError(
            f"--suite {version}: its scenarios run on machines of their own (docs/benchmark.md); {given_as} "
            "gives a base to a suite whose scenarios name none (spatial-1): leave it out"
        )
    config = source.config
    base = {
        "scenario": config.scenario.to_dict(),
        "gains": {key: dict(g) for key, g in config.gains.items()},
        "observer_gamma": list(config.observer_gamma),
        "observer_gain": config.observer_gain,
    }
    return version, base


def build_spec(
    quick: bool,
    labels: str | None,
    seeds: int | None,
    suite: str | None,
    tuned: Path | None,
    quiet: bool = False,
    scenario_file: Path | None = None,
    model: str | None = None,
) -> BenchmarkSpec:
    """The benchmark's specification from the options, every one checked; a ``UserError`` if not."""
    from uvms.benchmark import BenchmarkSpec, default_labels, read_tuned
    from uvms.benchmark.suite import OWN_MACHINES
    from uvms.benchmark.suite import protocol as protocol_of

    version, base = _suite_and_base(suite, scenario_file, model)
    own = version in OWN_MACHINES
    if tuned is not None and not own and not (tuned / "tune.json").is_file():
        _refuse_other_suite(tuned, version)
    protocol = protocol_of(version, quick)
    quick_protocol = protocol_of(version, True)
    if quick and seeds is not None and seeds != quick_protocol.seeds:
        raise UserError(
            f"--seeds = {seeds}: conflicts with --quick, which runs {quick_protocol.seeds} seeds of "
            f"{quick_protocol.duration:g} s; "
            "give one or the other"
        )
    try:
        wanted = tuple(default_labels(quick) if labels is None else unique_labels(labels))
    except typer.BadParameter as exc:
        raise UserError(f"--labels: {exc.message}") from None
    check_budget_setting()
    try:
        probe = BenchmarkSpec(suite_version=version, labels=wanted, quick=quick, base=base)
        found = {} if tuned is None or own else read_tuned(tuned, probe.machine(), _form(probe))
        _check_tuned(None if own else tuned, found, wanted, quiet)
        spec = BenchmarkSpec(
            suite_version=version,
            labels=wanted,
            seeds=protocol.seeds if seeds is None else seeds,
            duration=protocol.duration,
            quick=quick,
            tuned=found,
            tuned_from=None if tuned is None else str(tuned),
            base=base,
        )
        if tuned is not None and own:  # suite 2: the tuned gains per scenario of an earlier --tune
            from uvms.benchmark.tuning import apply_tuning, read_tuning

            spec = apply_tuning(spec, read_tuning(tuned, version), f"--tuned {tuned}")
            _check_tuned(tuned, _tuned_labels(spec), wanted, quiet)
        return spec
    except ValueError as exc:
        text = str(exc)
        for name in ("labels", "seeds", "suite_version"):
            if text.startswith(f"{name}"):
                text = f"--{'suite' if name == 'suite_version' else name}{text[len(name) :]}"
        raise UserError(text) from None


def _refuse_other_suite(tuned: Path, version: str) -> None:
    """Refuse ``--tuned DIR`` holding a benchmark result (of suite 2's ``--tune``) on another suite."""
    path = tuned / "benchmark.json"
    if not path.is_file():
        return  # read_tuned names the missing tune.json
    try:
        theirs = json.loads(path.read_text(encoding="utf-8")).get("suite_version")
    except (OSError, ValueError, AttributeError):
        theirs = None
    raise UserError(
        f"--tuned {tuned}: suite_version = {theirs!r}: a benchmark result's tuned gains, and this run is "
        f"suite {version!r}; gains tuned on one suite's scenarios are not another's (give a `uvms tune "
        "--out` directory)"
    )


def _tuned_labels(spec: BenchmarkSpec) -> dict[str, Any]:
    """The labels tuned on any of ``spec``'s scenarios (suite 2's per-scenario gains)."""
    return {label: True for tuned in spec.tuned_by_scenario.values() for label in tuned}


def _form(spec: BenchmarkSpec) -> str:
    """The benchmark's observer form (:meth:`~uvms.benchmark.BenchmarkSpec.observer_gain`)."""
    return spec.observer_gain()


def _check_size(spec: BenchmarkSpec, quiet: bool, tune: bool = False, workers: int | None = None) -> None:
    """Refuse a benchmark whose tables would not fit the memory budget; say how long a long one takes.

    Its every sweep is built first (:func:`~uvms.benchmark.run.plan`, once), so a tuned value the
    runs' own rules refuse is a ``UserError`` naming ``--tuned``, before any run. The estimate
    counts everything the command runs (:func:`_work`): with ``tune``, the studies' trials and
    the tuned runs; spread over the cores here, or a local Dask cluster's ``workers``.
    """
    from uvms.benchmark.run import plan
    from uvms.cli._source import spread

    try:
        parts = plan(spec)
    except ValueError as exc:
        raise UserError(f"--tuned {spec.tuned_from}: {exc}" if spec.tuned_from else str(exc)) from None
    if spec.general:  # suite 1 said its defaults' (say_default_gain_warnings)
        _say_gain_warnings(parts, quiet)
    work = _work(spec, parts, tune)
    first = parts[0].sweep
    announce_work(
        work,
        quiet,
        spread=workers or spread(first.scenario_at(first.points()[0])),
        stop="Ctrl-C stops it (a benchmark keeps nothing of a part)",
    )
    runs = work[-1].runs
    check_run_memory(
        runs,
        spec.duration or 0.0,
        f"a benchmark of {runs:,} runs",
        "give fewer --seeds or --labels (or --quick)",
    )


def _say_gain_warnings(parts: list[Any], quiet: bool, said: tuple[str, ...] = ()) -> tuple[str, ...]:
    """Say once, a line each, what the gains of a general suite's runs warn of; all said so far.

    Every run resolves its gains with their warnings silenced (in worker processes they would be
    raw Python warnings, once per process or lost); the same warning holds on every run, so the
    command says it here (:func:`uvms.sweeps.loops.gain_warnings_of`), through the console as
    suite 1 says its defaults'. ``said``: messages said before (the default gains', before tuning),
    not repeated for the tuned parts.
    """
    from uvms.sweeps.loops import gain_warnings_of

    found = list(said)
    for sweep in (part.sweeps[0] for part in parts):
        found.extend(m for m in gain_warnings_of(sweep) if m not in found)
    warn(found[len(said) :], quiet)
    return tuple(found)


def _work(spec: BenchmarkSpec, parts: list[Any], tune: bool) -> list[WorkPart]:
    """What the command runs, for its ETA: the tuning studies' runs (with ``tune``), then the benchmark's.

    Each part's steps at its own machine's cost a step (:func:`uvms.cli._source.step_cost`). The
    studies' runs are every trial on the training seeds, the tuned and default gains on the test
    seeds and the budget's reference (:attr:`uvms.tune.TuneSpec.n_runs`); with ``tune`` every
    label of every scenario also runs at its tuned gains, as many runs again as at its default
    ones (:func:`~uvms.benchmark.run.plan` knows the tuned labels only once they are tuned).
    """
    from uvms.benchmark.run import work
    from uvms.cli._source import step_cost

    def part(name: str, scenarios: list[tuple[Any, int]], unit: str = "runs") -> WorkPart:
        steps = [runs * sc.control_samples() * sc.steps_per_control() for sc, runs in scenarios]
        seconds = math.fsum(n * step_cost(sc) for n, (sc, _) in zip(steps, scenarios, strict=True))
        return WorkPart(name, sum(runs for _, runs in scenarios), float(sum(steps)), seconds, unit)

    found = work(parts)
    if not tune:
        return [part("benchmark", found)]
    from uvms.benchmark.tuning import groups, study_spec, tuning_protocol

    studies = [study_spec(spec, entries, tuning_protocol(spec.quick)) for entries in groups(spec).values()]
    trials = part("tuning", [(study.scenario, study.n_runs) for study in studies], "trial runs")
    return [trials, part("benchmark", [(sc, 2 * runs) for sc, runs in found])]


def _check_tuned(tuned: Path | None, found: dict[str, Any], wanted: tuple[str, ...], quiet: bool) -> None:
    """Refuse ``--tuned`` that holds none of the labels to run; warn of those it does not hold."""
    if tuned is None:
        return
    missing = [label for label in wanted if label not in found]
    if len(missing) == len(wanted):
        raise UserError(
            f"--tuned {tuned}: holds tuned gains of {', '.join(found) or 'no label'}, none of the labels "
            f"to run ({', '.join(wanted)}); give --labels among them, or another study"
        )
    if missing:
        warn(
            [
                f"--tuned {tuned} holds no tuned gains of {', '.join(missing)}: "
                f"{'it runs' if len(missing) == 1 else 'they run'} at the default gains only"
            ],
            quiet,
        )


PAPER_COLUMNS = (("RMS [m]", "rms"), ("energy [N² s]", "control_energy"), ("HF", "hf_share"))
"""The headline columns of a machine without thrusters (header, row key): the paper's."""
THRUSTER_COLUMNS = (
    ("RMS [m]", "rms"),
    ("thrust [N² s]", "thrust_energy"),
    ("sat.", "saturation_share"),
    ("tilt [°]", "max_roll_pitch_deg"),
    ("TV", "chattering"),
)
"""The headline columns of a machine with thrusters (``benchmark.json`` and the leaderboard: every metric)."""


def _row_table(rows: list[dict[str, Any]], title: str, metrics: tuple[str, ...]) -> Table:
    chosen = THRUSTER_COLUMNS if "thrust_energy" in metrics else PAPER_COLUMNS
    columns = [(h, k) for h, k in chosen if k in metrics]
    table = new_table(title)
    for name in ("scenario", "label", "gains", *(h for h, _ in columns), "diverged"):
        table.add_column(escape(name), justify="left" if name in ("scenario", "label", "gains") else "right")
    for row in rows:
        shown = ["-" if row[k] is None else f"{row[k]:.3g}" for _, k in columns]
        table.add_row(
            row["scenario"],
            row["label"],
            "tuned" if row["tuned"] else "default",
            *shown,
            str(row["diverged"]),
        )
    return table


def _tune(spec: BenchmarkSpec, quiet: bool, client: Any = None) -> BenchmarkSpec:
    """``spec`` at the gains its ``--tune`` studies find (:func:`uvms.benchmark.tuning.tune_suite`)."""
    from uvms.benchmark.tuning import apply_tuning, tune_suite, tuning_protocol

    with WorkProgress("tune", "trials", quiet) as bar:
        try:
            record = tune_suite(spec, tuning_protocol(spec.quick), bar.update, client)
        except KeyboardInterrupt:
            raise Interrupted("interrupted; a benchmark keeps nothing of a partial tuning") from None
        except ValueError as exc:
            raise UserError(f"--tune: {exc}") from None
    try:
        return apply_tuning(spec, record)
    except ValueError as exc:
        raise UserError(f"--tune: {exc}") from None


def _say_tuned_gain_warnings(spec: BenchmarkSpec, quiet: bool) -> None:
    """After tuning: what the tuned gains warn of that the defaults did not (:func:`_say_gain_warnings`)."""
    from uvms.benchmark.run import plan

    try:
        parts = plan(spec)
    except ValueError:  # the run refuses it in its own words (a UserError)
        return
    said = _say_gain_warnings([p for p in parts if not p.tuned], True)
    _say_gain_warnings([p for p in parts if p.tuned], quiet, said)


def _resolve_tune(spec: BenchmarkSpec, tune: bool | None, tuned: Path | None) -> bool:
    """Whether the command tunes: ``--tune``/``--no-tune`` as given, else its suite's default.

    Suite 2 (:data:`~uvms.benchmark.suite.OWN_MACHINES`) tunes unless ``--tuned`` gives stored
    gains; suites 1 and spatial-1 do not (their tuned gains come from ``uvms tune``, ``--tuned``).
    """
    from uvms.benchmark.suite import OWN_MACHINES

    if tune is not None:
        return tune
    return spec.suite_version in OWN_MACHINES and tuned is None


def _check_tune(spec: BenchmarkSpec, tuned: Path | None) -> None:
    """Refuse ``--tune`` off suite 2, or with ``--tuned``; build (and so check) every study."""
    from uvms.benchmark.suite import OWN_MACHINES
    from uvms.benchmark.tuning import groups, study_spec, tuning_protocol

    if spec.suite_version not in OWN_MACHINES:
        raise UserError(
            f"--tune: suite {spec.suite_version} runs one machine; tune it with `uvms tune --out DIR` and "
            f"give --tuned DIR (--tune tunes suite {', '.join(OWN_MACHINES)}'s machines each)"
        )
    if tuned is not None:
        raise UserError(f"--tune with --tuned {tuned}: give one (--tuned reuses the gains --tune stored)")
    try:
        for entries in groups(spec).values():
            study_spec(spec, entries, tuning_protocol(spec.quick))
    except ValueError as exc:
        raise UserError(f"--tune: {exc}") from None


@contextmanager
def _notices_said(quiet: bool) -> Iterator[None]:
    """The cluster's repairs and the runs' gain warnings as ``warning:`` lines, not raw Python warnings.

    (:class:`~uvms.sweeps.runner.SweepNotice`: a silent worker's runs sent to the others, a stalled
    chunk submitted again; the sweeps and the tuning's batches of the benchmark warn so. A
    :class:`~uvms.controllers.GainWarning` a run's packing gives, such as a tuned gain below the
    reaching condition at the start, is said once however many runs give it.)
    """
    from uvms.controllers import GainWarning
    from uvms.sweeps.runner import SweepNotice

    shown = warnings.showwarning
    said: set[str] = set()

    def show(message: Any, category: type[Warning], *rest: Any, **options: Any) -> None:
        if issubclass(category, SweepNotice):
            warn([str(message)], quiet)
        elif issubclass(category, GainWarning):
            if str(message) not in said:
                said.add(str(message))
                warn([str(message)], quiet)
        else:
            shown(message, category, *rest, **options)

    warnings.showwarning = show
    try:
        yield
    finally:
        warnings.showwarning = shown


def _backend(backend: str, scheduler: str | None, workers: int | None) -> Any:
    """The context of the command's runs: None locally, else one Dask client for all of them.

    ``--backend dask``: connected once (:func:`uvms.sweeps.runner.dask_client`: the scheduler at
    ``--scheduler``, else a ``LocalCluster`` of ``--workers``), its workers checked, closed at the end.
    """
    from contextlib import nullcontext

    if backend != "dask":
        return nullcontext(None)
    from uvms.sweeps.runner import dask_client

    return dask_client(scheduler, workers)


def run(
    spec: BenchmarkSpec,
    out: Path,
    force: bool,
    old: dict[str, Any] | None,
    as_json: bool,
    quiet: bool,
    tune: bool = False,
    backend: str = "local",
    scheduler: str | None = None,
    workers: int | None = None,
) -> None:
    """Body of ``uvms benchmark`` once the options are checked: lock, tune (``--tune``), run, write.

    On ``backend`` ``dask`` the tuning's trial batches and every sweep run on one client (:func:`_backend`).
    """
    from uvms.benchmark import changes, run_benchmark
    from uvms.benchmark.store import BENCHMARK_FILE, RUNS_FILE, save_benchmark
    from uvms.report.leaderboard import LEADERBOARD_NAME, write_leaderboard
    from uvms.sweeps import SweepError

    # Locked (one writer per folder); the bar shows from the first report.
    with Output(out, force, "uvms benchmark") as output, output.abandon_empty(), _notices_said(quiet):
        try:
            with _backend(backend, scheduler, workers) as client:
                if tune:
                    spec = _tune(spec, quiet, client)
                    _say_tuned_gain_warnings(spec, quiet)
                with WorkProgress("benchmark", "runs", quiet) as bar:
                    try:
                        result = run_benchmark(spec, bar.update, client)
                    except ValueError as exc:  # a run's own rules refused it
                        raise UserError(str(exc)) from None
        except KeyboardInterrupt:  # in a run, or while the cluster starts or is checked
            raise Interrupted("interrupted; a benchmark keeps nothing of a partial run") from None
        except SweepError as exc:  # a run's fault, no scheduler, no worker, other versions: one line
            raise UserError(str(exc)) from None
        folder = output.folder
        assert folder is not None
        try:
            save_benchmark(result.document, result.table, folder)
            write_leaderboard(result.document, folder / LEADERBOARD_NAME, result.table)
        except OSError as exc:
            raise UserError(f"cannot write {exc.filename or folder}: {exc.strerror or exc}") from None
        output.commit()
    doc = result.document
    found = None if old is None else changes(old, doc)
    if as_json:
        sys.stdout.write(
            json.dumps({**doc, **({} if found is None else {"changes": [c.text() for c in found]})}) + "\n"
        )
        return
    if not quiet:
        err.print(
            f"{sum(r['seeds'] for r in doc['rows'])} runs in {doc['wall_s']:.1f} s; "
            f"wrote {out}/{BENCHMARK_FILE}, "
            f"{LEADERBOARD_NAME}, {RUNS_FILE}",
            highlight=False,
        )
    quick = ", --quick" if spec.quick else ""
    from uvms.benchmark.suite import OWN_MACHINES

    model = "its machines" if spec.suite_version in OWN_MACHINES else spec.machine()["model"]
    title = f"Benchmark suite {spec.suite_version} on {model}: median over {spec.seeds} seeds{quick}"
    show_table(_row_table(doc["rows"], title, tuple(doc["metrics"])))
    if found is not None:
        if not found:
            stdout.print("compared with the old result: nothing changed", highlight=False)
        for change in found:
            stdout.print(escape(f"changed: {change.text()}"), highlight=False, soft_wrap=True)


def benchmark(
    out: Annotated[Path, typer.Option("--out", help="The benchmark's result directory.")],
    quick: Annotated[
        bool,
        typer.Option(
            "--quick",
            help="3 seeds of 20 s instead of 10 of 200 s (spatial-1: 10 s instead of 60, suite 2: 30 s "
            "instead of 60): a first look.",
        ),
    ] = False,
    labels: Annotated[
        str | None,
        typer.Option(
            help="Comma-separated labels. Default: every registered controller with every registered "
            "observer; with --quick every controller alone and every observer on nftsmc."
        ),
    ] = None,
    seeds: Annotated[int | None, typer.Option(help="Seeds per scenario and label (default 10).")] = None,
    suite: Annotated[
        str | None,
        typer.Option(
            help="Suite version: 1 (the default), spatial-1 (--scenario spatial) or 2 (the field's machines, "
            "each scenario on its own: helix-current, pose, payload, thruster loss told and untold, "
            "rexrov-oberon, alpha5-fixed)."
        ),
    ] = None,
    tuned: Annotated[
        Path | None,
        typer.Option(
            help="A `uvms tune --out` directory: its labels run at their tuned gains too (suite 2: an "
            "earlier `--suite 2` result's directory, whose benchmark.json stores its tuned gains: not "
            "tuned again)."
        ),
    ] = None,
    tune: Annotated[
        bool | None,
        typer.Option(
            "--tune/--no-tune",
            help="Suite 2 (its default, unless --tuned): first tune every label on equal terms on each "
            "machine and task (30 trials on 2 training seeds of 20 s; --quick: 3 trials on 1 seed of "
            "10 s), training seeds disjoint from the test seeds; the tuned gains run too and are stored "
            "in benchmark.json. --no-tune: the default gains only. Suites 1 and spatial-1 do not tune "
            "(give --tuned).",
            show_default=False,
        ),
    ] = None,
    backend: BackendOpt = "local",
    scheduler: SchedulerOpt = None,
    workers: WorkersOpt = None,
    compare: Annotated[
        Path | None, typer.Option(help="An earlier benchmark.json: say what changed since.")
    ] = None,
    scenario_file: Annotated[
        Path | None,
        typer.Option(
            "--scenario",
            help="paper (the default: suite 1, the paper's planar conditions), spatial (the general suite "
            "spatial-1 on the BlueROV2 Heavy with its arm) or a general scenario file of any machine (the "
            "general suite's changes on the file's scenario and gains).",
        ),
    ] = None,
    model: ModelOpt = None,
    force: Force = False,
    as_json: AsJson = False,
    quiet: Quiet = False,
) -> None:
    """Run every label on the benchmark's fixed suite of scenarios, on the same seeds and terms.

    The suite (versioned; docs/benchmark.md): the paper's planar condition at 20 % and 80 %
    uncertainty under the uniform and the under models, and a reaching start 5 cm off the path.
    Each scenario × label runs 10 seeds of 200 s (--quick: 3 of 20 s) from a fixed base seed, at
    default gains and, with --tuned, at tuned gains; each row gives the median and 5-95 % band of
    the RMS error, IAE, control energy, peak |tau|, high-frequency share and chattering. With
    --scenario spatial (or a general scenario file, any machine) the general suite spatial-1: the
    helix at 20 % (uniform) and 50 % (under) model error, 10 seeds of 60 s (--quick: 3 of 10 s),
    rows of RMS, control and thrust energy, saturation share, max tilt and chattering. --suite 2
    runs each scenario on its own machine (the BlueROV2 Heavy with its arm in a current drawn per
    seed, on the pose task, picking up a payload and losing a thruster at 20 s; the RexROV with its
    arm; the fixed Alpha 5), 10 seeds of 60 s (--quick: 3 of 30 s), rows with the peak error and
    the posture deviation too; by default it first tunes every label on equal terms on each machine
    and task (training seeds disjoint from the test seeds), runs each at its default and its tuned
    gains and stores the tuned gains in benchmark.json, which --tuned DIR reuses without tuning
    again (--no-tune: the default gains only). With --backend dask every run, the tuning's trials
    and the benchmark's sweeps, goes to one Dask cluster (--scheduler, or a local one of --workers
    processes), with the same rows as on the local backend. Writes
    --out/benchmark.json (a stable schema), index.html (a sortable leaderboard) and runs.parquet.

    Examples
    --------
        uvms benchmark --quick --out bench

        uvms benchmark --labels csmc,nftsmc+do --seeds 20 --out bench

        uvms benchmark --tuned tuned-gains --out bench-tuned --compare bench/benchmark.json

        uvms benchmark --scenario spatial --quick --out bench-sp

        uvms benchmark --suite 2 --quick --out bench-2t

        uvms benchmark --suite 2 --quick --no-tune --out bench-2

        uvms benchmark --suite 2 --quick --tuned bench-2t --out bench-2r

        uvms benchmark --suite 2 --backend dask --scheduler tcp://10.0.0.5:8786 --out bench-2d
    """
    from uvms.benchmark import load

    try:
        check_backend_options(backend, scheduler, workers)
        spec = build_spec(quick, labels, seeds, suite, tuned, quiet, scenario_file, model)
        tune = _resolve_tune(spec, tune, tuned)
        if tune:
            _check_tune(spec, tuned)
        if not spec.general:
            say_default_gain_warnings(spec.labels, quiet)  # every label runs at its default gains
        _check_size(spec, quiet, tune, workers)
        old = None
        if compare is not None:
            try:
                old = load(compare)
            except ValueError as exc:
                raise UserError(f"--compare {exc}") from None
        run(spec, out, force, old, as_json, quiet, tune, backend, scheduler, workers)
    except UserError as exc:
        raise fail(str(exc), exc.code) from None


def register(app: typer.Typer) -> None:
    """Add ``benchmark`` to ``app``."""
    add_commands(app, benchmark)
