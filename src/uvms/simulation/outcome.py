"""What the closed-loop kernel hands back: one record per run (:data:`OUTCOME`).

It is composed of the components' accumulators (the metrics' error accumulators,
:data:`uvms.metrics.ACCUMULATORS`, and the effort accumulators,
:data:`uvms.simulation.effort.ACCUMULATORS`) and the simulation's own fields: the status, the last
finite state and the number of log rows written.
"""

from __future__ import annotations

import numpy as np

from uvms.metrics import ACCUMULATORS as ERRORS
from uvms.metrics import Metrics
from uvms.simulation.effort import ACCUMULATORS as EFFORT

__all__ = ["OUTCOME", "STATUS_DIVERGED", "STATUS_INTERRUPTED", "STATUS_OK", "metrics_of"]

STATUS_OK = 0
STATUS_DIVERGED = 1
STATUS_INTERRUPTED = 2

OUTCOME = np.dtype(
    [
        ("errors", ERRORS),
        ("effort", EFFORT),
        ("status", np.int64),  # STATUS_OK completed, STATUS_DIVERGED, STATUS_INTERRUPTED
        ("q_end", np.float64, (5,)),  # last finite state
        ("dq_end", np.float64, (5,)),
        ("rows", np.int64),  # log rows written
    ]
)
"""The accumulators and the end of one run."""


def metrics_of(out: np.void, has_observer: bool) -> Metrics:
    """The measures of one run's :data:`OUTCOME` record."""
    return Metrics.from_accumulators(out["errors"], out["effort"], has_observer)
