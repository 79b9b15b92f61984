"""Forward kinematics of the planar vehicle + 2R arm (the paper's eq. 2-3), compiled.

Generalised coordinates ``q = [x, y, ψ, θ1, θ2]`` in the earth frame: the vehicle's position [m] and
yaw [rad], then the two joint angles [rad]. The first joint sits at ``base_offset`` in the body
frame; link 1 points along the angle ``φ1 = ψ + θ1``, link 2 along ``φ2 = ψ + θ1 + θ2``.

Positions here are *relative to the vehicle origin* ``o = (x, y)``; the Jacobian of a point p has
the columns ``(1, 0)``, ``(0, 1)`` for x and y and ``ẑ × (p − o_j)`` for each revolute coordinate j
that moves it (ψ turns the whole system about o, θ1 about the base, θ2 about joint 2).

All functions are scalar style and allocate nothing.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from uvms._jit import jit_inline
from uvms.model import layout as L

Array = npt.NDArray[np.float64]


@jit_inline
def frames(P: Array, q: Array) -> tuple[float, float, float, float, float, float, float, float, float, float]:
    """Return ``(c0, s0, c1, s1, c2, s2, rbx, rby, rjx, rjy)``.

    ``(ck, sk)`` are cos and sin of ψ, φ1, φ2; ``rb`` is the arm base and ``rj`` joint 2, both
    relative to the vehicle origin, in the earth frame [m].
    """
    psi = q[2]
    phi1 = psi + q[3]
    phi2 = phi1 + q[4]
    c0 = math.cos(psi)
    s0 = math.sin(psi)
    c1 = math.cos(phi1)
    s1 = math.sin(phi1)
    c2 = math.cos(phi2)
    s2 = math.sin(phi2)
    bx = P[L.BASE_X]
    by = P[L.BASE_Y]
    rbx = c0 * bx - s0 * by
    rby = s0 * bx + c0 * by
    l1 = P[L.LINK0 + L.L_LENGTH]
    rjx = rbx + l1 * c1
    rjy = rby + l1 * s1
    return c0, s0, c1, s1, c2, s2, rbx, rby, rjx, rjy


@jit_inline
def end_effector(P: Array, q: Array) -> tuple[float, float]:
    """End-effector position ``μ = f(q) = (x_t, y_t)`` in the earth frame [m] (eq. 2)."""
    _c0, _s0, _c1, _s1, c2, s2, _rbx, _rby, rjx, rjy = frames(P, q)
    l2 = P[L.LINK0 + L.LINK_STRIDE + L.L_LENGTH]
    return q[0] + rjx + l2 * c2, q[1] + rjy + l2 * s2


@jit_inline
def jacobian_into(P: Array, q: Array, J: Array) -> None:
    """Write the task Jacobian ``J(q) = ∂μ/∂q`` (2 × 5, eq. 3) into ``J``."""
    _c0, _s0, _c1, _s1, c2, s2, rbx, rby, rjx, rjy = frames(P, q)
    l2 = P[L.LINK0 + L.LINK_STRIDE + L.L_LENGTH]
    ex = rjx + l2 * c2
    ey = rjy + l2 * s2
    J[0, 0] = 1.0
    J[1, 0] = 0.0
    J[0, 1] = 0.0
    J[1, 1] = 1.0
    J[0, 2] = -ey
    J[1, 2] = ex
    J[0, 3] = -(ey - rby)
    J[1, 3] = ex - rbx
    J[0, 4] = -l2 * s2
    J[1, 4] = l2 * c2


@jit_inline
def jacobian_dot_qdot(P: Array, q: Array, dq: Array) -> tuple[float, float]:
    """``J̇(q, q̇) q̇`` [m/s²]: the end-effector acceleration at ``q̈ = 0`` (centripetal terms)."""
    _c0, _s0, c1, s1, c2, s2, rbx, rby, _rjx, _rjy = frames(P, q)
    l1 = P[L.LINK0 + L.L_LENGTH]
    l2 = P[L.LINK0 + L.LINK_STRIDE + L.L_LENGTH]
    w0 = dq[2]
    w1 = w0 + dq[3]
    w2 = w1 + dq[4]
    ax = -w0 * w0 * rbx - w1 * w1 * l1 * c1 - w2 * w2 * l2 * c2
    ay = -w0 * w0 * rby - w1 * w1 * l1 * s1 - w2 * w2 * l2 * s2
    return ax, ay
