"""The ``uvms`` command line. Each command: check the options, make one library call, report.

Messages and progress go to standard error; results to standard output. A user's mistake gets a
one-line message and exit code 1 (2 for usage errors, as typer/click give them), never a traceback.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Annotated

import numpy as np
import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from uvms import cli_animate, cli_report, cli_scenario
from uvms import cli_runs as runs
from uvms.errors import SimulationDiverged

app = typer.Typer(
    help="Simulate underwater vehicle-manipulator systems and their robust controllers.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
err = Console(stderr=True, emoji=False)
out = Console(emoji=False)


def _fail(message: str) -> typer.Exit:
    for line in message.splitlines() or [""]:
        err.print(f"[bold red]error:[/] {escape(line)}", highlight=False, soft_wrap=True)
    return typer.Exit(code=1)


def _given(ctx: typer.Context, names: tuple[str, ...]) -> set[str]:
    """The options among ``names`` that the user gave on the command line (not left at the default)."""
    sources = {name: ctx.get_parameter_source(name) for name in names}
    return {name for name, source in sources.items() if source is not None and source.name != "DEFAULT"}


_RUN_OPTIONS = ("uncertainty", "noise", "duration", "dt", "control_period")


@app.callback()
def _main() -> None:
    """Simulate underwater vehicle-manipulator systems and their robust controllers."""


@app.command()
def release(
    duration: Annotated[float, typer.Option(help="Simulated time [s].")] = 20.0,
    dt: Annotated[float, typer.Option(help="RK4 integration step [s].")] = 1e-3,
    current_x: Annotated[float, typer.Option(help="Ocean current along earth x [m/s].")] = 0.1,
    current_y: Annotated[float, typer.Option(help="Ocean current along earth y [m/s].")] = 0.2,
    as_json: Annotated[bool, typer.Option("--json", help="Print the summary as JSON only.")] = False,
) -> None:
    """Release the system at rest in a current, with no control, and report how it drifts.

    The default parameters and start (``substitute-parameters.md``); the paper's current.

    Examples
    --------
        uvms release

        uvms release --duration 60 --current-x 0 --current-y 0.5 --json
    """
    from uvms.simulation import release as run_release

    for name, value in (("--duration", duration), ("--dt", dt)):
        if not (math.isfinite(value) and value > 0):
            raise _fail(f"{name} = {value!r}: must be a finite number > 0")
    if not (math.isfinite(current_x) and math.isfinite(current_y)):
        raise _fail(f"current = ({current_x!r}, {current_y!r}): must be finite")
    log_dt = max(dt, 0.01)
    log_dt = round(log_dt / dt) * dt
    try:
        result = run_release(current=(current_x, current_y), duration=duration, dt=dt, log_dt=log_dt)
    except SimulationDiverged as exc:
        raise _fail(str(exc)) from None
    except ValueError as exc:
        raise _fail(str(exc)) from None
    summary = {
        "duration_s": float(result.t[-1]),
        "current": [current_x, current_y],
        "vehicle_start": result.q[0, :3].tolist(),
        "vehicle_end": result.q[-1, :3].tolist(),
        "vehicle_velocity_end": result.dq[-1, :3].tolist(),
        "joints_end": result.q[-1, 3:].tolist(),
        "end_effector_start": result.mu[0].tolist(),
        "end_effector_end": result.mu[-1].tolist(),
        "kinetic_energy_end_J": float(result.kinetic_energy[-1]),
    }
    if as_json:
        sys.stdout.write(json.dumps(summary) + "\n")
        return
    table = Table(title=f"Passive release in a current of ({current_x}, {current_y}) m/s")
    for col in ("t [s]", "x [m]", "y [m]", "ψ [rad]", "θ1 [rad]", "θ2 [rad]", "|v| [m/s]", "T [J]"):
        table.add_column(escape(col), justify="right")
    n = len(result.t)
    for i in sorted({0, n // 8, n // 4, n // 2, 3 * n // 4, n - 1}):
        speed = float(np.hypot(result.dq[i, 0], result.dq[i, 1]))
        row = [f"{result.t[i]:.2f}", *(f"{v:.4f}" for v in result.q[i]), f"{speed:.4f}"]
        table.add_row(*row, f"{result.kinetic_energy[i]:.4f}")
    out.print(table)
    drift = result.q[-1, :2] - result.q[0, :2]
    out.print(
        f"The vehicle drifted {np.hypot(*drift):.3f} m along ({drift[0]:.3f}, {drift[1]:.3f}) m; "
        f"the water moved {math.hypot(current_x, current_y) * result.t[-1]:.3f} m. "
        f"Its final velocity is ({result.dq[-1, 0]:.4f}, {result.dq[-1, 1]:.4f}) m/s."
    )


@app.command()
def simulate(
    ctx: typer.Context,
    controller: Annotated[str, typer.Option(help="Controller: csmc, ntsmc or nftsmc.")] = "nftsmc",
    observer: Annotated[str, typer.Option(help="Disturbance observer: do or none.")] = "do",
    seed: runs.Seed = 0,
    uncertainty: runs.Uncertainty = 0.2,
    noise: runs.NoiseOpt = runs.NoisePreset.zero_mean,
    duration: runs.Duration = 200.0,
    dt: runs.Dt = 1e-3,
    control_period: runs.ControlPeriod = None,
    out_dir: Annotated[Path | None, typer.Option("--out", help="Write the run and its figures here.")] = None,
    as_json: runs.AsJson = False,
    quiet: runs.Quiet = False,
    scenario_file: runs.ScenarioFile = None,
) -> None:
    """Simulate one controller on the paper's uncertain working condition and print its metrics.

    With --out, writes run.parquet (the log; pandas.read_parquet opens it), run.json (settings,
    seeds, metrics, versions), fig3.png/svg and fig4.png/svg. With --scenario FILE, the file gives
    the scenario and the gains, and the options given on the command line override it.

    Examples
    --------
        uvms simulate

        uvms simulate --controller csmc --observer none --noise off --out out/csmc

        uvms simulate --seed 3 --uncertainty 0.5 --json

        uvms simulate --scenario my-scenario.toml --duration 20
    """
    try:
        runs.run_simulate(
            controller,
            observer,
            seed,
            uncertainty,
            noise,
            duration,
            dt,
            control_period,
            out_dir,
            as_json,
            quiet,
            scenario_file,
            _given(ctx, _RUN_OPTIONS),
        )
    except runs.UserError as exc:
        raise _fail(str(exc)) from None


@app.command()
def compare(
    ctx: typer.Context,
    labels: Annotated[
        str, typer.Option(help="Comma-separated labels: controller or controller+observer.")
    ] = ",".join(runs.PAPER_LABELS),
    seed: runs.Seed = 0,
    uncertainty: runs.Uncertainty = 0.2,
    noise: runs.NoiseOpt = runs.NoisePreset.zero_mean,
    duration: runs.Duration = 200.0,
    dt: runs.Dt = 1e-3,
    control_period: runs.ControlPeriod = None,
    out_dir: Annotated[
        Path | None, typer.Option("--out", help="Write the runs, Table 1 and figures here.")
    ] = None,
    as_json: runs.AsJson = False,
    quiet: runs.Quiet = False,
    scenario_file: runs.ScenarioFile = None,
) -> None:
    """Run the paper's comparison (CSMC, NTSMC, NFTSMC + observer) and print Table 1 beside the paper's.

    Every label runs with the same seed: the same model error and the same noise. With --out,
    writes table1.json, fig3.png/svg (positions and errors against time), fig4.png/svg (the x-y
    path with the vehicle and arm, and the zoomed inset) and one folder per run. With --scenario
    FILE, the file gives the scenario and every label's gains; options given override it.

    Examples
    --------
        uvms compare

        uvms compare --noise off --out out

        uvms compare --scenario my-scenario.toml --json

        uvms compare --seed 2 --json | jq '.rows[] | {label, rms_x, rms_y}'
    """
    try:
        runs.run_compare(
            labels,
            seed,
            uncertainty,
            noise,
            duration,
            dt,
            control_period,
            out_dir,
            as_json,
            quiet,
            scenario_file,
            _given(ctx, _RUN_OPTIONS),
        )
    except runs.UserError as exc:
        raise _fail(str(exc)) from None


RangeOpt = Annotated[str | None, typer.Option(help="A:B:N (N values from A to B) or a,b,c.")]


@app.command()
def sweep(
    ctx: typer.Context,
    uncertainty: RangeOpt = None,
    current_speed: RangeOpt = None,
    disturbance_scale: RangeOpt = None,
    noise_std: RangeOpt = None,
    K: Annotated[str | None, typer.Option("--K", help="Switching gain K [m/s²]: A:B:N or a,b,c.")] = None,
    Phi: Annotated[str | None, typer.Option("--Phi", help="Boundary layer Φ: A:B:N or a,b,c.")] = None,
    Gamma: Annotated[
        str | None, typer.Option("--Gamma", help="Observer gain Γ [kg/s]: A:B:N or a,b,c.")
    ] = None,
    grid: Annotated[
        list[str] | None, typer.Option(help="Any sweep field: FIELD=A:B:N (repeatable), e.g. lam=0.5:2:4.")
    ] = None,
    seeds: Annotated[int, typer.Option(help="Monte Carlo samples per grid point and label.")] = 10,
    base_seed: Annotated[int, typer.Option(help="Seed of the sweep; each run's seed derives from it.")] = 0,
    labels: Annotated[str, typer.Option(help="Comma-separated labels.")] = ",".join(runs.PAPER_LABELS),
    duration: runs.Duration = 200.0,
    noise: runs.NoiseOpt = runs.NoisePreset.zero_mean,
    out_dir: Annotated[Path | None, typer.Option("--out", help="The sweep's result directory.")] = None,
    backend: Annotated[str, typer.Option(help="local (all cores) or dask.")] = "local",
    scheduler: Annotated[str | None, typer.Option(help="Dask scheduler address, tcp://HOST:PORT.")] = None,
    workers: Annotated[int | None, typer.Option(help="Worker processes of a local Dask cluster.")] = None,
    resume: Annotated[bool, typer.Option(help="Go on with the sweep stored in --out.")] = False,
    as_json: runs.AsJson = False,
    quiet: runs.Quiet = False,
    scenario_file: runs.ScenarioFile = None,
) -> None:
    """Sweep scenario and gain fields × labels × seeds (Monte Carlo): the paper's Fig. 5 and more.

    Each run is a 200 s run of the paper's scenario with the grid point's values; each seed draws
    the model error and the noise afresh (the same for every label and point). With --out, writes
    runs.parquet (one row per run), traces.parquet (the error norm over time), sweep.json, and
    keeps finished chunks so that --resume goes on after an interrupt. With --scenario FILE, every
    grid point starts from the file's scenario and gains (--duration and --noise override it only
    when given); the file is part of the sweep, so --resume with another file is refused.

    Examples
    --------
        uvms sweep --uncertainty 0.2:0.8:7 --seeds 10 --out sweep-u

        uvms sweep --K 1,2,5 --Phi 0.02:0.2:4 --seeds 5 --labels csmc,nftsmc+do --out sweep-gains

        uvms sweep --uncertainty 0.2:0.8:7 --backend dask --scheduler tcp://10.0.0.5:8786 --out sweep-u

        uvms sweep --scenario my-scenario.toml --K 1,2,5 --seeds 5 --out sweep-file

        uvms plot sweep-u
    """
    from uvms import cli_sweep

    if backend not in ("local", "dask"):
        raise typer.BadParameter(f"unknown backend {backend!r}; known: local, dask", param_hint="--backend")
    ranges = {
        "uncertainty": uncertainty,
        "current_speed": current_speed,
        "disturbance_scale": disturbance_scale,
        "noise_std": noise_std,
        "K": K,
        "Phi": Phi,
        "Gamma": Gamma,
    }
    try:
        spec = cli_sweep.build_spec(
            ranges,
            grid or [],
            labels,
            seeds,
            base_seed,
            duration,
            noise.value,
            scenario_file,
            _given(ctx, ("duration", "noise")),
        )
        cli_sweep.run(spec, out_dir, backend, scheduler, workers, resume, as_json, quiet)
    except cli_sweep.UserError as exc:
        raise _fail(str(exc)) from None


@app.command()
def plot(
    sweep_dir: Annotated[Path, typer.Argument(help="A directory written by `uvms sweep --out`.")],
) -> None:
    """Draw a sweep's figures (PNG and SVG, into the sweep's directory).

    Fig. 5 (the error norm over time against the parameter change) and the median RMS with its
    5-95 % band against every swept field.

    Examples
    --------
        uvms plot sweep-u
    """
    from uvms.plots.sweep import write_sweep_figures

    try:
        paths = write_sweep_figures(sweep_dir)
    except ValueError as exc:
        raise _fail(str(exc)) from None
    for path in paths:
        sys.stdout.write(f"{path}\n")


cli_scenario.register(app)
cli_report.register(app)
cli_animate.register(app)


def main() -> None:  # pragma: no cover - the console-script entry point
    """Run the command line."""
    app()
