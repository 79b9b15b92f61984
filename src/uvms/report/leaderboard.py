"""The benchmark's leaderboard: one self-contained HTML page of a ``benchmark.json``.

One table per scenario of the suite, a row per label and gains (default or tuned), ranked by the
median RMS, after a radar figure per label across the scenarios (:mod:`uvms.report.radar`: each
headline metric normalised per scenario against the best label there); every metric's cell shows the
median and, as a small inline SVG figure, its 5-95 % band on an axis shared by the column
(logarithmic where every value is positive). Clicking a header sorts by it (an inline script of a
few lines; the page needs nothing outside itself). Rendered from ``templates/leaderboard.html.j2``
with autoescape on.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from uvms.benchmark.run import row_metrics
from uvms.report.columns import EFFORT_HEADERS
from uvms.report.median_view import median_views
from uvms.report.radar import radar_figures
from uvms.report.render import template, write_page

__all__ = ["HEADERS", "LEADERBOARD_NAME", "build_leaderboard", "write_leaderboard"]

LEADERBOARD_NAME = "index.html"
"""The page's file name in the benchmark's directory."""
TEMPLATE = "leaderboard.html.j2"
HEADERS = {
    "rms": "RMS ‖e‖ [m]",
    "rms_x": "RMS x [m]",
    "rms_y": "RMS y [m]",
    "rms_z": "RMS z [m]",
    "e_max": "peak ‖e‖ [m]",
    **EFFORT_HEADERS,
    "control_energy": "control energy ∫‖τ‖² dt [N² s]",
    "thrust_energy": "thrust energy ∫ΣT² dt [N² s]",
    "saturation_share": "saturation share [-]",
    "max_roll_pitch_deg": "max roll/pitch [deg]",
    "max_posture_deviation_deg": "max posture deviation [deg]",
}
"""The header of each metric of a row (docs/metrics.md, docs/benchmark.md)."""
WIDTH = 90
"""Width of a band's figure [px]."""


@dataclass(frozen=True)
class Band:
    """A metric's cell: the median's text and value, and the band's figure in pixels (None: no figure)."""

    text: str
    value: str
    title: str
    low: float | None = None
    high: float | None = None
    mid: float | None = None


@dataclass(frozen=True)
class Row:
    """One label at default or tuned gains in one scenario."""

    rank: int
    label: str
    gains: str
    gains_text: str
    runs: str
    diverged: bool
    cells: list[Band]


@dataclass(frozen=True)
class ScenarioTable:
    """A scenario's table."""

    name: str
    description: str
    rows: list[Row]


def _scale(values: list[float]) -> Callable[[float], float]:
    """A function from a value to its pixel on an axis that holds ``values`` (log if all are > 0)."""
    log = all(v > 0 for v in values)
    points = [math.log10(v) if log else v for v in values]
    low, high = min(points), max(points)
    span = high - low or 1.0

    def pixel(v: float) -> float:
        p = math.log10(v) if log else v
        return round(4 + (WIDTH - 8) * (p - low) / span, 1)

    return pixel


def _tables(doc: dict[str, Any]) -> list[ScenarioTable]:
    metrics = row_metrics(doc)
    tables = []
    for entry in doc["suite"]:
        rows = [r for r in doc["rows"] if r["scenario"] == entry["name"]]
        rows.sort(key=lambda r: (r["rms"] is None, r["rms"] if r["rms"] is not None else 0.0))
        scales = {}
        for name in metrics:
            values = [v for r in rows for v in (r[name], *r[f"{name}_band"]) if v is not None]
            scales[name] = _scale(values) if values else None
        out = []
        for rank, r in enumerate(rows, 1):
            cells = []
            for name in metrics:
                mid, (p05, p95) = r[name], r[f"{name}_band"]
                if mid is None:
                    why = "not a metric of this machine" if r["completed"] else "no run completed"
                    cells.append(Band("-", "", why))
                    continue
                title = f"median {mid:.6g}, 5-95 % band {p05:.4g} to {p95:.4g}"
                pixel = scales[name]
                assert pixel is not None  # the column has this value
                cells.append(Band(f"{mid:.3g}", repr(mid), title, pixel(p05), pixel(p95), pixel(mid)))
            gains = ", ".join(f"{k} = {_plain(v)}" for k, v in r["gains"].items())
            runs = f"{r['completed']} of {r['seeds']}"
            out.append(
                Row(
                    rank,
                    r["label"],
                    "tuned" if r["tuned"] else "default",
                    gains,
                    runs,
                    r["diverged"] > 0,
                    cells,
                )
            )
        tables.append(ScenarioTable(entry["name"], entry["description"], out))
    return tables


def _plain(value: Any) -> str:
    if isinstance(value, list):
        return "(" + ", ".join(_plain(v) for v in value) + ")"
    return f"{value:g}" if isinstance(value, float) else str(value)


def build_leaderboard(doc: dict[str, Any], table: pd.DataFrame | None = None) -> str:
    """The leaderboard page of a benchmark document (``benchmark.json``, already checked).

    With the benchmark's ``table`` of runs, a suite-2 page also shows each label's median run of
    its first scenario in 3-D (:func:`uvms.report.median_view.median_views`).
    """
    protocol = doc["protocol"]
    metrics = row_metrics(doc)
    plant = doc.get("plant")
    facts = [
        ("suite version", doc["suite_version"]),
        *(
            [("plant", f"{plant['model']} ({plant['kind']}, task_dim {plant['task_dim']})")]
            if isinstance(plant, dict)
            else []
        ),
        ("code version", doc["code_version"]),
        (
            "protocol",
            f"{protocol['seeds']} seeds from base seed {protocol['base_seed']}, "
            f"{protocol['duration']:g} s each, "
            f"{protocol.get('noise', '-')} noise{' (--quick)' if protocol['quick'] else ''}; median and "
            f"{protocol['band'][0]:.0%}-{protocol['band'][1]:.0%} band over the completed seeds",
        ),
        ("machine", ", ".join(f"{k} {v}" for k, v in doc["machine"].items())),
        ("created", f"{doc['created']} in {doc['wall_s']:.1f} s"),
        ("tuned gains", doc["tuned_from"] or "none given (default gains only)"),
    ]
    return template(TEMPLATE).render(
        title=f"uvms benchmark, suite {doc['suite_version']}",
        facts=facts,
        headers=[HEADERS[name] for name in metrics],
        columns=list(metrics),
        tables=_tables(doc),
        radars=radar_figures(doc),
        views=median_views(doc, table),
        width=WIDTH,
    )


def write_leaderboard(
    doc: dict[str, Any], path: str | os.PathLike[str], table: pd.DataFrame | None = None
) -> Path:
    """Write :func:`build_leaderboard`'s page atomically at ``path``."""
    return write_page(Path(path), build_leaderboard(doc, table))
