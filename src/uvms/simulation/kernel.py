"""The compiled closed loop: plant, sensors, controller, observer and metrics in one time loop.

One call simulates one run (:func:`run`), with no Python work and no allocation inside the loop:

1. every control period ``T_c`` (zero-order hold), the sensors read ``q_m = q + mean + std ∘ z``
   (and ``q̇`` with optional noise), one fresh standard-normal draw per coordinate from the run's
   own generator (:mod:`uvms.rng`); the measured end-effector position comes from ``q_m``;
2. the controller evaluates the nominal task-space model ``Λ̂, N̂_μ, J, P_N`` at the measured state
   (the nominal model knows neither the current nor the disturbance), its sliding variable and
   law, subtracts the observer's estimate, adds the null-space term and saturates;
3. the observer state Υ advances by explicit Euler over ``T_c`` (eq. 20);
4. the plant advances ``T_c / dt`` RK4 steps under the held command (through the optional
   first-order actuator lag, averaged exactly over each step), the current and the disturbance;
   the true error metrics accumulate at every integration step.

The lumped disturbance the observer aims at is measured from the plant: ``τ_dis = Λ̂ μ̈ + N̂_μ − F_μ``
with ``μ̈`` the true end-effector acceleration at the sample (RK4's first stage), so the observer
error ``τ̃ = τ_dis − τ̂_dis`` and the Lyapunov function ``V = ½ sᵀs + ½ τ̃ᵀτ̃`` (26) are logged.

A state that stops being finite or leaves ``|q_i|, |q̇_i| <= bound`` stops the run; the last
finite state, the time and everything accumulated so far are kept.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from uvms._jit import jit, jit_inline
from uvms.controllers import sat, surface
from uvms.model.kinematics import end_effector_of, frames_of, jacobian_dot_qdot_of, jacobian_of
from uvms.model.plant import Vec5, plant
from uvms.model.task_space import null_projector_entry, task_space_of
from uvms.rng import normal_pair
from uvms.scenario.trajectories import desired
from uvms.simulation import layout as K
from uvms.simulation.effort import highpass_coefficients, highpass_start, highpass_step
from uvms.simulation.rk4 import rk4_of

Array = npt.NDArray[np.float64]


@jit
def _wrap(a: float) -> float:
    """Angle wrapped to (−π, π]."""
    return a - 2.0 * math.pi * math.floor((a + math.pi) / (2.0 * math.pi))


@jit_inline
def _toward(a: Vec5, b: Vec5, g: float) -> Vec5:
    """``a + (b − a) g``: the first-order lag's step from the command ``a`` and the actuator ``b``."""
    return (
        a[0] + (b[0] - a[0]) * g,
        a[1] + (b[1] - a[1]) * g,
        a[2] + (b[2] - a[2]) * g,
        a[3] + (b[3] - a[3]) * g,
        a[4] + (b[4] - a[4]) * g,
    )


@jit
def run(
    P: Array,
    Pn: Array,
    C: Array,
    rng: npt.NDArray[np.uint64],
    log: Array,
    trace: Array,
    out: Array,
    stop: npt.NDArray[np.int64],
) -> int:
    """Simulate one run. ``P``: true plant, ``Pn``: nominal model, ``C``: configuration.

    ``rng`` is the run's generator state (advanced in place), ``log`` the decimated log
    (rows × :data:`~uvms.simulation.layout.LOG_WIDTH`; zero rows log nothing), ``trace`` the
    true error norm ``‖e‖`` every ``C[TRACE_EVERY]`` control periods (as many points as it has
    room for; NaN after a divergence), ``out`` the accumulators (see :mod:`uvms.simulation.layout`).
    ``stop`` is a stop flag that another thread may set: the kernel looks at ``stop[0]`` about every
    ``STOP_POLL`` integration steps (at the start of a control period; at least every period) and,
    if it is set, ends there as interrupted, keeping what it computed. Returns the status (0
    completed, 1 diverged, 2 interrupted).
    """
    dt = C[K.DT]
    n_sub = int(C[K.N_SUB])
    poll = max(1, K.STOP_POLL // n_sub)  # about STOP_POLL integration steps between looks at stop
    n_ctrl = int(C[K.N_CTRL])
    log_every = int(C[K.LOG_EVERY])
    bound = C[K.BOUND]
    Tc = dt * n_sub
    vcx = C[K.CURRENT]
    vcy = C[K.CURRENT + 1]
    o = K.TAU_EXT
    tau_ext = (C[o], C[o + 1], C[o + 2], C[o + 3], C[o + 4])
    ctrl = int(C[K.CTRL])
    # Parameters, gains, path and state as values (tuples): arrays handed to a compiled function
    # are reference-counted at every call, and the compiler cannot keep them in registers.
    p = plant(P)
    pn = plant(Pn)
    o = K.GAINS
    g0 = (C[o], C[o + 1], C[o + 2], C[o + 3], C[o + 4], C[o + 5], C[o + 6], C[o + 7])
    o = K.GAINS + K.GAIN_ROW
    g1 = (C[o], C[o + 1], C[o + 2], C[o + 3], C[o + 4], C[o + 5], C[o + 6], C[o + 7])
    observer = C[K.OBSERVER] > 0.0
    gam0 = C[K.GAMMA]
    gam1 = C[K.GAMMA + 1]
    coupling = C[K.COUPLING]
    null_mode = int(C[K.NULL_MODE])
    traj_kind = int(C[K.TRAJ_KIND])
    o = K.TRAJ
    traj = (C[o], C[o + 1], C[o + 2], C[o + 3], C[o + 4], C[o + 5])
    vel_noise = C[K.VEL_NOISE] > 0.0
    lag = C[K.LAG]
    decay = math.exp(-dt / lag) if lag > 0.0 else 0.0
    mean_gain = (1.0 - decay) * lag / dt if lag > 0.0 else 0.0  # average of the lag response over a step
    tol = C[K.SETTLE_TOL]
    trace_every = max(1, int(C[K.TRACE_EVERY]))
    for i in range(trace.shape[0]):
        trace[i] = np.nan

    o = K.Q0
    q = (C[o], C[o + 1], C[o + 2], C[o + 3], C[o + 4])
    o = K.DQ0
    dq = (C[o], C[o + 1], C[o + 2], C[o + 3], C[o + 4])
    zero = (0.0, 0.0, 0.0, 0.0, 0.0)
    tau_cmd = zero
    tau_prev = zero
    tau_act = zero
    q_prev = q
    dq_prev = dq
    f_prev = frames_of(p, q)
    tau0 = np.empty(5)
    cmd = np.empty(5)
    hpc = highpass_coefficients(C[K.HF_CUTOFF], Tc)  # the high-pass of the high-frequency share
    hp = np.zeros((2, 5))  # its state per component of τ
    for i in range(K.OUT_SIZE):
        out[i] = 0.0
    out[K.REACH] = -1.0
    out[K.REACH + 1] = -1.0
    ups0 = 0.0
    ups1 = 0.0
    rows = 0
    status = K.STATUS_OK
    e2x = 0.0  # true squared errors at the start of the run, for the trapezoid end correction
    e2y = 0.0
    t = 0.0
    k = 0
    for k in range(n_ctrl):
        t = k * Tc
        if k % poll == 0 and stop[0] != 0:
            status = K.STATUS_INTERRUPTED
            break
        # 1. Sensors.
        z0, z1 = normal_pair(rng)
        z2, z3 = normal_pair(rng)
        z4, _ = normal_pair(rng)
        qm = (
            q[0] + C[K.NOISE_MEAN] + C[K.NOISE_STD] * z0,
            q[1] + C[K.NOISE_MEAN + 1] + C[K.NOISE_STD + 1] * z1,
            q[2] + C[K.NOISE_MEAN + 2] + C[K.NOISE_STD + 2] * z2,
            q[3] + C[K.NOISE_MEAN + 3] + C[K.NOISE_STD + 3] * z3,
            q[4] + C[K.NOISE_MEAN + 4] + C[K.NOISE_STD + 4] * z4,
        )
        dqm = dq
        if vel_noise:
            z0, z1 = normal_pair(rng)
            z2, z3 = normal_pair(rng)
            z4, _ = normal_pair(rng)
            dqm = (
                dq[0] + C[K.VEL_STD] * z0,
                dq[1] + C[K.VEL_STD + 1] * z1,
                dq[2] + C[K.VEL_STD + 2] * z2,
                dq[3] + C[K.VEL_STD + 3] * z3,
                dq[4] + C[K.VEL_STD + 4] * z4,
            )

        # 2. Controller on the nominal model at the measured state.
        xd, yd, vxd, vyd, axd, ayd = desired(traj_kind, traj, t)
        fm = frames_of(pn, qm)  # the kinematics of the measured state, once
        _, Lam, Nmu, J, Jbar, _, _, _ = task_space_of(pn, fm, dqm, 0.0, 0.0)
        mx, my = end_effector_of(pn, qm, fm)
        mdx = 0.0
        mdy = 0.0
        for i in range(5):
            mdx += J[i] * dqm[i]
            mdy += J[5 + i] * dqm[i]
        ex = xd - mx
        ey = yd - my
        s0, eq0, ds0 = surface(ctrl, g0, ex, vxd - mdx)
        s1, eq1, ds1 = surface(ctrl, g1, ey, vyd - mdy)
        v0 = axd + eq0 + g0[0] * sat(s0, g0[1])
        v1 = ayd + eq1 + g1[0] * sat(s1, g1[1])
        F0 = Lam[0] * v0 + Lam[1] * v1 + Nmu[0]
        F1 = Lam[2] * v0 + Lam[3] * v1 + Nmu[1]
        th0 = 0.0
        th1 = 0.0
        if observer:
            if k == 0:
                ups0 = -gam0 * mdx  # Υ(0) = −Γ μ̇(0): τ̂_dis(0) = 0
                ups1 = -gam1 * mdy
            th0 = ups0 + gam0 * mdx  # (19)
            th1 = ups1 + gam1 * mdy
            F0 -= th0  # (17)
            F1 -= th1
        for i in range(5):
            tau0[i] = 0.0
            if null_mode >= 1:
                tau0[i] = -C[K.NULL_D + i] * dqm[i]
            if null_mode == 2:
                dev = qm[i] - C[K.POSTURE + i]
                if i >= 2:
                    dev = _wrap(dev)
                tau0[i] -= C[K.NULL_K + i] * dev
        for i in range(5):
            ti = J[i] * F0 + J[5 + i] * F1
            for j in range(5):
                ti += null_projector_entry(J, Jbar, i, j) * tau0[j]
            lim = C[K.TAU_MAX + i]
            if ti > lim:
                ti = lim
            elif ti < -lim:
                ti = -lim
            cmd[i] = ti
        tau_cmd = (cmd[0], cmd[1], cmd[2], cmd[3], cmd[4])

        # 3. Observer, explicit Euler over one control period (eq. 20).
        if observer:
            det = Lam[0] * Lam[3] - Lam[1] * Lam[2]
            w0 = F0 + th0 - Nmu[0]
            w1 = F1 + th1 - Nmu[1]
            iw0 = (Lam[3] * w0 - Lam[1] * w1) / det
            iw1 = (-Lam[2] * w0 + Lam[0] * w1) / det
            ups0 += Tc * (-gam0 * iw0 - coupling * ds0 * s0)
            ups1 += Tc * (-gam1 * iw1 - coupling * ds1 * s1)

        # Metrics of the sample: measured error, reaching, total variation, high-frequency share.
        out[K.EM2] += ex * ex * Tc
        out[K.EM2 + 1] += ey * ey * Tc
        out[K.EMMAX] = max(out[K.EMMAX], abs(ex))
        out[K.EMMAX + 1] = max(out[K.EMMAX + 1], abs(ey))
        if out[K.REACH] < 0.0 and abs(s0) <= g0[1]:
            out[K.REACH] = t
        if out[K.REACH + 1] < 0.0 and abs(s1) <= g1[1]:
            out[K.REACH + 1] = t
        if k > 0:
            for i in range(5):
                out[K.TV + i] += abs(tau_cmd[i] - tau_prev[i])
        for i in range(5):
            if k == 0:
                hp[0, i], hp[1, i] = highpass_start(hpc, tau_cmd[i])
            y, hp[0, i], hp[1, i] = highpass_step(hpc, tau_cmd[i], hp[0, i], hp[1, i])
            out[K.HF2] += y * y * Tc
            out[K.TAU2] += tau_cmd[i] * tau_cmd[i] * Tc
        tau_prev = tau_cmd
        q_prev = q
        dq_prev = dq

        # 4. Plant.
        tdx = 0.0
        tdy = 0.0
        for j in range(n_sub):
            tj = t + j * dt
            if j == 0:
                px, py = xd, yd
            else:
                px, py, _, _, _, _ = desired(traj_kind, traj, tj)
            f = frames_of(p, q)  # the kinematics of the true state, once: metrics, sample, RK4
            if j == 0:
                f_prev = f
            mux, muy = end_effector_of(p, q, f)
            etx = px - mux
            ety = py - muy
            if k == 0 and j == 0:
                e2x = etx * etx
                e2y = ety * ety
            out[K.E2] += etx * etx * dt
            out[K.E2 + 1] += ety * ety * dt
            out[K.IAE] += abs(etx) * dt
            out[K.IAE + 1] += abs(ety) * dt
            out[K.EMAX] = max(out[K.EMAX], abs(etx))
            out[K.EMAX + 1] = max(out[K.EMAX + 1], abs(ety))
            if j == 0 and k % trace_every == 0 and k // trace_every < trace.shape[0]:
                trace[k // trace_every] = math.sqrt(etx * etx + ety * ety)
            if abs(etx) > tol:
                out[K.SETTLE] = tj + dt
            if abs(ety) > tol:
                out[K.SETTLE + 1] = tj + dt
            tau_step = tau_cmd
            if lag > 0.0:
                tau_step = _toward(tau_cmd, tau_act, mean_gain)
                tau_act = _toward(tau_cmd, tau_act, decay)
            energy = 0.0
            for i in range(5):
                energy += tau_step[i] * tau_step[i]
            out[K.ENERGY] += energy * dt
            out[K.PEAK2] = max(out[K.PEAK2], energy)
            if j == 0:
                Jt = jacobian_of(p, f)
                jx, jy = jacobian_dot_qdot_of(p, f, dq)
            ok, q_next, dq_next, a1 = rk4_of(p, q, dq, f, tau_step, vcx, vcy, tau_ext, dt)
            if j == 0:
                # True end-effector acceleration at the sample from RK4's first stage a1 = q̈(t_k).
                ax = jx
                ay = jy
                for i in range(5):
                    ax += Jt[i] * a1[i]
                    ay += Jt[5 + i] * a1[i]
                tdx = Lam[0] * ax + Lam[1] * ay + Nmu[0] - F0
                tdy = Lam[2] * ax + Lam[3] * ay + Nmu[1] - F1
            for i in range(5):
                if not (abs(q_next[i]) <= bound and abs(dq_next[i]) <= bound):
                    ok = False
            if not ok:  # keep the last good state
                status = K.STATUS_DIVERGED
                t = tj
                break
            q = q_next
            dq = dq_next
        if status == K.STATUS_DIVERGED:
            break
        # The observer's error and the Lyapunov function (26), then the log row of the sample.
        ox = tdx - th0
        oy = tdy - th1
        out[K.OBS2] += ox * ox * Tc
        out[K.OBS2 + 1] += oy * oy * Tc
        if k % log_every == 0 and rows < log.shape[0]:
            row = log[rows]
            row[K.L_T] = t
            for i in range(5):
                row[K.L_Q + i] = q_prev[i]
                row[K.L_DQ + i] = dq_prev[i]
                row[K.L_TAU + i] = tau_cmd[i]
            mux, muy = end_effector_of(p, q_prev, f_prev)
            row[K.L_MU] = mux
            row[K.L_MU + 1] = muy
            row[K.L_MU_D] = xd
            row[K.L_MU_D + 1] = yd
            row[K.L_E] = xd - mux
            row[K.L_E + 1] = yd - muy
            row[K.L_E_MEAS] = ex
            row[K.L_E_MEAS + 1] = ey
            row[K.L_S] = s0
            row[K.L_S + 1] = s1
            row[K.L_TAU_HAT] = th0
            row[K.L_TAU_HAT + 1] = th1
            row[K.L_TAU_DIS] = tdx
            row[K.L_TAU_DIS + 1] = tdy
            row[K.L_V] = 0.5 * (s0 * s0 + s1 * s1 + ox * ox + oy * oy)
            rows += 1

    if status == K.STATUS_OK:
        t = n_ctrl * Tc
        # Trapezoid end correction of ∫ e² dt: + dt/2 (e(T)² − e(0)²).
        xd, yd, _, _, _, _ = desired(traj_kind, traj, t)
        mux, muy = end_effector_of(p, q, frames_of(p, q))
        ex = xd - mux
        ey = yd - muy
        out[K.E2] += 0.5 * dt * (ex * ex - e2x)
        out[K.E2 + 1] += 0.5 * dt * (ey * ey - e2y)
        out[K.IAE] += 0.5 * dt * (abs(ex) - math.sqrt(e2x))  # the same for ∫ |e| dt
        out[K.IAE + 1] += 0.5 * dt * (abs(ey) - math.sqrt(e2y))
        out[K.EMAX] = max(out[K.EMAX], abs(ex))
        out[K.EMAX + 1] = max(out[K.EMAX + 1], abs(ey))
    out[K.T_END] = t
    out[K.STATUS] = status
    for i in range(5):
        out[K.Q_END + i] = q[i]
        out[K.DQ_END + i] = dq[i]
    out[K.ROWS] = rows
    return status
