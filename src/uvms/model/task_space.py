"""Operational-space (task-space) dynamics of the end-effector, compiled (EQUATIONS.md §2, eq. 8).

    Λ(q)  = (J M⁻¹ Jᵀ)⁻¹                        task-space inertia M_μ [kg], 2 × 2
    N_μ   = Λ (J M⁻¹ n(q, q̇, V_c) − J̇ q̇)         task-space bias [N]
    J̄     = M⁻¹ Jᵀ Λ                            dynamically consistent inverse, 5 × 2
    P_N   = I₅ − Jᵀ J̄ᵀ                          null-space projector for joint-space commands

so that with ``τ = Jᵀ F_μ + P_N τ₀`` the end-effector obeys ``Λ μ̈ + N_μ = F_μ`` exactly, whatever
``τ₀`` (Khatib's dynamically consistent decomposition). ``n = h + d + G`` is the model's whole
bias of :mod:`uvms.model.dynamics`.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from uvms._jit import jit, jit_inline
from uvms.model.dynamics import terms_of
from uvms.model.kinematics import Frames, Jacobian, frames_of, jacobian_dot_qdot_of, jacobian_of
from uvms.model.linalg import Upper, cho_solve5, cholesky5, write_upper
from uvms.model.plant import Plant, Record, Vec5, plant, vec5

Array = npt.NDArray[np.float64]
Pair = tuple[float, float]
Quad = tuple[float, float, float, float]
JBar = tuple[float, float, float, float, float, float, float, float, float, float]
"""``J̄`` (5 × 2) row by row: ``(J̄00, J̄01, J̄10, J̄11, ..., J̄41)``."""
TaskSpaceValues = tuple[bool, Quad, Pair, Jacobian, JBar, Upper, Vec5, Vec5]
"""``(ok, Λ, N_μ, J, J̄, R, h, d)`` of :func:`task_space_of`."""
TaskSpaceParts = tuple[bool, Quad, Pair, Jacobian, JBar, Upper, Vec5, Vec5, tuple[Vec5, Vec5], Pair]
"""``(ok, Λ, N_μ, J, J̄, R, h, d, Y, J̇ q̇)`` of :func:`task_space_parts`."""


@jit
def task_space_of(p: Plant, f: Frames, dq: Vec5, vcx: float, vcy: float) -> TaskSpaceValues:
    """``(ok, Λ, N_μ, J, J̄, R, h, d)`` at ``(q, q̇)``, ``f`` being the frames of ``q``.

    ``Λ`` is 2 × 2 row by row, ``J`` 2 × 5 and ``J̄`` 5 × 2 row by row, ``R`` the Cholesky factor
    of the mass matrix (:func:`~uvms.model.linalg.cholesky5`), ``h`` the bias and ``d`` the
    damping. The projector ``P_N`` is :func:`null_projector_entry`. ``ok`` is ``False`` (and the
    rest meaningless) when the mass matrix or ``J M⁻¹ Jᵀ`` is singular (the arm stretched out or
    folded is fine: the vehicle's own degrees of freedom keep ``J`` of full rank).
    """
    ok, Lam, N_mu, J, J_bar, R, h, d, _, _ = task_space_parts(p, f, dq, vcx, vcy)
    return ok, Lam, N_mu, J, J_bar, R, h, d


@jit_inline
def task_space_parts(p: Plant, f: Frames, dq: Vec5, vcx: float, vcy: float) -> TaskSpaceParts:
    """:func:`task_space_of` and two of its intermediates: ``(ok, Λ, N_μ, J, J̄, R, h, d, Y, J̇ q̇)``.

    ``Y = (M⁻¹ J₀ᵀ, M⁻¹ J₁ᵀ)`` are the columns of ``M⁻¹ Jᵀ`` (5 × 2), ``J̇ q̇`` the end-effector's
    centripetal acceleration (:func:`~uvms.model.kinematics.jacobian_dot_qdot_of`) [m/s²]: what the
    general kernel's task space (:func:`uvms.model.multibody.backend.task_space`) hands on besides,
    so that it does not compute them a second time.
    """
    M, h, d = terms_of(p, f, dq, vcx, vcy)
    J = jacobian_of(p, f)
    ok, R = cholesky5(M)
    if not ok:
        return False, (0.0, 0.0, 0.0, 0.0), (0.0, 0.0), J, J, R, h, d, (h, h), (0.0, 0.0)
    x0 = cho_solve5(R, (J[0], J[1], J[2], J[3], J[4]))
    x1 = cho_solve5(R, (J[5], J[6], J[7], J[8], J[9]))
    y = cho_solve5(R, (h[0] + d[0], h[1] + d[1], h[2] + d[2], h[3] + d[3], h[4] + d[4]))
    a00 = 0.0
    a01 = 0.0
    a11 = 0.0
    jy0 = 0.0
    jy1 = 0.0
    for i in range(5):
        a00 += J[i] * x0[i]
        a01 += J[i] * x1[i]
        a11 += J[5 + i] * x1[i]
        jy0 += J[i] * y[i]
        jy1 += J[5 + i] * y[i]
    det = a00 * a11 - a01 * a01
    if not det > 0.0:
        return False, (0.0, 0.0, 0.0, 0.0), (0.0, 0.0), J, J, R, h, d, (x0, x1), (0.0, 0.0)
    l00 = a11 / det
    l01 = -a01 / det
    l10 = -a01 / det
    l11 = a00 / det
    ax, ay = jacobian_dot_qdot_of(p, f, dq)
    r0 = jy0 - ax
    r1 = jy1 - ay
    N_mu = (l00 * r0 + l01 * r1, l10 * r0 + l11 * r1)
    J_bar = (
        x0[0] * l00 + x1[0] * l10,
        x0[0] * l01 + x1[0] * l11,
        x0[1] * l00 + x1[1] * l10,
        x0[1] * l01 + x1[1] * l11,
        x0[2] * l00 + x1[2] * l10,
        x0[2] * l01 + x1[2] * l11,
        x0[3] * l00 + x1[3] * l10,
        x0[3] * l01 + x1[3] * l11,
        x0[4] * l00 + x1[4] * l10,
        x0[4] * l01 + x1[4] * l11,
    )
    return True, (l00, l01, l10, l11), N_mu, J, J_bar, R, h, d, (x0, x1), (ax, ay)


@jit_inline
def null_projector_entry(J: Jacobian, J_bar: JBar, i: int, j: int) -> float:
    """``P_N[i, j]`` of ``P_N = I₅ − Jᵀ J̄ᵀ``."""
    return (1.0 if i == j else 0.0) - J[i] * J_bar[2 * j] - J[5 + i] * J_bar[2 * j + 1]


@jit
def task_space_work() -> tuple[Array, Array, Array, Array, Array, Array]:
    """Fresh work arrays for :func:`task_space_into`: ``M`` (5 × 5), then ``h, d, x0, x1, y`` (5 each)."""
    return np.empty((5, 5)), np.empty(5), np.empty(5), np.empty(5), np.empty(5), np.empty(5)


@jit
def task_space_into(
    P: Record,
    q: Array,
    dq: Array,
    vcx: float,
    vcy: float,
    Lam: Array,
    N_mu: Array,
    J: Array,
    J_bar: Array,
    P_null: Array,
    M: Array,
    h: Array,
    d: Array,
    x0: Array,
    x1: Array,
    y: Array,
) -> bool:
    """Fill ``Λ`` (2 × 2), ``N_μ`` (2), ``J`` (2 × 5), ``J̄`` (5 × 2) and ``P_N`` (5 × 5).

    The array form of :func:`task_space_of`. ``M`` (5 × 5), ``h, d, x0, x1, y`` (5 each) are work
    arrays (:func:`task_space_work`); on return ``M`` holds the Cholesky factor of the mass matrix,
    ``h`` the bias and ``d`` the damping. Returns ``False`` when the mass matrix or ``J M⁻¹ Jᵀ``
    is singular.
    """
    p = plant(P)
    ok, Lv, Nv, Jv, Bv, R, hv, dv = task_space_of(p, frames_of(p, vec5(q)), vec5(dq), vcx, vcy)
    write_upper(R, M)
    for i in range(5):
        h[i] = hv[i]
        d[i] = dv[i]
    if not ok:
        return False
    Lam[0, 0] = Lv[0]
    Lam[0, 1] = Lv[1]
    Lam[1, 0] = Lv[2]
    Lam[1, 1] = Lv[3]
    N_mu[0] = Nv[0]
    N_mu[1] = Nv[1]
    for i in range(5):
        J[0, i] = Jv[i]
        J[1, i] = Jv[5 + i]
        J_bar[i, 0] = Bv[2 * i]
        J_bar[i, 1] = Bv[2 * i + 1]
    for i in range(5):
        for j in range(5):
            P_null[i, j] = null_projector_entry(Jv, Bv, i, j)
    return True
