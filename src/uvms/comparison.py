"""The comparisons: the paper's (planar, Table 1) and the spatial scenario's, each on one seed.

Every label runs with the same seed, so with the same nominal-model error and the same noise.
Each row of either carries ``rms`` (the RMS of the norm of the task error [m]) and ``completed``;
the spatial rows also ``thrust_energy`` (``∫ Σ T_i² dt`` [N² s]), ``max_roll_pitch_deg`` and
``max_posture_deviation_deg`` (the joints' largest excursion from their posture), which the planar
system has no counterpart of (no thrusters, no roll or pitch), so its rows leave them
out.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from uvms.errors import SimulationInterrupted
from uvms.observers import DOGains
from uvms.paper import TABLE1
from uvms.scenario import Scenario
from uvms.simulation.closed_loop import PAPER_LABELS, Result, parse_label, simulate

if TYPE_CHECKING:
    from uvms.scenario import SpatialScenario
    from uvms.simulation.spatial import SpatialResult

SPATIAL_LABELS = ("csmc", "ntsmc", "nftsmc", "nftsmc+do", "ctc")
"""The labels ``uvms compare --scenario spatial`` runs by default: every controller, and NFTSMC with
the observer."""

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
            row["rms"] = math.hypot(metrics["rms_x"], metrics["rms_y"])  # sqrt(mean(e_x² + e_y²))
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


SPATIAL_ROW_METRICS = (
    "rms",
    "e_max",
    "thrust_energy",
    "max_roll_pitch_deg",
    "saturation_share",
    "saturated",
    "effort_saturation_share",
    "chattering",
    "tau_rms",
    "force_gap",
    "max_posture_deviation_deg",
)


@dataclass(frozen=True)
class SpatialComparison:
    """The runs of a spatial comparison, in label order."""

    results: tuple[SpatialResult, ...]

    def rows(self) -> list[dict[str, Any]]:
        """One row per label: the metrics of :class:`~uvms.simulation.spatial.SpatialMetrics`.

        ``rms_x``, ``rms_y`` (and ``rms_z`` for a position task) are the per-axis RMS errors; a pose
        task (m = 6) adds ``rms_orientation_deg`` and ``max_orientation_deg`` [deg], ``rms`` staying
        the position's [m]; a model whose joints have rated speeds adds ``max_joint_speed_ratio``,
        ``overspeed_share`` and ``fastest_joint``.
        """
        from uvms.simulation.spatial import union_keys

        rows = []
        for r in self.results:
            metrics = r.metrics.to_dict()
            row: dict[str, Any] = {
                "label": r.label,
                "controller": r.run.controller,
                "observer": r.run.observer,
            }
            row.update({name: metrics[name] for name in SPATIAL_ROW_METRICS})
            row.update({f"rms_{axis}": value for axis, value in zip("xyz", r.metrics.rms_axes, strict=False)})
            if r.metrics.rms_orientation_deg is not None:  # a pose task (m = 6): the orientation apart
                row["rms_orientation_deg"] = r.metrics.rms_orientation_deg
                row["max_orientation_deg"] = r.metrics.max_orientation_deg
            if r.metrics.max_joint_speed_ratio is not None:  # a model with rated joint speeds
                row["max_joint_speed_ratio"] = r.metrics.max_joint_speed_ratio
                row["overspeed_share"] = r.metrics.overspeed_share
                row["fastest_joint"] = r.metrics.fastest_joint
            row.update({k: metrics[k] for k in union_keys(r.run.scenario.task_dim)})
            row["seed"] = r.run.seed
            row["completed"] = r.completed
            rows.append(row)
        return rows


def compare_spatial(
    scenario: SpatialScenario,
    labels: Sequence[str] = SPATIAL_LABELS,
    *,
    seed: int = 0,
    gains: Mapping[str, Mapping[str, Any]] | None = None,
    progress: Callable[[str], None] | None = None,
    observer_gamma: float | Sequence[float] | None = None,
    observer_gain: str | None = None,
) -> SpatialComparison:
    """Run each label on the spatial ``scenario`` with ``seed``; ``gains`` maps a controller key to its gains.

    ``observer_gamma`` is the observer's gain for the labels with one and ``observer_gain`` its
    form (default: the spatial ones; :func:`~uvms.simulation.spatial.resolve_spatial`).

    All labels are resolved (checked) before the first run. ``progress(label)`` is called after each
    run. On Ctrl-C the :class:`~uvms.errors.SimulationInterrupted` carries the finished runs
    (``finished``) as well as the interrupted one's partial result.
    """
    from uvms.simulation.spatial import resolve_spatial, run_spatial

    if not labels:
        raise ValueError("labels: give at least one label to compare")
    gains = gains or {}
    runs = [
        resolve_spatial(
            scenario,
            label,
            seed=seed,
            gains=gains.get(parse_label(label)[0]),
            observer_gamma=observer_gamma if parse_label(label)[1] == "do" else None,
            observer_gain=observer_gain,
        )
        for label in labels
    ]
    results: list[SpatialResult] = []
    for run in runs:
        try:
            results.append(run_spatial(run))
        except SimulationInterrupted as exc:
            exc.finished = tuple(results)
            raise
        if progress is not None:
            progress(run.label)
    return SpatialComparison(tuple(results))
