"""``uvms compare`` and ``uvms simulate`` on a general scenario (any machine): its runs, tables and files.

Which scenario runs is :func:`uvms.cli._source.choose`'s (``--scenario spatial``, a general
scenario file, ``--model NAME|FILE``): it gives the scenario, the gains and the observer's gain
and its form, and the run options given override it.

Of the run options, ``--seed``, ``--uncertainty``, ``--uncertainty-model``, ``--duration``,
``--dt``, ``--control-period`` and ``--noise off|zero-mean`` apply to the spatial scenario
(``zero-mean`` is its documented sensor levels, :class:`uvms.scenario.SensorNoise`; ``paper`` is
the planar paper's and is refused).
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

from rich.markup import escape
from rich.table import Table

from uvms.cli._common import (
    Interrupted,
    UserError,
    err,
    gain_warnings,
    label_progress,
    metric_table,
    new_table,
    run_failures,
    show_table,
    stdout,
    unique_labels,
    warn,
)
from uvms.cli._output import Output

if TYPE_CHECKING:
    from uvms.comparison import SpatialComparison
    from uvms.config import SpatialConfig
    from uvms.scenario import SpatialScenario
    from uvms.simulation.spatial import SpatialResult


class RunOptions(Protocol):
    """What the spatial comparison reads of :class:`uvms.cli.runs.RunOptions` (which calls it)."""

    @property
    def seed(self) -> int: ...  # noqa: D102
    @property
    def settings(self) -> dict[str, Any]: ...  # noqa: D102
    @property
    def out(self) -> Path | None: ...  # noqa: D102
    @property
    def force(self) -> bool: ...  # noqa: D102
    @property
    def as_json(self) -> bool: ...  # noqa: D102
    @property
    def quiet(self) -> bool: ...  # noqa: D102


def spatial_config(config: SpatialConfig, settings: dict[str, Any], quiet: bool = False) -> SpatialConfig:
    """The general configuration :func:`uvms.cli._source.choose` gave, with the run options given.

    A ``UserError`` naming the option.
    """
    from uvms.config.overrides import timing_notes

    scenario = with_run_options(config.scenario, settings)
    warn(timing_notes(config.scenario, scenario), quiet)
    return config.replace(scenario=scenario)


def with_run_options(base: SpatialScenario, settings: dict[str, Any]) -> SpatialScenario:
    """``base`` with the run options the user gave (``--duration`` ...); a ``UserError`` naming the option."""
    from uvms.config.overrides import step_changes
    from uvms.scenario import SensorNoise

    changes: dict[str, Any] = {}
    for name in ("uncertainty", "duration"):
        if name in settings:
            changes[name] = settings[name]
    if settings.get("uncertainty_model") is not None:
        changes["uncertainty_model"] = settings["uncertainty_model"]
    if "noise" in settings:
        noise = settings["noise"]
        if noise == "off":
            changes["noise"] = SensorNoise(**dict.fromkeys(SensorNoise.__dataclass_fields__, 0.0))
        elif noise != "zero-mean":
            raise UserError(
                f"--noise = {noise!r}: the spatial scenario takes zero-mean (its sensors' documented "
                "levels) or off; paper is the planar paper's noise"
            )
    changes.update(step_changes(base, settings))
    try:
        return base.replace(**changes)
    except ValueError as exc:
        raise UserError(str(exc).replace("SpatialScenario.", "--").replace("_", "-")) from None


def _labels(text: str, given: bool) -> list[str]:
    import typer

    from uvms.comparison import SPATIAL_LABELS
    from uvms.simulation.closed_loop import parse_label

    if not given:
        return list(SPATIAL_LABELS)
    wanted = unique_labels(text)
    for label in wanted:
        try:
            parse_label(label)
        except ValueError as exc:
            raise typer.BadParameter(str(exc), param_hint="--labels") from None
    return wanted


LEFT_OUT = (
    "view.html and spatial.png are left out to stop at once; `uvms report DIR` draws the 3-D views "
    "from the logs"
)
"""What an interrupted spatial command does not write, and why (the slow figures: seconds for a long run)."""


def _save(
    comparison: SpatialComparison, output: Output, results: tuple[Any, ...], figures: bool = True
) -> None:
    """The runs' folders, ``spatial.json``, each run's 3-D view and the still ``spatial.png``.

    ``figures=False`` (after a Ctrl-C) writes only the runs and ``spatial.json``: the 3-D views and
    the still take seconds for a long run, and a Ctrl-C must end within 2 s (:data:`LEFT_OUT`).
    """
    from uvms.comparison import SpatialComparison
    from uvms.io import run_folder, save_spatial_comparison

    assert output.folder is not None
    kept = SpatialComparison(results) if results else comparison
    with output.saving():
        save_spatial_comparison(kept, output.folder)
        if not figures:
            output.commit()
            return
        from uvms.plots.motion import motion_of  # (here: the plots' import alone takes a second or more)
        from uvms.plots.views import still
        from uvms.report.view3d import write_view

        for result in kept.results:
            write_view(motion_of(result), output.folder / run_folder(result.label) / "view.html")
        best = min(kept.results, key=lambda r: r.metrics.rms)
        still(motion_of(best), output.folder / "spatial.png")
    output.commit()


def table(rows: list[dict[str, Any]], title: str) -> Table:
    """The spatial comparison's table: tracking, thrust and attitude per label."""
    t = new_table(title)
    rated = any("max_joint_speed_ratio" in r for r in rows)
    for col in (
        "label",
        "RMS ‖e‖\n[mm]",
        "max ‖e‖\n[mm]",
        "∫ΣT²\n[N² s]",
        "saturated\n[%]",
        "max roll/\npitch [°]",
        *(("max q̇/\nrated",) if rated else ()),
    ):
        t.add_column(escape(col), justify="left" if col == "label" else "right")
    for r in rows:
        t.add_row(
            escape(r["label"]),
            f"{1e3 * r['rms']:.2f}",
            f"{1e3 * r['e_max']:.1f}",
            f"{r['thrust_energy']:.4g}",
            f"{100 * r['saturation_share']:.2f}" + (" (!)" if r["saturated"] else ""),
            f"{r['max_roll_pitch_deg']:.2f}",
            *((_speed_cell(r),) if rated else ()),
        )
    return t


SPATIAL_EFFORT_COLUMNS = (
    ("control_energy", "energy\n[N² s]"),
    ("peak_tau", "peak\n‖τ‖"),
    ("hf_share", "HF"),
    ("iae_x", "IAE x\n[m s]"),
    ("iae_y", "IAE y\n[m s]"),
    ("iae_z", "IAE z\n[m s]"),
    ("settle_time", "settle\n[s]"),
    ("reach_time", "reach\n[s]"),
)
"""The spatial comparison's second table: the planar comparison's effort table, on every axis."""


def effort_table(rows: list[dict[str, Any]], title: str) -> Table:
    """Effort, IAE per axis, and the settling and reaching times of each label (docs/metrics.md).

    ``settle [s]`` and ``reach [s]`` are the largest over the task axes (the time from which every
    axis stays within the band; by which every axis has reached its surface once); ``-`` if never.
    """

    def latest(row: dict[str, Any], name: str) -> float:
        values = [v for k, v in row.items() if k.startswith(f"{name}_")]
        return max(values) if values and not any(math.isnan(v) for v in values) else math.nan

    rows = [
        {**r, "settle_time": latest(r, "settle_time"), "reach_time": latest(r, "reach_time")} for r in rows
    ]
    return metric_table(rows, title, SPATIAL_EFFORT_COLUMNS)


def _speed_cell(row: dict[str, Any]) -> str:
    """``max q̇/rated`` of a row, marked when a joint went past its rating; blank without ratings."""
    ratio = row.get("max_joint_speed_ratio")
    if ratio is None:
        return ""
    return f"{ratio:.2f}" + (" (!)" if ratio > 1.0 else "")


def run_compare_spatial(labels: str, labels_given: bool, options: RunOptions, general: SpatialConfig) -> None:
    """Body of ``uvms compare`` on a general scenario (``general``: :func:`uvms.cli._source.choose`'s)."""
    from uvms.comparison import compare_spatial
    from uvms.errors import SimulationDiverged, SimulationInterrupted

    wanted = _labels(labels, labels_given)
    config = spatial_config(general, options.settings, options.quiet)
    scenario = config.scenario
    with Output(options.out, options.force, "uvms compare") as output:
        _announce(scenario, len(wanted), options.quiet)
        with label_progress(wanted, options.quiet) as progress:
            try:
                comparison = compare_spatial(
                    scenario,
                    wanted,
                    seed=options.seed,
                    gains=config.gains,
                    observer_gamma=config.observer_gamma,
                    observer_gain=config.observer_gain,
                    progress=progress,
                )
            except ValueError as exc:
                raise UserError(str(exc)) from None
            except SimulationDiverged as exc:
                raise UserError(f"{exc.result.label}: {exc}; nothing is written for a diverged run") from None
            except SimulationInterrupted as exc:
                if output.folder is not None and exc.finished:
                    _save(comparison_of(exc.finished), output, exc.finished, figures=False)
                    raise Interrupted(
                        f"{exc}; the finished runs are written to {output.folder}; {LEFT_OUT}"
                    ) from None
                raise Interrupted(str(exc)) from None
        rows = comparison.rows()
        if output.folder is not None:
            _save(comparison, output, ())
            if not options.quiet:
                err.print(
                    f"wrote {output.folder}/spatial.json, spatial.png and one folder per run (run.parquet, "
                    "run.json, view.html)",
                    highlight=False,
                )
    _saturation_warnings(rows, scenario, options.quiet)
    if options.as_json:
        from uvms.atomic import json_safe

        sys.stdout.write(json.dumps({"rows": json_safe(rows)}) + "\n")
        return
    show_table(
        table(rows, f"Spatial comparison on {scenario.model}: seed {options.seed}, {scenario.duration:g} s")
    )
    show_table(effort_table(rows, _effort_title(scenario)))
    stdout.print(
        escape("True end-effector error; ∫ΣT² is the thrust energy (docs/spatial.md)."), highlight=False
    )


def _effort_title(scenario: SpatialScenario) -> str:
    return f"Effort on {scenario.model}: HF = power share of τ above {scenario.high_frequency_cutoff():g} Hz"


def comparison_of(results: tuple[Any, ...]) -> SpatialComparison:
    """The comparison of the runs that finished."""
    from uvms.comparison import SpatialComparison

    return SpatialComparison(tuple(results))


def _announce(scenario: SpatialScenario, runs: int, quiet: bool) -> None:
    if not quiet:
        err.print(
            f"spatial scenario: {scenario.model}, {scenario.path}, current {scenario.current_speed:g} m/s "
            f"toward {scenario.current_direction:g}°, {scenario.uncertainty:.0%} uncertainty, "
            f"{scenario.duration:g} s; {runs} run{'s' if runs != 1 else ''}",
            highlight=False,
        )


def _saturation_warnings(rows: list[dict[str, Any]], scenario: SpatialScenario, quiet: bool) -> None:
    """Warning lines: thrusters saturated beyond the scenario's share, joints past their ratings.

    One line per run whose thrusters saturated beyond ``thrusters.saturation_warning`` (the issue:
    not hidden), and one for all the runs whose arm went past its joints' rated speeds (which the
    plant does not limit).
    """
    if quiet:
        return
    for row in rows:
        if row["saturated"]:
            err.print(
                f"warning: {row['label']}: thrusters saturated {100 * row['saturation_share']:.1f} % of "
                f"the time (over {100 * scenario.thrusters.saturation_warning:g} %)",
                highlight=False,
            )
    _overspeed_warning(rows)


def _overspeed_warning(rows: list[dict[str, Any]]) -> None:
    """One line for the runs whose arm went past its joints' rated speeds (the plant does not limit it).

    One run: its share of the time and its largest ratio; several: how many, and the worst. The
    table's ``max q̇/rated`` column and the JSON (``overspeed_share``, ``fastest_joint``) hold the
    rest, so that the line fits a terminal's 80 columns.
    """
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


def _save_run(result: SpatialResult, output: Output, view: bool = True) -> None:
    """One run's folder: ``run.parquet``, ``run.json`` and its 3-D view ``view.html`` (as compare's).

    ``view=False`` (after a Ctrl-C) leaves the view out, as :func:`_save` does its figures.
    """
    from uvms.io import save_spatial_run

    assert output.folder is not None
    with output.saving():
        save_spatial_run(result, output.folder)
        if view:  # (imported here: the plots' import alone takes a second or more)
            from uvms.plots.motion import motion_of
            from uvms.report.view3d import write_view

            write_view(motion_of(result), output.folder / "view.html")
    output.commit()


def _kept(output: Output, result: SpatialResult) -> str:
    """Write the partial run where the command writes (``--out``); say where, or that nothing is."""
    if output.folder is None:
        return "; nothing is written without --out"
    if len(result.log) == 0:
        return "; it stopped before its first log row, so nothing is written"
    if result.status != "interrupted":  # diverged: no Ctrl-C waits, so it has the time for its view
        _save_run(result, output)
        return f"; the run up to then is written to {output.folder}"
    _save_run(result, output, view=False)  # interrupted: stop at once
    return f"; the run up to then is written to {output.folder} (view.html is left out to stop at once)"


def run_simulate_spatial(label: str, options: RunOptions, general: SpatialConfig) -> None:
    """Body of ``uvms simulate`` on a general scenario: one run, its metrics row, its folder."""
    from uvms.comparison import SpatialComparison
    from uvms.simulation.closed_loop import parse_label
    from uvms.simulation.spatial import resolve_spatial, run_spatial

    config = spatial_config(general, options.settings, options.quiet)
    scenario = config.scenario
    controller, observer = parse_label(label)
    with gain_warnings(options.quiet):
        try:
            run = resolve_spatial(
                scenario,
                label,
                seed=options.seed,
                gains=config.gains[controller],
                observer_gamma=config.observer_gamma if observer == "do" else None,
                observer_gain=config.observer_gain,
            )
        except ValueError as exc:
            raise UserError(str(exc)) from None
    with Output(options.out, options.force, "uvms simulate") as output:
        _announce(scenario, 1, options.quiet)
        with (
            label_progress([label], options.quiet),
            run_failures(lambda partial: _kept(output, partial), prefix=f"{label}: "),
        ):
            result = run_spatial(run)
        if output.folder is not None:
            _save_run(result, output)
            if not options.quiet:
                err.print(f"wrote {output.folder}/run.parquet, run.json, view.html", highlight=False)
    (row,) = SpatialComparison((result,)).rows()
    _saturation_warnings([row], scenario, options.quiet)
    if options.as_json:
        from uvms.atomic import json_safe

        sys.stdout.write(json.dumps({"label": label, "seed": options.seed, "metrics": json_safe(row)}) + "\n")
        return
    show_table(table([row], f"{label} on {scenario.model}: seed {options.seed}, {scenario.duration:g} s"))
    show_table(effort_table([row], _effort_title(scenario)))
