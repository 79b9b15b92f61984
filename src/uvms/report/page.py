"""The report's one page, for every machine: records from :mod:`uvms.io` in, the page's text out.

One page for a comparison of either loop (the paper's, ``table1.json``; the general one's,
``spatial.json``), one run, or a sweep alone. Its sections come from what the results hold, not
from their kind:

- **Table 1** (the paper's numbers, ours and their ratio) where the rows have its numbers;
- **Tracking** and **Effort and the machine**: one row per run, a column for each metric of
  :data:`uvms.report.columns.COLUMNS` that any row has (the union: IAE, settling and reaching
  times and τ̃ of the paper's runs; thrust energy, the share at a thrust limit, roll and pitch,
  posture and joint speeds of the general loop's; the RMS, energy and chattering of both);
- **Figures**: those the folder's kind of comparison draws (:data:`FIGURES`), each embedded only if
  its run-set fingerprint is its table's;
- **3-D views**: the interactive view (:mod:`uvms.report.view3d`) of every run of a machine with a
  free or fixed base; a planar base has its 2-D figures;
- **Runs, seeds and gains**, the **Scenario** (every field with its unit) and the **Versions**;
- a **Sweep** of either kind (:mod:`uvms.report.sweep`) and a **Tuning study**
  (:mod:`uvms.report.tune`), when given.

The layout is the Jinja2 template ``templates/report.html.j2`` (package data, with its style sheet
``report.css``), rendered with autoescape on; :func:`context` gathers what it shows into small
records, the numbers already formatted (:mod:`uvms.report.cells`), so the template only lays them
out.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import markupsafe

from uvms.fields import units
from uvms.io import (
    SPATIAL_FILE,
    TABLE1_FILE,
    ComparisonRecord,
    SweepData,
    is_finished,
    load_comparison,
    load_info,
    load_sweep,
)
from uvms.plots.fingerprint import run_set
from uvms.report.cells import Fig, Num, figure, fmt, gains, machine_of, num, number
from uvms.report.columns import (
    AXES,
    COLUMNS,
    TABLE1_KEYS,
    Column,
    unknown_columns,
)
from uvms.report.render import template, write_page
from uvms.report.sweep import sweep_machine, sweep_part
from uvms.report.tune import tune_part
from uvms.scenario import HF_CUTOFF, GeneralScenario, Scenario
from uvms.scenario.paths import PATH_KINDS
from uvms.tune.machine import PAPER_MACHINE
from uvms.tune.result import check_machine, load_tune
from uvms.versions import versions

if TYPE_CHECKING:
    from uvms.plots.motion import Motion

REPORT_NAME = "report.html"
"""File name of the page inside the comparison's directory, unless told otherwise."""
TEMPLATE = "report.html.j2"
"""The page's template, in this package's ``templates`` folder."""


@dataclass(frozen=True)
class Shown:
    """A comparison folder's figure: file, title, caption, and whether it carries its runs' fingerprint."""

    name: str
    title: str
    caption: str
    checked: bool = True


FIGURES: dict[str, tuple[Shown, ...]] = {
    "paper": (
        Shown(
            "fig3.png",
            "Fig. 3: end-effector position and error against time",
            "Left: the desired and the true end-effector positions x and y [m]; right: the true tracking "
            "errors μ̃ = μ_d − μ [m].",
        ),
        Shown(
            "fig4.png",
            "Fig. 4: the x–y path",
            "The desired and the true end-effector paths [m], the vehicle and the arm of the last label "
            "drawn at a few instants (each with its time), and beside them a zoomed inset around the "
            "desired point at t = 30 s.",
        ),
    ),
    "spatial": (
        Shown(
            "spatial.png",
            "The run of least RMS",
            "The vehicle (box), the arm and the end-effector's trace against the desired path, in 3-D and in "
            "top and side projections, at the end of the run of least RMS ‖e‖.",
            checked=False,  # written with spatial.json, in the same folder; it carries no fingerprint
        ),
    ),
}
"""The figures of a comparison of each loop (:func:`loop_of`); one run's folder shows those it has."""

SCENARIO_UNITS: dict[str, str] = {
    **{key: unit or "-" for key, unit in {**units(GeneralScenario), **units(Scenario)}.items()},
    **{
        f"path_params.{n}": u
        for kind in PATH_KINDS.values()
        for n, u in zip(kind.names, kind.units, strict=True)
    },
}
"""Units of the scenario's rows in the report, by flattened key (``params.vehicle.mass``,
``params.arm.links[1].mass``, ``thrusters.saturation_warning``), generated from the single
description of every setting (:func:`uvms.fields.units`) of either scenario and the path kinds'
parameters (:data:`~uvms.scenario.paths.PATH_KINDS`); ``-`` for a setting without one (a name, a
count, a factor)."""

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
class MetricRow:
    """A run's metrics: its label, whether it diverged, whether its thrusters saturated, its cells."""

    label: str
    diverged: bool
    saturated: bool
    cells: list[Num]


@dataclass(frozen=True)
class Metrics:
    """A table of the runs' metrics (tracking, or effort and the machine): headers, caption, rows."""

    id: str
    title: str
    headers: list[str]
    caption: str
    rows: list[MetricRow]


@dataclass(frozen=True)
class RunRow:
    """A run's label, components, seed, state and gains, as text."""

    label: str
    machine: str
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
    """Labels of the table whose run.json is absent."""
    again: str
    """The command that writes the folder again."""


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
class Comparison:
    """A comparison's (or one run's) sections; Table 1 None where the rows have no paper numbers."""

    table1: Table1 | None
    metrics: list[Metrics]
    figures: list[Fig]
    views: list[markupsafe.Markup]
    views_missing: list[str]
    """Runs of a 3-D machine whose folder has no ``run.parquet`` to draw."""
    runs: Runs
    scenario: ScenarioTable | None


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
        The directory of a comparison of either loop (``uvms compare --out DIR``, ``uvms compare
        --scenario spatial --out DIR``), of one run (``uvms simulate --out DIR``) or of a finished
        sweep of either kind (``uvms sweep --out DIR``: a page of the sweep alone).
    sweep_dir
        A finished sweep directory (``uvms sweep --out DIR2``; its figures from ``uvms plot
        DIR2``) to include. None (the default) includes none: the page shows only what it is
        told to, never a sweep found beside the comparison.
    tune_dir
        A tuning study's directory (``uvms tune --out DIR3``, or its ``tune.json``) to include:
        its fair Table 1 and its Pareto figure. None includes none.
    spatial
        More motions (:class:`uvms.plots.motion.Motion`) to show in the section "3-D views",
        each as the interactive view of :func:`uvms.report.view3d.fragment` (a canvas and its
        inline script), after those of the comparison's runs. A page without a view has no script.

    Returns
    -------
    str
        One HTML5 document with everything embedded. A figure whose run-set fingerprint
        (:mod:`uvms.plots.fingerprint`) is not that of the runs in the page's tables is left out,
        with the note :func:`left_out` gives.

    Raises
    ------
    ValueError
        If ``out_dir`` holds no comparison, no run and no finished sweep (the message says to
        run ``uvms compare --out DIR`` first), if a file of it cannot be read or fails its
        checksum, if ``out_dir`` is a sweep and ``sweep_dir`` is given too, or if ``sweep_dir``
        is given and holds no finished sweep.
    """
    return render(out_dir, sweep_dir, tune_dir, spatial=spatial)[0]


def render(
    out_dir: str | os.PathLike[str],
    sweep_dir: str | os.PathLike[str] | None = None,
    tune_dir: str | os.PathLike[str] | None = None,
    *,
    spatial: Sequence[Motion] = (),
) -> tuple[str, list[str]]:
    """:func:`build_report`'s page and its warnings, from one reading of the folders.

    The warnings are :func:`left_out`'s lines and one for a sweep of another machine than the runs'.
    """
    page = _load(out_dir, sweep_dir, tune_dir, spatial)
    return template(TEMPLATE).render(page), page["notes"]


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
    return _left_out(_load(out_dir, sweep_dir, tune_dir))


def _left_out(page: Mapping[str, Any]) -> list[str]:
    comparison: Comparison | None = page["comparison"]
    figures = [
        *([] if comparison is None else comparison.figures),
        *([] if page["sweep"] is None else page["sweep"].figures),
        *([] if page["tune"] is None else [page["tune"].figure]),
    ]
    return [f.note for f in figures if f.note]


def _plant(comparison: ComparisonRecord) -> dict[str, Any] | None:
    """The machine of a comparison's runs as a study records it (``{"kind", "model", "task_dim"}``)."""
    for run in comparison.runs.values():
        model = run.scenario.get("model")
        if model is None:  # the paper's planar scenario: its study is of paper-planar's general one
            return dict(PAPER_MACHINE)
        return {"kind": "general", "model": model, "task_dim": run.scenario.get("task_dim")}
    return None


def _load(
    out_dir: str | os.PathLike[str],
    sweep_dir: str | os.PathLike[str] | None,
    tune_dir: str | os.PathLike[str] | None = None,
    spatial: Sequence[Motion] = (),
) -> dict[str, Any]:
    out = Path(out_dir)
    comparison = None
    if _is_sweep(out):
        if sweep_dir is not None:
            raise ValueError(f"{out} is a sweep; give a comparison's folder with --sweep {sweep_dir}")
        sweep_dir = out
    else:
        comparison = load_comparison(out)
    stored = None if sweep_dir is None else (Path(sweep_dir), load_sweep(Path(sweep_dir)))
    tuned = None
    if tune_dir is not None:
        data = load_tune(Path(tune_dir))
        plant = None if comparison is None else _plant(comparison)
        if plant is not None:  # a study tuned on another machine or task than the comparison's is refused
            check_machine(
                f"--tune {tune_dir}",
                data,
                plant,
                "tune on the comparison's own scenario: `uvms tune --scenario` as it was compared",
            )
        tuned = (Path(tune_dir), data)
    return context(comparison, stored, tuned, spatial)


def _is_sweep(folder: Path) -> bool:
    """Whether ``folder`` is a sweep's (its ``sweep.json``) and holds no comparison or run."""
    index = (TABLE1_FILE, SPATIAL_FILE, "run.json")
    return (folder / "sweep.json").is_file() and not any((folder / name).is_file() for name in index)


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
    return publish(out_dir, sweep_dir, path, tune_dir, spatial=spatial)[0]


def publish(
    out_dir: str | os.PathLike[str],
    sweep_dir: str | os.PathLike[str] | None = None,
    path: str | os.PathLike[str] | None = None,
    tune_dir: str | os.PathLike[str] | None = None,
    *,
    spatial: Sequence[Motion] = (),
) -> tuple[Path, list[str]]:
    """:func:`write_report`, and the page's warnings (as :func:`render`): what ``uvms report`` prints."""
    target = Path(out_dir) / REPORT_NAME if path is None else Path(path)
    if target.is_dir():
        raise ValueError(f"{target} is a directory; give the page's file name, e.g. {target / REPORT_NAME}")
    text, warnings = render(out_dir, sweep_dir, tune_dir, spatial=spatial)
    return write_page(target, text), warnings


# --- the page's data ----------------------------------------------------------------------------


def context(
    comparison: ComparisonRecord | None,
    sweep: tuple[Path, SweepData] | None,
    tune: tuple[Path, dict[str, Any]] | None = None,
    spatial: Sequence[Motion] = (),
) -> dict[str, Any]:
    """Everything the template shows, from a comparison (None: a sweep alone), a sweep, a study, motions.

    The records of a comparison, a sweep and a tuning study; the interactive 3-D view of each run of
    a 3-D machine and of each motion of ``spatial`` (:func:`uvms.report.view3d.fragment`).
    """
    if comparison is None and sweep is None:
        raise ValueError("give a comparison's folder, a sweep's, or both")
    part = None if comparison is None else _comparison(comparison, spatial)
    swept = None if sweep is None else sweep_part(*sweep, alone=comparison is None)
    tuned = None if tune is None else tune_part(*tune)
    toc = [
        *([("table1-section", "Table 1")] if part and part.table1 else []),
        *((m.id.removesuffix("-table"), m.title) for m in (part.metrics if part else [])),
        *([("figures", "Figures")] if part else []),
        *([("view3d-section", "3-D views")] if part and (part.views or part.views_missing) else []),
        *([("runs", "Runs, seeds and gains"), ("scenario", "Scenario")] if part else []),
        *([("sweep", "Sweep")] if swept else []),
        *([("tune", "Tuning on equal terms")] if tuned else []),
        ("versions", "Versions"),
    ]
    where = comparison.directory if comparison is not None else sweep[0]  # type: ignore[index]
    machines = _machines(comparison)
    page: dict[str, Any] = {
        "title": f"uvms report: {where.resolve().name}",
        "kind": "sweep" if comparison is None else "run" if comparison.single else "comparison",
        "directory": str(where.resolve()),
        "summary": _summary(comparison, machines) if comparison is not None else _sweep_lead(sweep),
        "toc": toc,
        "comparison": part,
        "sweep": swept,
        "tune": tuned,
        "versions": _versions(comparison, None if sweep is None else sweep[1]),
    }
    page["mismatch"] = _mismatch(machines, sweep)
    page["notes"] = [*_left_out(page), *page["mismatch"]]
    return page


def _machines(comparison: ComparisonRecord | None) -> list[str]:
    if comparison is None:
        return []
    return list(dict.fromkeys(machine_of(run.scenario) for run in comparison.runs.values() if run.scenario))


def _mismatch(machines: list[str], sweep: tuple[Path, SweepData] | None) -> list[str]:
    """One line if the sweep is of another machine than the comparison's runs."""
    if sweep is None or not machines:
        return []
    theirs = sweep_machine(sweep[1])
    if theirs in machines:
        return []
    return [
        f"--sweep {sweep[0]} is a sweep of {theirs}, but the runs of the page are of {', '.join(machines)}: "
        "their numbers do not compare; give a sweep of the same machine"
    ]


def _summary(comparison: ComparisonRecord, machines: list[str]) -> str:
    labels = ", ".join(str(r["label"]) for r in comparison.rows)
    seeds = sorted({fmt(run.seed) for run in comparison.runs.values()})
    summary = [*([f"{', '.join(machines)}"] if machines else []), f"labels {labels}"]
    if seeds:
        summary.append(f"seed {', '.join(seeds)}")
    scenarios = [run.scenario for run in comparison.runs.values()]
    if scenarios and scenarios[0]:
        s = scenarios[0]
        summary.append(f"{fmt(s.get('duration'))} s")
        uncertainty = s.get("uncertainty")
        if isinstance(uncertainty, int | float) and not isinstance(uncertainty, bool):
            summary.append(f"{uncertainty:.0%} parameter uncertainty")
    return "; ".join(summary)


def _sweep_lead(sweep: tuple[Path, SweepData] | None) -> str:
    assert sweep is not None
    data = sweep[1]
    return f"{sweep_machine(data)}; labels {', '.join(data.labels)}; swept {', '.join(data.fields)}"


def _comparison(comparison: ComparisonRecord, spatial: Sequence[Motion]) -> Comparison:
    views, missing = _views(comparison, spatial)
    # Table 1 is the paper's table, beside its numbers: its loop's alone (a general run's l2/max per
    # axis are in its tracking table)
    table1 = _table1(comparison) if loop_of(comparison) == "paper" else None
    return Comparison(
        table1=table1,
        metrics=_metrics(comparison),
        figures=_comparison_figures(comparison, "Table 1" if table1 else "the runs' table"),
        views=views,
        views_missing=missing,
        runs=_runs(comparison),
        scenario=_scenario(comparison),
    )


def loop_of(comparison: ComparisonRecord) -> str:
    """``paper`` for runs of the paper's protocol (:func:`uvms.comparison.follows_paper`), else ``spatial``.

    It says which figures and command make the folder: the one place that tells them apart.
    """
    from uvms.comparison import follows_paper

    paper = (comparison.directory / TABLE1_FILE).is_file() or any(
        "model" not in r.scenario or follows_paper(r.scenario) for r in comparison.runs.values()
    )
    return "paper" if paper else "spatial"


def _again(comparison: ComparisonRecord) -> str:
    """The command that writes the comparison's folder again."""
    scenario = " --scenario spatial" if loop_of(comparison) == "spatial" else ""
    command = "simulate" if comparison.single else "compare"
    return f"uvms {command}{scenario} --out {comparison.directory} --force"


def _views(
    comparison: ComparisonRecord, spatial: Sequence[Motion]
) -> tuple[list[markupsafe.Markup], list[str]]:
    """The interactive 3-D view of each run of a free- or fixed-base machine, then of each motion.

    A run is of a machine of the general core when its scenario names a ``model``; a planar base's
    motion is drawn by the comparison's 2-D figures. Ids ``view3d-1``, ``view3d-2`` and so on.
    """
    motions: list[Motion] = []
    missing = []
    for label, run in comparison.runs.items():
        if "model" not in run.scenario:
            continue
        if not (run.directory / "run.parquet").is_file():
            missing.append(label)
            continue
        from uvms.plots.motion import motion_of_folder  # the model's kinematics: only where needed

        motion = motion_of_folder(run.directory)
        if motion.spec.base.joint != "planar":
            motions.append(motion)
    motions.extend(spatial)
    if not motions:
        return [], missing
    from uvms.report.view3d import fragment  # it renders with this package's templates

    return [fragment(m, f"view3d-{k}") for k, m in enumerate(motions, 1)], missing


def _table1(comparison: ComparisonRecord) -> Table1 | None:
    """Table 1 of the rows that have its numbers (:data:`TABLE1_KEYS`), beside the paper's where known."""
    shown = [row for row in comparison.rows if any(number(row.get(k)) is not None for k in TABLE1_KEYS)]
    if not shown:
        return None
    durations = {run.scenario.get("duration") for run in comparison.runs.values()}
    duration = durations.pop() if len(durations) == 1 else None
    rows = []
    for row in shown:
        label = str(row["label"])
        paper = comparison.paper.get(label, {})
        lines = []
        for axis in AXES:
            cells = []
            for name in ("rms", "l2"):
                ours = number(row.get(f"{name}_{axis}"))
                ref = number(row.get(f"paper_{name}_{axis}", paper.get(f"{name}_{axis}")))
                ratio = ours / ref if ours is not None and ref else None
                cells.append(num(ours, name, digits=4))
                cells.append(num(ref, f"paper_{name}", digits=6))
                shade = "" if ratio is None else " better" if ratio <= 1 else " worse"
                cells.append(num(ratio, f"ratio_{name}", digits=3, extra=shade))
            cells.append(num(number(row.get(f"max_{axis}")), "max", digits=4))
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


def _metrics(comparison: ComparisonRecord) -> list[Metrics]:
    """The tracking table and the effort table: the columns of :data:`COLUMNS` that any row has."""
    cutoffs = {run.scenario.get("hf_cutoff") or HF_CUTOFF for run in comparison.runs.values()}
    cutoff = cutoffs.pop() if len(cutoffs) == 1 else None
    above = f"{cutoff:g} Hz" if isinstance(cutoff, int | float) else "the scenario's hf_cutoff"
    threshold = _saturation_warning(comparison)
    captions = {
        "tracking": (
            "The true end-effector error of each run (against the real end-effector): the RMS of its norm "
            "and of each axis, its largest norm, a pose task's orientation error θ, the integral absolute "
            "error ∫|e_i| dt, the RMS of the measured error, the reaching time of each sliding variable and "
            "the settling time of each axis, and the RMS of the observer's error τ̃. docs/metrics.md defines "
            "each; a column is shown where a run has it, “-” where another does not."
        ),
        "effort": (
            "What each run spends and what its machine did: the control energy ∫‖τ‖² dt, the peak and the "
            f"RMS of ‖τ‖, the high-frequency share of τ (the share of its power above {above}, through a "
            "2nd-order Butterworth high-pass), its total variation, the thrust energy ∫ΣT² dt, the share of "
            "the time with any thruster at its limit (“saturated” over "
            f"{fmt(100 * threshold)} %, the scenario's thrusters.saturation_warning) or any τ at its limit, "
            "the largest gap between the applied and the commanded τ, the largest roll or pitch, the "
            "largest change of a joint from its posture, and the largest ratio of a joint's speed to its "
            "rating (“over” above 1: faster than its actuator can, which the plant does not limit)."
        ),
    }
    titles = {"tracking": "Tracking", "effort": "Effort and the machine"}
    tables = []
    for group in ("tracking", "effort"):
        present = [
            c
            for c in (*COLUMNS, *unknown_columns(comparison.rows))
            if c.group == group and any(number(r.get(c.key)) is not None for r in comparison.rows)
        ]
        if not present:
            continue
        rows = []
        for r in comparison.rows:
            label = str(r["label"])
            rows.append(
                MetricRow(
                    label,
                    r.get("completed") is False,
                    bool(r.get("saturated")),
                    [_metric_cell(r, c, label) for c in present],
                )
            )
        tables.append(
            Metrics(
                f"{group}-table",
                titles[group],
                [c.header for c in present],
                captions[group],
                rows,
            )
        )
    return tables


def _metric_cell(row: Mapping[str, Any], column: Column, label: str) -> Num:
    """A row's metric, flagged where the run saturated its thrusters or overran a joint's rating."""
    cell = num(number(row.get(column.key)), column.key, column.digits, label=label, factor=column.factor)
    flag = {
        "saturation_share": " (saturated)" if row.get("saturated") else "",
        "max_joint_speed_ratio": " (over)" if (number(row.get(column.key)) or 0.0) > 1.0 else "",
    }.get(column.key, "")
    if not flag or cell.value is None:
        return cell
    return Num(cell.text + flag, cell.col, "num worse", cell.value, label)


def _saturation_warning(comparison: ComparisonRecord) -> float:
    """The scenario's ``thrusters.saturation_warning`` (its default, 0.1, if no run says)."""
    for run in comparison.runs.values():
        value = number((run.scenario.get("thrusters") or {}).get("saturation_warning"))
        if value is not None:
            return value
    return 0.1


def comparison_run_set(comparison: ComparisonRecord) -> str | None:
    """The run-set fingerprint of a comparison's runs, from their ``run.json``; None if one is missing."""
    if any(str(row["label"]) not in comparison.runs for row in comparison.rows):
        return None
    return run_set(load_info(run.directory) for run in comparison.runs.values())


def _comparison_figures(comparison: ComparisonRecord, table: str) -> list[Fig]:
    """The figures of the folder's kind (:data:`FIGURES`), checked against the runs of ``table``."""
    shown = [
        s
        for s in FIGURES[loop_of(comparison)]
        if not comparison.single or (comparison.directory / s.name).is_file()
    ]
    check = (comparison_run_set(comparison), table) if any(s.checked for s in shown) else None
    return [
        figure(
            comparison.directory / s.name,
            s.title,
            s.caption,
            _again(comparison),
            check if s.checked else None,
        )
        for s in shown
    ]


def _runs(comparison: ComparisonRecord) -> Runs:
    rows = []
    for row in comparison.rows:
        label = str(row["label"])
        run = comparison.runs.get(label)
        seed = run.seed if run is not None and run.seed is not None else row.get("seed")
        completed = run.completed if run is not None and run.completed is not None else row.get("completed")
        if completed is False:
            state = f"no: diverged at t = {fmt(None if run is None else run.t_end)} s"
        else:
            state = "-" if completed is None else "yes"
        controller = row.get("controller", None if run is None else run.controller)
        observer = row.get("observer", None if run is None else run.observer)
        rows.append(
            RunRow(
                label=label,
                machine="-" if run is None or not run.scenario else machine_of(run.scenario),
                controller="-" if controller is None else str(controller),
                observer="-" if observer is None else str(observer),
                seed=fmt(seed),
                state=state,
                gains=gains(None if run is None else run.gains),
                observer_gains=gains(None if run is None else run.observer_gains),
            )
        )
    missing = [str(r["label"]) for r in comparison.rows if str(r["label"]) not in comparison.runs]
    return Runs(rows, missing, _again(comparison).removesuffix(" --force"))


REPLACED_BY = {"current_velocity": ("current_speed", "current_direction", "current_elevation")}
"""A general scenario's settings that, given, replace others (left at their defaults): not shown."""


def in_effect(scenario: Mapping[str, Any]) -> dict[str, Any]:
    """A run's scenario without the settings that another one given replaces (:data:`REPLACED_BY`).

    The paper's general scenario gives ``current_velocity``, the planar ``(V_c,x, V_c,y)``
    exactly; its speed, direction and elevation, at their defaults, take no effect.
    """
    hidden = {name for key, names in REPLACED_BY.items() if scenario.get(key) is not None for name in names}
    return {key: value for key, value in scenario.items() if key not in hidden}


def _scenario(comparison: ComparisonRecord) -> ScenarioTable | None:
    by_label = {label: in_effect(run.scenario) for label, run in comparison.runs.items() if run.scenario}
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


# --- the sweep ----------------------------------------------------------------------------------


# --- the tuning study ---------------------------------------------------------------------------


# --- versions -----------------------------------------------------------------------------------


def _versions(comparison: ComparisonRecord | None, sweep: SweepData | None) -> Versions:
    sources: dict[str, dict[str, Any]] = {}
    if comparison is not None:
        sources = {label: run.versions for label, run in comparison.runs.items() if run.versions}
    if sweep is not None and sweep.versions:
        sources["sweep"] = sweep.versions
    return version_table(sources)


def version_table(sources: dict[str, dict[str, Any]]) -> Versions:
    """The versions table of results (``{name: {package: version}}``) and of this report."""
    sources = {**sources, "this report": versions()}
    columns = _group_equal(sources)
    names = list(dict.fromkeys(name for v in columns.values() for name in v))
    rows = [(name, [fmt(v.get(name, "-")) for v in columns.values()]) for name in names]
    return Versions(list(columns), rows)


# --- pieces -------------------------------------------------------------------------------------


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
        yield prefix, fmt(value)


def _split_key(key: str) -> tuple[str, str]:
    """Section and name of a flattened scenario key: ``params.vehicle`` and ``mass``."""
    parts = key.split(".")
    depth = 2 if parts[0] == "params" and len(parts) > 2 else 1
    if len(parts) <= depth:
        return "run", key
    return ".".join(parts[:depth]), ".".join(parts[depth:])
