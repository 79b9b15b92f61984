"""A tuning study's trade-off: RMS tracking error against control energy of every trial, per label.

One panel per label, on shared axes (log-log), so that the labels compare at a glance: each trial
of the search on the training seeds (filled: within the budget; hollow: over it or diverged), the
chosen trial (a star), the base gains (trial 0, a square), the control-energy limit (a dashed
line) and the label's Pareto front over its feasible trials (a step line).
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from uvms.plots.style import colours, display_name, save
from uvms.tune.result import load_tune

__all__ = ["pareto", "tune_run_set", "write_pareto"]


def _front(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """The points not beaten on both coordinates (lower energy and lower RMS), by energy."""
    front: list[tuple[float, float]] = []
    for energy, rms in sorted(points):
        if not front or rms < front[-1][1]:
            front.append((energy, rms))
    return front


def pareto(result: dict[str, Any]) -> Figure:
    """The figure of a study's outcome (``tune.json``'s content, :func:`uvms.tune.load_tune`).

    RMS in mm against control energy ∫‖τ‖² dt in N² s, both means over the training seeds.
    """
    labels = list(result["labels"])
    palette = colours(labels)
    fig = Figure(figsize=(4.2 * len(labels), 4.0), layout="constrained")
    axes = fig.subplots(1, len(labels), sharex=True, sharey=True, squeeze=False)[0]
    limit = result["budget"]["limits"].get("control_energy")
    for ax, label in zip(axes, labels, strict=True):
        entry = result["labels"][label]
        colour = palette[label]
        trials = [
            t for t in entry["trials"] if _finite(t["rms"]) and _finite(t["control_energy"]) and t["rms"] > 0
        ]
        for ok, marker in ((True, "o"), (False, "o")):
            xs = [t["control_energy"] for t in trials if t["feasible"] is ok]
            ys = [1e3 * t["rms"] for t in trials if t["feasible"] is ok]
            face = colour if ok else "none"
            name = "within budget" if ok else "over budget or diverged"
            ax.scatter(xs, ys, marker=marker, s=22, facecolors=face, edgecolors=colour, label=name)
        front = _front([(t["control_energy"], t["rms"]) for t in trials if t["feasible"]])
        if front:
            ax.step([e for e, _ in front], [1e3 * r for _, r in front], where="post", color=colour, lw=1.0)
        by_number = {t["number"]: t for t in trials}
        for number, marker, name in ((0, "s", "default gains"), (entry["trial"], "*", "chosen")):
            t = by_number.get(number)
            if t is not None:
                ax.scatter(
                    [t["control_energy"]],
                    [1e3 * t["rms"]],
                    marker=marker,
                    s=110,
                    color="black",
                    facecolors="none" if marker == "s" else "black",
                    label=name,
                    zorder=4,
                )
        if limit is not None:
            ax.axvline(limit, color="0.4", linestyle="--", linewidth=1.0, label="energy limit")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(display_name(label))
        ax.set_xlabel(r"control energy $\int \|\tau\|^2 dt$ [N$^2$ s], training mean")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("RMS error [mm], training mean")
    handles, texts = axes[0].get_legend_handles_labels()
    fig.legend(handles, texts, loc="outside lower center", ncols=len(texts), frameon=False)
    return fig


def _finite(value: Any) -> bool:
    return isinstance(value, int | float) and math.isfinite(value)


def tune_run_set(result: dict[str, Any]) -> str:
    """The fingerprint of a study's trials (what the figure draws), written into the figure's files.

    The report embeds ``pareto.png`` only if its fingerprint is that of the ``tune.json`` it shows.
    """
    text = json.dumps(result["labels"], sort_keys=True, allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def write_pareto(folder: str | Path) -> list[Path]:
    """Draw the Pareto figure of the study in ``folder`` into ``folder/pareto.png`` (and ``.svg``)."""
    folder = Path(folder)
    result = load_tune(folder)
    return save(pareto(result), folder / "pareto", tune_run_set(result))
