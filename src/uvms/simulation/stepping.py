"""How a configuration advances in an RK4 step: vectors by ``q + h v``, a free base by RKMK (order 4).

One implementation for every compiled time loop (the spatial closed loop,
:mod:`uvms.simulation.kernel`, and the replay, :mod:`uvms.simulation.prescribed_kernel`).

Joints and a planar base are vectors: a stage configuration is ``q + h v_s`` with the stage's
velocity ``v_s`` and the step's ``q + dt v̄`` with the RK4 mean ``v̄`` (classical RK4). A free
base's pose ``(x, R)`` lives on a group and is stepped by Runge-Kutta-Munthe-Kaas (Munthe-Kaas
1999, *High order Runge-Kutta methods on manifolds*): the position as the vector ODE
``ẋ = R ν₁`` (earth frame, each stage's own rotation ``R``; Fossen 2011, eq. 2.40), the attitude as
``R = R₀ exp(Θ)`` with the body-frame rate ``ω`` (Fossen's ``ν₂``) mapped by

    Θ̇ = dexp⁻¹_Θ(ω) = ω + ½ Θ × ω + (1/12) Θ × (Θ × ω),

so that the whole step is of order 4 (``tests/simulation/test_stepping.py`` and
``tests/simulation/test_prescribed.py`` measure the error ratio 16 when ``dt`` halves). Stepping
the pose by ``R(q₀) ν̄ dt`` and ``exp(ω̄ dt)`` with the RK4-weighted velocities instead is only
first order once the base rotates.

A step uses the rates table ``kb`` (at least 5 × 6: row ``s`` = stage ``s``'s ``[ẋ; Θ̇]``, row 4
their RK4 mean) and ``th`` (3, the stage's ``Θ``); neither is read for other bases. The order of
calls in one step from ``(q, v)`` with stage velocities ``v₁ = v, v₂, v₃, v₄``::

    stage_rates(base, q, v, kb, 0, th)           # stage 1 (Θ = 0)
    advance(base, nq, q, v, dt/2, kb, 0, qs, th)  # stage 2's configuration; then its v̇ at (qs, v₂)
    stage_rates(base, qs, v2, kb, 1, th)
    advance(base, nq, q, v2, dt/2, kb, 1, qs, th) # stage 3
    stage_rates(base, qs, v3, kb, 2, th)
    advance(base, nq, q, v3, dt, kb, 2, qs, th)   # stage 4
    stage_rates(base, qs, v4, kb, 3, th)
    rk4_mean(base, nv, v, v2, v3, v4, vbar, kb)
    advance(base, nq, q, vbar, dt, kb, 4, q_next, th)

Nothing allocates.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from uvms._jit import jit, jit_inline
from uvms.model.multibody import algorithms as A
from uvms.model.spatial import quat_rotation
from uvms.simulation.orientation import quat_mul

__all__ = ["RATE_ROWS", "advance", "exp_half", "rk4_mean", "stage_rates"]

Array = npt.NDArray[np.float64]

RATE_ROWS = 5
"""Rows of the rates table ``kb``: the four stages' ``[ẋ; Θ̇]`` and their RK4 mean."""


@jit_inline
def exp_half(x: float, y: float, z: float) -> tuple[float, float, float, float]:
    """The unit quaternion ``exp([x, y, z]/2)`` of a rotation vector [rad]."""
    angle = math.sqrt(x * x + y * y + z * z)
    if angle > 0.0:
        k = math.sin(0.5 * angle) / angle
        return math.cos(0.5 * angle), k * x, k * y, k * z
    return 1.0, 0.0, 0.0, 0.0


@jit_inline
def _rotate(w: float, x: float, y: float, z: float, tx: float, ty: float, tz: float, out: Array) -> None:
    """``out[3:7]`` = the unit quaternion ``(w, x, y, z) ⊗ exp(Θ/2)``, normalised (Θ [rad], body frame)."""
    d0, d1, d2, d3 = exp_half(tx, ty, tz)
    a0, a1, a2, a3 = quat_mul(w, x, y, z, d0, d1, d2, d3)
    m = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2 + a3 * a3)
    out[3] = a0 / m
    out[4] = a1 / m
    out[5] = a2 / m
    out[6] = a3 / m


@jit
def stage_rates(base: int, q: Array, v: Array, kb: Array, row: int, th: Array) -> None:
    """``kb[row] = [R(q) ν₁; dexp⁻¹_Θ(ω)]`` for a free base at stage ``row`` (nothing otherwise).

    ``q``, ``v`` the stage's configuration and velocity; ``th`` the stage's ``Θ`` as left by the
    :func:`advance` that made ``q`` (row 0, the step's start: ``Θ = 0``, not read). The series
    ``Σ B_k/k! ad_{−Θ}^k ω`` of the inverse of the exponential map's differential is kept to
    ``k = 2`` (``B_3 = 0``, so to ``k = 3``): with ``Θ = O(dt)`` the next term changes a step by
    ``O(dt⁵)``, as RK4 needs.
    """
    if base != A.FREE:
        return
    R00, R01, R02, R10, R11, R12, R20, R21, R22 = quat_rotation(q[3], q[4], q[5], q[6])
    kb[row, 0] = R00 * v[0] + R01 * v[1] + R02 * v[2]
    kb[row, 1] = R10 * v[0] + R11 * v[1] + R12 * v[2]
    kb[row, 2] = R20 * v[0] + R21 * v[1] + R22 * v[2]
    w0, w1, w2 = v[3], v[4], v[5]
    if row == 0:
        kb[row, 3] = w0
        kb[row, 4] = w1
        kb[row, 5] = w2
        return
    t0, t1, t2 = th[0], th[1], th[2]
    c0, c1, c2 = t1 * w2 - t2 * w1, t2 * w0 - t0 * w2, t0 * w1 - t1 * w0
    e0, e1, e2 = t1 * c2 - t2 * c1, t2 * c0 - t0 * c2, t0 * c1 - t1 * c0
    kb[row, 3] = w0 + 0.5 * c0 + e0 / 12.0
    kb[row, 4] = w1 + 0.5 * c1 + e1 / 12.0
    kb[row, 5] = w2 + 0.5 * c2 + e2 / 12.0


@jit
def advance(
    base: int, nq: int, q: Array, v: Array, h: float, kb: Array, row: int, out: Array, th: Array
) -> None:
    """``out`` = ``q`` advanced by ``h`` [s]: vector coordinates along ``v``, a free base along ``kb[row]``.

    Joints and a planar base ``q + h v``; a free base's position ``x + h kb[row, 0:3]`` and
    attitude ``q ⊗ exp(Θ/2)`` with ``Θ = h kb[row, 3:6]`` (``th`` receives ``Θ``, for the next
    :func:`stage_rates`).
    """
    if base != A.FREE:
        for i in range(nq):
            out[i] = q[i] + v[i] * h
        return
    for i in range(7, nq):
        out[i] = q[i] + v[i - 1] * h
    for i in range(3):
        out[i] = q[i] + h * kb[row, i]
        th[i] = h * kb[row, 3 + i]
    n = math.sqrt(q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6])
    _rotate(q[3] / n, q[4] / n, q[5] / n, q[6] / n, th[0], th[1], th[2], out)


@jit
def rk4_mean(base: int, nv: int, v1: Array, v2: Array, v3: Array, v4: Array, vbar: Array, kb: Array) -> None:
    """``vbar = (v₁ + 2 v₂ + 2 v₃ + v₄)/6`` and, for a free base, ``kb[4]`` = the same mean of rows 0-3."""
    for i in range(nv):
        vbar[i] = (v1[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]) / 6.0
    if base == A.FREE:
        for i in range(6):
            kb[4, i] = (kb[0, i] + 2.0 * kb[1, i] + 2.0 * kb[2, i] + kb[3, i]) / 6.0
