"""``uvms tune``: every label's gains tuned the same way under one effort budget, and the fair Table 1."""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.markup import escape

from uvms.cli._common import (
    PAPER_LABELS,
    AsJson,
    Force,
    Interrupted,
    NoiseOpt,
    NoisePreset,
    Quiet,
    ScenarioFile,
    UncertaintyModel,
    UserError,
    WorkProgress,
    add_commands,
    announce_work,
    check_budget_setting,
    err,
    fail,
    given,
    new_table,
    say_default_gain_warnings,
    show_table,
    unique_labels,
)
from uvms.cli._output import Output
from uvms.cli._source import ModelOpt

if TYPE_CHECKING:
    from uvms.tune import TuneSpec


def build_spec(
    labels: str,
    trials: int,
    train_seeds: int,
    test_seeds: int,
    seed: int,
    duration: float,
    noise: str,
    uncertainty: float | None,
    uncertainty_model: str | None,
    scenario_file: Path | None,
    ranges: list[str],
    max_control_energy: float | None,
    max_hf_share: float | None,
    budget_from: str,
    given_options: frozenset[str],
    model: str | None = None,
    max_thrust_energy: float | None = None,
) -> TuneSpec:
    """The study's specification from the options, checked before any trial runs.

    With ``scenario_file``, the file's scenario and gains are the base; of ``duration`` and
    ``noise`` only those in ``given_options`` (given on the command line) override it. ``model``
    (``--model``) picks the machine (:func:`uvms.cli._source.choose`).
    """
    from uvms.cli._source import choose
    from uvms.tune import Budget, TuneSpec, parse_range

    check_budget_setting()
    reference = None if budget_from.lower() == "none" else budget_from
    settings: dict[str, Any] = {  # the run options given on the command line
        name: value for name, value in (("duration", duration), ("noise", noise)) if name in given_options
    }
    if uncertainty is not None:
        settings["uncertainty"] = uncertainty
    if uncertainty_model is not None:
        settings["uncertainty_model"] = uncertainty_model
    try:
        source = choose(scenario_file, model, quiet=True)
        base = source.base(settings, {"duration": duration, "noise": noise})
        return TuneSpec(
            labels=tuple(unique_labels(labels)),
            trials=trials,
            train_seeds=train_seeds,
            test_seeds=test_seeds,
            seed=seed,
            **base,
            ranges=dict(parse_range(text) for text in ranges),
            budget=Budget(max_control_energy, max_hf_share, reference, max_thrust_energy),
        )
    except ValueError as exc:
        raise UserError(_option_names(str(exc))) from None


def _option_names(message: str) -> str:
    """The library's field names as the command line's options (``trials = 0`` → ``--trials 0``)."""
    names = (
        "trials",
        "train_seeds",
        "test_seeds",
        "seed",
        "max_control_energy",
        "max_hf_share",
        "max_thrust_energy",
    )
    for name in names:
        prefix = f"{name} = "
        if message.startswith(prefix):
            return f"--{name.replace('_', '-')} {message[len(prefix) :]}"
    return message


def run(spec: TuneSpec, out: Path, resume: bool, force: bool, as_json: bool, quiet: bool) -> None:
    """Body of ``uvms tune``: the study, its figure, the tables (or the JSON)."""
    from uvms.plots.pareto import write_pareto
    from uvms.tune import BudgetUnmet, TuneError, run_tune

    if resume and force:
        raise UserError("--resume and --force contradict each other: go on with the study, or replace it")
    # With --force the folder is locked here (the new study is written beside the old one and swapped
    # in); without, the study locks and checks its folder itself.
    output = Output(out if force else None, force, "uvms tune")
    t0 = time.perf_counter()
    _announce(spec, quiet)
    bar = WorkProgress("tune", "trials", quiet)
    reference = _reference_status(spec, quiet)

    def progress(done: int, total: int) -> None:
        if reference is not None:  # the budget's reference is measured: the trials begin
            reference.stop()
        bar.update(done, total)

    def warn(message: str) -> None:  # what the store did on its own: a journal moved aside
        err.print(f"[yellow]warning:[/] {escape(message)}", highlight=False, soft_wrap=True)

    unmet: BudgetUnmet | None = None
    staged = False
    try:
        output.prepare()
        folder = output.folder or out
        staged = folder != out  # --force over a study: the new one is written beside it
        with output.abandon_empty():
            try:
                with bar:
                    result = run_tune(
                        spec, folder, resume=resume, progress=progress, locked=force, notice=warn
                    )
            except BudgetUnmet as exc:
                result, unmet = exc.result, exc
            finally:
                if reference is not None:
                    reference.stop()
            write_pareto(folder)
        output.commit()
    except TuneError as exc:
        raise UserError(str(exc)) from None
    except OSError as exc:
        raise UserError(f"{exc.filename or out}: {exc.strerror or exc}") from None
    except KeyboardInterrupt:
        done = bar.completed
        if staged:
            raise Interrupted(
                f"interrupted; {out} is left as it was (--force replaces it only at the end)"
            ) from None
        if bar.started is None or done <= bar.started[1]:
            raise Interrupted(
                f"interrupted before any new trial finished; resume with --resume --out {out}"
            ) from None
        raise Interrupted(
            f"interrupted; the {done} finished trials are kept; resume with the same command and --resume"
        ) from None
    finally:
        output.release()
    wall = time.perf_counter() - t0
    if as_json:
        sys.stdout.write(json.dumps(_plain(result)) + "\n")
    else:
        if not quiet:
            err.print(
                f"{spec.trials} trials × {len(spec.labels)} labels in {wall:.1f} s into {out}",
                highlight=False,
            )
        show_tables(result)
    if unmet is not None:
        raise UserError(str(unmet))


def _announce(spec: TuneSpec, quiet: bool) -> None:
    """Say how long a long study takes before it starts: its runs, its steps, the time (all cores)."""
    from uvms.cli._source import spread, step_cost

    runs = spec.n_runs  # trials, then tuned and default on the test seeds, and the reference
    scenario = spec.scenario
    steps = runs * scenario.control_samples() * scenario.steps_per_control()
    announce_work(
        steps,
        quiet,
        runs=runs,
        spread=spread(scenario),
        stop="Ctrl-C stops it and keeps the finished trials",
        step_cost=step_cost(scenario),
    )


def _reference_status(spec: TuneSpec, quiet: bool) -> Any:
    """Say that the budget's reference runs (before the first trial), as a spinner or one line; or None.

    Returns what to ``stop()`` when the trials begin (a spinner on a terminal), else None.
    """
    if quiet or not spec.budget.needs_reference(spec.budget_metrics()):
        return None
    text = (
        f"tune: measuring the budget, {spec.budget.reference} at its default gains on "
        f"{spec.train_seeds} training seed{'s' if spec.train_seeds != 1 else ''} (the first run compiles "
        "the kernels) ..."
    )
    if not err.is_terminal:
        err.print(text, highlight=False, markup=False)
        return None
    spinner = err.status(escape(text), spinner="dots")
    spinner.start()
    return spinner


def _plain(value: Any) -> Any:
    from uvms.atomic import json_safe

    return json_safe(value)


def _mm(value: Any) -> str:
    return "-" if value is None or value != value else f"{1e3 * value:.4g}"


def _num(value: Any) -> str:
    return "-" if value is None or value != value else f"{value:.4g}"


def _budget_text(row: dict[str, Any]) -> str:
    if row["within_budget"]:
        return "yes"
    return "no: " + ", ".join(f"{m} +{100 * v:.3g} %" for m, v in row["budget_miss"].items())


def show_tables(result: dict[str, Any]) -> None:
    """The tuned gains and the fair Table 1 (held-out seeds), as ``uvms tune`` prints them."""
    from uvms.tune.result import tuned_machine

    machine = tuned_machine(result)
    model = machine["model"]
    budget = result["budget"]
    limits = ", ".join(f"{m} <= {v:.6g}" for m, v in budget["limits"].items()) or "none"
    source = f" (from {budget['reference']} at its default gains)" if budget["reference"] else ""
    axes = AXES[machine["kind"] == "planar"]
    gains = new_table(f"Gains tuned on {model} ({axes}); budget: {limits}{source}")
    for name in ("label", "tuned gains", "trial", "feasible\ntrials", "train RMS\n[mm]"):
        fold = name == "tuned gains"  # free text that may wrap
        gains.add_column(
            escape(name), justify="left" if fold else "right", overflow="fold" if fold else "ellipsis"
        )
    for label, row in result["labels"].items():
        text = ", ".join(f"{k.removeprefix('observer.')}={v:.4g}" for k, v in row["tuned"].items())
        gains.add_row(
            label,
            text,
            str(row["trial"]),
            f"{row['feasible_trials']} of {len(row['trials'])}",
            _mm(row["train_rms"]),
        )
    show_table(gains)
    seeds = len(result["test_seeds"])
    measured = set().union(*(row.keys() for row in result["labels"].values()))
    columns: Columns = (
        *((name, _cell(_mm, key)) for name, key in TRACKING if key in measured),
        ("diverged", lambda r: str(r["diverged"])),
    )
    _fair_table(result, f"Fair Table 1 on {model}: means over {seeds} held-out seeds", columns)
    columns = (
        *((name, _cell(_num, key)) for name, key in EFFORT if key in measured),
        ("within budget", _budget_text),
    )
    _fair_table(result, f"Effort on {model}: the same runs", columns)


Columns = tuple[tuple[str, Callable[[dict[str, Any]], str]], ...]

AXES = {True: "one value for both axes", False: "one value a gain, its axes kept in ratio"}
"""How a tuned gain's axes are set, by whether the study ran the paper's planar loop."""


TRACKING = (
    ("RMS\n[mm]", "test_rms"),
    ("RMS x\n[mm]", "test_rms_x"),
    ("RMS y\n[mm]", "test_rms_y"),
    ("RMS z\n[mm]", "test_rms_z"),
)
"""The fair Table 1's tracking columns ``(header, key)``: those the study measured (z: a third axis)."""
EFFORT = (
    ("energy\n[N² s]", "control_energy"),
    ("HF\nshare", "hf_share"),
    ("thrust\n[N² s]", "thrust_energy"),
    ("TV\n[N/s]", "chattering"),
)
"""The effort table's columns: those the study measured (thrust energy: a machine with thrusters)."""


def _cell(show: Callable[[Any], str], key: str) -> Callable[[dict[str, Any]], str]:
    """A column's cell: ``show`` of the row's ``key`` (absent: None)."""
    return lambda row: show(row.get(key))


def _fair_table(
    result: dict[str, Any], title: str, columns: tuple[tuple[str, Callable[[dict[str, Any]], str]], ...]
) -> None:
    """One table of the fair Table 1: a row per label and gains (tuned, default), ``columns`` after."""
    table = new_table(title)
    table.add_column("label")
    table.add_column("gains")
    for name, _ in columns:
        fold = name == "within budget"  # free text that may wrap
        table.add_column(
            escape(name), justify="left" if fold else "right", overflow="fold" if fold else "ellipsis"
        )
    for label, row in result["labels"].items():
        for which, r in (("tuned", row), ("default", row["default"])):
            table.add_row(label if which == "tuned" else "", which, *(cell(r) for _, cell in columns))
    show_table(table)


def tune(
    ctx: typer.Context,
    out_dir: Annotated[Path, typer.Option("--out", help="The study's directory (stored, resumable).")],
    labels: Annotated[str, typer.Option(help="Comma-separated labels to tune.")] = ",".join(PAPER_LABELS),
    trials: Annotated[int, typer.Option(help="Trials per label (the same for every label).")] = 30,
    train_seeds: Annotated[
        int, typer.Option(help="Seeds each trial runs on (the search sees only these).")
    ] = 3,
    test_seeds: Annotated[int, typer.Option(help="Held-out seeds the chosen gains are judged on.")] = 3,
    seed: Annotated[
        int, typer.Option(help="Seed of the study: its training and test seeds and the sampler's.")
    ] = 0,
    duration: Annotated[
        float,
        typer.Option(
            help="Simulated time of every run of the study, trials and held-out tests alike [s]: "
            "shorter than the paper's 200 s so that a study takes minutes. With --scenario FILE or "
            "spatial, the scenario's own unless given."
        ),
    ] = 50.0,
    noise: NoiseOpt = NoisePreset.zero_mean,
    uncertainty: Annotated[
        float | None, typer.Option(help="Parameter uncertainty fraction f. Default: the scenario's (0.2).")
    ] = None,
    uncertainty_model: UncertaintyModel = None,
    scenario_file: ScenarioFile = None,
    model: ModelOpt = None,
    range_: Annotated[
        list[str] | None,
        typer.Option(
            "--range",
            help="A gain's search range, GAIN=LOW:HIGH (every label with that gain) or LABEL.GAIN=LOW:HIGH; "
            "repeatable. Default: each per-axis gain from its default / 10 to × 10, log-uniform.",
        ),
    ] = None,
    max_control_energy: Annotated[
        float | None, typer.Option(help="Budget: largest mean control energy ∫‖τ‖² dt over the run [N² s].")
    ] = None,
    max_hf_share: Annotated[
        float | None, typer.Option(help="Budget: largest mean high-frequency share of τ's power [-].")
    ] = None,
    max_thrust_energy: Annotated[
        float | None,
        typer.Option(
            help="Budget: largest mean thrust energy ∫ Σ T_i² dt over the run [N² s] (with thrusters)."
        ),
    ] = None,
    budget_from: Annotated[
        str,
        typer.Option(
            help="The label whose mean effort at its default gains (training seeds) gives the limits not "
            "given; 'none' for no limit."
        ),
    ] = "nftsmc+do",
    resume: Annotated[bool, typer.Option(help="Go on with the study stored in --out.")] = False,
    force: Force = False,
    as_json: AsJson = False,
    quiet: Quiet = False,
) -> None:
    """Tune every label's gains on equal terms: the same optimizer, trials and effort budget.

    For each label, Optuna's TPE sampler (seeded) searches its gains for the least mean RMS tracking
    error over the training seeds, with the effort the machine's runs measure (control energy, the
    high-frequency share of τ, and thrust energy where there are thrusters) at or under the budget:
    the limits given, else those of --budget-from at its default gains. The chosen gains are then
    run on held-out test seeds, beside the default gains: the fair Table 1. Writes
    --out/tune.json, pareto.png and the stored study (study.json, study.journal): --resume goes on
    after an interrupt without repeating a finished trial, and the same --seed and --trials give
    the same gains. Every study runs on the one loop; with --scenario spatial, a general scenario
    file or --model (any machine) each per-axis gain is one number (the observer's Gamma keeps its
    ratios between axes), and tune.json names the machine (uvms benchmark --tuned refuses it on
    another).

    Examples
    --------
        uvms tune --labels csmc,nftsmc+do --trials 30 --train-seeds 3 --test-seeds 3 --out tune-out

        uvms tune --labels csmc,nftsmc+do --trials 30 --out tune-out --resume

        uvms tune --labels csmc --range K=0.5:20 --range lam=0.2:5 --max-control-energy 4e5 --out t2

        uvms tune --scenario spatial --labels csmc,nftsmc+do --trials 12 --duration 20 --out tune-sp

        uvms tune --labels stsmc+eso --trials 20 --range stsmc+eso.omega=5:100 --out tune-eso
    """
    try:
        spec = build_spec(
            labels,
            trials,
            train_seeds,
            test_seeds,
            seed,
            duration,
            noise.value,
            uncertainty,
            uncertainty_model,
            scenario_file,
            range_ or [],
            max_control_energy,
            max_hf_share,
            budget_from,
            given(ctx, ("duration", "noise")),
            model,
            max_thrust_energy,
        )
        if not spec.gains:  # the paper's scenario at the default gains (a file's were checked as it loaded)
            say_default_gain_warnings(spec.labels, quiet)  # the start of every search, and the budget's run
        run(spec, out_dir, resume, force, as_json, quiet)
    except UserError as exc:
        raise fail(str(exc), exc.code) from None


def register(app: typer.Typer) -> None:
    """Add ``tune`` to ``app``."""
    add_commands(app, tune)
