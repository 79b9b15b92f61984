"""``uvms sweep`` and ``uvms plot``: sweeps from the command line, and their figures."""

from __future__ import annotations

import json
import sys
import time
import warnings
from collections.abc import Collection
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

from uvms.config import ConfigError, load_file, to_dict
from uvms.controllers import GainWarning
from uvms.sweeps import FIELDS, SweepError, SweepSpec, parse_values
from uvms.sweeps.runner import run_sweep

err = Console(stderr=True, emoji=False)

SHORTCUTS = ("uncertainty", "current_speed", "disturbance_scale", "noise_std", "K", "Phi", "Gamma")


class UserError(Exception):
    """A mistake in the options: reported as one line, exit code 1."""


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
) -> SweepSpec:
    """The sweep's specification from the options, checked.

    With ``scenario_file``, the file's scenario and gains are the base of every grid point; of
    ``duration`` and ``noise`` only those named in ``given`` (given on the command line) override it.
    """
    values: dict[str, tuple[float, ...]] = {}
    config = None
    noise_preset: str | None = noise
    if scenario_file is not None:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", GainWarning)
                loaded = load_file(scenario_file)
        except ConfigError as exc:
            raise UserError(str(exc)) from None
        config = to_dict(loaded)
        duration = duration if "duration" in given else loaded.scenario.duration
        noise_preset = noise if "noise" in given else None
    try:
        for name, text in ranges.items():
            if text is not None:
                values[name] = parse_values(f"--{name.replace('_', '-')}", text)
        for item in grid:
            name, sep, text = item.partition("=")
            if not sep:
                raise ValueError(f"--grid {item!r}: give FIELD=A:B:N; fields: {', '.join(FIELDS)}")
            if name not in FIELDS:
                raise ValueError(f"unknown sweep field {name!r}; valid fields: {', '.join(FIELDS)}")
            values[name] = parse_values(f"--grid {name}", text)
        if not values:
            values["uncertainty"] = (0.2,)
        return SweepSpec(
            grid=values,
            labels=tuple(label.strip() for label in labels.split(",") if label.strip()),
            seeds=seeds,
            base_seed=base_seed,
            duration=duration,
            noise=noise_preset,
            config=config,
        )
    except ValueError as exc:
        raise UserError(str(exc)) from None


def run(
    spec: SweepSpec,
    out: Path | None,
    backend: str,
    scheduler: str | None,
    workers: int | None,
    resume: bool,
    as_json: bool,
    quiet: bool,
) -> None:
    """Body of ``uvms sweep``."""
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

    try:
        result = run_sweep(
            spec, out, backend=backend, scheduler=scheduler, workers=workers, resume=resume, progress=progress
        )
    except SweepError as exc:
        raise UserError(str(exc)) from None
    except KeyboardInterrupt:
        where = f"; resume with the same command and --resume --out {out}" if out is not None else ""
        raise UserError(f"interrupted; the finished chunks are kept{where}") from None
    finally:
        bar.stop()
    wall = time.perf_counter() - t0
    summary = summarise(result.table, spec)
    if as_json:
        sys.stdout.write(json.dumps({"runs": spec.n_runs, "wall_s": wall, "summary": summary}) + "\n")
        return
    if not quiet:
        where = f" into {out}" if out is not None else ""
        err.print(f"{spec.n_runs} runs in {wall:.1f} s{where}", highlight=False)
    from rich.table import Table

    fields = list(spec.grid)
    table = Table(title="median RMS [m] (5-95 % over seeds)")
    for name in [*fields, "label", "rms_x", "rms_y", "diverged"]:
        table.add_column(name, justify="right")
    for row in summary:
        table.add_row(
            *(f"{row[f]:g}" for f in fields),
            row["label"],
            f"{row['rms_x_median']:.3g} ({row['rms_x_p05']:.2g}-{row['rms_x_p95']:.2g})",
            f"{row['rms_y_median']:.3g} ({row['rms_y_p05']:.2g}-{row['rms_y_p95']:.2g})",
            str(row["diverged"]),
        )
    Console(emoji=False).print(table)


def summarise(table: Any, spec: SweepSpec) -> list[dict[str, Any]]:
    """Median and 5-95 % band of the RMS per grid point and label."""
    fields = list(spec.grid)
    rows = []
    for keys, group in table.groupby([*fields, "label"], sort=False):
        keys = keys if isinstance(keys, tuple) else (keys,)
        row: dict[str, Any] = dict(zip([*fields, "label"], keys, strict=True))
        for axis in ("x", "y"):
            values = group[f"rms_{axis}"]
            row[f"rms_{axis}_median"] = float(values.median())
            row[f"rms_{axis}_p05"] = float(values.quantile(0.05))
            row[f"rms_{axis}_p95"] = float(values.quantile(0.95))
        row["diverged"] = int((~group["completed"]).sum())
        rows.append(row)
    return rows
