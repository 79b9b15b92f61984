"""What the report shows of a run's metrics: a column for each, with its header and display factor.

:data:`COLUMNS` is every metric a run's row may have (the paper's loop's and the general loop's), in
the order shown, in two groups: ``tracking`` (the error) and ``effort`` (what it cost and what the
machine did). A column appears on the page when any row has a number for it, so a comparison of
either loop shows the metrics it holds; a number no column names gets one under its key
(:func:`unknown_columns`). :data:`TABLE1_KEYS` are Table 1's; the sweep's summary tables take their
medians from :data:`SWEEP_TRACKING` and :data:`SWEEP_EFFORT`, those the sweep's runs have.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from uvms.report.cells import number
from uvms.sweeps.summary import EFFORT

__all__ = [
    "COLUMNS",
    "EFFORT_HEADERS",
    "SWEEP_COLUMNS",
    "SWEEP_COUNTS",
    "SWEEP_EFFORT",
    "SWEEP_TRACKING",
    "TABLE1_KEYS",
    "Column",
    "unknown_columns",
]

AXES = ("x", "y")
TABLE1_KEYS = tuple(f"{name}_{axis}" for name in ("l2", "max") for axis in AXES)
"""The keys of Table 1 (with ``rms_x``, ``rms_y``) that a row has only there: its section appears
when a row has one of them."""


@dataclass(frozen=True)
class Column:
    """A metric's column: its row key, header, display factor and significant digits."""

    key: str
    header: str
    factor: float = 1.0
    digits: int = 4
    group: str = "tracking"
    """``tracking`` (the error) or ``effort`` (what it cost, what the machine did)."""


def _axes(key: str, header: str, factor: float = 1.0, group: str = "tracking") -> tuple[Column, ...]:
    return tuple(Column(f"{key}_{a}", header.format(a), factor, 4, group) for a in ("x", "y", "z"))


COLUMNS: tuple[Column, ...] = (
    Column("rms", "RMS ‖e‖ [mm]", 1e3),
    *_axes("rms", "RMS {} [mm]", 1e3),
    Column("e_max", "max ‖e‖ [mm]", 1e3),
    Column("rms_orientation_deg", "RMS θ [°]"),
    Column("max_orientation_deg", "max θ [°]"),
    *_axes("l2", "L2 {} [m √s]"),
    *_axes("max", "max |e {}| [mm]", 1e3),
    *_axes("iae", "IAE {} [m s]"),
    *_axes("rms_meas", "RMS measured {} [mm]", 1e3),
    *_axes("l2_meas", "L2 measured {} [m √s]"),
    *_axes("max_meas", "max measured |e {}| [mm]", 1e3),
    *_axes("reach_time", "reaching {} [s]"),
    *_axes("settle_time", "settling {} [s]"),
    *_axes("observer_rms", "RMS τ̃ {} [N]"),
    Column("control_energy", "energy [N² s]", group="effort"),
    Column("peak_tau", "peak ‖τ‖ [N]", group="effort"),
    Column("tau_rms", "RMS ‖τ‖ [N]", group="effort"),
    Column("hf_share", "HF share [-]", group="effort"),
    Column("chattering", "TV [N/s]", group="effort"),
    Column("thrust_energy", "∫ΣT² [N² s]", group="effort"),
    Column("saturation_share", "at a thrust limit [%]", 100.0, 3, "effort"),
    Column("effort_saturation_share", "τ at a limit [%]", 100.0, 3, "effort"),
    Column("force_gap", "max ‖τ − τ_cmd‖ [N]", 1.0, 3, "effort"),
    Column("max_roll_pitch_deg", "max roll/pitch [°]", 1.0, 3, "effort"),
    Column("max_posture_deviation_deg", "max posture change [°]", 1.0, 3, "effort"),
    Column("max_joint_speed_ratio", "max q̇ / rated", 1.0, 3, "effort"),
    Column("overspeed_share", "over rated [%]", 100.0, 3, "effort"),
)
"""Every metric a run's row may have, in the order shown: a column appears when any row has it. A
number of a row that none of these (nor Table 1) names gets a column under its key (:func:`_unknown`)."""

EFFORT_HEADERS = {c.key: c.header for c in COLUMNS if c.key in EFFORT}
"""The header of each effort metric (:data:`uvms.sweeps.summary.EFFORT`; docs/metrics.md)."""

SWEEP_TRACKING = ("rms", "rms_x", "rms_y", "rms_z")
"""The medians of a sweep's first summary table, those its runs have."""
SWEEP_EFFORT = (
    *EFFORT,
    "thrust_energy",
    "saturation_share",
    "max_roll_pitch_deg",
    "max_posture_deviation_deg",
    "max_joint_speed_ratio",
)
"""The medians of a sweep's second summary table, those its runs have."""
SWEEP_COUNTS = ("saturated",)
"""Flags a sweep's runs may carry, counted per grid point beside the diverged runs."""

SWEEP_COLUMNS = {c.key: c for c in COLUMNS if c.key in SWEEP_TRACKING + SWEEP_EFFORT}
"""The header and display factor of each median of a sweep's summary: those of the runs' tables."""


def unknown_columns(rows: Sequence[Mapping[str, Any]]) -> list[Column]:
    """A column, under its key, for each number of the rows that no table of the page knows.

    So a metric the loop measures after this page was written is shown, not dropped.
    """
    known = {c.key for c in COLUMNS} | set(TABLE1_KEYS) | {"seed"}
    keys = dict.fromkeys(
        k
        for r in rows
        for k, v in r.items()
        if k not in known and not k.startswith("paper_") and number(v) is not None
    )
    return [Column(k, k, group="effort") for k in keys]
