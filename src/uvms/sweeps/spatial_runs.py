"""The chunks of a spatial sweep: its runs one after the other, their rows and error-norm traces.

:func:`run_spatial_chunk` is what :func:`uvms.sweeps.execute.run_chunk_status` calls for a sweep
of the spatial scenario (:mod:`uvms.sweeps.spatial` says why one run at a time).
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt
import pandas as pd

from uvms.controllers import GainWarning
from uvms.errors import SimulationDiverged, SimulationInterrupted
from uvms.simulation.spatial import SpatialResult, SpatialRun, resolve_spatial, run_spatial
from uvms.simulation.spatial_kernel import STATUS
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


def run_spatial_chunk(
    spec: SweepSpec, start: int, stop: int
) -> tuple[pd.DataFrame, np.ndarray, npt.NDArray[np.int64]]:
    """Runs ``start`` to ``stop − 1`` of a spatial sweep: their rows, traces and statuses.

    Each run is :func:`~uvms.simulation.spatial.run_spatial` in this thread. Ctrl-C stops the
    running run: it and the runs after it get the status ``interrupted`` and no row (the table
    holds the rows of the runs before it only).
    """
    points = spec.points()
    every = spatial_trace_every(spec)
    traces = np.full((stop - start, spatial_trace_points(spec)), np.nan)
    status = np.full(stop - start, STATUS["interrupted"], dtype=np.int64)
    rows: list[dict[str, Any]] = []
    for i, run in enumerate(range(start, stop)):
        p, lab, j = spec.locate(run)
        point = points[p]
        label = spec.labels[lab]
        seed = spec.run_seed(j)
        try:
            scenario = spec.scenario_at(point)
            scenario = scenario.replace(log_period=every * scenario.control_period)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", GainWarning)
                gains = spatial_gains(point, label, spec.config)
                gamma = spatial_gamma(label, spec.config)
                resolved = resolve_spatial(
                    scenario,
                    label,
                    seed=seed,
                    gains=gains,
                    observer_gamma=gamma,
                    observer_gain=spatial_observer_gain(spec.config),
                )
            result = run_spatial(resolved)
        except SimulationDiverged as exc:
            result = exc.result
        except (SimulationInterrupted, KeyboardInterrupt):
            break
        status[i] = STATUS[result.status]
        rows.append({**spec.run_columns(run), **spatial_row(result)})
        norm = np.sqrt((result.error**2).sum(axis=1))
        traces[i, : norm.size] = norm
    return pd.DataFrame(rows), traces, status


def run_spatial_runs(runs: Sequence[SpatialRun]) -> list[SpatialResult]:
    """Resolved general runs one after the other in this thread, as a chunk runs them: their results.

    For studies that pick their own gains per run (``uvms tune``), the general loop's counterpart
    of :func:`uvms.sweeps.resolved.run_resolved`. Each run logs one row per run (its
    ``log_period`` set to its length: what is logged changes, nothing that is simulated or
    measured), so a result is the very metrics ``simulate_spatial`` gives; a diverged run gives
    its partial result (``completed`` False). Ctrl-C raises ``KeyboardInterrupt``.
    """
    out: list[SpatialResult] = []
    for run in runs:
        sc = run.scenario
        sc = sc.replace(log_period=max(1, sc.control_samples()) * sc.control_period)
        try:
            result = run_spatial(dataclasses.replace(run, scenario=sc))
        except SimulationDiverged as exc:
            result = exc.result
        except SimulationInterrupted:
            raise KeyboardInterrupt from None
        out.append(result)
    return out
