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
from uvms.model.dynamics import terms
from uvms.model.kinematics import jacobian_dot_qdot, jacobian_into
from uvms.model.linalg import cho_solve_upper, cholesky_upper

Array = npt.NDArray[np.float64]


@jit
def task_space_work() -> tuple[Array, Array, Array, Array, Array, Array]:
    """Fresh work arrays for :func:`task_space_into`: ``M`` (5 × 5), then ``h, d, x0, x1, y`` (5 each)."""
    return np.empty((5, 5)), np.empty(5), np.empty(5), np.empty(5), np.empty(5), np.empty(5)


@jit_inline
def task_space_into(
    P: Array,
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

    ``M`` (5 × 5), ``h, d, x0, x1, y`` (5 each) are work arrays (:func:`task_space_work`); on return
    ``M`` holds the Cholesky factor of the mass matrix, ``h`` the bias and ``d`` the damping.
    Returns ``False`` when the mass matrix or ``J M⁻¹ Jᵀ`` is singular (the arm stretched out or
    folded is fine: the vehicle's own degrees of freedom keep ``J`` of full rank).
    """
    terms(P, q, dq, vcx, vcy, M, h, d)
    if not cholesky_upper(M):
        return False
    jacobian_into(P, q, J)
    for i in range(5):
        x0[i] = J[0, i]
        x1[i] = J[1, i]
        y[i] = h[i] + d[i]
    cho_solve_upper(M, x0)
    cho_solve_upper(M, x1)
    cho_solve_upper(M, y)
    a00 = 0.0
    a01 = 0.0
    a11 = 0.0
    jy0 = 0.0
    jy1 = 0.0
    for i in range(5):
        a00 += J[0, i] * x0[i]
        a01 += J[0, i] * x1[i]
        a11 += J[1, i] * x1[i]
        jy0 += J[0, i] * y[i]
        jy1 += J[1, i] * y[i]
    det = a00 * a11 - a01 * a01
    if not det > 0.0:
        return False
    Lam[0, 0] = a11 / det
    Lam[0, 1] = -a01 / det
    Lam[1, 0] = -a01 / det
    Lam[1, 1] = a00 / det
    ax, ay = jacobian_dot_qdot(P, q, dq)
    r0 = jy0 - ax
    r1 = jy1 - ay
    N_mu[0] = Lam[0, 0] * r0 + Lam[0, 1] * r1
    N_mu[1] = Lam[1, 0] * r0 + Lam[1, 1] * r1
    for i in range(5):
        J_bar[i, 0] = x0[i] * Lam[0, 0] + x1[i] * Lam[1, 0]
        J_bar[i, 1] = x0[i] * Lam[0, 1] + x1[i] * Lam[1, 1]
    for i in range(5):
        for j in range(5):
            P_null[i, j] = (1.0 if i == j else 0.0) - J[0, i] * J_bar[j, 0] - J[1, i] * J_bar[j, 1]
    return True
