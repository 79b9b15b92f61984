"""The chunks of a spatial sweep: its runs in one batch on every core, their rows and error-norm traces.

:func:`run_spatial_chunk` is what :func:`uvms.sweeps.execute.run_chunk_status` calls for a sweep
of the spatial scenario, locally and on each Dask worker: it resolves the chunk's runs and runs
them in one call of the general loop's batch (:func:`uvms.simulation.batch.simulate_batch`,
``prange`` over the runs), each row the very result ``simulate_spatial`` gives for its settings.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt
import pandas as pd

from uvms.controllers import GainWarning
from uvms.simulation.batch import simulate_batch
from uvms.simulation.spatial import SpatialResult, SpatialRun, resolve_spatial
from uvms.sweeps.spatial import spatial_gains, spatial_gamma, spatial_observer_gain, spatial_row
from uvms.sweeps.spec import SweepSpec

__all__ = ["run_spatial_chunk", "run_spatial_runs", "spatial_trace_every", "spatial_trace_points"]


def spatial_trace_every(spec: SweepSpec) -> int:
    """Control periods between two points of the error-norm trace (at most a run's length)."""
    scenarios = [spec.scenario_at(p) for p in spec.points()]
    period = scenarios[0].control_period
    shortest = min(s.control_samples() for s in scenarios)
    return max(1, min(round(spec.trace_period / period), shortest))


def spatial_trace_points(spec: SweepSpec) -> int:
    """Points of each run's trace: those of the longest run (shorter runs are NaN after their end)."""
    every = spatial_trace_every(spec)
    samples: list[int] = [spec.scenario_at(p).control_samples() for p in spec.points()]
    return max(math.ceil(n / every) for n in samples)


def spatial_runs(spec: SweepSpec, start: int, stop: int) -> list[SpatialRun]:
    """Runs ``start`` to ``stop − 1`` of a spatial sweep, resolved, each logging at the trace's period.

    The scenario's ``log_period`` is set to the trace period, which changes what is logged and
    nothing that is simulated or measured.
    """
    points = spec.points()
    every = spatial_trace_every(spec)
    scenarios: dict[int, Any] = {}
    runs = []
    for run in range(start, stop):
        p, lab, j = spec.locate(run)
        point = points[p]
        label = spec.labels[lab]
        if p not in scenarios:
            scenario = spec.scenario_at(point)
            scenarios[p] = scenario.replace(log_period=every * scenario.control_period)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", GainWarning)
            runs.append(
                resolve_spatial(
                    scenarios[p],
                    label,
                    seed=spec.run_seed(j),
                    gains=spatial_gains(point, label, spec.config),
                    observer_gamma=spatial_gamma(label, spec.config),
                    observer_gain=spatial_observer_gain(spec.config),
                )
            )
    return runs


def run_spatial_chunk(
    spec: SweepSpec, start: int, stop: int, threads: int, flag: npt.NDArray[np.int64]
) -> tuple[pd.DataFrame, np.ndarray, npt.NDArray[np.int64]]:
    """Runs ``start`` to ``stop − 1`` of a spatial sweep: their rows, traces and statuses.

    The runs go in one batch (:func:`~uvms.simulation.batch.simulate_batch`) on ``threads``
    threads (0: Numba's default, every core). ``flag`` (raised by Ctrl-C) stops it: the runs not
    finished get the status ``interrupted`` (their rows are no results), the finished keep theirs.
    A diverged run's row holds what it measured up to its end. The table has a row per run.
    """
    runs = spatial_runs(spec, start, stop)
    batch = simulate_batch(runs, keep_logs=False, trace=True, threads=threads, stop=flag)
    points = spatial_trace_points(spec)
    traces = np.full((stop - start, points), np.nan)
    width = min(points, batch.traces.shape[1])
    traces[:, :width] = batch.traces[:, :width]
    rows: list[dict[str, Any]] = []
    for i, result in enumerate(batch.results):
        columns = spec.run_columns(start + i)
        rows.append({**columns, **spatial_row(result)} if result is not None else columns)
    return pd.DataFrame(rows), traces, batch.status


def run_spatial_runs(runs: Sequence[SpatialRun]) -> list[SpatialResult]:
    """Resolved general runs in one batch on every core (:func:`~uvms.simulation.batch.simulate_batch`).

    For studies that pick their own gains per run (``uvms tune``), the general loop's counterpart
    of :func:`uvms.sweeps.resolved.run_resolved`. No log is kept (the metrics, status and end state
    are all in a result), so a result holds the very metrics ``simulate_spatial`` gives; a diverged
    run gives its partial result (``completed`` False). Ctrl-C raises ``KeyboardInterrupt``.
    """
    batch = simulate_batch(runs, keep_logs=False)
    if any(result is None or result.status == "interrupted" for result in batch.results):
        raise KeyboardInterrupt
    return [result for result in batch.results if result is not None]
