"""The paper's comparison: CSMC, NTSMC and NFTSMC + disturbance observer on one scenario and seed.

Every label runs with the same seed, so with the same nominal-model error and the same noise.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from uvms.errors import SimulationInterrupted
from uvms.observers import DOGains
from uvms.paper import TABLE1
from uvms.scenario import Scenario
from uvms.simulation.closed_loop import PAPER_LABELS, Result, parse_label, simulate

ROW_METRICS = (
    "rms_x",
    "rms_y",
    "l2_x",
    "l2_y",
    "max_x",
    "max_y",
    "iae_x",
    "iae_y",
    "rms_meas_x",
    "rms_meas_y",
    "control_energy",
    "peak_tau",
    "hf_share",
    "chattering",
    "reach_time_x",
    "reach_time_y",
    "settle_time_x",
    "settle_time_y",
    "observer_rms_x",
    "observer_rms_y",
)


@dataclass(frozen=True)
class Comparison:
    """The runs of a comparison, in label order."""

    results: tuple[Result, ...]

    def rows(self) -> list[dict[str, Any]]:
        """Table 1 rows: label, controller, observer, our metrics, the paper's where it has them."""
        rows = []
        for r in self.results:
            metrics = r.metrics.to_dict()
            row: dict[str, Any] = {
                "label": r.label,
                "controller": r.spec.controller,
                "observer": r.spec.observer,
            }
            row.update({name: metrics[name] for name in ROW_METRICS})
            row["seed"] = r.spec.seed
            row["completed"] = r.completed
            paper = TABLE1.get(r.label, {})
            row.update({f"paper_{k}": v for k, v in paper.items()})
            rows.append(row)
        return rows


def compare(
    scenario: Scenario,
    labels: Sequence[str] = PAPER_LABELS,
    *,
    seed: int = 0,
    gains: dict[str, Any] | None = None,
    observer_gains: DOGains | None = None,
    progress: Callable[[str], None] | None = None,
) -> Comparison:
    """Run each label on ``scenario`` with ``seed``; ``gains`` maps a controller key to its gains.

    ``observer_gains`` are used by the labels with the disturbance observer (default: ``DOGains()``).

    All labels are checked before the first run. ``progress(label)`` is called after each run. On
    Ctrl-C the :class:`~uvms.errors.SimulationInterrupted` carries the finished runs (``finished``)
    as well as the interrupted one's partial result.
    """
    if not labels:
        raise ValueError("labels: give at least one label to compare")
    for label in labels:
        parse_label(label)
    gains = gains or {}
    results = []
    for label in labels:
        controller, observer = parse_label(label)
        obs = observer_gains if observer == "do" else None
        try:
            results.append(
                simulate(scenario, label, seed=seed, gains=gains.get(controller), observer_gains=obs)
            )
        except SimulationInterrupted as exc:
            exc.finished = tuple(results)  # what had finished is kept
            raise
        if progress is not None:
            progress(label)
    return Comparison(tuple(results))
