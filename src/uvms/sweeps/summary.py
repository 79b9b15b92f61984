"""The one summary of a sweep: per grid point and label, the median and 5-95 % band of each metric.

A diverged run's metrics cover only the part it ran, so they are not comparable with those of a
completed run: diverged runs are **excluded** from the medians and bands and **counted** beside them
(``diverged``). A point where every run diverged has no median (NaN in Python, ``null`` in JSON).
The command line's table, its ``--json`` and the HTML report all show this summary.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = [
    "BAND",
    "EFFORT",
    "METRICS",
    "METRIC_SETS",
    "SPATIAL_HEADLINE",
    "SPATIAL_METRICS",
    "SUMMARY_METRICS",
    "SWEEP_METRICS",
    "MetricSet",
    "spatial_summary",
    "summarise",
    "summary",
]

BAND = (0.05, 0.95)
"""The quantiles of the band: 5 % and 95 % (linear between order statistics, as ``numpy.quantile``)."""

EFFORT = ("iae_x", "iae_y", "control_energy", "peak_tau", "hf_share", "chattering")
"""The effort, chattering and integral-error metrics of the summary (docs/metrics.md)."""
METRICS = ("rms_x", "rms_y", *EFFORT)
"""The planar task's tracking, effort, chattering and integral-error metrics (in :data:`SUMMARY_METRICS`)."""
SPATIAL_METRICS = (
    "rms",
    "rms_x",
    "rms_y",
    "rms_z",
    "e_max",
    "thrust_energy",
    "saturation_share",
    "chattering",
    "tau_rms",
    "max_roll_pitch_deg",
    "max_posture_deviation_deg",
    "max_joint_speed_ratio",
    "overspeed_share",
)
"""The error norm, the thrust, the attitude, the posture and the joints' speeds (a part of
:data:`SUMMARY_METRICS`)."""
SPATIAL_HEADLINE = ("rms", "thrust_energy", "max_roll_pitch_deg")
"""The metrics each summary row also carries under their own name (their median), where it has them."""
SUMMARY_METRICS = tuple(dict.fromkeys((*METRICS, "iae_z", *SPATIAL_METRICS)))
"""Every metric a sweep's summary holds where its runs have it (the union of :data:`METRICS` and
:data:`SPATIAL_METRICS`): tracking (``rms_z`` and ``iae_z`` on a 3-D task), effort and chattering,
the thrust with thrusters, the attitude on a free base, the joints' speeds on a model with rated
joints (docs/metrics.md)."""


def summarise(
    table: Any,
    fields: Sequence[str],
    metrics: Sequence[str] = ("rms_x", "rms_y"),
    counts: Sequence[str] = (),
) -> list[dict[str, Any]]:
    """One row per grid point and label of a sweep's ``runs`` table (a ``pandas.DataFrame``).

    Each row holds the swept ``fields``' values, ``label``, ``runs`` (how many), ``completed``,
    ``diverged``, and for each of ``metrics`` its ``_median``, ``_p05`` and ``_p95`` over the
    completed runs (NaN where none completed); for each of ``counts`` (a column of booleans) how
    many of the group's runs it flags. Rows keep the table's order of first appearance.
    """
    keys = [*fields, "label"]
    rows = []
    for values, group in table.groupby(keys, sort=False):
        values = values if isinstance(values, tuple) else (values,)
        row: dict[str, Any] = dict(zip(keys, values, strict=True))
        completed = group["completed"].to_numpy(dtype=bool)
        row.update(runs=int(completed.size), completed=int(completed.sum()), diverged=int((~completed).sum()))
        row.update({name: int(group[name].to_numpy(dtype=bool).sum()) for name in counts})
        for name in metrics:
            kept = group[name].to_numpy(dtype=np.float64)[completed]
            if kept.size:
                low, mid, high = np.quantile(kept, (BAND[0], 0.5, BAND[1]))
            else:
                low = mid = high = float("nan")
            row.update({f"{name}_median": float(mid), f"{name}_p05": float(low), f"{name}_p95": float(high)})
        rows.append(row)
    return rows


@dataclass(frozen=True)
class MetricSet:
    """What a sweep's summary holds for the runs of one loop: its metrics, flags and headline.

    ``metrics`` are summarised where the runs table has them (``rms_z`` only on a 3-D task, the
    joint speeds only on a machine with rated joints); ``counts`` are columns of booleans counted
    per row; each of ``headline`` is also carried under its own name (its median).
    """

    metrics: tuple[str, ...]
    counts: tuple[str, ...] = ()
    headline: tuple[str, ...] = ()


SWEEP_METRICS = MetricSet(SUMMARY_METRICS, ("saturated",), SPATIAL_HEADLINE)
"""The one summary of every sweep, whatever its machine: :data:`SUMMARY_METRICS` where the runs
table has them, the saturated runs counted where it has thrusters (more than the scenario's
``thrusters.saturation_warning`` share of their time at a thrust limit)."""
METRIC_SETS: dict[str, MetricSet] = {"paper": SWEEP_METRICS, "spatial": SWEEP_METRICS}
"""The summary of a sweep of each stored kind (:data:`uvms.sweeps.spec.SCENARIOS`): the one set."""


def summary(table: Any, fields: Sequence[str], kind: str = "paper") -> list[dict[str, Any]]:
    """:func:`summarise` of a sweep with :data:`SWEEP_METRICS`, those its runs table has: the one summary.

    What ``uvms sweep`` prints and its ``--json`` holds. ``kind``, the sweep's stored kind, must be one
    of :data:`METRIC_SETS`; every kind has the one set.
    """
    chosen = METRIC_SETS[kind]
    metrics = [name for name in chosen.metrics if name in table.columns]
    counts = [name for name in chosen.counts if name in table.columns]  # saturated: with thrusters
    rows = summarise(table, fields, metrics, counts=counts)
    for row in rows:
        row.update({name: row[f"{name}_median"] for name in chosen.headline if name in metrics})
    return rows


def spatial_summary(table: Any, fields: Sequence[str]) -> list[dict[str, Any]]:
    """:func:`summary` of a spatial sweep (a thin alias)."""
    return summary(table, fields, "spatial")
