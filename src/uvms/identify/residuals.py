"""Replay one log on a machine and compare its base attitude with the measured one.

For each :class:`~uvms.identify.logs.AttitudeLog`, :func:`run_log` replays the log's joints
(:func:`uvms.simulation.prescribed.replay`) after a settle with the joints held at their first
sample, from the measured static start attitude (or level), and samples the simulated φ, θ at the
measured times: the residual is ``w_θ (θ_sim − θ_meas)`` and ``w_φ (φ_sim − φ_meas)`` [deg] at every
compared sample, pitch rows first.

A run that diverges keeps what it computed; the rest of its samples get :data:`DIVERGED_RESIDUAL`
(a large, constant residual, so the search turns away from that corner without a NaN).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from uvms.errors import SimulationDiverged
from uvms.identify.logs import AttitudeLog, static_window
from uvms.models import ModelSpec
from uvms.simulation.prescribed import JointSpeedWarning, ReplayResult, initial_pose, replay

__all__ = ["DIVERGED_RESIDUAL", "LogErrors", "LogRun", "ReplaySettings", "errors", "run_log"]

Array = npt.NDArray[np.float64]

DIVERGED_RESIDUAL = 90.0
"""Residual [deg] of every sample a diverged replay did not reach."""


@dataclass(frozen=True)
class ReplaySettings:
    """How each log is replayed and weighed.

    ``dt`` the RK4 step [s]; ``settle`` the seconds with the joints held before the log [s] (the
    Hinsdale pack and Kolano's simulator: 10 s); ``hold`` base coordinates held (default none: the
    base is free in all six, as the real vehicle was); ``start`` the base's attitude when the settle
    begins, ``"measured"`` (the log's static start φ, θ: a right model then starts at rest) or
    ``"level"``; ``pitch_weight``, ``roll_weight`` the residual's weights [1/deg]; ``weighting``
    ``"sample"`` (every sample counts once: the covariance's assumption) or ``"log"`` (each log
    counts once: samples weighed by ``1/√n_log``, so long logs do not dominate).
    """

    dt: float = 0.01
    settle: float = 10.0
    hold: tuple[str, ...] = ()
    start: Literal["measured", "level"] = "measured"
    pitch_weight: float = 1.0
    roll_weight: float = 1.0
    weighting: Literal["sample", "log"] = "sample"

    def __post_init__(self) -> None:
        object.__setattr__(self, "hold", tuple(self.hold))
        for name, low in (("dt", 0.0), ("settle", None), ("pitch_weight", None), ("roll_weight", None)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ValueError(f"{name} = {v!r}: must be a finite number")
            if (low is not None and v <= low) or v < 0:
                raise ValueError(f"{name} = {v!r}: must be {'> 0' if low is not None else '>= 0'}")
            object.__setattr__(self, name, float(v))
        if self.pitch_weight == 0 and self.roll_weight == 0:
            raise ValueError("pitch_weight = roll_weight = 0: at least one must be > 0")
        if self.start not in ("measured", "level"):
            raise ValueError(f"start = {self.start!r}: must be 'measured' or 'level'")
        if self.weighting not in ("sample", "log"):
            raise ValueError(f"weighting = {self.weighting!r}: must be 'sample' or 'log'")


@dataclass(frozen=True)
class LogRun:
    """One replayed log at the compared samples: ``t`` [s], simulated and measured φ, θ [deg]."""

    name: str
    t: Array
    roll: Array
    pitch: Array
    roll_measured: Array
    pitch_measured: Array
    status: str
    max_speed_ratio: float | None = None
    """The largest ``|q̇_j| / velocity_j`` of the replayed joints (None: none rated)."""

    def residual(self, settings: ReplaySettings) -> Array:
        """``[w_θ (θ − θ_meas); w_φ (φ − φ_meas)]`` [deg × weight], scaled as ``settings.weighting`` says."""
        r = np.concatenate(
            [
                settings.pitch_weight * (self.pitch - self.pitch_measured),
                settings.roll_weight * (self.roll - self.roll_measured),
            ]
        )
        if settings.weighting == "log":
            r /= math.sqrt(self.t.size)
        return r


def _sampled(result: ReplayResult, t: Array) -> tuple[Array, Array, int]:
    """Simulated φ, θ at ``t`` (linear between log rows); samples past the run's end are counted."""
    reached = int(np.count_nonzero(t <= result.t[-1] + 1e-9))
    roll = np.full(t.size, np.nan)
    pitch = np.full(t.size, np.nan)
    roll[:reached] = np.interp(t[:reached], result.t, result.roll)
    pitch[:reached] = np.interp(t[:reached], result.t, result.pitch)
    return roll, pitch, reached


def run_log(spec: ModelSpec, log: AttitudeLog, settings: ReplaySettings) -> LogRun:
    """Replay ``log`` on ``spec`` (see the module's docstring)."""
    keep = log.compared()
    t = log.t[keep]
    roll_m, pitch_m = log.roll[keep], log.pitch[keep]
    if settings.start == "measured":
        rpy = (static_window(t, roll_m, end=False), static_window(t, pitch_m, end=False), 0.0)
    else:
        rpy = (0.0, 0.0, 0.0)
    q0 = initial_pose(spec, rpy_deg=rpy)
    status = "completed"
    try:
        with warnings.catch_warnings():  # the log's speed is reported once, by identify()
            warnings.simplefilter("ignore", JointSpeedWarning)
            result = replay(
                spec, log.trajectory, t_start=float(t[0]), t_end=float(t[-1]), dt=settings.dt,
                settle=settings.settle, hold=settings.hold, q0=q0,
            )  # fmt: skip
    except SimulationDiverged as exc:
        result = exc.result
        status = "diverged"
    roll, pitch, reached = _sampled(result, t)
    if reached < t.size:
        status = "diverged"
        roll[reached:] = roll_m[reached:] + DIVERGED_RESIDUAL
        pitch[reached:] = pitch_m[reached:] + DIVERGED_RESIDUAL
    return LogRun(log.name, t, roll, pitch, roll_m, pitch_m, status, result.max_speed_ratio)


@dataclass(frozen=True)
class LogErrors:
    """A log's errors [deg]: RMSE of θ and φ, and the static θ at the start and end (simulated, measured)."""

    name: str
    pitch_rmse: float
    roll_rmse: float
    pitch_start: float
    pitch_end: float
    pitch_start_measured: float
    pitch_end_measured: float
    status: str

    @property
    def dpitch(self) -> float:
        """Simulated start-to-end change of the static pitch [deg]."""
        return self.pitch_end - self.pitch_start

    @property
    def dpitch_measured(self) -> float:
        """Measured start-to-end change of the static pitch [deg]."""
        return self.pitch_end_measured - self.pitch_start_measured

    def to_dict(self) -> dict[str, float | str]:
        """Plain numbers by name, the changes included."""
        return {
            "name": self.name,
            "pitch_rmse_deg": self.pitch_rmse,
            "roll_rmse_deg": self.roll_rmse,
            "pitch_start_deg": self.pitch_start,
            "pitch_end_deg": self.pitch_end,
            "pitch_start_measured_deg": self.pitch_start_measured,
            "pitch_end_measured_deg": self.pitch_end_measured,
            "dpitch_deg": self.dpitch,
            "dpitch_measured_deg": self.dpitch_measured,
            "status": self.status,
        }


def errors(run: LogRun) -> LogErrors:
    """The RMSEs and static attitudes of one replayed log (static: medians over the ends' 1.5 s)."""

    def rmse(a: Array, b: Array) -> float:
        return float(np.sqrt(np.mean((a - b) ** 2)))

    t = run.t
    return LogErrors(
        run.name,
        rmse(run.pitch, run.pitch_measured),
        rmse(run.roll, run.roll_measured),
        static_window(t, run.pitch, end=False),
        static_window(t, run.pitch, end=True),
        static_window(t, run.pitch_measured, end=False),
        static_window(t, run.pitch_measured, end=True),
        run.status,
    )
