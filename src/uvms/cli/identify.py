"""``uvms identify``: fit a model's parameters to logs of its base attitude, test them on held-out logs."""

from __future__ import annotations

import glob
import json
import sys
import time
import warnings
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.markup import escape

from uvms.cli._common import AsJson, Force, Quiet, UserError, add_commands, err, fail, new_table, show_table
from uvms.cli.replay import _pairs, _smoothing


def _paths(patterns: list[str], option: str) -> list[Path]:
    """The files the globs match, each once, in order; a pattern that matches nothing is refused."""
    out: list[Path] = []
    for pattern in patterns:
        found = sorted(glob.glob(pattern)) or ([pattern] if Path(pattern).is_file() else [])
        if not found:
            raise UserError(f"{option} {pattern!r}: matches no file")
        out += [Path(p) for p in found if Path(p) not in out]
    return out


def _digests(*files: str | Path) -> dict[str, str]:
    """SHA-256 of each input file (a preset's name is no file): what ``inputs.json`` records of them."""
    from uvms.atomic import file_digest

    return {str(f): file_digest(Path(f)) for f in files if Path(f).is_file()}


def _split(train: list[Path], test: list[Path]) -> None:
    """A held-out log that is also a training log is refused (by the file, and by its name)."""
    resolved = {p.resolve(): p for p in train}
    stems = {p.stem: p for p in train}
    for p in test:
        if p.resolve() in resolved or p.stem in stems:
            other = resolved.get(p.resolve(), stems.get(p.stem))
            raise UserError(
                f"--test {p}: is also a training log ({other}); the held-out logs must not be in training"
            )


def run(
    model: str,
    train: list[str],
    test: list[str],
    params: list[str],
    joints: dict[str, str],
    options: dict[str, Any],
    out: Path | None,
    force: bool,
    as_json: bool,
    quiet: bool,
) -> None:
    """Body of ``uvms identify``: check everything, one :func:`uvms.identify.identify` call, write, report."""
    from uvms.cli._output import Output
    from uvms.cli.model import _load
    from uvms.identify import ParameterError, ReplaySettings, SpecSpace, identify, parse_parameter
    from uvms.identify.fit import check_split
    from uvms.identify.logs import read_attitude_log
    from uvms.models import ModelError, ModelSpec

    spec = _load(model)
    assert isinstance(spec, ModelSpec)
    space = SpecSpace(spec)
    try:
        parameters = [parse_parameter(text) for text in params]
        for p in parameters:  # a path the model lacks, a start outside the bounds: before any work
            p.check_start(space.value(p.path) if p.start is None else p.start)
        settings = ReplaySettings(
            dt=options["dt"], settle=options["settle"], start=options["start"],
            weighting=options["weighting"], pitch_weight=options["pitch_weight"],
            roll_weight=options["roll_weight"],
            hold=tuple(h for h in options["hold"].replace(",", " ").split() if h),
        )  # fmt: skip
    except (ParameterError, ValueError) as exc:
        raise UserError(str(exc)) from None
    names = [b.name for b in spec.bodies[1:]]
    for joint in (*joints, *options["offset"], *options["scale"]):
        if joint not in names:
            raise UserError(
                f"--joint {joint!r}: the model {spec.name!r} has no such joint; joints: {', '.join(names)}"
            )
    train_files, test_files = _paths(train, "--train"), _paths(test, "--test")
    _split(train_files, test_files)

    def read(path: Path) -> Any:
        return read_attitude_log(
            path, joints, scale=options["scale"], offset=options["offset"], time=options["time"],
            roll=options["roll"],
            pitch=options["pitch"], roll_scale=options["roll_scale"], pitch_scale=options["pitch_scale"],
            smoothing=options["smoothing"],
        )  # fmt: skip

    output = Output(out, force, "uvms identify")
    with output:
        try:
            train_logs = [read(p) for p in train_files]
            test_logs = [read(p) for p in test_files]
            check_split(train_logs, test_logs)
        except ValueError as exc:
            raise UserError(str(exc)) from None
        began = time.perf_counter()
        status = err.status("identifying (the first replay compiles the kernels) ...", spinner="dots")
        if not quiet:
            status.start()

        def progress(line: str) -> None:
            if not quiet:
                status.update(escape(line))

        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                result = identify(
                    space, parameters, train_logs, test_logs, settings=settings, restarts=options["restarts"],
                    seed=options["seed"], workers=options["workers"], max_nfev=options["max_nfev"],
                    progress=progress,
                    extra={
                        "model": spec.name, "model_source": model, "space": "spec",
                        "train_files": [str(p) for p in train_files],
                        "test_files": [str(p) for p in test_files],
                        "input_sha256": _digests(model, *train_files, *test_files),
                    },
                )  # fmt: skip
        except (ParameterError, ModelError, ValueError) as exc:
            raise UserError(str(exc)) from None
        finally:
            status.stop()
        if not quiet:
            for message in sorted({str(w.message) for w in caught}):
                err.print(f"[yellow]warning:[/] {escape(message)}", highlight=False, soft_wrap=True)
        wall = time.perf_counter() - began
        if output.folder is not None:
            with output.saving():
                result.save(output.folder / "identify.json")
            output.commit()
    data = result.to_dict()
    if as_json:
        sys.stdout.write(json.dumps(data) + "\n")
        return
    if not quiet:
        where = f" into {out / 'identify.json'}" if out is not None else ""
        err.print(
            f"{len(train_logs)} training logs, {result.nfev} evaluations in {wall:.1f} s{where}",
            highlight=False,
        )
    table = new_table(f"Fitted parameters of {spec.name}")
    for column in ("parameter", "start", "fitted", "σ", "bounds"):
        table.add_column(column)
    for p in result.parameters:
        table.add_row(
            p.path, f"{p.start:.6g}", f"{result.fitted[p.path]:.6g}", f"{result.sigma[p.path]:.2g}",
            escape(f"[{p.lower:g}, {p.upper:g}]"),
        )  # fmt: skip
    show_table(table)
    errors = new_table(f"Median RMSE [deg] on {spec.name}")
    for column in ("logs", "n", "pitch", "roll"):
        errors.add_column(column)
    s = data["summary"]
    errors.add_row(
        "train, start values",
        str(len(result.train)),
        _f(s["train_start_median_pitch_rmse_deg"]),
        _f(s["train_start_median_roll_rmse_deg"]),
    )
    errors.add_row(
        "train",
        str(len(result.train)),
        _f(s["train_median_pitch_rmse_deg"]),
        _f(s["train_median_roll_rmse_deg"]),
    )
    if result.test:
        errors.add_row(
            "held out",
            str(len(result.test)),
            _f(s["test_median_pitch_rmse_deg"]),
            _f(s["test_median_roll_rmse_deg"]),
        )
    show_table(errors)


def _f(value: float | None) -> str:
    return "" if value is None else f"{value:.3f}"


def identify(
    model: Annotated[str, typer.Argument(help="A preset name or a model file (TOML).")],
    train: Annotated[
        list[str], typer.Option("--train", help="Training logs: files or globs (quote them); repeatable.")
    ],
    param: Annotated[
        list[str],
        typer.Option(
            "--param",
            help="A fitted parameter, PATH=START:LOWER:UPPER or PATH=:LOWER:UPPER (start = the model's "
            "value); PATH into the model, e.g. bodies.vehicle.cob[0]; repeatable.",
        ),
    ],
    joint: Annotated[
        list[str],
        typer.Option(
            "--joint",
            "-j",
            help="NAME=COLUMN: the model's joint NAME follows the logs' COLUMN, as in uvms replay. "
            "Repeat for each joint.",
        ),
    ],
    test: Annotated[
        list[str] | None, typer.Option("--test", help="Held-out logs: files or globs; repeatable.")
    ] = None,
    offset: Annotated[
        list[str] | None,
        typer.Option(
            help="NAME=VALUE: add VALUE [rad or m] to the joint's logged angle "
            "(model = scale * log + offset)."
        ),
    ] = None,
    scale: Annotated[
        list[str] | None, typer.Option(help="NAME=VALUE: multiply the joint's logged angle by VALUE.")
    ] = None,
    time_column: Annotated[str, typer.Option("--time", help="The logs' time column [s].")] = "t",
    roll: Annotated[str, typer.Option(help="The logs' measured roll column [deg].")] = "roll_deg",
    pitch: Annotated[str, typer.Option(help="The logs' measured pitch column [deg].")] = "pitch_deg",
    roll_scale: Annotated[
        float, typer.Option(help="Factor bringing the logged roll to the model's (NED).")
    ] = 1.0,
    pitch_scale: Annotated[
        float,
        typer.Option(help="Factor bringing the logged pitch to the model's (NED, nose up +); -1 flips it."),
    ] = 1.0,
    smoothing: Annotated[
        str, typer.Option(help="The joints' spline: smooth, cubic, or a number λ.")
    ] = "smooth",
    dt: Annotated[float, typer.Option(help="RK4 step of each replay [s].")] = 0.01,
    settle: Annotated[
        float, typer.Option(help="Seconds each replay settles, joints held, before its log.")
    ] = 10.0,
    start: Annotated[
        str, typer.Option(help="The base's attitude as the settle begins: measured or level.")
    ] = "measured",
    hold: Annotated[str, typer.Option(help="Base coordinates held, e.g. 'u v w' (default none: free).")] = "",
    weighting: Annotated[
        str, typer.Option(help="sample (each sample once) or log (each log once).")
    ] = "sample",
    pitch_weight: Annotated[float, typer.Option(help="Weight of the pitch residual [1/deg].")] = 1.0,
    roll_weight: Annotated[float, typer.Option(help="Weight of the roll residual [1/deg].")] = 1.0,
    restarts: Annotated[int, typer.Option(help="Extra starts drawn inside the bounds (seeded).")] = 0,
    seed: Annotated[int, typer.Option(help="Seed of the restarts' starts.")] = 0,
    workers: Annotated[
        int | None, typer.Option(help="Processes replaying the logs. Default: every core.")
    ] = None,
    max_nfev: Annotated[int, typer.Option(help="Iterations of least squares, at most.")] = 50,
    out: Annotated[Path | None, typer.Option("--out", help="Write identify.json there.")] = None,
    force: Force = False,
    as_json: AsJson = False,
    quiet: Quiet = False,
) -> None:
    """Fit a model's parameters to logged runs; report the held-out logs' errors.

    Each log is replayed on MODEL with its joints prescribed from the logged angles (--joint),
    the base free, after a settle with the joints held; the residual is the simulated minus the
    logged roll and pitch at every sample. Bounded least squares (scipy, trust-region reflective)
    fits the --param values on the --train logs; the result gives each value's σ from the
    Jacobian (s² (JᵀJ)⁻¹), the errors of every training and held-out log, the split, the seed and
    the versions (--out DIR/identify.json, atomically). A parameter the model does not have,
    bounds that exclude the start, a held-out log that is also a training log: refused before any
    work. See docs/identify.md.

    Examples
    --------
        uvms identify rov.toml --train 'a*.csv' --test 'b*.csv' -j arm=d --param 'bodies.rov.cob[0]=:-1:1'

        uvms identify rov.toml --train a.csv -j arm=e --offset arm=-3 --param 'bodies.rov.volume=:0:1' --out f
    """
    for name, value, allowed in (
        ("--start", start, ("measured", "level")),
        ("--weighting", weighting, ("sample", "log")),
    ):
        if value not in allowed:
            raise fail(f"{name} {value!r}: must be one of {', '.join(allowed)}")
    options = {
        "time": time_column, "roll": roll, "pitch": pitch, "roll_scale": roll_scale,
        "pitch_scale": pitch_scale,
        "smoothing": _smoothing(smoothing), "dt": dt, "settle": settle, "start": start, "hold": hold,
        "weighting": weighting,
        "pitch_weight": pitch_weight, "roll_weight": roll_weight, "restarts": restarts, "seed": seed,
        "workers": workers, "max_nfev": max_nfev,
    }  # fmt: skip
    try:
        joints = _pairs("--joint", joint, number=False)
        options["offset"] = _pairs("--offset", offset or [], number=True)
        options["scale"] = _pairs("--scale", scale or [], number=True)
        run(model, train, test or [], param, joints, options, out, force, as_json, quiet)
    except UserError as exc:
        raise fail(str(exc), exc.code) from None


def register(app: typer.Typer) -> None:
    """Add ``identify`` to ``app``."""
    add_commands(app, identify)
