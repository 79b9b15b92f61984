"""The classical fourth-order Runge-Kutta step of the plant, compiled, allocation-free.

The input ``τ``, the external disturbance and the current are held constant over the step (a
zero-order hold, as from a digital controller). The state ``(q, q̇)`` travels as values (5-tuples):
:func:`rk4_of` returns the new state, so that nothing in the step is an array (no reference
counts, no memory traffic the compiler cannot see through), and it takes the frames of the start
state from the caller, who needs them anyway (the end-effector, its Jacobian): the kinematics of a
state are computed once.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from uvms._jit import jit_inline
from uvms.model.dynamics import forward_dynamics_inline
from uvms.model.kinematics import Frames, frames_of
from uvms.model.plant import Plant, Vec5

Array = npt.NDArray[np.float64]


@jit_inline
def _axpy(x: Vec5, a: float, y: Vec5) -> Vec5:
    """``x + a y``."""
    return (x[0] + a * y[0], x[1] + a * y[1], x[2] + a * y[2], x[3] + a * y[3], x[4] + a * y[4])


@jit_inline
def _advance(x: Vec5, sixth: float, k1: Vec5, k2: Vec5, k3: Vec5, k4: Vec5) -> Vec5:
    """``x + dt/6 (k1 + 2 k2 + 2 k3 + k4)``, ``sixth`` being ``dt / 6``."""
    return (
        x[0] + sixth * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
        x[1] + sixth * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
        x[2] + sixth * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]),
        x[3] + sixth * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3]),
        x[4] + sixth * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4]),
    )


@jit_inline
def rk4_of(
    p: Plant,
    q: Vec5,
    dq: Vec5,
    f: Frames,
    tau: Vec5,
    vcx: float,
    vcy: float,
    tau_ext: Vec5,
    dt: float,
) -> tuple[bool, Vec5, Vec5, Vec5]:
    """One RK4 step of ``dt`` [s] from ``(q, q̇)``, whose frames are ``f``: ``(ok, q, q̇, q̈(t))``.

    ``q̈(t)`` is the first stage, the acceleration at the start. ``ok`` is ``False`` if a stage met
    a singular mass matrix; the state returned is then the start state.
    """
    half = 0.5 * dt
    # The four stages in one loop: one inlined copy of the forward dynamics, not four (each
    # copy costs seconds of compile time), and no call in the hot loop.
    fs = f
    vs = dq
    qs = q
    a1 = a2 = a3 = a4 = v2 = v3 = v4 = dq
    for stage in range(4):
        if stage > 0:
            fs = frames_of(p, qs)
        ok, a = forward_dynamics_inline(p, fs, vs, tau, vcx, vcy, tau_ext)
        if not ok:
            return False, q, dq, a
        if stage == 0:
            a1 = a
            v2 = _axpy(dq, half, a1)
            qs = _axpy(q, half, dq)
            vs = v2
        elif stage == 1:
            a2 = a
            v3 = _axpy(dq, half, a2)
            qs = _axpy(q, half, v2)
            vs = v3
        elif stage == 2:
            a3 = a
            v4 = _axpy(dq, dt, a3)
            qs = _axpy(q, dt, v3)
            vs = v4
        else:
            a4 = a
    sixth = dt / 6.0
    return True, _advance(q, sixth, dq, v2, v3, v4), _advance(dq, sixth, a1, a2, a3, a4), a1
