"""The logs an identification fits: the joints' motion to replay and the base's measured attitude.

An :class:`AttitudeLog` is one run of the real machine: a :class:`JointTrajectory` of its
prescribed joints, and the base's roll φ and pitch θ as measured [deg], on the log's own clock, in
the model's convention (Fossen ZYX angles of the body frame in the earth frame; NED/FRD for the
shipped models). A log whose sensor uses another convention is brought to it by a scale per
channel (the Hinsdale pack's pitch is nose-down positive, so its ``pitch_scale`` is -1).

:func:`read_attitude_log` reads CSV and Parquet files: the joints with
:func:`uvms.logs.read_joint_log` (the reader of ``uvms replay``), the attitude columns beside them.
Every problem is one line naming the file, the column and the rule, before any work starts.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from uvms.simulation.joint_trajectory import JointTrajectory

__all__ = ["AttitudeLog", "read_attitude_log", "static_window"]

Array = npt.NDArray[np.float64]

STATIC_WINDOW = 1.5
"""Seconds at each end of a log over which the static attitude is the median (the pack's window)."""


@dataclass(frozen=True)
class AttitudeLog:
    """One logged run: the joints to replay and the base attitude to compare with.

    ``t`` [s] the measured samples' times, ``roll``, ``pitch`` [deg] the measured φ, θ at them (the
    model's convention); ``trajectory`` the prescribed joints' motion on the same clock. Only the
    samples in ``[trajectory.t_start, trajectory.t_end]`` are compared.
    """

    name: str
    trajectory: JointTrajectory
    t: Array
    roll: Array
    pitch: Array

    def __post_init__(self) -> None:
        for name in ("t", "roll", "pitch"):
            object.__setattr__(self, name, np.asarray(getattr(self, name), dtype=np.float64))
        if not (
            self.t.ndim == 1 and self.t.shape == self.roll.shape == self.pitch.shape and self.t.size >= 2
        ):
            raise ValueError(f"log {self.name!r}: t, roll and pitch must be 1-D of one length (>= 2)")
        for name in ("t", "roll", "pitch"):
            bad = int(np.count_nonzero(~np.isfinite(getattr(self, name))))
            if bad:
                raise ValueError(
                    f"log {self.name!r}: {name} has {bad} values that are not finite; must be finite"
                )
        if np.any(np.diff(self.t) <= 0):
            raise ValueError(f"log {self.name!r}: t does not increase; time must increase strictly")

    @property
    def span(self) -> tuple[float, float]:
        """The part of the log replayed and compared [s]: the measured samples within the trajectory."""
        inside = self.t[(self.t >= self.trajectory.t_start) & (self.t <= self.trajectory.t_end)]
        return float(inside[0]), float(inside[-1])

    def compared(self) -> npt.NDArray[np.bool_]:
        """Which samples are compared: those within :attr:`span`."""
        a, b = self.span
        return (self.t >= a) & (self.t <= b)


def static_window(t: Array, x: Array, end: bool, window: float = STATIC_WINDOW) -> float:
    """The median of ``x`` over the first (``end=False``) or last ``window`` seconds of ``t``."""
    sel = t >= t[-1] - window if end else t <= t[0] + window
    return float(np.median(x[sel]))


def read_attitude_log(
    path: str | Path,
    joints: Mapping[str, str],
    *,
    offset: Mapping[str, float] | None = None,
    scale: Mapping[str, float] | None = None,
    time: str = "t",
    roll: str = "roll_deg",
    pitch: str = "pitch_deg",
    roll_scale: float = 1.0,
    pitch_scale: float = 1.0,
    smoothing: Any = "smooth",
    name: str | None = None,
) -> AttitudeLog:
    """Read one CSV or Parquet log.

    Parameters
    ----------
    path
        The file (``.csv`` or ``.parquet``).
    joints
        Model joint (its child body's name) → column.
    offset, scale
        Per joint: ``q = scale * column + offset`` [rad or m] (default 1 and 0).
    time, roll, pitch
        The columns of t [s] and of the measured φ, θ [deg].
    roll_scale, pitch_scale
        Factors bringing the measured angles to the model's convention (±1).
    smoothing
        The joints' spline (:class:`JointTrajectory`'s ``smoothing``).
    name
        The log's name; default the file's stem.
    """
    import pandas as pd

    from uvms.logs import read_joint_log

    path = Path(path)
    joint_log = read_joint_log(path, joints, time=time, offset=offset, scale=scale)  # checks the joints
    if path.suffix.lower() not in (".csv", ".parquet", ".pq"):
        raise ValueError(f"{path}: the measured attitude is read from tables only (.csv, .parquet)")
    frame = pd.read_parquet(path) if path.suffix.lower() != ".csv" else pd.read_csv(path)
    for col in (roll, pitch):
        if col not in frame.columns:
            raise ValueError(f"{path}: no column {col!r}; columns: {', '.join(map(str, frame.columns))}")
    angles = {}
    for channel, col, factor in (("roll", roll, roll_scale), ("pitch", pitch, pitch_scale)):
        values = pd.to_numeric(frame[col], errors="coerce").to_numpy(dtype=np.float64, na_value=np.nan)
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            raise ValueError(
                f"{path}: column {col!r} ({channel}): {bad.size} missing or not finite values "
                f"(first at row {bad[0]}); the compared attitude must be complete"
            )
        angles[channel] = factor * values
    return AttitudeLog(
        name or path.stem, joint_log.trajectory(smoothing), joint_log.t, angles["roll"], angles["pitch"]
    )
