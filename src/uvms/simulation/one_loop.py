"""The planar run through the one closed loop: a resolved planar run as a general one (:func:`spatial_run`).

The scenario maps by :meth:`uvms.scenario.Scenario.to_spatial`: every planar setting, the start,
the null-space posture, the actuators' limits and lag and the noise per coordinate included
(refused in one line: what has no counterpart yet, :class:`~uvms.scenario.to_spatial.NoCounterpart`);
the controller's gains per task axis (x, y) are the planar ones, the observer the diagonal form
with the planar Γ and coupling (the paper's, :mod:`uvms.observers.spatial`), the seed the same, all
resolved by the general face (:func:`~uvms.simulation.spatial.resolve_spatial`):
the general kernel (:mod:`uvms.simulation.spatial_kernel`, on the planar backend) then runs the
planar kernel's run bit for bit (docs/one-loop.md). It is the planar face's one path
(:func:`uvms.simulation.closed_loop.run_spec`): nothing falls back to the planar kernel.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from typing import Any

import numpy as np

from uvms.controllers import GainWarning
from uvms.simulation import spatial_kernel as SK
from uvms.simulation.budget import check_memory
from uvms.simulation.log import LOG
from uvms.simulation.spatial import SpatialResult, SpatialRun, resolve_spatial, run_records, spatial_result

__all__ = ["general_arguments", "run_planar", "spatial_run"]


def general_arguments(gains: Any, observer_gains: Any) -> dict[str, Any]:
    """The general face's arguments (:func:`~uvms.simulation.spatial.resolve_spatial`) of planar gains.

    ``gains`` a controller's gains (``CSMCGains``...): every field by name (a per-axis one as its
    x, y pair, :func:`~uvms.controllers.base.pack_axes` packs each axis as the planar type does);
    ``observer_gains`` a :class:`~uvms.observers.DOGains` or None: its Γ per axis, its coupling and
    the diagonal form (the paper's constant Γ).
    """
    out: dict[str, Any] = {"gains": {f.name: getattr(gains, f.name) for f in dataclasses.fields(gains)}}
    if observer_gains is not None:
        out.update(
            observer_gamma=tuple(observer_gains.Gamma),
            observer_coupling=bool(observer_gains.coupling),
            observer_gain="diagonal",
        )
    return out


def spatial_run(run: Any) -> SpatialRun:
    """The general run (:class:`~uvms.simulation.spatial.SpatialRun`) of the resolved planar ``run``.

    ``run`` is a :class:`uvms.simulation.closed_loop.RunSpec` (not imported here: the planar face
    imports this module): its scenario by :meth:`~uvms.scenario.Scenario.to_spatial`, its gains by
    :func:`general_arguments`, resolved by the general face. The planar gains were checked (and
    warned of) when they were made, so their re-packing per axis says nothing again.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        return resolve_spatial(
            run.scenario.to_spatial(),
            run.label,
            seed=run.seed,
            **general_arguments(run.gains, run.observer_gains),
        )


def run_planar(run: Any) -> tuple[int, SpatialResult, np.ndarray]:
    """Simulate the resolved planar ``run`` on the general kernel: its status, result and planar log.

    The status (0 completed, 1 diverged, 2 interrupted; Ctrl-C ends the run,
    :func:`~uvms.simulation.interrupt.call_interruptibly`), the general run's result (its
    :class:`~uvms.metrics.Metrics` and end state, :func:`~uvms.simulation.spatial.spatial_result`;
    nothing raised) and its log as rows of the planar :data:`~uvms.simulation.log.LOG`, read from
    the general records (:func:`~uvms.simulation.spatial.run_records`) field by field: what
    :func:`uvms.simulation.closed_loop.run_spec` wraps in its ``Result``. Raises
    :class:`~uvms.scenario.to_spatial.NoCounterpart` for a scenario the general one cannot hold.
    """
    sc = run.scenario
    srun = spatial_run(run)
    n_rows = math.ceil(sc.control_samples() / sc.controls_per_log())
    check_memory(  # the general kernel's log and its planar copy
        n_rows * (SK.LOG.itemsize + LOG.itemsize) * 1.0,
        f"the log of {n_rows:,} rows ({sc.duration:g} s at a log period of {sc.log_period:g} s)",
        "shorten the duration, or set a coarser scenario.log_period in a scenario file",
    )
    status, C, glog, gout = run_records(srun)  # the planar noise stream: spawn(2)[1]
    o = gout[0]
    n = int(o["rows"])
    if status == 1 and n > 0 and glog[n - 1]["t"] + sc.control_period > o["t_end"]:
        n -= 1  # the planar kernel logs a sample once its period is integrated
    log = np.zeros(n, LOG)
    for field, (general, width) in LOG_FIELDS.items():
        log[field] = glog[general][:n] if width == 0 else glog[general][:n, :width]
    return int(status), spatial_result(srun, C, glog[:0], gout), log


LOG_FIELDS = {
    "t": ("t", 0),
    "q": ("q", 5),
    "dq": ("v", 5),
    "mu": ("mu", 2),
    "mu_d": ("mu_d", 2),
    "e": ("e", 2),
    "e_meas": ("e_meas", 2),
    "s": ("s", 2),
    "tau": ("tau_cmd", 5),
    "tau_dis_hat": ("tau_hat", 2),
    "tau_dis": ("tau_dis", 2),
    "V": ("V", 0),
}
"""Field of the planar log → (field of the general log, its width on the paper's plant; 0: a scalar)."""
