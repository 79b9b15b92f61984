"""The classical fourth-order Runge-Kutta step of the plant, compiled, allocation-free.

The input ``τ``, the external disturbance and the current are held constant over the step (a
zero-order hold, as from a digital controller). State: ``q`` and ``q̇`` (5 each), updated in place.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from uvms._jit import jit, jit_inline
from uvms.model.dynamics import forward_dynamics_into

Array = npt.NDArray[np.float64]


@jit
def rk4_work() -> tuple[Array, Array, Array, Array, Array, Array, Array, Array, Array, Array, Array]:
    """Fresh work arrays for :func:`rk4_step`, to allocate once outside the time loop.

    ``M`` (5 × 5), then ``h, d, qt, a1, a2, a3, a4, v2, v3, v4`` (5 each).
    """
    return (
        np.empty((5, 5)),
        np.empty(5),
        np.empty(5),
        np.empty(5),
        np.empty(5),
        np.empty(5),
        np.empty(5),
        np.empty(5),
        np.empty(5),
        np.empty(5),
        np.empty(5),
    )


@jit_inline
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
    h: Array,
    d: Array,
    qt: Array,
    a1: Array,
    a2: Array,
    a3: Array,
    a4: Array,
    v2: Array,
    v3: Array,
    v4: Array,
) -> bool:
    """Advance ``(q, q̇)`` by ``dt`` [s] in place; the rest are the work arrays of :func:`rk4_work`.

    On return ``a1`` holds ``q̈`` at the start of the step. Separate arrays rather than rows of one
    (views would be reference-counted at every step). Returns ``False`` if a stage met a singular
    mass matrix; the state is then left unchanged.
    """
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
