"""Former home of the sweeps' and studies' batch runs: thin aliases of :mod:`uvms.sweeps.loops`.

:func:`run_spatial_chunk` is a chunk of a sweep (:func:`uvms.sweeps.execute.run_chunk_status`,
one path for every scenario).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import pandas as pd

from uvms.sweeps.execute import run_chunk_status, trace_every, trace_points
from uvms.sweeps.loops import run_spatial_runs
from uvms.sweeps.spec import SweepSpec

__all__ = [
    "run_spatial_chunk",
    "run_spatial_runs",
    "spatial_trace_every",
    "spatial_trace_points",
]

spatial_trace_every = trace_every
spatial_trace_points = trace_points


def run_spatial_chunk(
    spec: SweepSpec, start: int, stop: int, threads: int, flag: npt.NDArray[np.int64]
) -> tuple[pd.DataFrame, np.ndarray, npt.NDArray[np.int64]]:
    """Runs ``start`` to ``stop − 1`` of a sweep: its rows, traces and statuses (:func:`run_chunk_status`)."""
    return run_chunk_status(spec.to_dict(), start, stop, threads, flag)
