"""Sweeps' and studies' runs on the general loop's batch: every core, one compiled call.

:func:`run_spatial_chunk` is what :func:`uvms.sweeps.execute.run_chunk_status` calls for a sweep
of the spatial scenario, locally and on each Dask worker: it resolves the chunk's runs and runs
them in one call of the general loop's batch (:func:`uvms.simulation.batch.simulate_batch`,
``prange`` over the runs), each row the very result ``simulate_spatial`` gives for its settings.

:func:`run_planar_runs` is the same batch for resolved runs of the paper's planar scenario (a
planar sweep's chunk, a planar study's trials): each run mapped to the general loop
(:func:`uvms.simulation.one_loop.spatial_run`), its records read back into the planar ones
(:func:`uvms.simulation.one_loop.planar_outcome`), its trace the planar kernel's. A run the
mapper refuses (:class:`~uvms.scenario.to_spatial.NoCounterpart`: parameters off the planar
backend's form) is refused in one line before any run starts.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import pandas as pd

from uvms.controllers import GainWarning
from uvms.simulation.batch import run_records, simulate_batch
from uvms.simulation.closed_loop import RunSpec
from uvms.simulation.interrupt import call_interruptibly, stop_flag
from uvms.simulation.one_loop import planar_outcome, spatial_run
from uvms.simulation.outcome import OUTCOME
from uvms.simulation.spatial import SpatialResult, SpatialRun, resolve_spatial
from uvms.sweeps.spatial import spatial_gains, spatial_gamma, spatial_observer_gain, spatial_row
from uvms.sweeps.spec import SweepSpec

__all__ = [
    "PlanarBatch",
    "run_planar_runs",
    "run_spatial_chunk",
    "run_spatial_runs",
    "spatial_trace_every",
    "spatial_trace_points",
]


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
    of :func:`run_planar_runs`. No log is kept (the metrics, status and end state
    are all in a result), so a result holds the very metrics ``simulate_spatial`` gives; a diverged
    run gives its partial result (``completed`` False). Ctrl-C raises ``KeyboardInterrupt``.
    """
    batch = simulate_batch(runs, keep_logs=False)
    if any(result is None or result.status == "interrupted" for result in batch.results):
        raise KeyboardInterrupt
    return [result for result in batch.results if result is not None]


@dataclass(frozen=True)
class PlanarBatch:
    """What :func:`run_planar_runs` gives, in the order of its runs."""

    out: npt.NDArray[np.void]
    """Each run's :data:`~uvms.simulation.outcome.OUTCOME` record (its status included)."""
    traces: np.ndarray
    """n × points: ``‖e‖`` [m] every ``trace_every`` control periods (NaN after a run's end)."""
    status: npt.NDArray[np.int64]
    """Each run's status (:data:`~uvms.simulation.outcome.STATUS_INTERRUPTED`: not a result)."""


def run_planar_runs(
    runs: Sequence[RunSpec],
    trace_every: Sequence[int] | None = None,
    threads: int = 0,
    stop: npt.NDArray[np.int64] | None = None,
) -> PlanarBatch:
    """Resolved planar runs (:func:`~uvms.simulation.closed_loop.resolve`) in one batch on every core.

    Each run is the general loop's (:func:`~uvms.simulation.batch.run_records` of
    :func:`~uvms.simulation.one_loop.spatial_run`, the planar backend) and its record the planar
    kernel's, bit for bit. ``trace_every`` (one per run), if given: each run's trace holds the true
    error norm ``‖e‖ = sqrt(e_x² + e_y²)`` [m] at every ``trace_every[i]``-th control sample, as the
    planar kernel's ``trace_every`` (the general loop logs at that period, and the trace is the
    ``‖e‖`` of its log rows, a row being written at its sample as the planar trace point is); the
    traces have ``ceil(samples / trace_every)`` points of the longest run. Without it, no trace
    (and the general loop logs one row a run). ``threads`` > 0 sets Numba's thread count.

    ``stop``, the stop flag (raised by Ctrl-C): each running run ends within about a second and
    the runs not started at once, with the status ``interrupted`` (finished runs keep theirs).
    With ``stop`` None, the batch runs in a worker thread and Ctrl-C raises its flag
    (:func:`~uvms.simulation.interrupt.call_interruptibly`); the statuses say what it stopped.
    """
    if stop is not None:
        return _planar_batch(runs, trace_every, threads, stop)
    batch, _ = call_interruptibly(_planar_batch, stop_flag(), runs, trace_every, threads)
    return batch


def _planar_batch(
    runs: Sequence[RunSpec], trace_every: Sequence[int] | None, threads: int, stop: npt.NDArray[np.int64]
) -> PlanarBatch:
    """:func:`run_planar_runs` with its stop flag, in the calling thread."""
    n = len(runs)
    samples = [run.scenario.control_samples() for run in runs]
    every = list(trace_every) if trace_every is not None else samples
    points = max((math.ceil(k / e) for k, e in zip(samples, every, strict=True)), default=0)
    traces = np.full((n, points if trace_every is not None else 0), np.nan)
    out = np.zeros(n, OUTCOME)
    mapped = [spatial_run(run) for run in runs]  # NoCounterpart (one line) before any run starts
    if runs:
        rec = run_records(
            mapped,
            keep_logs=False,
            trace=trace_every is not None,
            log_every=every,
            threads=threads,
            stop=stop,
        )
        width = min(traces.shape[1], rec.traces.shape[1])
        for i in range(n):
            out[i] = planar_outcome(rec.out[i], int(rec.status[i]), 0)
            traces[i, :width] = rec.traces[i, :width]
    return PlanarBatch(out, traces, out["status"].copy())
