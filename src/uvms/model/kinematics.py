"""Forward kinematics of the planar vehicle + 2R arm (the paper's eq. 2-3), compiled.

Generalised coordinates ``q = [x, y, ψ, θ1, θ2]`` in the earth frame: the vehicle's position [m] and
yaw [rad], then the two joint angles [rad]. The first joint sits at ``base_offset`` in the body
frame; link 1 points along the angle ``φ1 = ψ + θ1``, link 2 along ``φ2 = ψ + θ1 + θ2``.

Positions here are *relative to the vehicle origin* ``o = (x, y)``; the Jacobian of a point p has
the columns ``(1, 0)``, ``(0, 1)`` for x and y and ``ẑ × (p − o_j)`` for each revolute coordinate j
that moves it (ψ turns the whole system about o, θ1 about the base, θ2 about joint 2).

**Hot path.** The ``*_of`` functions take values only (the :class:`~uvms.model.plant.Plant`, state
tuples) and the :data:`Frames` of the state, which a caller computes once per state with
:func:`frames_of` and hands to every function that needs it (the trigonometry is the dearest part
of the model). The array functions (:func:`frames`, :func:`end_effector`, :func:`jacobian_into`,
:func:`jacobian_dot_qdot`) are the same computations for callers that hold arrays.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from uvms._jit import jit_inline
from uvms.model.plant import Plant, Record, Vec5, plant, vec5

Array = npt.NDArray[np.float64]
Frames = tuple[float, float, float, float, float, float, float, float, float, float]
"""``(c0, s0, c1, s1, c2, s2, rbx, rby, rjx, rjy)`` of a configuration (:func:`frames_of`)."""
Jacobian = tuple[float, float, float, float, float, float, float, float, float, float]
"""The 2 × 5 task Jacobian row by row: ``(J00, ..., J04, J10, ..., J14)``."""


@jit_inline
def frames_of(p: Plant, q: Vec5) -> Frames:
    """Return ``(c0, s0, c1, s1, c2, s2, rbx, rby, rjx, rjy)`` at the configuration ``q``.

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
    bx = p.base_x
    by = p.base_y
    rbx = c0 * bx - s0 * by
    rby = s0 * bx + c0 * by
    l1 = p.length1
    rjx = rbx + l1 * c1
    rjy = rby + l1 * s1
    return c0, s0, c1, s1, c2, s2, rbx, rby, rjx, rjy


@jit_inline
def end_effector_of(p: Plant, q: Vec5, f: Frames) -> tuple[float, float]:
    """End-effector position ``μ = f(q) = (x_t, y_t)`` in the earth frame [m] (eq. 2)."""
    l2 = p.length2
    return q[0] + f[8] + l2 * f[4], q[1] + f[9] + l2 * f[5]


@jit_inline
def jacobian_of(p: Plant, f: Frames) -> Jacobian:
    """The task Jacobian ``J(q) = ∂μ/∂q`` (2 × 5, eq. 3), row by row."""
    _c0, _s0, _c1, _s1, c2, s2, rbx, rby, rjx, rjy = f
    l2 = p.length2
    ex = rjx + l2 * c2
    ey = rjy + l2 * s2
    return (1.0, 0.0, -ey, -(ey - rby), -l2 * s2, 0.0, 1.0, ex, ex - rbx, l2 * c2)


@jit_inline
def jacobian_dot_qdot_of(p: Plant, f: Frames, dq: Vec5) -> tuple[float, float]:
    """``J̇(q, q̇) q̇`` [m/s²]: the end-effector acceleration at ``q̈ = 0`` (centripetal terms)."""
    _c0, _s0, c1, s1, c2, s2, rbx, rby, _rjx, _rjy = f
    l1 = p.length1
    l2 = p.length2
    w0 = dq[2]
    w1 = w0 + dq[3]
    w2 = w1 + dq[4]
    ax = -w0 * w0 * rbx - w1 * w1 * l1 * c1 - w2 * w2 * l2 * c2
    ay = -w0 * w0 * rby - w1 * w1 * l1 * s1 - w2 * w2 * l2 * s2
    return ax, ay


@jit_inline
def frames(P: Record, q: Array) -> Frames:
    """:func:`frames_of` for the parameter record ``P`` and the array ``q``."""
    return frames_of(plant(P), vec5(q))


@jit_inline
def end_effector(P: Record, q: Array) -> tuple[float, float]:
    """End-effector position ``μ = f(q) = (x_t, y_t)`` in the earth frame [m] (eq. 2)."""
    p = plant(P)
    qv = vec5(q)
    return end_effector_of(p, qv, frames_of(p, qv))


@jit_inline
def jacobian_into(P: Record, q: Array, J: Array) -> None:
    """Write the task Jacobian ``J(q) = ∂μ/∂q`` (2 × 5, eq. 3) into ``J``."""
    p = plant(P)
    Jv = jacobian_of(p, frames_of(p, vec5(q)))
    for i in range(5):
        J[0, i] = Jv[i]
        J[1, i] = Jv[5 + i]


@jit_inline
def jacobian_dot_qdot(P: Record, q: Array, dq: Array) -> tuple[float, float]:
    """``J̇(q, q̇) q̇`` [m/s²]: the end-effector acceleration at ``q̈ = 0`` (centripetal terms)."""
    p = plant(P)
    return jacobian_dot_qdot_of(p, frames_of(p, vec5(q)), vec5(dq))
