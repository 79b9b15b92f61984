"""Computing chunks of a sweep: the resolved runs, the batch of the general loop, the rows of the table.

:func:`run_chunk` is what every backend calls, locally or on a Dask worker: from the sweep's
plain-typed specification and a range of run numbers it resolves the runs, runs them in one
batch on every core (:func:`uvms.sweeps.spatial_runs.run_planar_runs` for the paper's scenario,
:func:`~uvms.sweeps.spatial_runs.run_spatial_chunk` for the spatial one: both the general loop's
batch, :mod:`uvms.simulation.batch`) and returns the table rows and traces. It depends on nothing
but its arguments.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt
import pandas as pd

from uvms.simulation.closed_loop import resolve
from uvms.simulation.interrupt import stop_flag
from uvms.simulation.outcome import STATUS_OK, metrics_of
from uvms.sweeps.spatial_runs import (
    run_planar_runs,
    run_spatial_chunk,
    spatial_trace_every,
    spatial_trace_points,
)
from uvms.sweeps.spec import SweepSpec


def trace_points(spec: SweepSpec) -> int:
    """Number of points of each run's error-norm trace."""
    if spec.scenario == "spatial":
        return spatial_trace_points(spec)
    scenario = spec.scenario_at(spec.points()[0])
    every = max(1, round(spec.trace_period / scenario.control_period))
    samples: int = scenario.control_samples()
    return math.ceil(samples / every)


def trace_times(spec: SweepSpec) -> np.ndarray:
    """The times [s] of the trace points."""
    scenario = spec.scenario_at(spec.points()[0])
    every = (
        spatial_trace_every(spec)
        if spec.scenario == "spatial"
        else max(1, round(spec.trace_period / scenario.control_period))
    )
    return np.asarray(np.arange(trace_points(spec)) * every * scenario.control_period, dtype=np.float64)


def run_chunk(
    spec_dict: dict[str, Any], start: int, stop: int, threads: int = 0
) -> tuple[pd.DataFrame, np.ndarray]:
    """Runs ``start`` to ``stop − 1`` of the sweep: their table rows and their traces.

    ``threads`` > 0 sets Numba's thread count for the batch kernel (0 keeps the default, all cores).
    """
    table, traces, _status = run_chunk_status(spec_dict, start, stop, threads, stop_flag())
    return table, traces


def run_chunk_status(
    spec_dict: dict[str, Any], start: int, stop: int, threads: int, flag: npt.NDArray[np.int64]
) -> tuple[pd.DataFrame, np.ndarray, npt.NDArray[np.int64]]:
    """:func:`run_chunk` with a stop flag (``flag``, raised by Ctrl-C), and each run's status.

    A run whose status is ``STATUS_INTERRUPTED`` did not finish: its row is not a result.
    Either scenario's chunk is one call of the general loop's batch, with ``threads`` and ``flag``:
    a spatial sweep's rows are its results (:func:`uvms.sweeps.spatial_runs.run_spatial_chunk`),
    the paper's are the planar records and trace (:func:`uvms.sweeps.spatial_runs.run_planar_runs`,
    a point every ``trace_period``).
    """
    spec = SweepSpec.from_dict(spec_dict)
    if spec.scenario == "spatial":  # the spatial scenario's fields, rows and trace
        return run_spatial_chunk(spec, start, stop, threads, flag)
    points = spec.points()
    runs = []
    every = []
    rows: list[dict[str, Any]] = []
    scenarios: dict[int, Any] = {}
    for run in range(start, stop):
        p, lab, j = spec.locate(run)
        point = points[p]
        scenario = scenarios.get(p) or scenarios.setdefault(p, spec.scenario_at(point))
        label = spec.labels[lab]
        gains, obs = spec.gains_at(point, label)
        runs.append(resolve(scenario, label, seed=spec.run_seed(j), gains=gains, observer_gains=obs))
        every.append(max(1, round(spec.trace_period / scenario.control_period)))
        rows.append(spec.run_columns(run))
    batch = run_planar_runs(runs, every, threads, flag)
    out = batch.out
    traces = np.full((stop - start, trace_points(spec)), np.nan)
    width = min(traces.shape[1], batch.traces.shape[1])
    traces[:, :width] = batch.traces[:, :width]
    for i, row in enumerate(rows):
        row["completed"] = bool(batch.status[i] == STATUS_OK)
        row["t_end"] = float(out[i]["errors"]["t_end"])
        has_observer = row["observer"] != "none"
        row.update(metrics_of(out[i], has_observer).to_dict())
    return pd.DataFrame(rows), traces, batch.status
