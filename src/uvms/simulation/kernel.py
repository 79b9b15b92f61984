"""The compiled closed loop: plant, sensors, controller, observer and metrics in one time loop.

One call simulates one run (:func:`run`), with no Python work and no allocation inside the loop:

1. every control period ``T_c`` (zero-order hold), the sensors read ``q_m = q + mean + std ∘ z``
   (and ``q̇`` with optional noise), one fresh standard-normal draw per coordinate from the run's
   own generator (:mod:`uvms.rng`); the measured end-effector position comes from ``q_m``;
2. the controller evaluates the nominal task-space model ``Λ̂, N̂_μ, J, P_N`` at the measured state
   (the nominal model knows neither the current nor the disturbance), its sliding variable and
   law, subtracts the observer's estimate, adds the null-space term and saturates;
3. the observer state Υ advances by explicit Euler over ``T_c`` (eq. 20): its law is
   :mod:`uvms.observers.disturbance` (``init``, ``estimate``, ``step``), inlined here;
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
from uvms.model.plant import Record, Vec5, plant
from uvms.model.task_space import null_projector_entry, task_space_of
from uvms.observers import disturbance as dob
from uvms.rng import normal_pair
from uvms.scenario.trajectories import desired
from uvms.simulation.effort import highpass_coefficients, highpass_start, highpass_step
from uvms.simulation.interrupt import STOP_POLL
from uvms.simulation.outcome import STATUS_DIVERGED, STATUS_INTERRUPTED, STATUS_OK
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
    P: Record,
    Pn: Record,
    C: Record,
    rng: npt.NDArray[np.uint64],
    log: npt.NDArray[np.void],
    trace: Array,
    out: Record,
    stop: npt.NDArray[np.int64],
) -> int:
    """Simulate one run from its records: plant, nominal model, configuration.

    ``P`` is the true plant and ``Pn`` the nominal model (:data:`uvms.model.plant.PARAMS` records),
    ``C`` the configuration (a :data:`uvms.simulation.config.CONFIG` record).
    ``rng`` is the run's generator state (advanced in place), ``log`` the decimated log (records of
    :data:`uvms.simulation.log.LOG`; zero rows log nothing), ``trace`` the true error norm ``‖e‖``
    every ``C["measures"]["trace_every"]`` control periods (as many points as it has room for; NaN
    after a divergence), ``out`` the run's :data:`uvms.simulation.outcome.OUTCOME` record.
    ``stop`` is a stop flag that another thread may set: the kernel looks at ``stop[0]`` about every
    ``STOP_POLL`` integration steps (at the start of a control period; at least every period) and,
    if it is set, ends there as interrupted, keeping what it computed. Returns the status (0
    completed, 1 diverged, 2 interrupted).
    """
    steps = C["steps"]
    dt = steps["dt"]
    n_sub = steps["n_sub"]
    poll = max(1, STOP_POLL // n_sub)  # about STOP_POLL integration steps between looks at stop
    n_ctrl = steps["n_ctrl"]
    log_every = steps["log_every"]
    bound = steps["bound"]
    Tc = dt * n_sub
    water = C["water"]
    vcx = water["current"][0]
    vcy = water["current"][1]
    a = water["tau_ext"]
    tau_ext = (a[0], a[1], a[2], a[3], a[4])
    controller = C["controller"]
    ctrl = controller["index"]
    # Parameters, gains, path and state as values (tuples): arrays handed to a compiled function
    # are reference-counted at every call, and the compiler cannot keep them in registers.
    p = plant(P)
    pn = plant(Pn)
    g = controller["gains"]
    g0 = (g[0, 0], g[0, 1], g[0, 2], g[0, 3], g[0, 4], g[0, 5], g[0, 6], g[0, 7])
    g1 = (g[1, 0], g[1, 1], g[1, 2], g[1, 3], g[1, 4], g[1, 5], g[1, 6], g[1, 7])
    obs = C["observer"]
    observer = obs["on"] != 0
    og = dob.gains_of(obs)
    ns = C["null_space"]
    null_mode = ns["mode"]
    null_d = ns["damping"]
    null_k = ns["stiffness"]
    posture = ns["posture"]
    trajectory = C["trajectory"]
    traj_kind = trajectory["kind"]
    a = trajectory["c"]
    traj = (a[0], a[1], a[2], a[3], a[4], a[5])
    noise = C["noise"]
    a = noise["mean"]
    mean = (a[0], a[1], a[2], a[3], a[4])
    a = noise["std"]
    std = (a[0], a[1], a[2], a[3], a[4])
    a = noise["velocity_std"]
    vstd = (a[0], a[1], a[2], a[3], a[4])
    vel_noise = noise["velocity"] != 0
    actuators = C["actuators"]
    tau_max = actuators["tau_max"]
    lag = actuators["lag"]
    decay = math.exp(-dt / lag) if lag > 0.0 else 0.0
    mean_gain = (1.0 - decay) * lag / dt if lag > 0.0 else 0.0  # average of the lag response over a step
    measures = C["measures"]
    tol = measures["settle_tol"]
    trace_every = max(1, measures["trace_every"])
    for i in range(trace.shape[0]):
        trace[i] = np.nan

    start = C["start"]
    a = start["q0"]
    q = (a[0], a[1], a[2], a[3], a[4])
    a = start["dq0"]
    dq = (a[0], a[1], a[2], a[3], a[4])
    zero = (0.0, 0.0, 0.0, 0.0, 0.0)
    tau_cmd = zero
    tau_prev = zero
    tau_act = zero
    q_prev = q
    dq_prev = dq
    f_prev = frames_of(p, q)
    tau0 = np.empty(5)
    cmd = np.empty(5)
    hpc = highpass_coefficients(measures["hf_cutoff"], Tc)  # the high-pass of the high-frequency share
    hp = np.zeros((2, 5))  # its state per component of τ
    acc = out["errors"]
    eff = out["effort"]
    for i in range(2):
        acc["e2"][i] = 0.0
        acc["emax"][i] = 0.0
        acc["iae"][i] = 0.0
        acc["em2"][i] = 0.0
        acc["emmax"][i] = 0.0
        acc["reach"][i] = -1.0
        acc["settle"][i] = 0.0
        acc["obs2"][i] = 0.0
    acc["t_end"] = 0.0
    eff["energy"] = 0.0
    eff["peak2"] = 0.0
    for i in range(5):
        eff["tv"][i] = 0.0
    eff["hf2"] = 0.0
    eff["tau2"] = 0.0
    ups = (0.0, 0.0)  # the observer's state Υ [N]
    rows = 0
    status = STATUS_OK
    e2x = 0.0  # true squared errors at the start of the run, for the trapezoid end correction
    e2y = 0.0
    t = 0.0
    k = 0
    for k in range(n_ctrl):
        t = k * Tc
        if k % poll == 0 and stop[0] != 0:
            status = STATUS_INTERRUPTED
            break
        # 1. Sensors.
        z0, z1 = normal_pair(rng)
        z2, z3 = normal_pair(rng)
        z4, _ = normal_pair(rng)
        qm = (
            q[0] + mean[0] + std[0] * z0,
            q[1] + mean[1] + std[1] * z1,
            q[2] + mean[2] + std[2] * z2,
            q[3] + mean[3] + std[3] * z3,
            q[4] + mean[4] + std[4] * z4,
        )
        dqm = dq
        if vel_noise:
            z0, z1 = normal_pair(rng)
            z2, z3 = normal_pair(rng)
            z4, _ = normal_pair(rng)
            dqm = (
                dq[0] + vstd[0] * z0,
                dq[1] + vstd[1] * z1,
                dq[2] + vstd[2] * z2,
                dq[3] + vstd[3] * z3,
                dq[4] + vstd[4] * z4,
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
                ups = dob.init(og, (mdx, mdy))  # Υ(0) = −Γ μ̇(0): τ̂_dis(0) = 0
            th0, th1 = dob.estimate(og, ups, (mdx, mdy))  # (19)
            F0 -= th0  # (17)
            F1 -= th1
        for i in range(5):
            tau0[i] = 0.0
            if null_mode >= 1:
                tau0[i] = -null_d[i] * dqm[i]
            if null_mode == 2:
                dev = qm[i] - posture[i]
                if i >= 2:
                    dev = _wrap(dev)
                tau0[i] -= null_k[i] * dev
        for i in range(5):
            ti = J[i] * F0 + J[5 + i] * F1
            for j in range(5):
                ti += null_projector_entry(J, Jbar, i, j) * tau0[j]
            lim = tau_max[i]
            if ti > lim:
                ti = lim
            elif ti < -lim:
                ti = -lim
            cmd[i] = ti
        tau_cmd = (cmd[0], cmd[1], cmd[2], cmd[3], cmd[4])

        # 3. Observer, explicit Euler over one control period (eq. 20).
        if observer:
            ups = dob.step(og, ups, Tc, (F0, F1), (th0, th1), Nmu, Lam, (s0, s1), (ds0, ds1))

        # Metrics of the sample: measured error, reaching, total variation, high-frequency share.
        em2 = acc["em2"]
        emmax = acc["emmax"]
        reach = acc["reach"]
        em2[0] += ex * ex * Tc
        em2[1] += ey * ey * Tc
        emmax[0] = max(emmax[0], abs(ex))
        emmax[1] = max(emmax[1], abs(ey))
        if reach[0] < 0.0 and abs(s0) <= g0[1]:
            reach[0] = t
        if reach[1] < 0.0 and abs(s1) <= g1[1]:
            reach[1] = t
        if k > 0:
            tv = eff["tv"]
            for i in range(5):
                tv[i] += abs(tau_cmd[i] - tau_prev[i])
        for i in range(5):
            if k == 0:
                hp[0, i], hp[1, i] = highpass_start(hpc, tau_cmd[i])
            y, hp[0, i], hp[1, i] = highpass_step(hpc, tau_cmd[i], hp[0, i], hp[1, i])
            eff["hf2"] += y * y * Tc
            eff["tau2"] += tau_cmd[i] * tau_cmd[i] * Tc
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
            e2 = acc["e2"]
            iae = acc["iae"]
            emax = acc["emax"]
            e2[0] += etx * etx * dt
            e2[1] += ety * ety * dt
            iae[0] += abs(etx) * dt
            iae[1] += abs(ety) * dt
            emax[0] = max(emax[0], abs(etx))
            emax[1] = max(emax[1], abs(ety))
            if j == 0 and k % trace_every == 0 and k // trace_every < trace.shape[0]:
                trace[k // trace_every] = math.sqrt(etx * etx + ety * ety)
            if abs(etx) > tol:
                acc["settle"][0] = tj + dt
            if abs(ety) > tol:
                acc["settle"][1] = tj + dt
            tau_step = tau_cmd
            if lag > 0.0:
                tau_step = _toward(tau_cmd, tau_act, mean_gain)
                tau_act = _toward(tau_cmd, tau_act, decay)
            energy = 0.0
            for i in range(5):
                energy += tau_step[i] * tau_step[i]
            eff["energy"] += energy * dt
            eff["peak2"] = max(eff["peak2"], energy)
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
                status = STATUS_DIVERGED
                t = tj
                break
            q = q_next
            dq = dq_next
        if status == STATUS_DIVERGED:
            break
        # The observer's error and the Lyapunov function (26), then the log row of the sample.
        ox = tdx - th0
        oy = tdy - th1
        obs2 = acc["obs2"]
        obs2[0] += ox * ox * Tc
        obs2[1] += oy * oy * Tc
        if k % log_every == 0 and rows < log.shape[0]:
            row = log[rows]
            row["t"] = t
            for i in range(5):
                row["q"][i] = q_prev[i]
                row["dq"][i] = dq_prev[i]
                row["tau"][i] = tau_cmd[i]
            mux, muy = end_effector_of(p, q_prev, f_prev)
            row["mu"][0] = mux
            row["mu"][1] = muy
            row["mu_d"][0] = xd
            row["mu_d"][1] = yd
            row["e"][0] = xd - mux
            row["e"][1] = yd - muy
            row["e_meas"][0] = ex
            row["e_meas"][1] = ey
            row["s"][0] = s0
            row["s"][1] = s1
            row["tau_dis_hat"][0] = th0
            row["tau_dis_hat"][1] = th1
            row["tau_dis"][0] = tdx
            row["tau_dis"][1] = tdy
            row["V"] = 0.5 * (s0 * s0 + s1 * s1 + ox * ox + oy * oy)
            rows += 1

    if status == STATUS_OK:
        t = n_ctrl * Tc
        # Trapezoid end correction of ∫ e² dt: + dt/2 (e(T)² − e(0)²).
        xd, yd, _, _, _, _ = desired(traj_kind, traj, t)
        mux, muy = end_effector_of(p, q, frames_of(p, q))
        ex = xd - mux
        ey = yd - muy
        e2 = acc["e2"]
        iae = acc["iae"]
        emax = acc["emax"]
        e2[0] += 0.5 * dt * (ex * ex - e2x)
        e2[1] += 0.5 * dt * (ey * ey - e2y)
        iae[0] += 0.5 * dt * (abs(ex) - math.sqrt(e2x))  # the same for ∫ |e| dt
        iae[1] += 0.5 * dt * (abs(ey) - math.sqrt(e2y))
        emax[0] = max(emax[0], abs(ex))
        emax[1] = max(emax[1], abs(ey))
    acc["t_end"] = t
    out["status"] = status
    for i in range(5):
        out["q_end"][i] = q[i]
        out["dq_end"][i] = dq[i]
    out["rows"] = rows
    return status
