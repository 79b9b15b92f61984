"""Sweeps' and studies' runs on the general loop's batch: every core, one compiled call.

A sweep's chunk (:func:`uvms.sweeps.execute.run_chunk_status`) resolves each of its runs and runs
them in one call of the general loop's batch (:mod:`uvms.simulation.batch`, ``prange`` over the
runs, locally and on each Dask worker). How a run is resolved and read back depends on the type of
its scenario, as long as there are two (:data:`LOOPS`, :func:`loop_of`; the paper's
:class:`~uvms.scenario.Scenario` and :class:`~uvms.scenario.SpatialScenario`):

- the paper's scenario: each run resolved (:func:`~uvms.simulation.closed_loop.resolve`), mapped to
  the general loop (:func:`uvms.simulation.one_loop.spatial_run`, the planar backend), its record
  read back into the planar one (:func:`uvms.simulation.one_loop.planar_outcome`), its trace the
  ``‖e‖`` of its log rows (:func:`run_planar_runs`). A run the mapper refuses
  (:class:`~uvms.scenario.to_spatial.NoCounterpart`) is refused in one line before any run starts;
- the spatial scenario: each run resolved (:func:`~uvms.simulation.spatial.resolve_spatial`),
  logging at the trace's period (which changes what is logged and nothing that is simulated or
  measured), each row the very result ``simulate_spatial`` gives.

Either way a run's gains are the base's (a scenario file's) with the grid point's gain fields
(:func:`uvms.sweeps.fields.gain_changes`, and ``Gamma`` on the labels with an observer).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import numpy.typing as npt

from uvms.controllers import REGISTRY, GainWarning
from uvms.observers import DOGains
from uvms.scenario import Scenario, SpatialScenario
from uvms.simulation.batch import run_records, simulate_batch
from uvms.simulation.closed_loop import RunSpec, parse_label, resolve
from uvms.simulation.interrupt import call_interruptibly, stop_flag
from uvms.simulation.one_loop import planar_outcome, spatial_run
from uvms.simulation.outcome import OUTCOME, STATUS_OK, metrics_of
from uvms.simulation.spatial import SpatialResult, SpatialRun, resolve_spatial
from uvms.sweeps.fields import gain_changes

__all__ = [
    "LOOPS",
    "PlanarBatch",
    "SweepLoop",
    "loop_of",
    "planar_gains",
    "run_planar_runs",
    "run_spatial_runs",
    "spatial_gains",
    "spatial_row",
]

Measures = list[dict[str, Any]]
"""Each run's measures, the columns of its row after the run's own (empty for a run not finished)."""


@dataclass(frozen=True)
class SweepLoop:
    """How the runs of one type of scenario resolve, log and run in the general loop's batch."""

    logging: Callable[[Any, int], Any]
    """A grid point's scenario as its runs take it: a trace point every ``every`` control periods."""
    resolve: Callable[[Any, Mapping[str, float], str, int, Any], Any]
    """``(scenario, point, label, seed, gains)`` → the resolved run (``gains``: :attr:`Base.gains`)."""
    run: Callable[[Sequence[Any], int, int, npt.NDArray[np.int64]], tuple[Measures, np.ndarray, Any]]
    """``(runs, every, threads, flag)`` → each run's measures, traces (n × points) and status."""


# --- the paper's scenario -------------------------------------------------------------------------


def planar_gains(point: Mapping[str, float], label: str, file: Any = None) -> tuple[Any, DOGains | None]:
    """The controller and observer gains of ``label`` at a point: ``file``'s (or defaults), then the point's.

    ``file``: a :class:`~uvms.sweeps.base.PlanarFile`, or None.
    """
    controller, observer = parse_label(label)
    spec = REGISTRY[controller]
    changes = gain_changes(point, label)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        gains = spec.gains(**changes) if file is None else replace(file.gains[controller], **changes)
        obs = None
        if observer == "do":
            obs = DOGains() if file is None else file.observer
            gamma = point.get("Gamma")
            if gamma is not None:
                obs = replace(obs, Gamma=(gamma, gamma))
    return gains, obs


def _resolve_planar(
    scenario: Scenario, point: Mapping[str, float], label: str, seed: int, file: Any
) -> RunSpec:
    gains, obs = planar_gains(point, label, file)
    return resolve(scenario, label, seed=seed, gains=gains, observer_gains=obs)


def _run_planar(
    runs: Sequence[RunSpec], every: int, threads: int, flag: npt.NDArray[np.int64]
) -> tuple[Measures, np.ndarray, npt.NDArray[np.int64]]:
    batch = run_planar_runs(runs, [every] * len(runs), threads, flag)
    measures = [
        {
            "completed": bool(batch.status[i] == STATUS_OK),
            "t_end": float(batch.out[i]["errors"]["t_end"]),
            **metrics_of(batch.out[i], run.observer != "none").to_dict(),
        }
        for i, run in enumerate(runs)
    ]
    return measures, batch.traces, batch.status


# --- the spatial scenario -------------------------------------------------------------------------


def spatial_gains(
    point: Mapping[str, float], label: str, config: Mapping[str, Any] | None = None
) -> dict[str, Any]:
    """The gains of ``label``'s controller at a grid point: ``config``'s (a file's), then the point's.

    The gains neither names are the controller's spatial defaults
    (:func:`~uvms.simulation.spatial.resolve_spatial`).
    """
    controller, _ = parse_label(label)
    gains = dict((config or {}).get("gains", {}).get(controller, {}))
    gains.update(gain_changes(point, label))
    return gains


def spatial_gamma(
    label: str, config: Mapping[str, Any] | None = None, point: Mapping[str, float] | None = None
) -> Any:
    """Γ of ``label``'s observer: the point's (every axis), else ``config``'s (a file's), or None.

    None: the default, or no observer.
    """
    _, observer = parse_label(label)
    if observer != "do":
        return None
    if point is not None and "Gamma" in point:
        return point["Gamma"]
    return (config or {}).get("observer_gamma")


def spatial_observer_gain(config: Mapping[str, Any] | None = None) -> Any:
    """The form of the observer's gain from ``config`` (a scenario file's), or None: the task's default."""
    return (config or {}).get("observer_gain")


def _spatial_logging(scenario: SpatialScenario, every: int) -> SpatialScenario:
    return scenario.replace(log_period=every * scenario.control_period)


def _resolve_spatial(
    scenario: SpatialScenario, point: Mapping[str, float], label: str, seed: int, config: Any
) -> SpatialRun:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        return resolve_spatial(
            scenario,
            label,
            seed=seed,
            gains=spatial_gains(point, label, config),
            observer_gamma=spatial_gamma(label, config, point),
            observer_gain=spatial_observer_gain(config),
        )


def spatial_row(result: SpatialResult) -> dict[str, Any]:
    """The measures of a spatial run as columns of a sweep's table (``rms_x``, ``rms_y``, ...)."""
    row = result.metrics.to_dict()
    axes = row.pop("rms_axes")
    row.update({f"rms_{a}": float(v) for a, v in zip("xyz", axes, strict=False)})
    row["status"] = result.status
    row["t_end"] = result.t_end
    return row


def _run_spatial(
    runs: Sequence[SpatialRun], every: int, threads: int, flag: npt.NDArray[np.int64]
) -> tuple[Measures, np.ndarray, npt.NDArray[np.int64]]:
    batch = simulate_batch(runs, keep_logs=False, trace=True, threads=threads, stop=flag)
    measures = [spatial_row(result) if result is not None else {} for result in batch.results]
    return measures, batch.traces, batch.status


def _as_is(scenario: Any, every: int) -> Any:
    return scenario


LOOPS: dict[type, SweepLoop] = {
    Scenario: SweepLoop(_as_is, _resolve_planar, _run_planar),
    SpatialScenario: SweepLoop(_spatial_logging, _resolve_spatial, _run_spatial),
}
"""The loop of each type of scenario (one entry once the scenario types are one)."""


def loop_of(scenario: Any) -> SweepLoop:
    """The :class:`SweepLoop` of ``scenario``'s type."""
    return LOOPS[type(scenario)]


# --- studies: resolved runs in one batch ----------------------------------------------------------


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
