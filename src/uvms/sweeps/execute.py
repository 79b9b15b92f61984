"""Computing chunks of a sweep: the resolved runs, the batch of the general loop, the rows of the table.

:func:`run_chunk` is what every backend calls, locally or on a Dask worker: from the sweep's
plain-typed specification and a range of run numbers it resolves the runs, runs them in one
batch on every core (the general loop's, :mod:`uvms.simulation.batch`, through the sweep's
:class:`~uvms.sweeps.loops.SweepLoop`) and returns the table rows and traces. It depends on
nothing but its arguments.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt
import pandas as pd

from uvms.simulation.interrupt import stop_flag
from uvms.sweeps.spec import SweepSpec


def trace_every(spec: SweepSpec) -> int:
    """Control periods between two points of the error-norm trace (at most the shortest run's length)."""
    scenarios = [spec.scenario_at(p) for p in spec.points()]
    shortest = min(s.control_samples() for s in scenarios)
    return max(1, min(round(spec.trace_period / scenarios[0].control_period), shortest))


def trace_points(spec: SweepSpec) -> int:
    """Points of each run's trace: those of the longest run (shorter runs are NaN after their end)."""
    every = trace_every(spec)
    samples: list[int] = [spec.scenario_at(p).control_samples() for p in spec.points()]
    return max(math.ceil(n / every) for n in samples)


def trace_times(spec: SweepSpec) -> np.ndarray:
    """The times [s] of the trace points."""
    period = spec.scenario_at(spec.points()[0]).control_period
    return np.asarray(np.arange(trace_points(spec)) * trace_every(spec) * period, dtype=np.float64)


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

    A run whose status is ``interrupted`` (2) did not finish: its row is its run's columns
    alone, not a result. The chunk is one call of the general loop's batch, with ``threads`` and
    ``flag``; each run logs a trace point every :func:`trace_every` control periods. A diverged
    run's row holds what it measured up to its end.
    """
    spec = SweepSpec.from_dict(spec_dict)
    loop = spec.loop
    every = trace_every(spec)
    points = spec.points()
    scenarios: dict[int, Any] = {}
    runs = []
    rows: list[dict[str, Any]] = []
    for run in range(start, stop):
        p, lab, j = spec.locate(run)
        if p not in scenarios:
            scenarios[p] = loop.logging(spec.scenario_at(points[p]), every)
        runs.append(
            loop.resolve(scenarios[p], points[p], spec.labels[lab], spec.run_seed(j), spec.base_gains)
        )
        rows.append(spec.run_columns(run))
    measures, batch_traces, status = loop.run(runs, every, threads, flag)
    traces = np.full((stop - start, trace_points(spec)), np.nan)
    width = min(traces.shape[1], batch_traces.shape[1])
    traces[:, :width] = batch_traces[:, :width]
    table = pd.DataFrame([{**columns, **measured} for columns, measured in zip(rows, measures, strict=True)])
    return table, traces, status
