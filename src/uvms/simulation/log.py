"""The closed loop's decimated log: one record per row (:data:`LOG`), and its column names.

Every field is float64 with no padding, so a log array is also a plain rows × :data:`LOG_WIDTH`
float64 table (:func:`as_table`) whose columns are :data:`LOG_COLUMNS`, the names of ``run.parquet``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = ["LOG", "LOG_COLUMNS", "LOG_WIDTH", "as_table", "span"]

F8 = np.float64

LOG = np.dtype(
    [
        ("t", F8),  # time of the control sample [s]
        ("q", F8, (5,)),  # true state at the sample
        ("dq", F8, (5,)),
        ("mu", F8, (2,)),  # true end-effector position [m]
        ("mu_d", F8, (2,)),  # desired end-effector position [m]
        ("e", F8, (2,)),  # true task error μ_d − μ [m]
        ("e_meas", F8, (2,)),  # measured task error [m]
        ("s", F8, (2,)),  # sliding variable
        ("tau", F8, (5,)),  # commanded τ (X, Y, N, τ1, τ2) [N, N m]
        ("tau_dis_hat", F8, (2,)),  # observer estimate τ̂_dis [N]
        ("tau_dis", F8, (2,)),  # lumped disturbance τ_dis seen by the observer [N]
        ("V", F8),  # Lyapunov function ½ sᵀs + ½ τ̃ᵀτ̃ (26)
    ]
)
"""One log row."""

_FIELDS: Mapping[str, tuple[Any, ...]] = LOG.fields or {}
_COMPONENTS = {
    "q": ("x", "y", "psi", "theta1", "theta2"),
    "dq": ("dx", "dy", "dpsi", "dtheta1", "dtheta2"),
    "tau": ("tau_X", "tau_Y", "tau_N", "tau_1", "tau_2"),
}
"""Column names of the 5-vectors; a pair ``f`` of task axes gives ``f_x, f_y``."""


def _columns() -> tuple[str, ...]:
    names: list[str] = []
    for name, (kind, *_) in _FIELDS.items():
        shape = kind.shape
        if not shape:
            names.append(name)
        elif name in _COMPONENTS:
            names.extend(_COMPONENTS[name])
        else:
            names.extend(f"{name}_{axis}" for axis in "xy")
    return tuple(names)


LOG_COLUMNS = _columns()
"""The log's columns in order: the fields of :data:`LOG`, vectors spelt out per component."""
LOG_WIDTH = len(LOG_COLUMNS)
"""Number of float64 columns of a log row."""


def as_table(log: np.ndarray) -> npt.NDArray[np.float64]:
    """A log array (records of :data:`LOG`) as its rows × :data:`LOG_WIDTH` float64 view."""
    return log.view(F8).reshape(log.shape[0], LOG_WIDTH)


def span(field: str) -> slice:
    """The columns of the table (:func:`as_table`) that hold ``field`` of :data:`LOG`."""
    kind, offset = _FIELDS[field][:2]
    return slice(offset // 8, (offset + kind.itemsize) // 8)
