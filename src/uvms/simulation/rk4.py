"""The classical fourth-order Runge-Kutta step of the plant, compiled, allocation-free.

The input ``τ``, the external disturbance and the current are held constant over the step (a
zero-order hold, as from a digital controller). State: ``q`` and ``q̇`` (5 each), updated in place.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from uvms._jit import jit
from uvms.model.dynamics import forward_dynamics_into

Array = npt.NDArray[np.float64]

WORK_ROWS = 10
"""Rows (of 5) of the stage work array ``S`` that :func:`rk4_step` needs."""


@jit
def rk4_step(
    P: Array,
    q: Array,
    dq: Array,
    tau: Array,
    vcx: float,
    vcy: float,
    tau_ext: Array,
    dt: float,
    M: Array,
    S: Array,
) -> bool:
    """Advance ``(q, q̇)`` by ``dt`` [s] in place. ``M`` (5 × 5) and ``S`` (10 × 5) are work arrays.

    Returns ``False`` if a stage met a singular mass matrix; the state is then left unchanged.
    """
    qt = S[0]
    a1 = S[1]
    a2 = S[2]
    a3 = S[3]
    a4 = S[4]
    v2 = S[5]
    v3 = S[6]
    v4 = S[7]
    h = S[8]
    d = S[9]
    half = 0.5 * dt
    if not forward_dynamics_into(P, q, dq, tau, vcx, vcy, tau_ext, a1, M, h, d):
        return False
    for i in range(5):
        v2[i] = dq[i] + half * a1[i]
        qt[i] = q[i] + half * dq[i]
    if not forward_dynamics_into(P, qt, v2, tau, vcx, vcy, tau_ext, a2, M, h, d):
        return False
    for i in range(5):
        v3[i] = dq[i] + half * a2[i]
        qt[i] = q[i] + half * v2[i]
    if not forward_dynamics_into(P, qt, v3, tau, vcx, vcy, tau_ext, a3, M, h, d):
        return False
    for i in range(5):
        v4[i] = dq[i] + dt * a3[i]
        qt[i] = q[i] + dt * v3[i]
    if not forward_dynamics_into(P, qt, v4, tau, vcx, vcy, tau_ext, a4, M, h, d):
        return False
    sixth = dt / 6.0
    for i in range(5):
        q[i] += sixth * (dq[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i])
        dq[i] += sixth * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i])
    return True
