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
``2 n_steps + 1`` rows). The configuration advances by :mod:`uvms.simulation.stepping`, the
one stepping of every compiled loop: joints and a planar base as vectors (``q + v dt``), a free
base's pose on the group by Runge-Kutta-Munthe-Kaas (Munthe-Kaas 1999), so that the whole step is
of order 4 (``tests/simulation/test_prescribed.py`` measures the ratio 16). The prescribed
entries of each stage configuration are then overwritten with the samples. The loop allocates
nothing.

The drag terms ``|v| v`` (quadratic damping, cylinder cross-flow) are only C¹ where a velocity
crosses zero; there the observed order is lower (the accuracy is still that of RK4 away from it).

A non-finite state, ``|q_i|`` or ``|v_i|`` above the bound, or an ``M_ff`` that is not positive
definite stops the run as diverged with the last good state kept; ``stop[0]`` set from another
thread (Ctrl-C) stops it as interrupted within :data:`~uvms.simulation.interrupt.STOP_POLL` steps.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from uvms._jit import jit
from uvms.model.multibody import algorithms as A
from uvms.simulation.interrupt import STOP_POLL
from uvms.simulation.stepping import RATE_ROWS, advance, rk4_mean, stage_rates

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
    bf: Array,
    tau_p: Array,
) -> bool:
    """``a`` = the whole ``v̇`` at ``(q, v)`` with ``v̇_p`` = ``ap`` (joints; held rows 0), and ``τ_p``.

    ``b`` (nv), ``M`` (nv × nv), ``Mf`` (nf × nf) and ``bf`` (nf) are work. ``False`` if ``M_ff``
    is not PD.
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
        bf[i] = -b[f[i]]  # the right-hand side −(n_f + M_fp v̇_p)
    if nf > 0:
        if not A.cholesky(Mf, nf):
            return False
        A.cho_solve(Mf, nf, bf)
        for i in range(nf):
            a[f[i]] = bf[i]
    for k in range(npr):
        s = b[p[k]]
        for i in range(nf):
            s += M[p[k], f[i]] * a[f[i]]
        tau_p[k] = s
    return True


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
    bf = np.empty(max(nf, 1))
    tau = np.empty(max(npr, 1))
    scratch = np.empty(max(npr, 1))
    kb = np.zeros((RATE_ROWS, 6))  # a free base's stage rates [ẋ (earth); Θ̇], row 4 their RK4 mean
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
        ok = _accelerations(info, bodies, work, q, v, current, p, f, ap[j], n_joint, a1, b, M, Mf, bf, tau)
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
        stage_rates(base, q, v, kb, 0, th)
        # stage 2: t + dt/2 from (q, v) along k1
        for i in range(nv):
            v2[i] = v[i] + 0.5 * dt * a1[i]
        advance(base, nq, q, v, 0.5 * dt, kb, 0, qs, th)
        _impose(qp, vp, j + 1, n_joint, jq, p, qs, v2)
        ok &= _accelerations(
            info, bodies, work, qs, v2, current, p, f, ap[j + 1], n_joint, a2, b, M, Mf, bf, scratch
        )
        stage_rates(base, qs, v2, kb, 1, th)
        # stage 3: t + dt/2 along k2
        for i in range(nv):
            v3[i] = v[i] + 0.5 * dt * a2[i]
        advance(base, nq, q, v2, 0.5 * dt, kb, 1, qs, th)
        _impose(qp, vp, j + 1, n_joint, jq, p, qs, v3)
        ok &= _accelerations(
            info, bodies, work, qs, v3, current, p, f, ap[j + 1], n_joint, a3, b, M, Mf, bf, scratch
        )
        stage_rates(base, qs, v3, kb, 2, th)
        # stage 4: t + dt along k3
        for i in range(nv):
            v4[i] = v[i] + dt * a3[i]
        advance(base, nq, q, v3, dt, kb, 2, qs, th)
        _impose(qp, vp, j + 2, n_joint, jq, p, qs, v4)
        ok &= _accelerations(
            info, bodies, work, qs, v4, current, p, f, ap[j + 2], n_joint, a4, b, M, Mf, bf, scratch
        )
        stage_rates(base, qs, v4, kb, 3, th)
        rk4_mean(base, nv, v, v2, v3, v4, vw, kb)
        for i in range(nv):
            v4[i] = v[i] + dt / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i])
        advance(base, nq, q, vw, dt, kb, 4, q_next, th)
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
