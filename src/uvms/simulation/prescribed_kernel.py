"""The compiled time loop of a run with prescribed coordinates (joints replayed, base DOFs held).

The equations of motion of the core, ``M(q) v̇ + n(q, v, V_c) = τ`` (Fossen 2011, eq. 7.190's
form for a vehicle with its arm; :mod:`uvms.model.multibody.algorithms`), partitioned into the
prescribed coordinates ``p`` (the replayed joints, then the held base coordinates) and the free
ones ``f``:

    [M_ff  M_fp] [v̇_f]   [n_f]   [τ_f]
    [M_pf  M_pp] [v̇_p] + [n_p] = [τ_p]

``v̇_p`` is given (the spline's ``q̈``, or 0 for a held coordinate) and ``τ_f = 0`` (no actuator
on a free coordinate), so

    M_ff v̇_f = −(n_f + M_fp v̇_p)              (the free accelerations)
    τ_p = M_pf v̇_f + M_pp v̇_p + n_p            (what the prescribed coordinates' actuators give)

One RNEA with ``v̇ = [0_f, v̇_p]`` gives ``b = M[:, p] v̇_p + n`` at once; the CRBA gives ``M``,
whose ``M_ff`` block is factored by Cholesky.

**Integration.** Classical RK4 on the free coordinates with the prescribed ones known functions
of time: at each stage time ``t + c dt`` (c = 0, ½, ½, 1) the prescribed coordinates take their
exact values, from arrays sampled before the loop at every half step (``qp``, ``vp``, ``ap``,
``2 n_steps + 1`` rows). Joints and a planar base are stepped as vectors
(:func:`uvms.simulation.spatial_kernel.integrate`, ``q + v dt``). A free base's pose is stepped
on the group by Runge-Kutta-Munthe-Kaas (Munthe-Kaas 1999): the position as the vector ODE
``ẋ = R(q) ν₁`` (earth frame, each stage's own ``R``), the attitude as ``R = R₀ exp(Θ)`` with
``Θ̇ = dexp⁻¹(ω) = ω + ½ Θ × ω + (1/12) Θ × (Θ × ω)`` (body-frame ``ω``), so that the whole step
is of order 4 (``tests/simulation/test_prescribed.py`` measures the ratio 16). Stepping the
position by ``R(q₀) ν̄ dt`` with the RK4-weighted ``ν̄`` and the attitude by ``exp(ω̄ dt)``, as
``spatial_kernel.rk4_step`` does, is only first order once the base rotates. The prescribed
entries of each stage configuration are then overwritten with the samples. The loop allocates
nothing.

The drag terms ``|v| v`` (quadratic damping, cylinder cross-flow) are only C¹ where a velocity
crosses zero; there the observed order is lower (the accuracy is still that of RK4 away from it).

A non-finite state, ``|q_i|`` or ``|v_i|`` above the bound, or an ``M_ff`` that is not positive
definite stops the run as diverged with the last good state kept; ``stop[0]`` set from another
thread (Ctrl-C) stops it as interrupted within :data:`~uvms.simulation.interrupt.STOP_POLL` steps.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from uvms._jit import jit, jit_inline
from uvms.model.multibody import algorithms as A
from uvms.model.spatial import quat_rotation
from uvms.simulation.interrupt import STOP_POLL
from uvms.simulation.orientation import quat_mul
from uvms.simulation.spatial_kernel import _exp_half, integrate

__all__ = ["CONFIG", "run"]

Array = npt.NDArray[np.float64]
Table = Any

CONFIG = np.dtype(
    [
        ("dt", np.float64),  # RK4 step [s]
        ("n_steps", np.int64),  # steps in the run
        ("log_every", np.int64),  # steps per log row
        ("bound", np.float64),  # divergence bound on |q_i|, |v_i|
        ("t0", np.float64),  # the first step's time [s]
        ("n_joint", np.int64),  # prescribed joints (the first entries of p)
        ("current", np.float64, (3,)),  # V_c, earth frame [m/s]
    ]
)
"""The run's clock, sizes and environment (one record)."""


@jit
def _accelerations(
    info: Table,
    bodies: Table,
    work: Table,
    q: Array,
    v: Array,
    current: Array,
    p: npt.NDArray[np.int64],
    f: npt.NDArray[np.int64],
    ap: Array,
    n_joint: int,
    a: Array,
    b: Array,
    M: Array,
    Mf: Array,
    tau_p: Array,
) -> bool:
    """``a`` = the whole ``v̇`` at ``(q, v)`` with ``v̇_p`` = ``ap`` (joints; held rows 0), and ``τ_p``.

    ``b`` (nv), ``M`` (nv × nv) and ``Mf`` (nf × nf) are work. ``False`` if ``M_ff`` is not PD.
    """
    nv = info[0]["nv"]
    npr = p.shape[0]
    nf = f.shape[0]
    A.kinematics(info, bodies, work, q)
    for i in range(nv):
        a[i] = 0.0
    for k in range(n_joint):
        a[p[k]] = ap[k]
    A.rnea(info, bodies, work, v, a, current, A.ALL_TERMS, b)
    A.crba(info, bodies, work, M)
    for i in range(nf):
        for j in range(nf):
            Mf[i, j] = M[f[i], f[j]]
        b[f[i]] = -b[f[i]]  # the right-hand side −(n_f + M_fp v̇_p), solved in place
    if nf > 0:
        if not A.cholesky(Mf, nf):
            return False
        _solve_gathered(Mf, nf, f, b)
        for i in range(nf):
            a[f[i]] = b[f[i]]
    for k in range(npr):
        s = b[p[k]]
        for i in range(nf):
            s += M[p[k], f[i]] * a[f[i]]
        tau_p[k] = s
    return True


@jit
def _solve_gathered(L: Array, n: int, idx: npt.NDArray[np.int64], x: Array) -> None:
    """Solve ``L Lᵀ y = x[idx]`` in place of ``x[idx]``."""
    for i in range(n):
        t = x[idx[i]]
        for k in range(i):
            t -= L[i, k] * x[idx[k]]
        x[idx[i]] = t / L[i, i]
    for i in range(n - 1, -1, -1):
        t = x[idx[i]]
        for k in range(i + 1, n):
            t -= L[k, i] * x[idx[k]]
        x[idx[i]] = t / L[i, i]


@jit_inline
def _base_rate(q: Array, v: Array, kb: Array, row: int) -> None:
    """``kb[row] = [R(q) ν₁; ω]``: the earth-frame rate of a free base's position, and its body rate."""
    R00, R01, R02, R10, R11, R12, R20, R21, R22 = quat_rotation(q[3], q[4], q[5], q[6])
    kb[row, 0] = R00 * v[0] + R01 * v[1] + R02 * v[2]
    kb[row, 1] = R10 * v[0] + R11 * v[1] + R12 * v[2]
    kb[row, 2] = R20 * v[0] + R21 * v[1] + R22 * v[2]
    kb[row, 3] = v[3]
    kb[row, 4] = v[4]
    kb[row, 5] = v[5]


@jit_inline
def _dexpinv(th: Array, kb: Array, row: int) -> None:
    """``Θ̇ = ω + ½ Θ × ω + (1/12) Θ × (Θ × ω)`` in place of ``kb[row, 3:6]`` (``R = R₀ exp(Θ)``).

    The series ``Σ B_k/k! ad_{−Θ}^k ω`` of the inverse of the exponential map's differential,
    kept to ``k = 2`` (``B_3 = 0``, so to ``k = 3``): with ``Θ = O(dt)`` the next term changes a
    step by ``O(dt⁵)``, as RK4 needs (Munthe-Kaas 1999, High order Runge-Kutta methods on manifolds).
    """
    w = (kb[row, 3], kb[row, 4], kb[row, 5])
    t = (th[0], th[1], th[2])
    c1 = (t[1] * w[2] - t[2] * w[1], t[2] * w[0] - t[0] * w[2], t[0] * w[1] - t[1] * w[0])
    c2 = (t[1] * c1[2] - t[2] * c1[1], t[2] * c1[0] - t[0] * c1[2], t[0] * c1[1] - t[1] * c1[0])
    for i in range(3):
        kb[row, 3 + i] = w[i] + 0.5 * c1[i] + c2[i] / 12.0


@jit_inline
def _base_stage(q: Array, kb: Array, row: int, h: float, qs: Array, th: Array) -> None:
    """A free base's stage pose ``x + h ẋ``, ``q ⊗ exp(Θ/2)`` with ``Θ = h Θ̇`` (``th`` receives Θ)."""
    for i in range(3):
        qs[i] = q[i] + h * kb[row, i]
        th[i] = h * kb[row, 3 + i]
    d0, d1, d2, d3 = _exp_half(th[0], th[1], th[2])
    n = math.sqrt(q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6])
    a0, a1, a2, a3 = quat_mul(q[3] / n, q[4] / n, q[5] / n, q[6] / n, d0, d1, d2, d3)
    m = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2 + a3 * a3)
    qs[3] = a0 / m
    qs[4] = a1 / m
    qs[5] = a2 / m
    qs[6] = a3 / m


@jit
def _impose(
    qp: Array,
    vp: Array,
    row: int,
    n_joint: int,
    jq: npt.NDArray[np.int64],
    p: npt.NDArray[np.int64],
    q: Array,
    v: Array,
) -> None:
    """The prescribed coordinates of ``(q, v)`` at sample ``row``: joints from the samples, held rates 0."""
    for k in range(n_joint):
        q[jq[k]] = qp[row, k]
        v[p[k]] = vp[row, k]
    for k in range(n_joint, p.shape[0]):
        v[p[k]] = 0.0


@jit
def run(
    info: Table,
    bodies: Table,
    work: Table,
    config: Table,
    p: npt.NDArray[np.int64],
    f: npt.NDArray[np.int64],
    jq: npt.NDArray[np.int64],
    qp: Array,
    vp: Array,
    ap: Array,
    state: Array,
    log_t: Array,
    log_q: Array,
    log_v: Array,
    log_tau: Array,
    out: Array,
    stop: npt.NDArray[np.int64],
) -> int:
    """Replay one run; returns its status (0 completed, 1 diverged, 2 interrupted).

    ``p`` the prescribed velocity coordinates (the ``n_joint`` joints first, then the held base
    coordinates), ``f`` the free ones, ``jq`` the joints' entries of ``q``; ``qp``, ``vp``, ``ap``
    (``2 n_steps + 1`` × n_joint) the joints' ``q, q̇, q̈`` at every half step; ``state`` (nq + nv)
    the initial state on entry and the last good state on return; the log rows (``t``, ``q``,
    ``v``, ``τ_p``) every ``log_every`` steps and at the end, as many as the arrays hold;
    ``out`` = [status, t_end, rows written].
    """
    c = config[0]
    i0 = info[0]
    nq = i0["nq"]
    nv = i0["nv"]
    base = i0["base"]
    dt = c["dt"]
    n_steps = c["n_steps"]
    log_every = c["log_every"]
    bound = c["bound"]
    n_joint = c["n_joint"]
    current = c["current"]
    npr = p.shape[0]
    nf = f.shape[0]
    t0 = c["t0"]
    q = state[:nq].copy()
    v = state[nq : nq + nv].copy()
    qs = np.empty(nq)
    q_next = np.empty(nq)
    v2 = np.empty(nv)
    v3 = np.empty(nv)
    v4 = np.empty(nv)
    vw = np.empty(nv)
    a1 = np.empty(nv)
    a2 = np.empty(nv)
    a3 = np.empty(nv)
    a4 = np.empty(nv)
    b = np.empty(nv)
    M = np.empty((nv, nv))
    Mf = np.empty((max(nf, 1), max(nf, 1)))
    tau = np.empty(max(npr, 1))
    scratch = np.empty(max(npr, 1))
    free = base == A.FREE
    kb = np.zeros((5, 6))  # a free base's stage rates [ẋ (earth); Θ̇], row 4 their RK4 mean
    th = np.zeros(3)
    status = 0
    rows = 0
    done = 0  # steps completed: q, v are the state at t0 + done dt
    for k in range(n_steps + 1):
        if k % STOP_POLL == 0 and stop[0] != 0:
            status = 2
            break
        t = t0 + k * dt
        j = 2 * k
        _impose(qp, vp, j, n_joint, jq, p, q, v)
        ok = _accelerations(info, bodies, work, q, v, current, p, f, ap[j], n_joint, a1, b, M, Mf, tau)
        if not ok:
            status = 1
            break
        if (k % log_every == 0 or k == n_steps) and rows < log_t.shape[0]:
            log_t[rows] = t
            for i in range(nq):
                log_q[rows, i] = q[i]
            for i in range(nv):
                log_v[rows, i] = v[i]
            for i in range(npr):
                log_tau[rows, i] = tau[i]
            rows += 1
        if k == n_steps:
            break
        if free:
            _base_rate(q, v, kb, 0)
        # stage 2: t + dt/2 from (q, v) along k1
        for i in range(nv):
            v2[i] = v[i] + 0.5 * dt * a1[i]
        integrate(base, nq, nv, q, v, 0.5 * dt, qs)
        if free:
            _base_stage(q, kb, 0, 0.5 * dt, qs, th)
        _impose(qp, vp, j + 1, n_joint, jq, p, qs, v2)
        ok &= _accelerations(
            info, bodies, work, qs, v2, current, p, f, ap[j + 1], n_joint, a2, b, M, Mf, scratch
        )
        if free:
            _base_rate(qs, v2, kb, 1)
            _dexpinv(th, kb, 1)
        # stage 3: t + dt/2 along k2
        for i in range(nv):
            v3[i] = v[i] + 0.5 * dt * a2[i]
        integrate(base, nq, nv, q, v2, 0.5 * dt, qs)
        if free:
            _base_stage(q, kb, 1, 0.5 * dt, qs, th)
        _impose(qp, vp, j + 1, n_joint, jq, p, qs, v3)
        ok &= _accelerations(
            info, bodies, work, qs, v3, current, p, f, ap[j + 1], n_joint, a3, b, M, Mf, scratch
        )
        if free:
            _base_rate(qs, v3, kb, 2)
            _dexpinv(th, kb, 2)
        # stage 4: t + dt along k3
        for i in range(nv):
            v4[i] = v[i] + dt * a3[i]
        integrate(base, nq, nv, q, v3, dt, qs)
        if free:
            _base_stage(q, kb, 2, dt, qs, th)
        _impose(qp, vp, j + 2, n_joint, jq, p, qs, v4)
        ok &= _accelerations(
            info, bodies, work, qs, v4, current, p, f, ap[j + 2], n_joint, a4, b, M, Mf, scratch
        )
        if free:
            _base_rate(qs, v4, kb, 3)
            _dexpinv(th, kb, 3)
        for i in range(nv):
            vw[i] = (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]) / 6.0
            v4[i] = v[i] + dt / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i])
        integrate(base, nq, nv, q, vw, dt, q_next)
        if free:
            for i in range(6):
                kb[4, i] = (kb[0, i] + 2.0 * kb[1, i] + 2.0 * kb[2, i] + kb[3, i]) / 6.0
            _base_stage(q, kb, 4, dt, q_next, th)
        _impose(qp, vp, j + 2, n_joint, jq, p, q_next, v4)
        for i in range(nq):
            if not abs(q_next[i]) <= bound:
                ok = False
        for i in range(nv):
            if not abs(v4[i]) <= bound:
                ok = False
        if not ok:  # keep the last good state
            status = 1
            break
        for i in range(nq):
            q[i] = q_next[i]
        for i in range(nv):
            v[i] = v4[i]
        done = k + 1
    for i in range(nq):
        state[i] = q[i]
    for i in range(nv):
        state[nq + i] = v[i]
    out[0] = status
    out[1] = t0 + done * dt
    out[2] = rows
    return status
