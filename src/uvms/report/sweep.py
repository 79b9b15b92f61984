"""The report's sweep section, for a sweep of either loop: its facts, summary tables and figures.

:func:`sweep_part` reads what ``uvms sweep --out DIR`` stored (:class:`uvms.io.SweepData`) into
the records the template shows: the facts of the sweep (its machine, grid, labels, seeds), one or
two summary tables from the one summary (:func:`uvms.sweeps.summary.summarise`: per grid point and
label the median and 5-95 % band over the completed runs of the metrics the runs have, and the
diverged and saturated runs counted), and the figures ``uvms plot DIR`` drew into the folder, each
embedded only if it carries the sweep's run-set fingerprint.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from uvms.io import SweepData
from uvms.plots.fingerprint import sweep_run_set
from uvms.plots.sweep import field_axis
from uvms.report.cells import Fig, Num, count_cell, figure, fmt, machine_of, number, summary_cell
from uvms.report.columns import SWEEP_COLUMNS, SWEEP_COUNTS, SWEEP_EFFORT, SWEEP_TRACKING
from uvms.sweeps.summary import summarise

__all__ = ["SummaryRow", "SweepPart", "SweepSummary", "summary_rows", "sweep_machine", "sweep_part"]


@dataclass(frozen=True)
class SummaryRow:
    """One grid point: its swept values (exact, shown) and per label its cells."""

    values: list[tuple[str, str, str]]
    """``(field, repr of the value, display)`` per swept field."""
    cells: list[Num]


@dataclass(frozen=True)
class SweepSummary:
    """Medians per label at each grid point: :func:`uvms.sweeps.summary.summarise`."""

    id: str
    title: str
    fields: list[tuple[str, str]]
    """``(field, axis label with unit)`` per swept field."""
    caption: str
    rows: list[SummaryRow]
    headers: list[str]
    """The headers of one label's cells."""


@dataclass(frozen=True)
class SweepPart:
    """The sweep's section: its facts, summaries and figures."""

    facts: list[tuple[str, str]]
    labels: tuple[str, ...]
    summaries: list[SweepSummary]
    figures: list[Fig]
    plot: str
    """The command that draws its figures."""

    @property
    def summary(self) -> SweepSummary:
        """The first summary (the tracking error's medians)."""
        return self.summaries[0]


def sweep_machine(data: SweepData) -> str:
    """The machine a sweep ran (its configured scenario's ``model``, :func:`uvms.report.cells.machine_of`)."""
    return machine_of((data.spec.get("config") or {}).get("scenario") or {})


def sweep_part(sweep: Path, data: SweepData, alone: bool = False) -> SweepPart:
    """The section of the sweep in ``sweep`` (``data``: :func:`uvms.io.load_sweep`); ``alone`` on a page."""
    spec = data.spec
    grid: dict[str, list[float]] = spec["grid"]
    table = data.table
    counts = [name for name in SWEEP_COUNTS if name in table.columns]
    facts = [
        ("directory", f"{sweep}" if alone else f"{sweep} (given with --sweep)"),
        ("machine", sweep_machine(data)),
        (
            "swept",
            "; ".join(f"{field} = {', '.join(fmt(v) for v in values)}" for field, values in grid.items()),
        ),
        ("labels", ", ".join(data.labels)),
        ("seeds per point", fmt(spec.get("seeds"))),
        ("base seed", fmt(spec.get("base_seed"))),
        ("duration", f"{fmt(spec.get('duration'))} s"),
        *([("noise", fmt(spec["noise"]))] if "noise" in spec else []),
        ("runs", f"{len(table)} ({data.diverged} diverged)"),
    ]
    if counts:
        base = (spec.get("config") or {}).get("scenario") or {}
        threshold = number((base.get("thrusters") or {}).get("saturation_warning"))
        share = fmt(100 * (0.1 if threshold is None else threshold))
        facts.append(("saturated", f"over {share} % of a run's time at a thrust limit"))
    scenario = str(spec.get("scenario", "paper"))
    tracking = tuple(c for c in SWEEP_TRACKING if c in table.columns)
    effort = tuple(c for c in SWEEP_EFFORT if c in table.columns)
    summaries = [
        _sweep_summary(
            data,
            "sweep-summary",
            "Median error at each grid point",
            tracking,
            [*counts, "diverged"],
            scenario,
            "Median of the true end-effector error's RMS [mm] over the completed runs at each grid point "
            "(all seeds), and in brackets the 5–95 % band. A diverged run's RMS covers only the part it "
            "ran: it is left out of the median and the band and counted under “diverged”; “all diverged” "
            "where no run completed. The same summary as the table and the JSON of uvms sweep.",
        )
    ]
    if effort:
        summaries.append(
            _sweep_summary(
                data,
                "sweep-effort",
                "Median effort at each grid point",
                effort,
                [],
                scenario,
                "Median effort, chattering, integral absolute error, thrust and attitude over the completed "
                "runs at each grid point, and in brackets the 5–95 % band (docs/metrics.md), as uvms sweep "
                "--json gives them.",
            )
        )
    plot = f"uvms plot {sweep}"
    return SweepPart(facts, data.labels, summaries, _sweep_figures(sweep, data), plot)


def _sweep_summary(
    data: SweepData,
    id_: str,
    title: str,
    columns: tuple[str, ...],
    counts: Sequence[str],
    scenario: str,
    caption: str,
) -> SweepSummary:
    """The table of :func:`uvms.sweeps.summary.summarise`: one row per grid point, cells per label.

    ``columns`` are the medians shown, ``counts`` the counted flags (``diverged``, ``saturated``).
    """
    fields = list(data.fields)
    flags = [c for c in counts if c != "diverged"]

    def cells_of(row: dict[str, Any] | None, label: str) -> list[Num]:
        medians = [summary_cell(row, c, label, SWEEP_COLUMNS[c].factor) for c in columns]
        return [*medians, *(count_cell(row, c, label) for c in counts)]

    summaries = summarise(data.table, fields, columns, counts=flags)
    rows = summary_rows(summaries, fields, data.labels, cells_of, scenario)
    named = {k: c.header for k, c in SWEEP_COLUMNS.items()}
    headers = [named.get(c, c) for c in (*columns, *counts)]
    return SweepSummary(id_, title, [(f, field_axis(f, scenario)[0]) for f in fields], caption, rows, headers)


def _sweep_figures(sweep: Path, data: SweepData) -> list[Fig]:
    """The figures ``uvms plot`` drew into the sweep's folder, each checked against its runs.

    Those of either kind of sweep that are there: the paper's Fig. 5 and the RMS bands, the general
    loop's error maps, tracking-thrust-attitude bands and the polar plot of the current's direction.
    """
    fields = list(data.fields)
    main = "uncertainty" if "uncertainty" in fields else fields[0]
    norm = (
        "Left: the true end-effector error norm ‖e‖ [m] against time and the swept value, the median "
        "over the seeds per label. Right: each run's median ‖e‖ over time, its median over the seeds and "
        "the 5–95 % band."
    )
    bands = (
        "per label the median over the completed runs and the 5–95 % band, as in the table above; diverged "
    )
    bands += "runs are marked at the top with their count."
    candidates = [
        ("fig5.png", f"Fig. 5: error norm over time against {main}", norm),
        *((f"error_{f}.png", f"Error norm over time against {f}", norm) for f in fields),
        *(
            (f"rms_{f}.png", f"RMS error against {f}", f"The RMS true error of x and y [m], {bands}")
            for f in fields
        ),
        *(
            (
                f"spatial_{f}.png",
                f"Tracking, thrust energy and attitude against {f}",
                "The RMS of ‖e‖ [mm], the thrust energy ∫ΣT² dt [N² s] and the largest roll or pitch "
                f"[°]: {bands}",
            )
            for f in fields
        ),
        (
            "polar_current_direction.png",
            "RMS by the current's direction",
            "The median RMS of ‖e‖ [mm] at each direction the current flows towards (north up, east right), "
            "per label, over the completed runs and the other swept fields.",
        ),
    ]
    check = (sweep_run_set(data), "the sweep's table")
    plot = f"uvms plot {sweep}"
    return [
        figure(sweep / name, title, caption, plot, check)
        for name, title, caption in candidates
        if (sweep / name).is_file()
    ]


def summary_rows(
    summaries: Iterable[Mapping[str, Any]],
    fields: Sequence[str],
    labels: Sequence[str],
    cells_of: Callable[[dict[str, Any] | None, str], list[Num]],
    scenario: str = "paper",
) -> list[SummaryRow]:
    """A sweep summary's table: one row per grid point, its swept values, ``cells_of(row, label)`` per label.

    ``summaries`` are the rows of :func:`uvms.sweeps.summary.summarise` (one per point and label);
    ``cells_of`` gets None for a label the point has no row of.
    """
    by_point: dict[tuple[float, ...], dict[str, dict[str, Any]]] = {}
    for summary in summaries:
        point = tuple(float(summary[f]) for f in fields)
        by_point.setdefault(point, {})[str(summary["label"])] = dict(summary)
    rows = []
    for point, per_label in by_point.items():
        values = [
            (field, repr(value), fmt(value * field_axis(field, scenario)[1]))
            for field, value in zip(fields, point, strict=True)
        ]
        cells = [cell for label in labels for cell in cells_of(per_label.get(label), label)]
        rows.append(SummaryRow(values, cells))
    return rows
