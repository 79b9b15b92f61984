"""``uvms compare --scenario spatial``: the spatial comparison on the command line.

``--scenario`` takes a built-in name as well as a file (:data:`BUILT_IN`): ``paper`` is the
paper's planar scenario (the default without ``--scenario``), ``spatial`` the BlueROV2 Heavy with
the Alpha-like arm tracking a helix at depth (:func:`uvms.scenario.spatial`, docs/spatial.md). A
file of one of those names in the working folder is given as ``./paper`` or ``./spatial``.

Of the run options, ``--seed``, ``--uncertainty``, ``--uncertainty-model``, ``--duration``,
``--dt``, ``--control-period`` and ``--noise off|zero-mean`` apply to the spatial scenario
(``zero-mean`` is its documented sensor levels, :class:`uvms.scenario.SensorNoise`; ``paper`` is
the planar paper's and is refused).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

from rich.markup import escape
from rich.table import Table

from uvms.cli._common import (
    Interrupted,
    UserError,
    err,
    label_progress,
    show_table,
    stdout,
    unique_labels,
)
from uvms.cli._output import Output

if TYPE_CHECKING:
    from uvms.comparison import SpatialComparison
    from uvms.scenario import SpatialScenario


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


BUILT_IN = ("paper", "spatial")
"""The scenarios ``--scenario`` knows by name."""


def built_in(path: Path | None) -> str | None:
    """The built-in scenario ``--scenario`` names, or None for a file (or no option)."""
    if path is None:
        return None
    text = str(path)
    return text if text in BUILT_IN else None


def spatial_scenario(settings: dict[str, Any]) -> SpatialScenario:
    """The spatial scenario with the run options the user gave; a ``UserError`` naming the option."""
    from uvms.config.overrides import step_changes
    from uvms.scenario import SensorNoise, spatial

    base = spatial()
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


def _save(comparison: SpatialComparison, output: Output, results: tuple[Any, ...]) -> None:
    """The runs' folders, ``spatial.json``, each run's 3-D view and the still ``spatial.png``."""
    from uvms.comparison import SpatialComparison
    from uvms.io import run_folder, save_spatial_comparison
    from uvms.plots.motion import motion_of
    from uvms.plots.spatial import still
    from uvms.report.view3d import write_view

    assert output.folder is not None
    kept = SpatialComparison(results) if results else comparison
    with output.saving():
        save_spatial_comparison(kept, output.folder)
        for result in kept.results:
            write_view(motion_of(result), output.folder / run_folder(result.label) / "view.html")
        best = min(kept.results, key=lambda r: r.metrics.rms)
        still(motion_of(best), output.folder / "spatial.png")
    output.commit()


def table(rows: list[dict[str, Any]], title: str) -> Table:
    """The spatial comparison's table: tracking, thrust and attitude per label."""
    t = Table(title=escape(title))
    for col in (
        "label",
        "RMS ‖e‖ [mm]",
        "max ‖e‖ [mm]",
        "∫ΣT² [N² s]",
        "saturated [%]",
        "max roll/pitch [°]",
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
        )
    return t


def run_compare_spatial(labels: str, labels_given: bool, options: RunOptions) -> None:
    """Body of ``uvms compare --scenario spatial``."""
    from uvms.comparison import compare_spatial
    from uvms.errors import SimulationDiverged, SimulationInterrupted

    wanted = _labels(labels, labels_given)
    scenario = spatial_scenario(options.settings)
    with Output(options.out, options.force, "uvms compare") as output:
        if not options.quiet:
            err.print(
                f"spatial scenario: {scenario.model}, {scenario.path}, "
                f"current {scenario.current_speed:g} m/s "
                f"toward {scenario.current_direction:g}°, {scenario.uncertainty:.0%} uncertainty, "
                f"{scenario.duration:g} s; {len(wanted)} runs",
                highlight=False,
            )
        with label_progress(wanted, options.quiet) as progress:
            try:
                comparison = compare_spatial(scenario, wanted, seed=options.seed, progress=progress)
            except ValueError as exc:
                raise UserError(str(exc)) from None
            except SimulationDiverged as exc:
                raise UserError(f"{exc.result.label}: {exc}; nothing is written for a diverged run") from None
            except SimulationInterrupted as exc:
                if output.folder is not None and exc.finished:
                    _save(comparison_of(exc.finished), output, exc.finished)
                    raise Interrupted(f"{exc}; the finished runs are written to {output.folder}") from None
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
    for row in rows:
        if row["saturated"] and not options.quiet:
            err.print(
                f"warning: {row['label']}: thrusters saturated {100 * row['saturation_share']:.1f} % of "
                f"the time (over {100 * scenario.thrusters.saturation_warning:g} %)",
                highlight=False,
            )
    if options.as_json:
        from uvms.atomic import json_safe

        sys.stdout.write(json.dumps({"rows": json_safe(rows)}) + "\n")
        return
    show_table(table(rows, f"Spatial comparison: seed {options.seed}, {scenario.duration:g} s"))
    stdout.print(
        escape("True end-effector error; ∫ΣT² is the thrust energy (docs/spatial.md)."), highlight=False
    )


def comparison_of(results: tuple[Any, ...]) -> SpatialComparison:
    """The comparison of the runs that finished."""
    from uvms.comparison import SpatialComparison

    return SpatialComparison(tuple(results))
