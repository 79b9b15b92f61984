"""The report's data and its rendering: records from :mod:`uvms.io` in, the page's text out.

The page's layout is the Jinja2 template ``templates/report.html.j2`` (package data, with its style
sheet ``report.css``), rendered with autoescape on. This module gathers what the template shows into
small records (:func:`context`): the numbers already formatted, each cell with its ``data-*``
values, so the template only lays them out.
"""

from __future__ import annotations

import base64
import math
import os
import re
import struct
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from uvms.fields import units
from uvms.io import (
    ComparisonRecord,
    SweepData,
    is_finished,
    load_comparison,
    load_info,
    load_sweep,
    versions,
)
from uvms.plots.fingerprint import figure_run_set, run_set, sweep_run_set
from uvms.plots.pareto import tune_run_set
from uvms.plots.sweep import RMS_COLUMNS, field_axis
from uvms.report.render import template, write_page
from uvms.scenario import HF_CUTOFF, Scenario
from uvms.sweeps.summary import EFFORT, summarise
from uvms.tune.result import check_machine, load_tune
from uvms.tune.spec import PLANAR_MACHINE

if TYPE_CHECKING:
    from uvms.plots.motion import Motion

REPORT_NAME = "report.html"
"""File name of the page inside the comparison's directory, unless told otherwise."""
TEMPLATE = "report.html.j2"
"""The page's template, in this package's ``templates`` folder."""

AXES = ("x", "y")

EFFORT_HEADERS = {
    "iae_x": "IAE x [m s]",
    "iae_y": "IAE y [m s]",
    "control_energy": "energy [N² s]",
    "peak_tau": "peak ‖τ‖ [N]",
    "hf_share": "HF share [-]",
    "chattering": "TV [N/s]",
}
"""The header of each effort metric (:data:`uvms.sweeps.summary.EFFORT`; docs/metrics.md)."""

SCENARIO_UNITS: dict[str, str] = {key: unit or "-" for key, unit in units(Scenario).items()}
"""Units of the scenario's rows in the report, by flattened key (``params.vehicle.mass``,
``params.arm.links[1].mass``), generated from the single description of every setting
(:func:`uvms.fields.units`); ``-`` for a setting without one (a name, a count, a factor)."""

_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_INDEX = re.compile(r"\[\d+\]")


def unit_of(key: str) -> str:
    """The unit of a flattened scenario key (:data:`SCENARIO_UNITS`); ``""`` if it is not known.

    A link beyond the default two has the units of the first (``params.arm.links[3].mass``).
    """
    if key in SCENARIO_UNITS:
        return SCENARIO_UNITS[key]
    return SCENARIO_UNITS.get(_INDEX.sub("[0]", key), "")


# --- what the template shows --------------------------------------------------------------------


@dataclass(frozen=True)
class Num:
    """A numeric table cell: its text, its classes and the exact value behind it (``data-value``)."""

    text: str
    col: str
    css: str = "num"
    value: str | None = None
    """``repr`` of the number (``"inf"`` for a diverged statistic), None for an empty cell."""
    label: str = ""


@dataclass(frozen=True)
class Fig:
    """An embedded figure, or (``uri`` empty) why it is not shown and how to draw it.

    ``note`` is empty for a missing file; for a figure left out, the one-line reason (its run set
    is not the table's).
    """

    id: str
    name: str
    title: str
    caption: str
    command: str
    uri: str = ""
    width: int = 0
    height: int = 0
    note: str = ""


@dataclass(frozen=True)
class Table1Line:
    """One axis of a label in Table 1: RMS, paper, ratio, L2, paper, ratio, max |e|."""

    axis: str
    cells: list[Num]


@dataclass(frozen=True)
class Table1Row:
    """A label's two lines (x and y) of Table 1."""

    label: str
    diverged: bool
    lines: list[Table1Line]


@dataclass(frozen=True)
class Table1:
    """Table 1: its caption and its rows."""

    caption: str
    rows: list[Table1Row]


@dataclass(frozen=True)
class EffortRow:
    """A label's effort, chattering and integral absolute error."""

    label: str
    diverged: bool
    cells: list[Num]


@dataclass(frozen=True)
class Effort:
    """The effort table: its headers, caption and rows."""

    headers: list[str]
    caption: str
    rows: list[EffortRow]


@dataclass(frozen=True)
class RunRow:
    """A run's label, components, seed, state and gains, as text."""

    label: str
    controller: str
    observer: str
    seed: str
    state: str
    gains: list[tuple[str, str]]
    observer_gains: list[tuple[str, str]]


@dataclass(frozen=True)
class Runs:
    """The table of runs, seeds and gains."""

    rows: list[RunRow]
    missing: list[str]
    """Labels of Table 1 whose run.json is absent."""
    directory: str


@dataclass(frozen=True)
class ScenarioField:
    """One scenario field: its name, its value in each column, its unit."""

    name: str
    values: list[str]
    unit: str


@dataclass(frozen=True)
class ScenarioSection:
    """A group of scenario fields (``run``, ``params.vehicle``, ...)."""

    name: str
    fields: list[ScenarioField]


@dataclass(frozen=True)
class ScenarioTable:
    """The scenario of each group of runs with equal scenarios."""

    same: str
    columns: list[str]
    sections: list[ScenarioSection]
    span: int


@dataclass(frozen=True)
class SummaryRow:
    """One grid point: its swept values (exact, shown) and per label the RMS and diverged cells."""

    values: list[tuple[str, str, str]]
    """``(field, repr of the value, display)`` per swept field."""
    cells: list[Num]


@dataclass(frozen=True)
class SweepSummary:
    """The median RMS error per label at each grid point: :func:`uvms.sweeps.summary.summarise`."""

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
    summary: SweepSummary
    effort: SweepSummary | None
    """The median effort metrics (None for a sweep stored before they were measured)."""
    figures: list[Fig]


@dataclass(frozen=True)
class TuneRow:
    """One line of the fair Table 1: a label at its tuned or its default gains, on the test seeds."""

    label: str
    which: str
    gains: list[tuple[str, str]]
    cells: list[Num]
    budget: str


@dataclass(frozen=True)
class TunePart:
    """The tuning study's section: its facts, the fair Table 1 and the Pareto figure."""

    facts: list[tuple[str, str]]
    rows: list[TuneRow]
    figure: Fig


@dataclass(frozen=True)
class Versions:
    """The package versions of each result and of the report."""

    columns: list[str]
    rows: list[tuple[str, list[str]]]


# --- public API ---------------------------------------------------------------------------------


def find_sweep(out_dir: str | os.PathLike[str]) -> Path | None:
    """A sweep directory beside ``out_dir`` (or inside it), if there is one.

    The report does not use it: a page includes a sweep only when told which
    (``build_report(out_dir, sweep_dir)``, ``uvms report DIR --sweep PATH``). It is kept for scripts
    that look for one.

    Parameters
    ----------
    out_dir
        A comparison's directory (``uvms compare --out``).

    Returns
    -------
    Path or None
        The folder holding ``sweep.json`` and a finished sweep's ``runs.parquet``, among the
        sub-folders of ``out_dir`` and then its siblings; of several, the one whose ``sweep.json``
        was written last. None if there is none.
    """
    out = Path(out_dir).resolve()
    if not out.is_dir():
        return None
    for place in (out, out.parent):
        try:
            candidates = [p for p in place.iterdir() if p.is_dir() and p != out]
        except OSError:
            continue
        finished = [p for p in candidates if is_finished(p)]
        if finished:
            return max(sorted(finished), key=lambda p: (p / "sweep.json").stat().st_mtime)
    return None


def build_report(
    out_dir: str | os.PathLike[str],
    sweep_dir: str | os.PathLike[str] | None = None,
    tune_dir: str | os.PathLike[str] | None = None,
    *,
    spatial: Sequence[Motion] = (),
) -> str:
    """The HTML page of a comparison (and of a sweep), as text.

    Parameters
    ----------
    out_dir
        The directory of ``uvms compare --out DIR`` (or of ``uvms simulate --out DIR``).
    sweep_dir
        A finished sweep directory (``uvms sweep --out DIR2``; its figures from ``uvms plot
        DIR2``) to include. None (the default) includes none: the page shows only what it is
        told to, never a sweep found beside the comparison.
    tune_dir
        A tuning study's directory (``uvms tune --out DIR3``, or its ``tune.json``) to include:
        its fair Table 1 and its Pareto figure. None includes none.
    spatial
        Spatial motions (:class:`uvms.plots.motion.Motion`) to show in a section "3-D view", each
        as the interactive view of :func:`uvms.report.view3d.fragment` (a canvas and its inline
        script). None by default: the page then has no script at all.

    Returns
    -------
    str
        One HTML5 document with everything embedded. A figure whose run-set fingerprint
        (:mod:`uvms.plots.fingerprint`) is not that of the runs in the page's tables is left out,
        with the note :func:`left_out` gives.

    Raises
    ------
    ValueError
        If ``out_dir`` holds no comparison and no run (the message says to run ``uvms compare
        --out DIR`` first), if its ``table1.json`` or ``run.json`` cannot be read, or if
        ``sweep_dir`` is given and holds no finished sweep.
    """
    return template(TEMPLATE).render(_load(out_dir, sweep_dir, tune_dir, spatial))


def left_out(
    out_dir: str | os.PathLike[str],
    sweep_dir: str | os.PathLike[str] | None = None,
    tune_dir: str | os.PathLike[str] | None = None,
) -> list[str]:
    """Why figures of :func:`build_report`'s page are left out: one line per figure, none if none.

    Each line names the figure and both fingerprints (the figure's and its tables' run set), or
    says that the figure carries none, and which command draws it again. Raises as
    :func:`build_report`.
    """
    page = _load(out_dir, sweep_dir, tune_dir)
    figures = [
        *page["figures"],
        *([] if page["sweep"] is None else page["sweep"].figures),
        *([] if page["tune"] is None else [page["tune"].figure]),
    ]
    return [f.note for f in figures if f.note]


def _load(
    out_dir: str | os.PathLike[str],
    sweep_dir: str | os.PathLike[str] | None,
    tune_dir: str | os.PathLike[str] | None = None,
    spatial: Sequence[Motion] = (),
) -> dict[str, Any]:
    comparison = load_comparison(Path(out_dir))
    stored = None if sweep_dir is None else (Path(sweep_dir), load_sweep(Path(sweep_dir)))
    tuned = None
    if tune_dir is not None:
        data = load_tune(Path(tune_dir))
        # this page is the paper's planar comparison: a study tuned on another machine is refused
        check_machine(
            f"--tune {tune_dir}",
            data,
            dict(PLANAR_MACHINE),
            "this page is the paper's planar comparison; tune on it with `uvms tune` without --scenario",
        )
        tuned = (Path(tune_dir), data)
    return context(comparison, stored, tuned, spatial)


def write_report(
    out_dir: str | os.PathLike[str],
    sweep_dir: str | os.PathLike[str] | None = None,
    path: str | os.PathLike[str] | None = None,
    tune_dir: str | os.PathLike[str] | None = None,
    *,
    spatial: Sequence[Motion] = (),
) -> Path:
    """Write :func:`build_report`'s page atomically (a temporary file beside it, then a rename).

    Parameters
    ----------
    out_dir, sweep_dir, tune_dir, spatial
        As :func:`build_report`.
    path
        Where to write the page; default ``out_dir/report.html``.

    Returns
    -------
    Path
        The page's path.

    Raises
    ------
    ValueError
        As :func:`build_report`, or if ``path`` is a directory.
    """
    target = Path(out_dir) / REPORT_NAME if path is None else Path(path)
    if target.is_dir():
        raise ValueError(f"{target} is a directory; give the page's file name, e.g. {target / REPORT_NAME}")
    return write_page(target, build_report(out_dir, sweep_dir, tune_dir, spatial=spatial))


# --- the page's data ----------------------------------------------------------------------------


def context(
    comparison: ComparisonRecord,
    sweep: tuple[Path, SweepData] | None,
    tune: tuple[Path, dict[str, Any]] | None = None,
    spatial: Sequence[Motion] = (),
) -> dict[str, Any]:
    """Everything the template shows, from a comparison, a sweep, a study and spatial motions.

    The records of a comparison, a sweep and a tuning study; the interactive 3-D view of each
    spatial motion (:func:`uvms.report.view3d.fragment`).
    """
    views = _views(spatial)
    toc = [
        ("table1-section", "Table 1"),
        ("effort", "Effort"),
        ("figures", "Figures"),
        *([("view3d-section", "3-D view")] if views else []),
        ("runs", "Runs, seeds and gains"),
        ("scenario", "Scenario"),
        *([("sweep", "Sweep")] if sweep is not None else []),
        *([("tune", "Tuning on equal terms")] if tune is not None else []),
        ("versions", "Versions"),
    ]
    return {
        "title": f"uvms report: {comparison.directory.resolve().name}",
        "kind": "run" if comparison.single else "comparison",
        "directory": str(comparison.directory.resolve()),
        "summary": _summary(comparison),
        "toc": toc,
        "table1": _table1(comparison),
        "effort": _effort(comparison),
        "figures": _comparison_figures(comparison),
        "views": views,
        "runs": _runs(comparison),
        "scenario": _scenario(comparison),
        "sweep": None if sweep is None else _sweep(*sweep),
        "tune": None if tune is None else _tune(*tune),
        "versions": _versions(comparison, None if sweep is None else sweep[1]),
    }


def _views(spatial: Sequence[Motion]) -> list[Any]:
    """The interactive 3-D view of each motion, with ids ``view3d-1``, ``view3d-2`` and so on."""
    if not spatial:
        return []
    from uvms.report.view3d import fragment  # it renders with this module's templates

    return [fragment(motion, f"view3d-{k}") for k, motion in enumerate(spatial, 1)]


def _summary(comparison: ComparisonRecord) -> str:
    labels = ", ".join(str(r["label"]) for r in comparison.rows)
    seeds = sorted({_fmt(run.seed) for run in comparison.runs.values()})
    summary = [f"labels {labels}"]
    if seeds:
        summary.append(f"seed {', '.join(seeds)}")
    scenarios = [run.scenario for run in comparison.runs.values()]
    if scenarios and scenarios[0]:
        s = scenarios[0]
        summary.append(f"{_fmt(s.get('duration'))} s")
        uncertainty = s.get("uncertainty")
        if isinstance(uncertainty, int | float):
            summary.append(f"{uncertainty:.0%} parameter uncertainty")
    return "; ".join(summary)


def _table1(comparison: ComparisonRecord) -> Table1:
    durations = {run.scenario.get("duration") for run in comparison.runs.values()}
    duration = durations.pop() if len(durations) == 1 else None
    rows = []
    for row in comparison.rows:
        label = str(row["label"])
        paper = comparison.paper.get(label, {})
        lines = []
        for axis in AXES:
            cells = []
            for name in ("rms", "l2"):
                ours = _float(row.get(f"{name}_{axis}"))
                ref = _float(row.get(f"paper_{name}_{axis}", paper.get(f"{name}_{axis}")))
                ratio = ours / ref if ours is not None and ref else None
                cells.append(_num(ours, name, digits=4))
                cells.append(_num(ref, f"paper_{name}", digits=6))
                shade = "" if ratio is None else " better" if ratio <= 1 else " worse"
                cells.append(_num(ratio, f"ratio_{name}", digits=3, extra=shade))
            cells.append(_num(_float(row.get(f"max_{axis}")), "max", digits=4))
            lines.append(Table1Line(axis, cells))
        rows.append(Table1Row(label, row.get("completed") is False, lines))
    length = (
        f"Our runs are {duration:g} s long, the paper's 200 s: RMS compares directly, L2 = RMS·√T "
        "grows with the duration. "
        if isinstance(duration, int | float) and duration != 200
        else ""
    )
    caption = (
        "True end-effector error (against the real end-effector, not the measured one). Ratio = ours / "
        "paper: green at or below the paper's error, red above it. "
        f"{length}The paper's numbers are for its own vehicle and gains; docs/comparison.md explains "
        "every gap."
    )
    return Table1(caption, rows)


def _effort(comparison: ComparisonRecord) -> Effort:
    rows = [
        EffortRow(
            str(row["label"]),
            row.get("completed") is False,
            [_num(_float(row.get(name)), name, digits=4) for name in EFFORT],
        )
        for row in comparison.rows
    ]
    cutoffs = {run.scenario.get("hf_cutoff") or HF_CUTOFF for run in comparison.runs.values()}
    cutoff = cutoffs.pop() if len(cutoffs) == 1 else None
    above = f"{cutoff:g} Hz" if isinstance(cutoff, int | float) else "the scenario's hf_cutoff"
    caption = (
        "What each label spends: the integral absolute true error ∫|e_i| dt, the control energy ∫‖τ‖² dt "
        "and the peak ‖τ‖ of the applied generalised force, the high-frequency share of τ (the share of "
        f"its power above {above}, through a 2nd-order Butterworth high-pass) and its total variation "
        "per second. docs/metrics.md defines each; “-” where the results predate it."
    )
    return Effort([EFFORT_HEADERS[name] for name in EFFORT], caption, rows)


def comparison_run_set(comparison: ComparisonRecord) -> str | None:
    """The run-set fingerprint of a comparison's runs, from their ``run.json``; None if one is missing."""
    if any(str(row["label"]) not in comparison.runs for row in comparison.rows):
        return None
    return run_set(load_info(run.directory) for run in comparison.runs.values())


def _comparison_figures(comparison: ComparisonRecord) -> list[Fig]:
    out = comparison.directory
    command = f"uvms {'simulate' if comparison.single else 'compare'} --out {out} --force"
    expected = comparison_run_set(comparison)
    check = (expected, "Table 1")
    return [
        _figure(
            out / "fig3.png",
            "Fig. 3: end-effector position and error against time",
            "Left: the desired and the true end-effector positions x and y [m]; right: the true tracking "
            "errors μ̃ = μ_d − μ [m].",
            command,
            check,
        ),
        _figure(
            out / "fig4.png",
            "Fig. 4: the x–y path",
            "The desired and the true end-effector paths [m], the vehicle and the arm of the last label "
            "drawn at a few instants (each with its time), and beside them a zoomed inset around the "
            "desired point at t = 30 s.",
            command,
            check,
        ),
    ]


def _runs(comparison: ComparisonRecord) -> Runs:
    rows = []
    for row in comparison.rows:
        label = str(row["label"])
        run = comparison.runs.get(label)
        seed = run.seed if run is not None and run.seed is not None else row.get("seed")
        completed = run.completed if run is not None and run.completed is not None else row.get("completed")
        if completed is False:
            state = f"no: diverged at t = {_fmt(None if run is None else run.t_end)} s"
        else:
            state = "-" if completed is None else "yes"
        controller = row.get("controller", None if run is None else run.controller)
        observer = row.get("observer", None if run is None else run.observer)
        rows.append(
            RunRow(
                label=label,
                controller="-" if controller is None else str(controller),
                observer="-" if observer is None else str(observer),
                seed=_fmt(seed),
                state=state,
                gains=_gains(None if run is None else run.gains),
                observer_gains=_gains(None if run is None else run.observer_gains),
            )
        )
    missing = [str(r["label"]) for r in comparison.rows if str(r["label"]) not in comparison.runs]
    return Runs(rows, missing, str(comparison.directory))


def _scenario(comparison: ComparisonRecord) -> ScenarioTable | None:
    by_label = {label: run.scenario for label, run in comparison.runs.items() if run.scenario}
    if not by_label:
        return None
    columns = _group_equal(by_label)
    flat = [dict(_flatten(scenario)) for scenario in columns.values()]
    keys = list(dict.fromkeys(key for f in flat for key in f))
    sections: dict[str, list[ScenarioField]] = {}
    for key in keys:
        section, name = _split_key(key)
        values = [f.get(key, "-") for f in flat]
        sections.setdefault(section, []).append(ScenarioField(name, values, unit_of(key)))
    return ScenarioTable(
        same="every run" if len(columns) == 1 else "each group of runs",
        columns=list(columns),
        sections=[ScenarioSection(name, fields) for name, fields in sections.items()],
        span=len(columns) + 2,
    )


def _sweep(sweep: Path, data: SweepData) -> SweepPart:
    spec = data.spec
    grid: dict[str, list[float]] = spec["grid"]
    facts = [
        ("directory", f"{sweep} (given with --sweep)"),
        (
            "swept",
            "; ".join(f"{field} = {', '.join(_fmt(v) for v in values)}" for field, values in grid.items()),
        ),
        ("labels", ", ".join(data.labels)),
        ("seeds per point", _fmt(spec.get("seeds"))),
        ("base seed", _fmt(spec.get("base_seed"))),
        ("duration", f"{_fmt(spec.get('duration'))} s"),
        ("noise", _fmt(spec.get("noise"))),
        ("runs", f"{len(data.table)} ({data.diverged} diverged)"),
    ]
    plot = f"uvms plot {sweep}"
    check = (sweep_run_set(data), "the sweep's table")
    main = "uncertainty" if "uncertainty" in data.fields else data.fields[0]
    figures = [
        _figure(
            sweep / "fig5.png",
            f"Fig. 5: error norm over time against {main}",
            "Left: the true end-effector error norm ‖e‖ [m] against time and the swept value, the median "
            "over the seeds per label. Right: each run's median ‖e‖ over time, its median over the seeds and "
            "the 5–95 % band.",
            plot,
            check,
        ),
        *(
            _figure(
                sweep / f"rms_{field}.png",
                f"RMS error against {field}",
                "The RMS true error of x and y [m], per label the median over the completed runs and the "
                "5–95 % band, as in the table above; diverged runs are marked at the top with their count.",
                plot,
                check,
            )
            for field in data.fields
        ),
    ]
    effort = None
    if all(name in data.table.columns for name in EFFORT):
        caption = (
            "Median effort, chattering and integral absolute error over the completed runs at each grid "
            "point, and in brackets the 5–95 % band (docs/metrics.md), as uvms sweep --json gives them."
        )
        effort = _sweep_summary(data, EFFORT, caption)
    return SweepPart(facts, data.labels, _sweep_summary(data), effort, figures)


def _tune(folder: Path, data: dict[str, Any]) -> TunePart:
    """The fair Table 1 of a study (``tune.json``) and its Pareto figure."""
    budget = data["budget"]
    limits = ", ".join(f"{m} ≤ {_fmt(v)}" for m, v in budget["limits"].items()) or "none"
    if budget.get("reference"):
        limits += f" (from {budget['reference']} at its default gains on the training seeds)"
    facts = [
        ("directory", f"{folder} (given with --tune)"),
        ("labels", ", ".join(data["labels"])),
        ("trials per label", _fmt(data.get("trials"))),
        ("training / test seeds", f"{len(data.get('train_seeds', []))} / {len(data.get('test_seeds', []))}"),
        ("seed", _fmt(data.get("seed"))),
        ("duration", f"{_fmt(data.get('duration'))} s"),
        ("budget", limits),
        ("within budget in the search", ", ".join(budget.get("met_by", [])) or "no label"),
        ("objective", _fmt(data.get("objective", "-"))),
    ]
    rows = []
    for label, entry in data["labels"].items():
        for which, r in (("tuned", entry), ("default", entry["default"])):
            gains = r.get("gains") or {}
            cells = [
                _num(_float(r.get(name)), name, 4, label=label)
                for name in (
                    "test_rms",
                    "test_rms_x",
                    "test_rms_y",
                    "control_energy",
                    "hf_share",
                    "chattering",
                )
            ]
            miss = ", ".join(f"{m} +{100 * v:.3g} %" for m, v in (r.get("budget_miss") or {}).items())
            text = "yes" if r.get("within_budget") else f"no ({miss})" if miss else "no"
            diverged = f"; {r['diverged']} diverged" if r.get("diverged") else ""
            rows.append(TuneRow(label, which, _gains(gains), cells, text + diverged))
    figure = _figure(
        folder / "pareto.png" if folder.is_dir() else folder.with_name("pareto.png"),
        "Pareto: RMS against control energy of every trial",
        "Each trial of the search, per label: the mean RMS tracking error [mm] against the mean control "
        "energy [N² s] over the training seeds; filled within the budget, hollow over it; the square is "
        "the default gains, the star the chosen ones, the dashed line the energy limit.",
        f"uvms tune ... --out {folder} (it draws pareto.png)",
        (tune_run_set(data), "the study's tune.json"),
    )
    return TunePart(facts, rows, figure)


def _sweep_summary(
    data: SweepData, columns: tuple[str, ...] = RMS_COLUMNS, caption: str = ""
) -> SweepSummary:
    """The table of :func:`uvms.sweeps.summary.summarise`: one row per grid point, cells per label.

    ``columns`` are the metrics shown; the RMS table (the default) also counts the diverged runs.
    """
    fields = list(data.fields)
    rms = columns == RMS_COLUMNS

    def cells_of(row: dict[str, Any] | None, label: str) -> list[Num]:
        cells = [summary_cell(row, column, label) for column in columns]
        return [*cells, count_cell(row, "diverged", label)] if rms else cells

    rows = summary_rows(summarise(data.table, fields, columns), fields, data.labels, cells_of)
    if rms:
        caption = (
            "Median RMS true error [m] over the completed runs at each grid point (all seeds), and in "
            "brackets the 5–95 % band. A diverged run's RMS covers only the part it ran: it is left out of "
            "the median and the band and counted under “diverged”; “all diverged” where no run completed. "
            "The same summary as the table and the JSON of uvms sweep."
        )
    headers = ["RMS x", "RMS y", "diverged"] if rms else [EFFORT_HEADERS[c] for c in columns]
    return SweepSummary([(f, field_axis(f)[0]) for f in fields], caption, rows, headers)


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
            (field, repr(value), _fmt(value * field_axis(field, scenario)[1]))
            for field, value in zip(fields, point, strict=True)
        ]
        cells = [cell for label in labels for cell in cells_of(per_label.get(label), label)]
        rows.append(SummaryRow(values, cells))
    return rows


def summary_cell(row: dict[str, Any] | None, column: str, label: str, factor: float = 1.0) -> Num:
    """A summary's median and 5-95 % band of ``column``, shown times ``factor`` (1e3: m → mm)."""
    if row is None:
        return Num("-", column, label=label)
    if not row["completed"]:
        return Num("all diverged", column, css="num worse", label=label)
    median = float(row[f"{column}_median"])
    band = f"{factor * float(row[f'{column}_p05']):.3g}–{factor * float(row[f'{column}_p95']):.3g}"
    return Num(f"{factor * median:.4g} ({band})", column, value=repr(median), label=label)


def count_cell(row: dict[str, Any] | None, key: str, label: str) -> Num:
    """A summary's count ``key`` (diverged, saturated runs) as "n of runs", marked when not zero."""
    count = None if row is None else int(row[key])
    text = "-" if row is None else f"{count} of {row['runs']}" if count else "0"
    css = "num worse" if count else "num"
    return Num(text, key, css=css, value=None if count is None else str(count), label=label)


def _versions(comparison: ComparisonRecord, sweep: SweepData | None) -> Versions:
    sources: dict[str, dict[str, Any]] = {
        label: run.versions for label, run in comparison.runs.items() if run.versions
    }
    if sweep is not None and sweep.versions:
        sources["sweep"] = sweep.versions
    return version_table(sources)


def version_table(sources: dict[str, dict[str, Any]]) -> Versions:
    """The versions table of results (``{name: {package: version}}``) and of this report."""
    sources = {**sources, "this report": versions()}
    columns = _group_equal(sources)
    names = list(dict.fromkeys(name for v in columns.values() for name in v))
    rows = [(name, [_fmt(v.get(name, "-")) for v in columns.values()]) for name in names]
    return Versions(list(columns), rows)


# --- pieces -------------------------------------------------------------------------------------


def _figure(path: Path, title: str, caption: str, command: str, check: tuple[str | None, str] | None) -> Fig:
    """The figure at ``path`` if its run set is ``check[0]`` (that of the table ``check[1]``).

    ``check`` None embeds the figure as it is (one written with its table, in the same folder).
    """
    if not path.is_file():
        return Fig(path.stem, path.name, title, caption, command)
    expected, table = check if check is not None else (None, "")
    found = figure_run_set(path)
    redraw = f"run `{command}` to draw it from them"
    note = ""
    if check is None:
        pass
    elif expected is None:
        note = (
            f"{path.name} is left out: a run of {table} has no run.json, so its run set is unknown; {redraw}"
        )
    elif found is None:
        note = (
            f"{path.name} is left out: it carries no run-set fingerprint, so nothing shows it was drawn "
            f"from the runs of {table} ({expected}); {redraw}"
        )
    elif found != expected:
        note = (
            f"{path.name} is left out: it was drawn from run set {found}, but {table} is run set "
            f"{expected}; {redraw}"
        )
    if note:
        return Fig(path.stem, path.name, title, caption, command, note=note)
    data = path.read_bytes()
    width = height = 0
    if data[:8] == _PNG_SIGNATURE and len(data) >= 24:
        width, height = struct.unpack(">II", data[16:24])
    uri = "data:image/png;base64," + base64.b64encode(data).decode("ascii")
    return Fig(path.stem, path.name, title, caption, command, uri, width, height)


def _num(value: float | None, column: str, digits: int, extra: str = "", label: str = "") -> Num:
    if value is None:
        return Num("-", column, label=label)
    if math.isinf(value):
        return Num("diverged", column, css="num worse", value="inf", label=label)
    return Num(f"{value:.{digits}g}", column, css=f"num{extra}", value=repr(value), label=label)


def _gains(gains: Mapping[str, Any] | None) -> list[tuple[str, str]]:
    return [(str(name), _fmt(value)) for name, value in (gains or {}).items()]


def _group_equal(columns: Mapping[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Merge columns with equal content: ``{"csmc, ntsmc": {...}, "sweep": {...}}``."""
    groups: list[tuple[list[str], dict[str, Any]]] = []
    for name, content in columns.items():
        for names, seen in groups:
            if seen == content:
                names.append(name)
                break
        else:
            groups.append(([name], content))
    if len(groups) == 1 and len(columns) > 1 and "this report" not in columns:
        return {"all runs": groups[0][1]}
    return {", ".join(names): content for names, content in groups}


def _flatten(value: Any, prefix: str = "") -> Iterable[tuple[str, str]]:
    """``(dotted.key, text)`` pairs of nested dicts; lists of dicts indexed ``links[0]``."""
    if isinstance(value, dict):
        if not value and prefix:
            yield prefix, "-"
        for key, item in value.items():
            yield from _flatten(item, f"{prefix}.{key}" if prefix else str(key))
    elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
        for i, item in enumerate(value):
            yield from _flatten(item, f"{prefix}[{i}]")
    else:
        yield prefix, _fmt(value)


def _split_key(key: str) -> tuple[str, str]:
    """Section and name of a flattened scenario key: ``params.vehicle`` and ``mass``."""
    parts = key.split(".")
    depth = 2 if parts[0] == "params" and len(parts) > 2 else 1
    if len(parts) <= depth:
        return "run", key
    return ".".join(parts[:depth]), ".".join(parts[depth:])


def _float(value: Any) -> float | None:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        return None
    number = float(value)
    return None if math.isnan(number) else number


def _fmt(value: Any) -> str:
    """Readable text of a value: 6 significant digits, lists comma-separated, None as '-'."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float | np.floating):
        return "-" if math.isnan(value) else f"{float(value):.6g}"
    if isinstance(value, list | tuple):
        return "(" + ", ".join(_fmt(v) for v in value) + ")" if value else "()"
    return str(value)
