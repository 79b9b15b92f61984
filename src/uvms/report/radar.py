"""The leaderboard's radar figures: where each label is strong and weak across a suite's scenarios.

One figure per label and gains (default, or tuned), a spoke per scenario of the suite and a closed
line per headline metric (:data:`RADAR_METRICS`). Each metric is normalised per scenario against the
best label there, so that 1 (the rim) is the best of the rows and smaller is worse:

- a metric where lower is better (RMS ‖e‖, control energy): ``s = v_best / v``, ``v_best`` the
  smallest median of the scenario's rows (a ratio: 0.5 is twice the best's); a row without a median
  (no run completed) scores 0;
- the runs completed: ``s = completed / seeds``.

Drawn with Matplotlib's object interface (no pyplot state) as PNG, embedded in the page as data URIs;
a suite of fewer than three scenarios has no radar (two spokes draw no area).
"""

from __future__ import annotations

import base64
import io
import math
from dataclasses import dataclass
from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = ["MIN_SCENARIOS", "RADAR_METRICS", "Radar", "radar_figures", "radar_png", "scores"]

RADAR_METRICS = (
    ("rms", "tracking: RMS ‖e‖", "#0969da"),
    ("control_energy", "effort: control energy", "#bc4c00"),
    ("completed", "runs completed", "#1a7f37"),
)
"""The metrics of a radar (row key, legend, colour); ``completed`` is the share of seeds completed."""
MIN_SCENARIOS = 3
"""Fewest scenarios a radar is drawn for."""


@dataclass(frozen=True)
class Radar:
    """One label's radar: its key (``label`` or ``label (tuned)``), the PNG as a data URI."""

    key: str
    uri: str


def _key(row: dict[str, Any]) -> str:
    return f"{row['label']} (tuned)" if row["tuned"] else str(row["label"])


def scores(doc: dict[str, Any]) -> tuple[list[str], dict[str, dict[str, list[float]]]]:
    """The scenarios, and each row key's normalised score per metric and scenario (in [0, 1]).

    A key without a row in a scenario (a tuned label only some scenarios ran) scores 0 there.
    """
    scenarios = [str(entry["name"]) for entry in doc["suite"]]
    keys = list(dict.fromkeys(_key(r) for r in doc["rows"]))
    out = {k: {m: [0.0] * len(scenarios) for m, _, _ in RADAR_METRICS} for k in keys}
    for i, name in enumerate(scenarios):
        rows = [r for r in doc["rows"] if r["scenario"] == name]
        for metric, _, _ in RADAR_METRICS:
            if metric == "completed":
                for r in rows:
                    out[_key(r)][metric][i] = r["completed"] / r["seeds"] if r["seeds"] else 0.0
                continue
            values = [r[metric] for r in rows if r.get(metric) is not None]
            best = min(values) if values else None
            for r in rows:
                v = r.get(metric)
                if v is None or best is None:
                    continue
                out[_key(r)][metric][i] = 1.0 if v <= best or v <= 0 else best / v
    return scenarios, out


def radar_png(scenarios: list[str], score: dict[str, list[float]], title: str) -> bytes:
    """The PNG of one key's radar: a spoke per scenario, a closed line per metric (:func:`scores`)."""
    n = len(scenarios)
    angles = [2 * math.pi * i / n for i in range(n)]
    fig = Figure(figsize=(3.6, 3.6), dpi=100)
    FigureCanvasAgg(fig)
    ax: Any = fig.add_subplot(projection="polar")  # a PolarAxes
    ax.set_theta_offset(math.pi / 2)
    ax.set_theta_direction(-1)
    for metric, legend, colour in RADAR_METRICS:
        values = score[metric]
        ax.plot([*angles, angles[0]], [*values, values[0]], color=colour, linewidth=1.5, label=legend)
        ax.fill([*angles, angles[0]], [*values, values[0]], color=colour, alpha=0.08)
    ax.set_ylim(0.0, 1.0)
    ax.set_yticks([0.25, 0.5, 0.75, 1.0])
    ax.set_yticklabels(["", "0.5", "", "1"], fontsize=6)
    ax.set_xticks(angles)
    ax.set_xticklabels(scenarios, fontsize=6)
    ax.set_title(title, fontsize=9)
    fig.legend(loc="lower center", ncol=3, fontsize=6, frameon=False)
    fig.subplots_adjust(left=0.12, right=0.88, top=0.86, bottom=0.16)
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", metadata={"Software": None})
    return buffer.getvalue()


def radar_figures(doc: dict[str, Any]) -> list[Radar]:
    """Every row key's radar, in the order the rows first name them; none under :data:`MIN_SCENARIOS`."""
    scenarios, all_scores = scores(doc)
    if len(scenarios) < MIN_SCENARIOS:
        return []
    out = []
    for key, score in all_scores.items():
        data = radar_png(scenarios, score, key)
        out.append(Radar(key, "data:image/png;base64," + base64.b64encode(data).decode("ascii")))
    return out
