"""One run's result, on every machine: :class:`Result`.

What every loop gives back, a single run's (:func:`uvms.simulation.general.run_general`, the paper's
planar face :func:`uvms.simulation.closed_loop.simulate` included) and each run of a batch
(:mod:`uvms.simulation.batch`): its resolved run, the true plant's model, its decimated log, its
:class:`uvms.metrics.Metrics`, its status and its end state. The comparison (:mod:`uvms.comparison`),
the store (:mod:`uvms.io`), the sweeps, the studies and the commands read a run only through it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from uvms.metrics import Metrics, absent_measures
from uvms.simulation.log import general_frame

if TYPE_CHECKING:
    import pandas as pd

    from uvms.models import ModelSpec

__all__ = ["Result"]

Array = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Result:
    """One run, on any machine: its inputs, its decimated log and its measures.

    The log is an array of :data:`~uvms.simulation.kernel.LOG` records; the properties
    below slice it to the model's sizes, :meth:`log_frame` names its columns by the one log schema
    (:data:`uvms.simulation.log.SCHEMA`) and :meth:`column` reads one of them.
    """

    run: Any
    """The resolved run (a :class:`uvms.simulation.general.GeneralRun`, which imports this module)."""
    spec: ModelSpec
    """The true plant's model (with :attr:`q` it drives a 3-D view)."""
    log: np.ndarray = field(repr=False)
    metrics: Metrics
    status: str
    """``completed``, ``diverged`` or ``interrupted``."""
    t_end: float
    q_end: Array
    v_end: Array

    @property
    def label(self) -> str:
        """``controller`` or ``controller+observer``; a Python controller's run ``python:NAME[+observer]``.

        (:class:`uvms.simulation.simulator.PythonRun`: its :attr:`settings_from` is the compiled
        label whose settings it took.)
        """
        return str(self.run.label)

    @property
    def settings_from(self) -> str | None:
        """A Python controller's run: the compiled label whose observer and settings it took; else None."""
        value = getattr(self.run, "settings_from", None)
        return None if value is None else str(value)

    @property
    def completed(self) -> bool:
        """Whether the run reached its duration."""
        return self.status == "completed"

    # --- what everything above the simulation reads: the comparison, the store, the commands

    @property
    def controller(self) -> str:
        """The controller's registry name (a Python controller's ``python:NAME``)."""
        return str(self.run.controller)

    @property
    def observer(self) -> str:
        """The observer's registry name (``none`` without one)."""
        return str(self.run.observer)

    @property
    def seed(self) -> int:
        """The run's seed."""
        return int(self.run.seed)

    @property
    def scenario(self) -> Any:
        """The scenario the run was asked on: the run's own, or the paper's planar one it was converted from.

        (:attr:`~uvms.simulation.general.GeneralRun.source`; the loop ran ``run.scenario``, its
        :meth:`~uvms.scenario.Scenario.to_general`.)
        """
        return self.run.scenario if self.run.source is None else self.run.source.scenario

    @property
    def dq_end(self) -> Array:
        """The end velocity :attr:`v_end` by the planar result's old name."""
        return self.v_end

    def column(self, name: str) -> Array:
        """One column of the log by its schema name (:meth:`log_frame`: ``e_x``, ``tau_cmd_yaw``, ``V``).

        An old name (``tau_X``, ``dx``, ``v_u``, ``tau_hat_x``: :data:`uvms.simulation.log.ALIASES`)
        reads its quantity's column in the old unit; any other name is a ``ValueError`` naming the
        log's columns.
        """
        from uvms.simulation.log import old_name

        frame = self.log_frame()
        if name in frame.columns:
            return np.asarray(frame[name].to_numpy(), dtype=np.float64)
        renamed = old_name(name, planar=True)
        if renamed is None or renamed[0] not in frame.columns:
            raise ValueError(f"unknown log column {name!r}; known: {', '.join(map(str, frame.columns))}")
        return np.asarray(frame[renamed[0]].to_numpy() / renamed[1], dtype=np.float64)

    def measures(self) -> dict[str, Any]:
        """Every measure the machine has, by key (:meth:`uvms.metrics.Metrics.to_dict`: ``rms``, ``rms_x``).

        Not those it lacks (:func:`uvms.metrics.absent_measures`: the thrust without thrusters, the
        roll and pitch off a free base), which the run measures as 0; :attr:`metrics` holds them.
        """
        absent = absent_measures(self.run.scenario)
        return {key: value for key, value in self.metrics.to_dict().items() if key not in absent}

    def log_frame(self) -> pd.DataFrame:
        """The decimated log as a frame of schema columns (:func:`uvms.simulation.log.general_frame`)."""
        return general_frame(self)

    def description(self) -> dict[str, Any]:
        """Everything about the run but its log (``run.json``, without the package versions).

        One shape for every run (docs/results.md): ``kind`` ``"spatial"`` (the one loop's; a
        ``run.json`` without it is of an older uvms), the label and its parts, the seed, the
        machine (``model``), the controller's ``gains`` and the observer's ``observer_gains`` by
        name (a per-axis one as m numbers; a run converted from the paper's planar face, as its
        gains objects were asked) and the observer's Γ per axis, the scenario as it was asked
        (:attr:`scenario`), the earth-frame
        current, the metrics, the status and the end state; a Python controller's run also
        ``settings_from`` (:attr:`settings_from`), its label and controller being ``python:NAME``.
        """
        run = self.run
        asked: dict[str, Any] = {}
        if run.source is not None:  # a paper run: its gains objects, by name
            from uvms.controllers.base import gains_to_dict

            obs = run.source.observer_gains
            asked = {
                "gains": gains_to_dict(run.source.gains),
                "observer_gains": None if obs is None else gains_to_dict(obs),
            }
        else:
            asked = {"gains": _plain(run.gain_values), "observer_gains": _plain(run.observer_values) or None}
        return {
            "kind": "spatial",
            "label": self.label,
            "controller": run.controller,
            "observer": run.observer,
            **({} if self.settings_from is None else {"settings_from": self.settings_from}),
            "seed": run.seed,
            "model": self.spec.name,
            "observer_gamma": run.gamma.tolist(),
            **({} if run.bandwidth is None else {"observer_bandwidth": run.bandwidth.tolist()}),
            "scenario": self.scenario.to_dict(),
            "current": run.scenario.current().tolist(),
            "metrics": self.metrics.to_dict(),
            "status": self.status,
            "completed": self.completed,
            "t_end": self.t_end,
            "q_end": self.q_end.tolist(),
            "v_end": self.v_end.tolist(),
            **asked,
        }

    @property
    def nq(self) -> int:  # noqa: D102
        return int(self.q_end.size)

    @property
    def nv(self) -> int:  # noqa: D102
        return int(self.v_end.size)

    @property
    def t(self) -> Array:
        """Log times [s]."""
        return np.asarray(self.log["t"])

    @property
    def q(self) -> Array:
        """Logged true configuration, rows × nq.

        A free base's ``[x, y, z, qw, qx, qy, qz, joints]``, a planar base's ``[x, y, ψ, joints]``,
        a fixed base's joints.
        """
        return np.asarray(self.log["q"][:, : self.nq])

    @property
    def v(self) -> Array:
        """Logged true velocity, rows × nv (free base ``[ν, joint rates]``, planar ``[ẋ, ẏ, ψ̇, ...]``)."""
        return np.asarray(self.log["v"][:, : self.nv])

    @property
    def mu(self) -> Array:
        """Logged true end-effector position, rows × 3 (earth frame, NED) [m]."""
        return np.asarray(self.log["mu"])

    @property
    def mu_d(self) -> Array:
        """Logged desired end-effector position, rows × 3 [m]."""
        return np.asarray(self.log["mu_d"])

    @property
    def error(self) -> Array:
        """Logged true task error, rows × m [m; rad for a pose task's ``e_o``, rows 3-5]."""
        return np.asarray(self.log["e"][:, : self.run.scenario.task_dim])

    @property
    def tau_commanded(self) -> Array:
        """Commanded generalized force, rows × nv."""
        return np.asarray(self.log["tau_cmd"][:, : self.nv])

    @property
    def tau_achieved(self) -> Array:
        """Achieved generalized force (B T or the direct force on the base; joint torques), rows × nv."""
        return np.asarray(self.log["tau_ach"][:, : self.nv])

    @property
    def thrust_commanded(self) -> Array:
        """Allocated (limited) thrusts, rows × thrusters [N]."""
        return np.asarray(self.log["thrust_cmd"][:, : len(self.spec.thrusters)])

    @property
    def thrust(self) -> Array:
        """Achieved thrusts (after the lag), rows × thrusters [N]."""
        return np.asarray(self.log["thrust"][:, : len(self.spec.thrusters)])

    @property
    def roll_pitch_deg(self) -> Array:
        """Logged roll and pitch, rows × 2 [deg]."""
        return np.asarray(
            np.degrees(np.column_stack([self.log["roll"], self.log["pitch"]])), dtype=np.float64
        )


def _plain(values: Any) -> dict[str, Any]:
    """Settings by name as plain types: a per-axis tuple (or array) as a list."""
    return {
        str(k): np.asarray(v).tolist() if isinstance(v, tuple | list | np.ndarray) else v
        for k, v in (values or {}).items()
    }
