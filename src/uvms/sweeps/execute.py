"""Computing chunks of a sweep: the inputs of each run, the batch kernel, the rows of the table.

:func:`run_chunk` is what every backend calls, locally or on a Dask worker: from the sweep's
plain-typed specification and a range of run numbers it builds the kernel inputs, runs the batch
kernel and returns the table rows and traces. It depends on nothing but its arguments.
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np
import numpy.typing as npt
import pandas as pd

from uvms.model.plant import PARAMS, pack
from uvms.simulation.closed_loop import noise_state, nominal_params, pack_config, resolve
from uvms.simulation.config import CONFIG
from uvms.simulation.interrupt import stop_flag
from uvms.simulation.outcome import OUTCOME, STATUS_OK, metrics_of
from uvms.sweeps.batch import run_batch
from uvms.sweeps.spatial_runs import run_spatial_chunk, spatial_trace_every, spatial_trace_points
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
    A spatial sweep's chunk is the general loop's batch
    (:func:`uvms.sweeps.spatial_runs.run_spatial_chunk`), with the same ``threads`` and ``flag``.
    """
    spec = SweepSpec.from_dict(spec_dict)
    if spec.scenario == "spatial":  # the one place that routes to the general loop's batch
        return run_spatial_chunk(spec, start, stop, threads, flag)
    if threads > 0:
        numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))  # type: ignore[attr-defined]
    n = stop - start
    points = spec.points()
    P = np.empty(n, PARAMS)
    Pn = np.empty(n, PARAMS)
    C = np.empty(n, CONFIG)
    rng = np.empty((n, 4), dtype=np.uint64)
    rows: list[dict[str, Any]] = []
    scenarios: dict[int, Any] = {}
    for i, run in enumerate(range(start, stop)):
        p, lab, j = spec.locate(run)
        point = points[p]
        scenario = scenarios.get(p) or scenarios.setdefault(p, spec.scenario_at(point))
        label = spec.labels[lab]
        gains, obs = spec.gains_at(point, label)
        seed = spec.run_seed(j)
        resolved = resolve(scenario, label, seed=seed, gains=gains, observer_gains=obs)
        C[i] = pack_config(resolved)
        C[i]["measures"]["trace_every"] = max(1, round(spec.trace_period / scenario.control_period))
        P[i] = pack(scenario.params)
        Pn[i] = pack(nominal_params(scenario, seed))
        rng[i] = noise_state(seed)
        rows.append(spec.run_columns(run))
    traces = np.empty((n, trace_points(spec)))
    out = np.zeros(n, OUTCOME)
    run_batch(P, Pn, C, rng, traces, out, flag)
    status = out["status"].copy()
    for i, row in enumerate(rows):
        row["completed"] = bool(status[i] == STATUS_OK)
        row["t_end"] = float(out[i]["errors"]["t_end"])
        has_observer = row["observer"] != "none"
        row.update(metrics_of(out[i], has_observer).to_dict())
    return pd.DataFrame(rows), traces, status
