"""What every observer of the task space shares: the largest task dimension and ``Λ̂⁻¹ w``.

The controller's model gives, at each sample, the task-space inertia Λ̂ = (J M̂⁻¹ Jᵀ)⁻¹ [kg; kg m²],
the task Jacobian J (m × nv) and ``Y = M̂⁻¹ Jᵀ`` (nv × m), which
:func:`~uvms.model.multibody.algorithms.task_space` leaves behind. An observer that needs the task
acceleration a force gives, ``Λ̂⁻¹ w`` [m/s²; rad/s²], forms it as ``J (Y w)``: no m × m solve.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from uvms._jit import jit_borrowed

__all__ = ["MAX_AXES", "solve_task"]

Array = npt.NDArray[np.float64]

MAX_AXES = 6
"""The largest task dimension."""


@jit_borrowed
def solve_task(J: Array, Y: Array, w: Array, m: int, nv: int, y: Array) -> None:
    """``w ← Λ̂⁻¹ w = J M̂⁻¹ Jᵀ w`` in place (m), through ``y = Y w`` (nv, work)."""
    for k in range(nv):
        t = 0.0
        for a in range(m):
            t += Y[k, a] * w[a]
        y[k] = t
    for a in range(m):
        t = 0.0
        for k in range(nv):
            t += J[a, k] * y[k]
        w[a] = t
