"""The one compiled closed loop: any model and base, an m-dimensional task, thrusters or direct forces.

One call (:func:`run`) simulates one run with the time loop inside, no Python work and no
allocation in the loop. Every control period ``T_c`` (zero-order hold):

1. **Sense.** ``q_m``, ``v_m`` = the true state plus a bias and Gaussian noise, one fresh
   standard-normal draw per tangent coordinate from the run's own generator (:mod:`uvms.rng`):
   position (earth frame), attitude as a small body-frame rotation ``q ⊗ exp(δ/2)``, joints;
   body-frame velocities and joint rates (drawn only when some of their spreads is > 0).
2. **Control** on the controller's model (its own tables, the perturbed spec, no current): the
   task-space quantities ``Λ̂, N̂_μ, J, J̄, P_N`` of the end-effector's m task rows at the measured
   state (:func:`~uvms.model.multibody.algorithms.task_space`), the per-axis law through the
   controller dispatch (:func:`uvms.controllers.law` on the axis' view
   :class:`~uvms.controllers.base.AxisView`: the commanded task acceleration ``v_a``, the
   sliding family's ``μ̈_d + a + K sat(s, Φ)``, from the axis' state ``x_a`` in the work record,
   zeroed at the start, and its new state), ``F_μ = Λ̂ v + N̂_μ − τ̂_dis`` (a force law's, ``pid``:
   ``F_μ = u − τ̂_dis``, its ``u`` holding the restoring force ``r̂_μ = J̄ᵀ ĝ(q_m)`` that the
   kernel computes for a law that reads it, :func:`task_restoring`), and
   ``τ = Jᵀ F_μ + P_N τ₀`` with the null-space command
   ``τ₀ = M̂ (−D v_m − K ∘ dev − K_i ∘ ∫ dev dt) + τ_s + n̂`` (τ_s: the joint servos; without
   the weighting M̂ in torque units, the planar kernel's) plus, for a free base, the roll/pitch
   hold (see :func:`_null_command`). On a pose task (m = 6) rows
   3-5 are ``ω`` (earth frame): their error is the quaternion error ``e_o`` of the measured
   end-effector orientation from the constant ``c["orient_d"]``, their error rate ``ω_d − ω = −ω``
   and ``μ̈_d = 0`` (:mod:`uvms.simulation.orientation`); the metrics take ``e_o`` per axis and its
   angle ``θ`` apart from the position's (``rot2``, ``rot_max``).
3. **Observe**: the run's observer (:mod:`uvms.observers`: ``none``, the disturbance observer ``do``
   of eqs. 17-20, the extended-state observer ``eso``...), called by its kernel index ``c["obs"]``
   through the observers' dispatch with its settings ``c["obs_gains"]`` and its state
   ``wk["obs_state"]`` (fixed slots per task axis, :mod:`uvms.observers.base`): its estimate τ̂_dis
   before the law, its step after it, from the measured task coordinates μ (a pose task's
   orientation rows: ``−e_o``) and velocities μ̇.
4. **Actuate.** With thrusters (``n_thr > 0``): the base's generalized forces as the body wrench
   (a free base's are; a planar base's x, y, ψ turned by the measured ψ) → thrust allocation
   (clipped weighted pseudo-inverse, or the bounded least squares) → thrust limits; over the
   period's RK4 steps each thrust follows its command through a first-order lag (exact decay,
   averaged over each step) and the base gets ``B T`` (a planar base its X, Y turned into the
   earth frame at the step's ψ, and N); the joint torques clipped to their effort limits. Direct
   (``n_thr = 0``, the paper's): every coordinate's command itself saturated at ``direct_limit``
   (so the logged and measured ``τ_cmd`` is the saturated one, as the planar kernel's) and lagged
   the same way (``direct_decay``, ``direct_mean_gain``); a fixed base has no base rows.
5. **Plant**: ``T_c / dt`` RK4 steps of the true model's forward dynamics (ABA, faster than
   CRBA + Cholesky at nv = 10: 9.8 against 11.1 µs on the development machine; for the paper's
   planar plant its closed forms, :mod:`uvms.model.multibody.backend`, as for the controller's
   task space) under the current and the constant disturbance. The configuration advances by
   :mod:`uvms.simulation.stepping` (the replay's too): joints as vectors, a free base's pose on
   the group by Runge-Kutta-Munthe-Kaas (position along each stage's own ``R(q) ν₁``, attitude
   through ``dexp⁻¹``), of order 4 (``tests/simulation/test_stepping.py`` measures the ratio 16).
   The metrics accumulate at every RK4 step on the true state.
6. **Measure** with the planar kernel's formulas at its points (:mod:`uvms.metrics`, docs/metrics.md):
   per task axis the true error's ``∫ e² dt`` and ``∫ |e| dt`` (and a pose task's ``∫ θ² dt``) by
   the trapezoid rule over the RK4 steps (a left sum with the end correction
   ``+ dt/2 (f(T) − f(0))`` at the end of a completed run, the planar kernel's rule, on every
   machine), its max (with the final state) and settling time at every RK4 step; the measured
   error's integral and max, the reaching time (first ``|s_a| <= Φ_a``) and the high-frequency
   share of ``τ_cmd`` (:mod:`uvms.simulation.effort`) at every sample; the control energy and
   peak of the applied force at every RK4 step. The lumped disturbance
   ``τ_dis = Λ̂ μ̈ + N̂_μ − F_μ`` is measured from the plant at each sample, ``μ̈ = J v̇ + J̇ v``
   the true end-effector acceleration from RK4's first stage (``S[0] = v̇``, by the core's
   outward pass or the planar closed forms: :func:`_tip_acceleration`), so the observer's error
   ``τ̃ = τ_dis − τ̂_dis`` is integrated and ``V = ½ sᵀs + ½ τ̃ᵀτ̃`` (26) logged.

**Events** (:data:`EVENTS`, :mod:`uvms.scenario.events`), each from its control period on: a
payload makes the plant's bodies the second set of records of ``bodies`` (the bodies with it;
the first ``nb`` are the bodies without), chosen once per period, so the tables a batch shares are
never written; a lost thruster gives the plant no thrust (its lag state held at 0) and, told, the
allocation is the one without it (``*_lost``, :func:`_allocate`). The controller's model never changes.

A state that stops being finite, or leaves ``|q_i|, |v_i| <= bound``, or a singular model stops
the run as diverged; the last good state, the time and everything accumulated so far are kept.
``stop[0]`` set by another thread (Ctrl-C, :mod:`uvms.simulation.interrupt`) ends the run as
interrupted at the start of a control period.

**Resumable, and an outside controller.** Everything that lives from one period to the next is
in the work record (:data:`LOOP`), so that a call can stop after the controller model of a period
(``k1``) and the next go on from there, with the same numbers as one call. With ``c["ctrl"]`` =
:data:`EXTERNAL` the law and its ``F_μ`` are replaced by the command the work record holds
(``F_μ`` or τ, with ``s`` and ``∂s/∂ė``: :func:`_external`), written between two calls by a
controller in Python (:class:`uvms.simulation.simulator.Simulator`): the rest of the loop is the
same code. A compiled law that sees the whole task (``c["ctrl_view"]`` = ``TASK``,
:mod:`uvms.controllers.base`) writes that same command itself, once a period, from the same
observation (:func:`_task_command`): it is the compiled twin of a Python controller.

The records (configuration :data:`CONFIG`, accumulators :data:`OUT`, log :data:`LOG`) are NumPy
structured dtypes composed from each component's own dtype, read by field name (``c["dt"]``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from uvms import controllers
from uvms import observers as obs
from uvms._jit import jit, jit_borrowed, jit_inline, registered
from uvms.controllers.base import FORCE, GAIN_SLOTS, GENERALIZED, STATE_SLOTS, AxisView, TaskView
from uvms.controllers.base import TASK as TASK_VIEW
from uvms.model.kinematics import frames_of, jacobian_dot_qdot_of, jacobian_of
from uvms.model.multibody import algorithms as A
from uvms.model.multibody import backend
from uvms.model.plant import plant, vec5
from uvms.model.spatial import quat_rotation
from uvms.model.thrusters import box_least_squares, clipped_pseudo_inverse
from uvms.observers.base import OBS_GAIN_SLOTS, OBS_STATE_SLOTS
from uvms.observers.task import MAX_AXES
from uvms.rng import normal_pair
from uvms.scenario.paths import SLOTS as PATH_SLOTS
from uvms.scenario.paths import desired3
from uvms.simulation.effort import highpass_coefficients, highpass_start, highpass_step
from uvms.simulation.orientation import orientation_error, quat_mul, rotation_angle, rotation_quaternion
from uvms.simulation.rk4 import rk4_of
from uvms.simulation.stepping import RATE_ROWS, advance, exp_half, rk4_mean, stage_rates

__all__ = [
    "CONFIG",
    "EXTERNAL",
    "GENERALIZED",
    "LOG",
    "LOOP",
    "MAX_AXES",
    "MAX_NQ",
    "MAX_NV",
    "MAX_THRUSTERS",
    "OUT",
    "STATUS",
    "TASK_FORCE",
    "WORK",
    "compose",
    "run",
]

Array = npt.NDArray[np.float64]
Table = Any
"""A structured array of :mod:`uvms.model.multibody.tables` or of this module, read by field name."""

MAX_NV = 16
"""The largest number of velocity coordinates (6 for a free base + 10 joints)."""
MAX_NQ = MAX_NV + 1
MAX_THRUSTERS = 12
STATUS = {"completed": 0, "diverged": 1, "interrupted": 2}
EXTERNAL = -1
"""``c["ctrl"]`` of an external command: no law, the command is in the work record (``cmd``)."""
TASK_FORCE = FORCE
"""``cmd_kind`` of an external command, the ``OUTPUT`` of the law that gives it
(:data:`uvms.controllers.base.OUTPUTS`): ``TASK_FORCE`` (``FORCE``), a task-space force F_μ (m
values), or :data:`GENERALIZED`, generalized forces τ (nv)."""
STOP_POLL = 2000
"""About how many integration steps pass between looks at the stop flag."""
PSEUDO_INVERSE, BOUNDED = 0, 1
INERTIA_WEIGHTED, TORQUE_UNITS = 0, 1
"""``c["null_weighting"]``: the null-space command's gains as rates weighted by M̂, or in torque units."""
RESTORING_TERMS = 4
"""RNEA's flag for the restoring forces g(q) alone (:func:`~uvms.model.multibody.algorithms.rnea`)."""
STEP_ROWS = 9 + RATE_ROWS
"""Rows of :func:`rk4_step`'s work array ``S``."""
assert STATE_SLOTS == 4, "the control step reads and writes a controller's state as four values"


def compose(*parts: np.dtype[Any]) -> np.dtype[Any]:
    """One record dtype holding every field of ``parts`` (the components' own dtypes), in order."""
    fields: list[Any] = []
    for p in parts:
        assert p.names is not None
        fields.extend(p.descr)
    return np.dtype(fields)


TIME = np.dtype(
    [
        ("dt", np.float64),  # RK4 step [s]
        ("n_sub", np.int64),  # RK4 steps per control period
        ("n_ctrl", np.int64),  # control periods in the run
        ("log_every", np.int64),  # control periods per log row
        ("bound", np.float64),  # divergence bound on |q_i|, |v_i|
    ]
)
"""The run's clock and its divergence bound."""

PLANT = np.dtype(
    [
        ("nq", np.int64),
        ("nv", np.int64),
        ("q0", np.float64, (MAX_NQ,)),
        ("v0", np.float64, (MAX_NV,)),
        ("current", np.float64, (3,)),  # V_c, earth frame [m/s]
        ("tau_ext", np.float64, (MAX_NV,)),  # constant disturbance on v's coordinates
    ]
)
"""The true plant's size, initial state and environment."""

SENSORS = np.dtype(
    [
        ("noise_on", np.int64),  # 0: exact sensors, no draw
        ("v_noise_on", np.int64),  # 1: the velocities are drawn too (some v_std > 0)
        ("q_std", np.float64, (MAX_NV,)),  # tangent coordinates: position, attitude (body), joints
        ("q_mean", np.float64, (MAX_NV,)),  # bias per tangent coordinate, added before the noise
        ("v_std", np.float64, (MAX_NV,)),  # ν (DVL, gyro) and joint rates
    ]
)
"""Sensor noise: biases and standard deviations per tangent coordinate, and which draws are made."""

TASK = np.dtype(
    [
        ("frame", np.int64),  # the end-effector frame's index in the model's frames
        ("m", np.int64),
        ("rows", np.int64, (MAX_AXES,)),  # rows of [ṗ; ω] the task holds (earth frame)
        ("path_kind", np.int64),
        ("path", np.float64, (PATH_SLOTS,)),
        ("orient_d", np.float64, (4,)),  # desired orientation Q_d (w, x, y, z), frame → earth (m = 6)
    ]
)
"""The task: frame, rows, desired path and (pose task) desired orientation."""

CONTROLLER = np.dtype(
    [
        ("control", np.int64),  # 1: closed loop; 0: no command at all (the plant alone, for tests)
        ("ctrl", np.int64),  # the controller's kernel index (uvms.controllers.CONTROLLERS)
        ("ctrl_output", np.int64),  # what its law's u is: ACCELERATION (0) or FORCE (1), its OUTPUT
        ("ctrl_restoring", np.int64),  # 1: its law reads r̂_μ = J̄ᵀ ĝ(q_m), computed for it alone
        ("ctrl_view", np.int64),  # how its law is called: AXIS (0) per axis, or TASK (1) once a period
        ("gains", np.float64, (MAX_AXES, GAIN_SLOTS)),  # packed per task axis
    ]
)
"""The task-space law: which controller, what its law returns and reads, its gains per axis."""

OBSERVER = np.dtype(
    [
        ("obs", np.int64),  # the observer's kernel index (uvms.observers.OBSERVERS)
        ("obs_gains", np.float64, (MAX_AXES, OBS_GAIN_SLOTS)),  # its packed settings per task axis
    ]
)
"""Which observer and its settings, in the fixed slots every observer reads its own from
(:mod:`uvms.observers.base`): an observer registered later needs no other record."""

NULL = np.dtype(
    [
        ("null_damping", np.float64, (MAX_NV,)),  # D of τ₀ = M̂ (−D v − K dev) [1/s]
        ("null_stiffness", np.float64, (MAX_NV,)),  # K [1/s²]
        ("null_integral", np.float64, (MAX_NV,)),  # K_i [1/s³]
        ("null_bias", np.int64),  # 1: τ₀ also holds the model's bias forces n̂
        ("null_weighting", np.int64),  # INERTIA_WEIGHTED: τ₀ = M̂ a₀; TORQUE_UNITS: τ₀ = a₀ (gains in N, N m)
        ("null_wrap", np.int64, (MAX_NV,)),  # 1: dev of this coordinate wrapped to (−π, π] (TORQUE_UNITS)
        ("joint_servo", np.int64),  # 1: the joints' part of τ₀ is a servo in torque units (below)
        ("joint_kp", np.float64, (MAX_NV,)),  # K_p of τ₀_j = −K_p dev − K_d q̇ − K_i ∫dev [N m/rad]
        ("joint_kd", np.float64, (MAX_NV,)),  # K_d [N m s/rad]
        ("joint_ki", np.float64, (MAX_NV,)),  # K_i [N m/(rad s)]; vehicle rows of the three unused
        ("posture", np.float64, (MAX_NQ,)),  # q_ref of dev
        ("hold", np.int64),  # 1: roll/pitch hold on (free base)
        ("hold_kp", np.float64),  # [1/s²] per unit of the tilt of the body's down vector
        ("hold_kd", np.float64),  # [1/s]
    ]
)
"""The null-space command and the roll/pitch hold."""

ACTUATORS = np.dtype(
    [
        ("n_thr", np.int64),
        ("n_dof", np.int64),  # controlled vehicle DOFs (rows of B_c)
        ("dof_rows", np.int64, (6,)),  # their rows of the body wrench
        ("method", np.int64),  # PSEUDO_INVERSE, BOUNDED
        ("B", np.float64, (6, MAX_THRUSTERS)),  # full allocation matrix (body wrench of unit thrusts)
        ("Bc", np.float64, (6, MAX_THRUSTERS)),  # its controlled rows
        ("pinv", np.float64, (MAX_THRUSTERS, 6)),  # weighted pseudo-inverse of B_c
        ("H", np.float64, (MAX_THRUSTERS, MAX_THRUSTERS)),  # B_cᵀ B_c + ε W
        ("lo", np.float64, (MAX_THRUSTERS,)),  # −max reverse thrust [N]
        ("hi", np.float64, (MAX_THRUSTERS,)),  # max forward thrust [N]
        ("decay", np.float64, (MAX_THRUSTERS,)),  # exp(−dt/T_c) per thruster (0: no lag)
        ("mean_gain", np.float64, (MAX_THRUSTERS,)),  # (1 − decay) T_c / dt: the lag's mean over a step
        ("effort", np.float64, (MAX_NV,)),  # joint torque limits (inf: none); vehicle rows unused
        ("inv_speed", np.float64, (MAX_NV,)),  # 1 / the joints' rated speeds [s/rad] (0: not rated)
        ("direct_limit", np.float64, (MAX_NV,)),  # direct actuation (n_thr = 0): |τ_i| limit per coordinate
        ("direct_decay", np.float64, (MAX_NV,)),  # exp(−dt/T) of its lag (0: no lag)
        ("direct_mean_gain", np.float64, (MAX_NV,)),  # (1 − decay) T / dt: the lag's mean over a step
    ]
)
"""The actuation: thrusters for the base (allocation, limits, lag) and the joints' torques clipped
at their effort limits, or, with ``n_thr = 0``, direct generalized forces on every coordinate (the
command saturated at its limit, then lagged); the joints' rated speeds."""

MEASURES = np.dtype(
    [
        ("settle_tol", np.float64, (MAX_AXES,)),  # |e_a| band of the settling time [m; rad]
        ("hf_cutoff", np.float64),  # cutoff f_c of the high-frequency share [Hz] (NaN: not measured)
    ]
)
"""The settings of the metrics (:mod:`uvms.metrics`, :mod:`uvms.simulation.effort`)."""

EVENTS = np.dtype(
    [
        (
            "payload_k",
            np.int64,
        ),  # from this control period on, the plant's bodies are its second set (−1: never)
        ("loss_k", np.int64),  # from this control period on, thruster loss_i gives no thrust (−1: never)
        ("loss_i", np.int64),  # the lost thruster's index
        ("loss_told", np.int64),  # 1: from loss_k on the allocation is the one without it (the *_lost fields)
        ("Bc_lost", np.float64, (6, MAX_THRUSTERS)),  # B_c with the lost thruster's column zeroed
        ("pinv_lost", np.float64, (MAX_THRUSTERS, 6)),  # its weighted pseudo-inverse (the lost row 0)
        ("H_lost", np.float64, (MAX_THRUSTERS, MAX_THRUSTERS)),  # its B_cᵀ B_c + ε W
        ("lo_lost", np.float64, (MAX_THRUSTERS,)),  # the limits, the lost thruster's 0
        ("hi_lost", np.float64, (MAX_THRUSTERS,)),
    ]
)
"""The scenario's events (:mod:`uvms.scenario.events`), each from its control period on: a payload
(the true model's ``bodies`` hold a second set of ``nb`` records after the first, the bodies with
the payload, :func:`uvms.models.payload.with_payload`), a thruster loss (the plant gets no thrust
from ``loss_i``; told, the allocation is the one without it)."""

CONFIG = compose(
    TIME,
    PLANT,
    SENSORS,
    TASK,
    CONTROLLER,
    OBSERVER,
    NULL,
    ACTUATORS,
    MEASURES,
    EVENTS,
)
"""The kernel's configuration (one record), composed from its components' dtypes."""

OUT = np.dtype(
    [
        ("status", np.int64),
        ("t_end", np.float64),
        ("rows", np.int64),  # log rows written
        ("q_end", np.float64, (MAX_NQ,)),
        ("v_end", np.float64, (MAX_NV,)),
        ("e2", np.float64, (MAX_AXES,)),  # ∫ e_a² dt, true task error per axis [m² s; rad² s]
        ("e_max", np.float64),  # max ‖e‖ of the position rows [m]
        ("rot2", np.float64),  # ∫ θ² dt, θ the true orientation error's angle (m = 6) [rad² s]
        ("rot_max", np.float64),  # max θ [rad]
        ("thrust_energy", np.float64),  # ∫ Σ T_i² dt [N² s]
        ("sat_time", np.float64),  # time with any thruster at its limit [s]
        ("effort_sat_time", np.float64),  # time with any joint torque at its limit [s]
        ("tv", np.float64, (MAX_NV,)),  # Σ_k |τ_k − τ_{k−1}| per coordinate (chattering)
        ("tau2", np.float64),  # ∫ ‖τ_cmd‖² dt
        ("max_tilt", np.float64),  # max(|roll|, |pitch|) [rad]
        ("max_dev", np.float64),  # max |q_j − posture_j| over the joints, every RK4 step [rad or m]
        ("v_max", np.float64, (MAX_NV,)),  # max |q̇_j| per joint coordinate, every RK4 step (base rows 0)
        ("overspeed_time", np.float64),  # time with any joint above its rated speed [s]
        ("force_gap", np.float64),  # max ‖τ_achieved − τ_cmd‖ over the samples
        # The planar kernel's measures (uvms.metrics), per task axis, at the same points:
        ("iae", np.float64, (MAX_AXES,)),  # ∫ |e_a| dt, true error, trapezoid [m s; rad s]
        ("e_abs_max", np.float64, (MAX_AXES,)),  # max |e_a|, true error [m; rad]
        ("em2", np.float64, (MAX_AXES,)),  # ∫ e_m,a² dt, measured error (control samples)
        ("em_max", np.float64, (MAX_AXES,)),  # max |e_m,a|
        ("reach", np.float64, (MAX_AXES,)),  # first sample time with |s_a| <= Φ_a [s] (−1: never)
        ("settle", np.float64, (MAX_AXES,)),  # last RK4 step's end with |e_a| > settle_tol_a [s]
        ("obs2", np.float64, (MAX_AXES,)),  # ∫ τ̃_a² dt, τ̃ = τ_dis − τ̂_dis (control samples)
        ("energy", np.float64),  # ∫ ‖τ_applied‖² dt over the RK4 steps [N² s]
        ("peak2", np.float64),  # max ‖τ_applied‖² [N²]
        ("hf2", np.float64),  # Σ_i ∫ hp(τ_cmd,i)² dt (control samples; tau2 is its denominator)
    ]
)
"""The accumulators (one record)."""

LOG = np.dtype(
    [
        ("t", np.float64),
        ("q", np.float64, (MAX_NQ,)),
        ("v", np.float64, (MAX_NV,)),
        ("mu", np.float64, (3,)),  # true end-effector position, earth frame
        ("mu_d", np.float64, (3,)),
        ("e", np.float64, (MAX_AXES,)),  # true task error
        ("e_meas", np.float64, (MAX_AXES,)),  # measured task error (what the controller saw)
        ("s", np.float64, (MAX_AXES,)),
        ("tau_hat", np.float64, (MAX_AXES,)),
        ("tau_cmd", np.float64, (MAX_NV,)),  # commanded generalized force
        ("tau_ach", np.float64, (MAX_NV,)),  # achieved: B T (lagged, limited) and clipped joint torques
        ("thrust_cmd", np.float64, (MAX_THRUSTERS,)),
        ("thrust", np.float64, (MAX_THRUSTERS,)),
        ("roll", np.float64),
        ("pitch", np.float64),
        ("tau_dis", np.float64, (MAX_AXES,)),  # the lumped disturbance Λ̂ μ̈ + N̂_μ − F_μ
        ("V", np.float64),  # ½ sᵀs + ½ τ̃ᵀτ̃ (26)
    ]
)
"""One row of the decimated log (taken at the start of a control period)."""

LOOP = np.dtype(
    [
        ("started", np.int64),  # 0: the next call of run initialises the run
        ("k", np.int64),  # the control period the run is at
        (
            "ready",
            np.int64,
        ),  # 1: period k's controller model is done (sensed, task space, τ̂); its command next
        ("status", np.int64),  # STATUS
        ("n_rows", np.int64),  # log rows written
        ("t", np.float64),  # time reached [s]
        ("th_start", np.float64),  # θ(0) of a pose task, for the trapezoid end correction of ∫ θ² dt
        # The state and the lag states: the plant's (q, v), the direct forces' and the thrusts' lags.
        ("q", np.float64, (MAX_NQ,)),
        ("v", np.float64, (MAX_NV,)),
        ("tau_app", np.float64, (MAX_NV,)),  # the generalized force the plant gets over one RK4 step
        ("tau_act", np.float64, (MAX_NV,)),  # direct: the achieved force (the lag's state)
        ("thrust", np.float64, (MAX_THRUSTERS,)),  # T: the thrusts (the lag's state) [N]
        ("tau_prev", np.float64, (MAX_NV,)),  # τ_cmd of the last period (chattering)
        ("hp", np.float64, (2 * MAX_NV,)),  # the high-pass state per coordinate of τ_cmd (2 × nv)
        ("e_start", np.float64, (MAX_AXES,)),  # |e_a(0)|, for the trapezoid end correction
        # The controller's view of the period (what a Python controller observes, uvms.simulation.simulator):
        # flat, of the largest sizes; the kernel reshapes the first m·m, m·nv, ... entries (C order).
        ("qm", np.float64, (MAX_NQ,)),  # measured q
        ("vm", np.float64, (MAX_NV,)),  # measured v
        ("Lam", np.float64, (MAX_AXES * MAX_AXES,)),  # Λ̂ (m × m)
        ("Nmu", np.float64, (MAX_AXES,)),  # N̂_μ
        ("J", np.float64, (MAX_AXES * MAX_NV,)),  # J (m × nv)
        ("Jbar", np.float64, (MAX_NV * MAX_AXES,)),  # J̄ = M̂⁻¹ Jᵀ Λ̂ (nv × m)
        ("PN", np.float64, (MAX_NV * MAX_NV,)),  # P_N (nv × nv)
        ("Mw", np.float64, (MAX_NV * MAX_NV,)),  # the Cholesky factor of M̂ (max(nv, 6)²)
        ("Y", np.float64, (MAX_NV * 6,)),  # M̂⁻¹ Jᵀ (nv × 6)
        ("nw", np.float64, (MAX_NV,)),  # n̂, the model's bias forces
        ("Rw", np.float64, (9,)),  # the measured end-effector's rotation (3 × 3, earth frame)
        ("pw", np.float64, (3,)),  # its position [m]
        ("eo", np.float64, (3,)),  # the measured orientation error e_o [rad] (m = 6)
        ("d", np.float64, (9,)),  # μ_d, μ̇_d, μ̈_d of the position rows (desired3), at a pause
        ("mu_dot", np.float64, (MAX_AXES,)),  # measured μ̇ = J v_m
        ("tau_hat", np.float64, (MAX_AXES,)),  # τ̂_dis of the observer
        ("g_hat", np.float64, (MAX_NV,)),  # ĝ(q_m), the model's restoring forces (a law that reads them)
        ("e", np.float64, (MAX_AXES,)),  # measured task error
        ("s", np.float64, (MAX_AXES,)),  # sliding variable
        ("ds", np.float64, (MAX_AXES,)),  # ∂s/∂ė
        ("F", np.float64, (MAX_AXES,)),  # F_μ
        ("tau_cmd", np.float64, (MAX_NV,)),  # τ_cmd
        ("tau_dis", np.float64, (MAX_AXES,)),  # the lumped disturbance at the sample
        # An external command (c["ctrl"] == EXTERNAL): F_μ (m) or τ (nv) by cmd_kind, with s and ∂s/∂ė.
        ("cmd_kind", np.int64),  # TASK_FORCE or GENERALIZED
        ("cmd", np.float64, (MAX_NV,)),
        ("cmd_s", np.float64, (MAX_AXES,)),
        ("cmd_ds", np.float64, (MAX_AXES,)),
        # The observation's task rows at a pause (_observe): e = μ_d − μ, ė = μ̇_d − μ̇ on every row.
        ("ob_mu_d", np.float64, (MAX_AXES,)),
        ("ob_mu_d_dot", np.float64, (MAX_AXES,)),
        ("ob_mu_d_ddot", np.float64, (MAX_AXES,)),
        ("ob_mu", np.float64, (MAX_AXES,)),
        ("ob_e_dot", np.float64, (MAX_AXES,)),
    ]
)
"""What lives from one control period to the next, so that :func:`run` can stop and go on (``k1``)."""

WORK = compose(
    np.dtype(
        [
            ("obs_state", np.float64, (MAX_AXES, OBS_STATE_SLOTS)),  # the observer's state per task axis
            ("ctrl_state", np.float64, (MAX_AXES, STATE_SLOTS)),  # the controller's state x_a per task axis
            ("null_int", np.float64, (MAX_NV,)),  # ∫ dev dt of the null-space command
            ("alloc_grad", np.float64, (MAX_THRUSTERS,)),
            ("alloc_free", np.int64, (MAX_THRUSTERS,)),
            ("alloc_idx", np.int64, (MAX_THRUSTERS,)),
            ("alloc_L", np.float64, (MAX_THRUSTERS, MAX_THRUSTERS)),
            ("alloc_y", np.float64, (MAX_THRUSTERS,)),
            ("alloc_c", np.float64, (MAX_THRUSTERS,)),
        ]
    ),
    LOOP,
)
"""The kernel's state beyond the plant's: the observer's and the controller's (fixed slots per task
axis, zeroed at the start of a run), the bounded allocation's and the loop's (:data:`LOOP`)."""


@jit_borrowed
def rk4_step(
    info: Table,
    bodies: Table,
    frames: Table,
    work: Table,
    q: Array,
    v: Array,
    tau: Array,
    tau_ext: Array,
    current: Array,
    dt: float,
    q_next: Array,
    v_next: Array,
    S: Array,
    M: Array,
    f: int,
    R: Array,
    p: Array,
) -> bool:
    """One RK4 step of the forward dynamics (ABA) from ``(q, v)`` into ``(q_next, v_next)``.

    The configuration advances by :mod:`uvms.simulation.stepping` (joints as vectors, a free base
    by Runge-Kutta-Munthe-Kaas: order 4). ``S`` (:data:`STEP_ROWS` × max(nq, nv, 6)) is work:
    rows 0-3 the stage accelerations, 4-6 the stage velocities, 7 the stage configuration, 8-12
    the free base's stage rates, 13 its ``Θ``; after the call ``S[0]`` is ``v̇(q, v)``. ``R``,
    ``p`` receive the pose of frame ``f`` at ``q`` (from the first stage's kinematics, computed
    once). ``False`` if a forward dynamics failed.

    On the planar backend (:mod:`uvms.model.multibody.backend`) the step is :func:`_rk4_planar`,
    the general step's arithmetic on values (only ``S[0]`` of ``S`` is then written); should a
    stage meet a singular mass matrix there, the general step (:func:`rk4_general`) is taken
    instead, so that what a diverging run keeps is the same.
    """
    if S.shape[0] < STEP_ROWS:
        raise ValueError("rk4_step: the work array S needs STEP_ROWS rows")
    if info[0]["backend"] == backend.PLANAR and _rk4_planar(
        info, bodies, frames, work, q, v, tau, tau_ext, current, dt, q_next, v_next, S[0], f, R, p
    ):
        return True
    return rk4_general(
        info, bodies, frames, work, q, v, tau, tau_ext, current, dt, q_next, v_next, S, M, f, R, p
    )


@jit_borrowed
def rk4_general(
    info: Table,
    bodies: Table,
    frames: Table,
    work: Table,
    q: Array,
    v: Array,
    tau: Array,
    tau_ext: Array,
    current: Array,
    dt: float,
    q_next: Array,
    v_next: Array,
    S: Array,
    M: Array,
    f: int,
    R: Array,
    p: Array,
) -> bool:
    """:func:`rk4_step` through arrays on any backend and base: a forward dynamics call per stage."""
    i0 = info[0]
    nq = i0["nq"]
    nv = i0["nv"]
    base = i0["base"]
    a1 = S[0]
    a2 = S[1]
    a3 = S[2]
    a4 = S[3]
    v2 = S[4]
    v3 = S[5]
    v4 = S[6]
    qs = S[7]
    kb = S[8 : 8 + RATE_ROWS]
    th = S[8 + RATE_ROWS]
    ok = backend.forward_dynamics(info, bodies, work, q, v, tau, tau_ext, current, a1, M)
    A.frame_pose(bodies, frames, work, f, R, p)
    stage_rates(base, q, v, kb, 0, th)
    for i in range(nv):
        v2[i] = v[i] + 0.5 * dt * a1[i]
    advance(base, nq, q, v, 0.5 * dt, kb, 0, qs, th)
    ok &= backend.forward_dynamics(info, bodies, work, qs, v2, tau, tau_ext, current, a2, M)
    stage_rates(base, qs, v2, kb, 1, th)
    for i in range(nv):
        v3[i] = v[i] + 0.5 * dt * a2[i]
    advance(base, nq, q, v2, 0.5 * dt, kb, 1, qs, th)
    ok &= backend.forward_dynamics(info, bodies, work, qs, v3, tau, tau_ext, current, a3, M)
    stage_rates(base, qs, v3, kb, 2, th)
    for i in range(nv):
        v4[i] = v[i] + dt * a3[i]
    advance(base, nq, q, v3, dt, kb, 2, qs, th)
    ok &= backend.forward_dynamics(info, bodies, work, qs, v4, tau, tau_ext, current, a4, M)
    stage_rates(base, qs, v4, kb, 3, th)
    for i in range(nv):
        v_next[i] = v[i] + dt / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i])
    if base == A.FREE:
        rk4_mean(base, nv, v, v2, v3, v4, qs, kb)
        advance(base, nq, q, qs, dt, kb, 4, q_next, th)
    else:  # vector coordinates in the planar kernel's order (rk4._advance): its Table 1, bit for bit
        for i in range(nq):
            q_next[i] = q[i] + dt / 6.0 * (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i])
    return ok


@jit_borrowed
def _rk4_planar(
    info: Table,
    bodies: Table,
    frames: Table,
    work: Table,
    q: Array,
    v: Array,
    tau: Array,
    tau_ext: Array,
    current: Array,
    dt: float,
    q_next: Array,
    v_next: Array,
    a1: Array,
    f: int,
    R: Array,
    p: Array,
) -> bool:
    """:func:`rk4_step` on the planar backend: the planar kernel's step (:func:`~uvms.simulation.rk4.rk4_of`).

    The state travels as values through the four stages (no stage arrays, the parameter record
    unpacked once, the body poses written once, at ``q``, for frame ``f``'s ``R`` and ``p``). It
    is :func:`rk4_step`'s general path bit for bit: the same closed forms
    (:func:`uvms.model.multibody.backend.forward_dynamics`) on the same stage states, summed in
    the same order (``tests/simulation/test_speed_paths.py``). ``a1`` receives ``v̇(q, v)``.
    ``False`` (and nothing written but ``R``, ``p``) if a stage met a singular mass matrix.
    """
    pl = plant(info[0]["planar"])
    qv = vec5(q)
    fr = frames_of(pl, qv)
    backend.poses(work, qv, fr)
    A.frame_pose(bodies, frames, work, f, R, p)
    ok, qn, vn, a = rk4_of(pl, qv, vec5(v), fr, vec5(tau), current[0], current[1], vec5(tau_ext), dt)
    if not ok:
        return False
    for i in range(5):
        q_next[i] = qn[i]
        v_next[i] = vn[i]
        a1[i] = a[i]
    return True


@jit_inline
def _tilt(q: Array) -> tuple[float, float]:
    """Roll and pitch [rad] of the unit quaternion ``q[3:7]`` (ZYX Euler angles)."""
    w, x, y, z = q[3], q[4], q[5], q[6]
    R20 = 2 * (x * z - y * w)
    R21 = 2 * (y * z + x * w)
    R22 = 1 - 2 * (x * x + y * y)
    return math.atan2(R21, R22), math.asin(max(-1.0, min(1.0, -R20)))


@jit_borrowed
def _measure(
    c: Table, rng: npt.NDArray[np.uint64], base: int, q: Array, v: Array, qm: Array, vm: Array
) -> None:
    """The sensors: ``q_m = (q + b) + σ_q z``, ``v_m = v + σ_v z`` (``c["q_mean"]``, ``q_std``, ``v_std``).

    Per tangent coordinate, the bias ``b`` added before the noise (the planar kernel's order, so a
    zero bias leaves the same bits); a free base's attitude is turned by the small body-frame
    rotation ``exp((b + σ z)/2)``. The draws: pairs of standard normals (:func:`uvms.rng.normal_pair`)
    over the tangent coordinates of ``q`` (a free base's three pairs first, then the rest in
    pairs, the odd one's second value unused), then, only when ``c["v_noise_on"]`` (some
    ``σ_v > 0``), over those of ``v`` in pairs; none when ``c["noise_on"]`` is 0.
    """
    nq = c["nq"]
    nv = c["nv"]
    for i in range(nq):
        qm[i] = q[i]
    for i in range(nv):
        vm[i] = v[i]
    if c["noise_on"] == 0:
        return
    qs = c["q_std"]
    qb = c["q_mean"]
    vs = c["v_std"]
    nb = 6 if base == A.FREE else 0
    if base == A.FREE:
        z0, z1 = normal_pair(rng)
        z2, z3 = normal_pair(rng)
        z4, z5 = normal_pair(rng)
        qm[0] = (q[0] + qb[0]) + qs[0] * z0
        qm[1] = (q[1] + qb[1]) + qs[1] * z1
        qm[2] = (q[2] + qb[2]) + qs[2] * z2
        d0, d1, d2, d3 = exp_half(qb[3] + qs[3] * z3, qb[4] + qs[4] * z4, qb[5] + qs[5] * z5)
        a0, a1, a2, a3 = quat_mul(q[3], q[4], q[5], q[6], d0, d1, d2, d3)
        qm[3] = a0
        qm[4] = a1
        qm[5] = a2
        qm[6] = a3
    off = nq - nv  # 1 for a free base (the quaternion's extra coordinate)
    for i in range(nb, nv, 2):
        z0, z1 = normal_pair(rng)
        qm[i + off] = (q[i + off] + qb[i]) + qs[i] * z0
        if i + 1 < nv:
            qm[i + 1 + off] = (q[i + 1 + off] + qb[i + 1]) + qs[i + 1] * z1
    if c["v_noise_on"] == 0:
        return
    for i in range(0, nv, 2):
        z0, z1 = normal_pair(rng)
        vm[i] += vs[i] * z0
        if i + 1 < nv:
            vm[i + 1] += vs[i + 1] * z1


@jit_borrowed
def _null_command(
    c: Table, wk: Table, Tc: float, base: int, qm: Array, vm: Array, Mw: Array, tau0: Array, dev: Array
) -> None:
    """The null-space command ``τ₀`` before the bias forces: inertia-weighted rates plus joint servos.

    Into ``tau0`` (nv); ``dev`` is scratch. ``τ₀ = M̂ a₀ + τ_s`` with the acceleration
    ``a₀ = −D v_m − K ∘ dev − K_i ∘ ∫ dev dt`` plus the roll/pitch hold, inertia-weighted by the
    Cholesky factor ``Mw`` of the model's M̂ (so that the gains are rates [1/s, 1/s², 1/s³] whatever
    a coordinate's inertia: the vehicle's 30 kg with added mass and the arm's 1e-4 to 1e-2 kg m²
    take the same numbers). The kernel adds ``n̂``, the model's bias forces, so that gravity and
    buoyancy do not act unopposed in the null space. The integral ``∫ dev dt`` (``wk["null_int"]``,
    advanced by ``dev T_c`` after use) removes the steady offset of the station that the current's
    drag, unknown to the model, would leave.

    **Joint servos** ``τ_s`` (``c["joint_servo"]`` = 1; 0 leaves ``τ₀ = M̂ a₀`` as it was): on each
    joint a PID in torque units, ``τ_s,j = −K_p dev_j − K_d q̇_j − K_i ∫ dev_j dt`` (the integral up
    to and with this sample) [N m/rad, N m s/rad, N m/(rad s)], added after the weighting and
    before the projection, as a real arm's joint servos hold their posture. The rates alone
    cannot hold a joint of small inertia ``J`` against a disturbance torque ``d``: their stiffness
    is ``J K`` (4e-4 N m/rad on the Alpha's 1e-4 kg m² wrist), so ``d`` = 0.05 N m winds the wrist
    ``d / (J K)`` ≈ 140 rad away. With ``K_i > 0`` a constant ``d`` on a joint the task does not see
    (its row of ``P_N`` is the unit row) leaves no steady deviation; with ``K_i = 0`` it leaves
    ``d / (K_p + J K)``. The integral of the servo shares ``wk["null_int"]`` with the rates'.

    **Torque units** (``c["null_weighting"]`` = :data:`TORQUE_UNITS`): no weighting, ``τ₀ = a₀``
    with the gains in torque units [N s/m, N m s/rad; N/m, N m/rad], and ``dev`` wrapped to
    (−π, π] on the coordinates ``c["null_wrap"]`` marks (revolute joints, a planar base's ψ): the
    planar kernel's ``τ₀ = −D q̇_m − K wrap(q_m − q_ref)``, bit for bit with ``K_i = 0``.

    ``dev`` of a free base: the position error ``Rᵀ (p − p_ref)`` in body axes and the attitude
    error ``2 sign(w) vec(q_ref⁻¹ ⊗ q)`` (a rotation vector, small-angle exact, no singularity
    short of a half turn); of joints ``q_j − q_j,ref``. The **roll/pitch hold** (``c["hold"]``)
    acts on the tilt of the body's down axis ``d = Rᵀ e_z`` (earth's down in body axes, ``(0, 0, 1)``
    when level): roll ``−k_p d_y − k_d p``, pitch ``k_p d_x − k_d q`` (like a metacentric restoring
    moment, ``−k_p sin φ`` for a pure roll φ; defined at any attitude). It is part of τ₀, before
    the projection, so that it acts in the task's null space.
    """
    nv = c["nv"]
    nq = c["nq"]
    D = c["null_damping"]
    K = c["null_stiffness"]
    Ki = c["null_integral"]
    r = c["posture"]
    acc = wk["null_int"]
    nvb = 3 if base == A.PLANAR else 0  # the base's DOFs: the rows before the joints
    if base == A.FREE:
        nvb = 6
        R00, R01, R02, R10, R11, R12, R20, R21, R22 = quat_rotation(qm[3], qm[4], qm[5], qm[6])
        n = math.sqrt(qm[3] * qm[3] + qm[4] * qm[4] + qm[5] * qm[5] + qm[6] * qm[6])
        w, x, y, z = qm[3] / n, qm[4] / n, qm[5] / n, qm[6] / n
        dx = qm[0] - r[0]
        dy = qm[1] - r[1]
        dz = qm[2] - r[2]
        dev[0] = R00 * dx + R10 * dy + R20 * dz
        dev[1] = R01 * dx + R11 * dy + R21 * dz
        dev[2] = R02 * dx + R12 * dy + R22 * dz
        e0, e1, e2, e3 = quat_mul(r[3], -r[4], -r[5], -r[6], w, x, y, z)
        sg = 2.0 if e0 >= 0.0 else -2.0
        dev[3] = sg * e1
        dev[4] = sg * e2
        dev[5] = sg * e3
        for i in range(7, nq):
            dev[i - 1] = qm[i] - r[i]
    else:
        R20 = 0.0
        R21 = 0.0
        for i in range(nv):
            dev[i] = qm[i] - r[i]
    torque = c["null_weighting"] == TORQUE_UNITS
    if torque:
        wrap = c["null_wrap"]
        for i in range(nv):
            if wrap[i] == 1:
                dev[i] = wrap_angle(dev[i])
    for i in range(nv):
        tau0[i] = -D[i] * vm[i] - K[i] * dev[i] - Ki[i] * acc[i]
        acc[i] += dev[i] * Tc
    if base == A.FREE and c["hold"] == 1:
        tau0[3] += -c["hold_kp"] * R21 - c["hold_kd"] * vm[3]
        tau0[4] += c["hold_kp"] * R20 - c["hold_kd"] * vm[4]
    if not torque:
        _inertia_weighted(Mw, nv, tau0, dev)  # (dev: its scratch)
    if c["joint_servo"] == 1:
        kp = c["joint_kp"]
        kd = c["joint_kd"]
        ki = c["joint_ki"]
        for i in range(nvb, nv):
            d = qm[i + nq - nv] - r[i + nq - nv]  # the joint's dev (nq − nv: the quaternion's extra 1)
            tau0[i] += -kp[i] * d - kd[i] * vm[i] - ki[i] * acc[i]  # acc: ∫ dev dt up to this sample


@jit_borrowed
def _tip_acceleration(
    info: Table,
    bodies: Table,
    frames: Table,
    work: Table,
    q: Array,
    v: Array,
    vdot: Array,
    current: Array,
    f: int,
    a6: Array,
) -> None:
    """The true ``[p̈; ω̇]`` of frame ``f`` (earth frame) at ``(q, v, v̇)``: ``J v̇ + J̇ v`` into ``a6``.

    The core: the outward pass at ``(q, v, v̇)`` and the frame's acceleration read from it. The
    planar backend's end-effector (``info["planar_tip"]``): the closed forms of eq. 3
    (:func:`~uvms.model.kinematics.jacobian_of`, :func:`~uvms.model.kinematics.jacobian_dot_qdot_of`)
    in the planar kernel's order, rows x, y (the others 0: the plant moves in the plane).
    """
    i0 = info[0]
    if i0["backend"] == backend.PLANAR and f == i0["planar_tip"]:
        p = plant(i0["planar"])
        fr = frames_of(p, vec5(q))
        Jt = jacobian_of(p, fr)
        ax, ay = jacobian_dot_qdot_of(p, fr, vec5(v))
        for i in range(5):
            ax += Jt[i] * vdot[i]
            ay += Jt[5 + i] * vdot[i]
        a6[0] = ax
        a6[1] = ay
        for r in range(2, 6):
            a6[r] = 0.0
        return
    A.kinematics(info, bodies, work, q)
    A.outward(info, bodies, work, v, vdot, current, 1 | A.MOTION_ONLY)
    A.frame_bias_acceleration(bodies, frames, work, f, a6)


@jit_inline
def wrap_angle(a: float) -> float:
    """Angle ``a`` [rad] wrapped to (−π, π] (the planar kernel's formula)."""
    return a - 2.0 * math.pi * math.floor((a + math.pi) / (2.0 * math.pi))


@jit_inline
def _speeds(o: Table, inv_speed: Array, v: Array, nvb: int, nv: int, dt: float) -> None:
    """``o["v_max"]`` ← max(·, |q̇_j|) per joint; ``dt`` onto ``o["overspeed_time"]`` if a joint is over.

    The joints are the coordinates ``nvb .. nv − 1``; one is over when above its rated speed,
    ``|q̇_j| · inv_speed_j > 1`` (``inv_speed_j`` = 0: not rated).
    """
    over = False
    for i in range(nvb, nv):
        a = abs(v[i])
        if a > o["v_max"][i]:
            o["v_max"][i] = a
        if a * inv_speed[i] > 1.0:
            over = True
    if over:
        o["overspeed_time"] += dt


@jit_inline
def _inertia_weighted(L: Array, nv: int, a: Array, y: Array) -> None:
    """``a ← M̂ a = L Lᵀ a`` with ``L`` the Cholesky factor of the model's M̂ (lower triangle)."""
    for i in range(nv):
        t = 0.0
        for j in range(i, nv):
            t += L[j, i] * a[j]
        y[i] = t
    for i in range(nv):
        t = 0.0
        for j in range(i + 1):
            t += L[i, j] * y[j]
        a[i] = t


@jit_inline
def _clip(x: Array, limit: Array, start: int, stop: int, out: Array) -> bool:
    """``out_i = x_i`` clipped to ``±limit_i`` for ``start <= i < stop``; whether any reached its limit."""
    hit = False
    for i in range(start, stop):
        xi = x[i]
        if xi >= limit[i]:
            xi = limit[i]
            hit = True
        elif xi <= -limit[i]:
            xi = -limit[i]
            hit = True
        out[i] = xi
    return hit


@jit_inline
def _body_wrench(base: int, q: Array, tau: Array, r: int) -> float:
    """Row ``r`` of the body-frame wrench [X, Y, Z, K, M, N] that the base's generalized force ``tau`` is.

    A free base's generalized force is the body wrench; a planar base's (x, y, ψ: earth frame) is
    ``X, Y = Rᵀ(ψ) (τ_x, τ_y)``, ``N = τ_ψ`` (no Z, K, M), ``ψ = q[2]``.
    """
    if base == A.FREE:
        return float(tau[r])
    if r == 0:
        return float(math.cos(q[2]) * tau[0] + math.sin(q[2]) * tau[1])
    if r == 1:
        return float(-math.sin(q[2]) * tau[0] + math.cos(q[2]) * tau[1])
    if r == 5:
        return float(tau[2])
    return 0.0


@jit_borrowed
def _allocate(
    c: Table, wk: Table, base: int, qm: Array, tau: Array, T_cmd: Array, tau6: Array, lost: int
) -> bool:
    """Thrusts ``T_cmd`` for the base's generalized force ``tau`` at the measured ``qm``: any at a limit.

    ``lost`` is the thruster the allocation knows to be lost (a told thruster loss, from its
    period on: the allocation without its column, ``c["*_lost"]``, which commands it 0 and does
    not count it at a limit), or −1.
    """
    nt = c["n_thr"]
    k = c["n_dof"]
    for j in range(k):
        tau6[j] = _body_wrench(base, qm, tau, c["dof_rows"][j])
    if lost >= 0:
        pinv = c["pinv_lost"][:nt, :k]
        lo = c["lo_lost"][:nt]
        hi = c["hi_lost"][:nt]
        Bc = c["Bc_lost"]
        H = c["H_lost"][:nt, :nt]
    else:
        pinv = c["pinv"][:nt, :k]
        lo = c["lo"][:nt]
        hi = c["hi"][:nt]
        Bc = c["Bc"]
        H = c["H"][:nt, :nt]
    clipped_pseudo_inverse(pinv, lo, hi, tau6[:k], T_cmd)
    at_limit = False
    for i in range(nt):
        if i != lost and (T_cmd[i] >= hi[i] or T_cmd[i] <= lo[i]):
            at_limit = True
    if at_limit and c["method"] == BOUNDED:
        cv = wk["alloc_c"][:nt]
        for i in range(nt):
            s = 0.0
            for j in range(k):
                s += Bc[j, i] * tau6[j]
            cv[i] = s
        box_least_squares(
            H,
            cv,
            lo,
            hi,
            T_cmd,
            wk["alloc_grad"][:nt],
            wk["alloc_free"][:nt],
            wk["alloc_idx"][:nt],
            wk["alloc_L"][:nt, :nt],
            wk["alloc_y"][:nt],
            10 * nt + 20,
        )
        at_limit = False
        for i in range(nt):
            if i != lost and (T_cmd[i] >= hi[i] or T_cmd[i] <= lo[i]):
                at_limit = True
    return at_limit


@jit_borrowed
def task_restoring(
    info: Table,
    bodies: Table,
    work: Table,
    q: Array,
    zero_v: Array,
    zero_current: Array,
    J_bar: Array,
    m: int,
    g: Array,
    out: Array,
) -> None:
    """``out = J̄ᵀ ĝ(q)`` [N, N m]: the model's weight and buoyancy (restoring forces) in task space.

    ``ĝ(q)`` (nv) is the core's RNEA with the restoring terms alone (flag 4) at ``v = v̇ = 0``
    (:func:`~uvms.model.multibody.algorithms.rnea`; the left-hand side of ``M v̇ + n = τ``, so
    ``+J̄ᵀ ĝ`` holds them), into ``g``; ``J̄`` (nv × m) is the task space's at the same ``q``. The
    kinematics is computed here (the planar backend's task space fills only the poses), over the
    model's work array, after the control step has read what it needs of it. ``zero_v`` (nv) and
    ``zero_current`` (3) hold zeros.
    """
    A.kinematics(info, bodies, work, q)
    A.rnea(info, bodies, work, zero_v, zero_v, zero_current, RESTORING_TERMS, g)
    nv = zero_v.shape[0]
    for a in range(m):
        sm = 0.0
        for i in range(nv):
            sm += J_bar[i, a] * g[i]
        out[a] = sm


@jit_borrowed
def _start(c: Table, wk: Table, o: Table) -> None:
    """The first call's set-up: the state at ``c["q0"], c["v0"]``, the lags at rest, the sums zeroed."""
    for i in range(c["nq"]):
        wk["q"][i] = c["q0"][i]
    for i in range(c["nv"]):
        wk["v"][i] = c["v0"][i]
    for i in range(MAX_NV):
        wk["tau_app"][i] = 0.0
        wk["tau_act"][i] = 0.0
    for i in range(MAX_THRUSTERS):
        wk["thrust"][i] = 0.0
    for i in range(2 * MAX_NV):
        wk["hp"][i] = 0.0
    for i in range(3):
        wk["eo"][i] = 0.0
    for a in range(MAX_AXES):
        wk["tau_dis"][a] = 0.0
        wk["e_start"][a] = 0.0
        for i in range(STATE_SLOTS):
            wk["ctrl_state"][a, i] = 0.0
        for i in range(OBS_STATE_SLOTS):
            wk["obs_state"][a, i] = 0.0
    wk["started"] = 1
    wk["k"] = 0
    wk["ready"] = 0
    wk["status"] = 0
    wk["n_rows"] = 0
    wk["t"] = 0.0
    wk["th_start"] = 0.0
    o["status"] = 0
    o["e_max"] = 0.0
    o["rot2"] = 0.0
    o["rot_max"] = 0.0
    o["thrust_energy"] = 0.0
    o["sat_time"] = 0.0
    o["effort_sat_time"] = 0.0
    o["tau2"] = 0.0
    o["max_tilt"] = 0.0
    o["max_dev"] = 0.0
    o["overspeed_time"] = 0.0
    o["force_gap"] = 0.0
    for a in range(MAX_AXES):
        o["e2"][a] = 0.0
        o["iae"][a] = 0.0
        o["e_abs_max"][a] = 0.0
        o["em2"][a] = 0.0
        o["em_max"][a] = 0.0
        o["reach"][a] = -1.0
        o["settle"][a] = 0.0
        o["obs2"][a] = 0.0
    o["energy"] = 0.0
    o["peak2"] = 0.0
    o["hf2"] = 0.0
    for i in range(MAX_NV):
        o["tv"][i] = 0.0
        o["v_max"][i] = 0.0


@jit_borrowed
def _observe(wk: Table, d: tuple[float, ...], rows: npt.NDArray[np.int64], m: int) -> None:
    """The desired task rows at a pause (``ob_mu_d*`` of :data:`LOOP`, and ``d``) for the observation.

    A position row ``r``: ``μ_d, μ̇_d, μ̈_d`` of the path [m, m/s, m/s²]; an orientation row (pose
    task, rows 3-5: ω): ``μ_d = μ̇_d = μ̈_d = 0``. The measured rows (``ob_mu``, ``e``,
    ``ob_e_dot``) are the sensing step's own, as the law takes them.
    """
    for i in range(9):
        wk["d"][i] = d[i]
    for a in range(m):
        r = rows[a]
        if r < 3:
            wk["ob_mu_d"][a] = d[r]
            wk["ob_mu_d_dot"][a] = d[3 + r]
            wk["ob_mu_d_ddot"][a] = d[6 + r]
        else:
            wk["ob_mu_d"][a] = 0.0
            wk["ob_mu_d_dot"][a] = 0.0
            wk["ob_mu_d_ddot"][a] = 0.0


@jit_borrowed
def _external(wk: Table, m: int, nv: int, Jbar: Array, s: Array, ds: Array, F: Array) -> None:
    """An external controller's command (``c["ctrl"]`` = :data:`EXTERNAL`) in place of the law and ``F_μ``.

    ``s`` and ``∂s/∂ė`` as the command gives them (``wk["cmd_s"]``, ``wk["cmd_ds"]``: the reaching time, the
    log, ``V`` and the observer's coupling term read them), and ``F_μ`` the command's
    (``cmd_kind`` = :data:`TASK_FORCE`) or, of generalized forces τ (:data:`GENERALIZED`), the
    task-space force they are, ``F_μ = J̄ᵀ τ`` (since ``J̄ᵀ Jᵀ = I`` and ``J̄ᵀ P_N = 0``), which the
    observer and the lumped disturbance take; the kernel then applies τ itself.
    """
    cmd = wk["cmd"]
    generalized = wk["cmd_kind"] == GENERALIZED
    for a in range(m):
        s[a] = wk["cmd_s"][a]
        ds[a] = wk["cmd_ds"][a]
        if not generalized:
            F[a] = cmd[a]
        else:
            sm = 0.0
            for i in range(nv):
                sm += Jbar[i, a] * cmd[i]
            F[a] = sm


@registered  # it calls the controllers' dispatch: cached per registered set (uvms.plugins)
@jit_borrowed
def _task_command(c: Table, wk: Table, k: int, t: float, d: tuple[float, ...]) -> None:
    """The command of a task-view law (``c["ctrl_view"]`` = ``TASK``) into the work record.

    Its :class:`~uvms.controllers.base.TaskView` is the observation a Python controller gets
    (:func:`_observe` fills the desired rows; the other fields are the period's own), its command
    goes where a Python controller's goes (``cmd``, ``cmd_s``, ``cmd_ds``, zeroed first, and
    ``cmd_kind`` by its ``OUTPUT``), and :func:`_external` and the rest of the loop take it from
    there. At period 0 its ``init`` sets its state from the first view.
    """
    m = c["m"]
    nq = c["nq"]
    nv = c["nv"]
    _observe(wk, d, c["rows"][:m], m)
    o = TaskView(
        t,
        c["dt"] * c["n_sub"],
        wk["ob_mu_d"][:m],
        wk["ob_mu_d_dot"][:m],
        wk["ob_mu_d_ddot"][:m],
        wk["ob_mu"][:m],
        wk["mu_dot"][:m],
        wk["e"][:m],
        wk["ob_e_dot"][:m],
        wk["qm"][:nq],
        wk["vm"][:nv],
        wk["Lam"][: m * m].reshape((m, m)),
        wk["Nmu"][:m],
        wk["J"][: m * nv].reshape((m, nv)),
        wk["Jbar"][: nv * m].reshape((nv, m)),
        wk["PN"][: nv * nv].reshape((nv, nv)),
        wk["g_hat"][:nv],
        wk["tau_hat"][:m],
    )
    wk["cmd_kind"] = c["ctrl_output"]  # FORCE or GENERALIZED, the kinds of an external command
    u = wk["cmd"][: nv if c["ctrl_output"] == GENERALIZED else m]
    s = wk["cmd_s"][:m]
    ds = wk["cmd_ds"][:m]
    u[:] = 0.0
    s[:] = 0.0
    ds[:] = 0.0
    if k == 0:
        controllers.task_init(c["ctrl"], c["gains"], wk["ctrl_state"], o)
    controllers.task_law(c["ctrl"], c["gains"], wk["ctrl_state"], o, u, s, ds)


@registered  # it calls the controllers' dispatch: cached per registered set (uvms.plugins)
@jit
def run(
    info: Table,
    bodies: Table,
    frames: Table,
    work: Table,
    m_info: Table,
    m_bodies: Table,
    m_frames: Table,
    m_work: Table,
    config: Table,
    state: Table,
    rng: npt.NDArray[np.uint64],
    log: Table,
    out: Table,
    k1: int,
    stop: npt.NDArray[np.int64],
) -> int:
    """Simulate one run, or its periods up to ``k1``: its status (0 completed, 1 diverged, 2 interrupted).

    ``info, bodies, frames`` are the true model's tables and ``work`` its work array;
    ``m_*`` the controller's model's. ``config`` is one :data:`CONFIG` record array (1 row),
    ``state`` one :data:`WORK` row, ``rng`` the run's generator state (advanced in place), ``log``
    an array of :data:`LOG` rows (as many as it has room for), ``out`` one :data:`OUT` row.
    ``stop[0]`` set by another thread ends the run as interrupted at the next look.

    **Resumable.** Everything that lives from one period to the next is in ``state``
    (:data:`LOOP`), so a run may be cut into calls: a call goes on from where the last one stopped
    (the first, with ``state["started"]`` 0, sets the run up) and stops *after the controller
    model of period* ``k1`` (sensed, task space, ``τ̂``: the observation of
    :mod:`uvms.simulation.simulator`), before its command, which the next call then applies; with
    ``k1 >= c["n_ctrl"]`` it runs to the end (the end correction included). One call with
    ``k1 = n_ctrl`` is the whole run, as the batch and :func:`~uvms.simulation.general.run_kernel`
    make it; the same periods in many calls give the same numbers, bit for bit.
    """
    c = config[0]
    o = out[0]
    wk = state[0]
    i0 = info[0]
    base = i0["base"]
    nvb = i0["nv_base"]
    dt = c["dt"]
    n_sub = c["n_sub"]
    n_ctrl = c["n_ctrl"]
    log_every = c["log_every"]
    bound = c["bound"]
    nq = c["nq"]
    nv = c["nv"]
    m = c["m"]
    f_ee = c["frame"]
    rows = c["rows"][:m]
    Tc = dt * n_sub
    poll = max(1, STOP_POLL // n_sub)
    current = c["current"]
    no_current = np.zeros(3)
    tau_ext = c["tau_ext"][:nv]
    ctrl = c["ctrl"]
    force_law = c["ctrl_output"] == FORCE
    restoring = c["ctrl_restoring"] == 1
    task_law = c["ctrl_view"] == TASK_VIEW  # the law writes the command an external controller would
    external = ctrl == EXTERNAL or task_law  # the command is in the work record (cmd)
    G = c["gains"]
    X = wk["ctrl_state"]  # the controller's state per task axis, zeroed by _start
    nt = c["n_thr"]
    B = c["B"]
    effort = c["effort"]
    decay = c["decay"]
    mean_gain = c["mean_gain"]
    kind = c["path_kind"]
    path = c["path"]
    pose = m == 6  # rows 3-5 are ω: the orientation error of uvms.simulation.orientation
    n_pos = min(m, 3)  # the position rows (0-2) come first
    qd = c["orient_d"]
    oi = c["obs"]  # the observer's kernel index
    op = c["obs_gains"]  # its settings per task axis
    ox = wk["obs_state"]  # its state per task axis, zeroed by _start
    # The state that lives across periods: views of the work record (LOOP), the first call sets it.
    q = wk["q"][:nq]
    v = wk["v"][:nv]
    qm = wk["qm"][:nq]
    vm = wk["vm"][:nv]
    w6 = max(nv, 6)
    Mw = wk["Mw"][: w6 * w6].reshape((w6, w6))
    Lam = wk["Lam"][: m * m].reshape((m, m))
    Nmu = wk["Nmu"][:m]
    J = wk["J"][: m * nv].reshape((m, nv))
    Jbar = wk["Jbar"][: nv * m].reshape((nv, m))
    PN = wk["PN"][: nv * nv].reshape((nv, nv))
    Y = wk["Y"][: nv * 6].reshape((nv, 6))
    nw = wk["nw"][:nv]
    Rw = wk["Rw"].reshape((3, 3))
    pw = wk["pw"]
    mu_dot = wk["mu_dot"][:m]
    mu_m = wk["ob_mu"][:m]  # the measured task coordinates μ (a pose task's rows: −e_o) [m; rad]
    ed = wk["ob_e_dot"][:m]  # the measured error rate ė = μ̇_d − μ̇ (a pose task's rows: −ω)
    e = wk["e"][:m]
    s = wk["s"][:m]
    ds = wk["ds"][:m]
    F = wk["F"][:m]
    tau_hat = wk["tau_hat"][:m]
    tau_cmd = wk["tau_cmd"][:nv]
    tau_prev = wk["tau_prev"][:nv]
    tau_app = wk["tau_app"][:nv]  # the generalized force the plant gets over one RK4 step
    tau_act = wk["tau_act"][:nv]  # direct: the achieved force (the lag's state), at rest
    T = wk["thrust"][:nt]
    eo = wk["eo"]  # measured orientation error e_o [rad] (m = 6)
    hp = wk["hp"][: 2 * nv].reshape((2, nv))  # the high-pass state per coordinate of τ_cmd
    tau_dis = wk["tau_dis"][:m]
    e_start = wk["e_start"][:m]  # |e_a(0)|, for the trapezoid end correction
    # Scratch of one period, once per call.
    q_next = np.empty(nq)
    v_next = np.empty(nv)
    S = np.empty((STEP_ROWS, max(nq, nv, 6)))
    Aw = np.empty((6, 6))
    dev = np.empty(nv)
    J6 = np.empty((6, nv))
    jdv = np.empty(6)
    acc = np.empty(m)
    r_hat = np.zeros(m)  # r̂_μ = J̄ᵀ ĝ(q_m), for a law that reads it (ctrl_restoring)
    zero_v = np.zeros(nv)
    g_hat = wk["g_hat"][:nv]  # ĝ(q_m), for a law that reads it: r̂_μ's, or a task view's (observation)
    restored = restoring or external
    ow = np.empty(m)
    oy = np.empty(nv)
    tau0 = np.empty(nv)
    direct_limit = c["direct_limit"]
    direct_decay = c["direct_decay"]
    direct_mean_gain = c["direct_mean_gain"]
    tau6 = np.empty(6)
    T_cmd = np.zeros(nt)
    T_step = np.zeros(nt)
    et = np.empty(m)
    settle_tol = c["settle_tol"]
    hpc = highpass_coefficients(c["hf_cutoff"], Tc)  # the high-pass of the high-frequency share
    a6 = np.empty(6)  # the true [p̈; ω̇] of the end-effector at the sample (earth frame)
    inv_speed = c["inv_speed"]
    posture = c["posture"]
    j0 = nq - (nv - nvb)  # the joints' first coordinate of q
    # The events (EVENTS): the plant's bodies before and after a payload, a lost thruster.
    nb = i0["nb"]
    payload_k = c["payload_k"]
    loss_k = c["loss_k"]
    before = bodies[:nb]
    after = bodies[nb : 2 * nb] if payload_k >= 0 else before
    tb = before  # the plant's bodies of the period

    if wk["started"] == 1 and wk["k"] >= n_ctrl:  # done: nothing more to do
        return int(wk["status"])
    if wk["started"] == 0:
        _start(c, wk, o)
    k0 = wk["k"]
    resume = wk["ready"] == 1  # period k0's controller model is done: its command comes next
    status = wk["status"]
    n_rows = wk["n_rows"]
    th_start = wk["th_start"]
    t = wk["t"]
    paused = False
    d = desired3(kind, path, k0 * Tc)
    if status != 0:
        return int(status)
    k_at = k0
    for k in range(k0, n_ctrl):
        k_at = k
        t = k * Tc
        tb = after if payload_k >= 0 and k >= payload_k else before
        dead = c["loss_i"] if loss_k >= 0 and k >= loss_k else -1  # the plant's lost thruster
        told = dead if c["loss_told"] == 1 else -1  # and the allocation's
        if resume:  # the controller model of this period was computed by the last call
            resume = False
        else:
            if k % poll == 0 and stop[0] != 0:
                status = 2
                break
            # 1. Sensors.
            _measure(c, rng, base, q, v, qm, vm)
            # 2. The controller's model at the measured state (it knows neither current nor disturbance).
            if not backend.task_space(
                m_info, m_bodies, m_frames, m_work, qm, vm, no_current, f_ee, rows,
                Lam, Nmu, J, Jbar, PN, Mw, Y, Aw, nw, J6, jdv,
            ):  # fmt: skip
                status = 1
                break
            A.frame_pose(m_bodies, m_frames, m_work, f_ee, Rw, pw)
            d = desired3(kind, path, t)
            if pose:
                w0, w1, w2, w3 = rotation_quaternion(Rw)
                eo[0], eo[1], eo[2], _ = orientation_error(qd[0], qd[1], qd[2], qd[3], w0, w1, w2, w3)
            for a in range(m):
                sm = 0.0
                for i in range(nv):
                    sm += J[a, i] * vm[i]
                mu_dot[a] = sm
                r = rows[a]
                if r < 3:
                    mu_m[a] = pw[r]
                    e[a] = d[r] - pw[r]
                    ed[a] = d[3 + r] - sm
                else:  # ω_d = 0: the error e_o and its rate ω_d − ω (uvms.simulation.orientation)
                    mu_m[a] = -eo[r - 3]
                    e[a] = eo[r - 3]
                    ed[a] = -sm
            if k == 0:
                obs.init(oi, op, ox, Tc, mu_m, mu_dot, m, Lam, J, Y, nv)
            obs.estimate(oi, op, ox, mu_m, mu_dot, m, Lam, tau_hat)
            if restored:
                task_restoring(m_info, m_bodies, m_work, qm, zero_v, no_current, Jbar, m, g_hat, r_hat)
            if k == k1:  # stop here: the command of period k is the next call's (uvms.simulation.simulator)
                _observe(wk, d, rows, m)
                paused = True
                break
        if not external:
            for a in range(m):
                r = rows[a]
                g = (G[a, 0], G[a, 1], G[a, 2], G[a, 3], G[a, 4], G[a, 5], G[a, 6], G[a, 7])
                x = (X[a, 0], X[a, 1], X[a, 2], X[a, 3])
                if r < 3:
                    view = AxisView(t, Tc, e[a], ed[a], d[6 + r], d[3 + r], mu_dot[a], r_hat[a])
                else:  # ω_d = ω̇_d = 0
                    view = AxisView(t, Tc, e[a], ed[a], 0.0, 0.0, mu_dot[a], r_hat[a])
                s[a], acc[a], ds[a], x = controllers.law(ctrl, g, x, view)
                X[a, 0], X[a, 1], X[a, 2], X[a, 3] = x
            for a in range(m):
                if force_law:  # acc holds the law's task force u, feed-forward included
                    F[a] = acc[a] - tau_hat[a]
                    continue
                sm = 0.0
                for b in range(m):
                    sm += Lam[a, b] * acc[b]
                F[a] = sm + Nmu[a] - tau_hat[a]  # the planar kernel's order: its Table 1, bit for bit
        else:  # the command the work record holds (an external controller's): F_μ, s, ∂s/∂ė
            if task_law:  # a compiled law writes it there from the view a Python controller gets
                _task_command(c, wk, k, t, d)
            _external(wk, m, nv, Jbar, s, ds, F)
        _null_command(c, wk, Tc, base, qm, vm, Mw, tau0, dev)
        if c["null_bias"] == 1:
            for i in range(nv):
                tau0[i] += nw[i]
        for i in range(nv):
            sm = 0.0
            for a in range(m):
                sm += J[a, i] * F[a]
            for j in range(nv):
                sm += PN[i, j] * tau0[j]
            tau_cmd[i] = sm if c["control"] == 1 else 0.0
        if external and wk["cmd_kind"] == GENERALIZED:  # a joint-space controller's τ as it is
            for i in range(nv):
                tau_cmd[i] = wk["cmd"][i]
        # 3. Observer.
        obs.step(oi, op, ox, Tc, F, tau_hat, Nmu, Lam, J, Y, mu_m, mu_dot, s, ds, m, nv, ow, oy)
        # 4. Actuation: thrusters for the base and clipped joint torques, or direct forces.
        if nt > 0:
            at_limit = _allocate(c, wk, base, qm, tau_cmd, T_cmd, tau6, told)
            effort_limit = _clip(tau_cmd, effort, nvb, nv, tau_app)
        else:  # direct: the command itself saturated (logged and measured, the planar kernel's), lagged later
            at_limit = _clip(tau_cmd, direct_limit, 0, nvb, tau_cmd)
            effort_limit = _clip(tau_cmd, direct_limit, nvb, nv, tau_cmd)
        if at_limit:
            o["sat_time"] += Tc
        if effort_limit:
            o["effort_sat_time"] += Tc
        if k > 0:
            for i in range(nv):
                o["tv"][i] += abs(tau_cmd[i] - tau_prev[i])
        for i in range(nv):
            tau_prev[i] = tau_cmd[i]
            o["tau2"] += tau_cmd[i] * tau_cmd[i] * Tc
        # Metrics of the sample (the planar kernel's): measured error, reaching, high-frequency share.
        for a in range(m):
            o["em2"][a] += e[a] * e[a] * Tc
            o["em_max"][a] = max(o["em_max"][a], abs(e[a]))
            if o["reach"][a] < 0.0 and abs(s[a]) <= G[a, 1]:
                o["reach"][a] = t
        for i in range(nv):
            if k == 0:
                hp[0, i], hp[1, i] = highpass_start(hpc, tau_cmd[i])
            y, hp[0, i], hp[1, i] = highpass_step(hpc, tau_cmd[i], hp[0, i], hp[1, i])
            o["hf2"] += y * y * Tc
        logging = k % log_every == 0 and n_rows < log.shape[0]
        # 5. Plant.
        for j in range(n_sub):
            tj = t + j * dt
            if nt > 0:
                energy = 0.0
                for i in range(nt):
                    if i == dead:  # lost: it gives nothing, whatever it is commanded
                        T_step[i] = 0.0
                        T[i] = 0.0
                        continue
                    T_step[i] = T_cmd[i] + (T[i] - T_cmd[i]) * mean_gain[i]
                    T[i] = T_cmd[i] + (T[i] - T_cmd[i]) * decay[i]
                    energy += T_step[i] * T_step[i]
                o["thrust_energy"] += energy * dt
                if base == A.FREE:
                    for r in range(6):
                        sm = 0.0
                        for i in range(nt):
                            sm += B[r, i] * T_step[i]
                        tau_app[r] = sm
                else:  # planar: the body's X, Y, N turned into x, y (earth frame) at the step's ψ
                    fx = 0.0
                    fy = 0.0
                    fn = 0.0
                    for i in range(nt):
                        fx += B[0, i] * T_step[i]
                        fy += B[1, i] * T_step[i]
                        fn += B[5, i] * T_step[i]
                    cs = math.cos(q[2])
                    sn = math.sin(q[2])
                    tau_app[0] = cs * fx - sn * fy
                    tau_app[1] = sn * fx + cs * fy
                    tau_app[2] = fn
            else:  # direct: each coordinate's lag, exact decay, the step's mean applied (the planar order)
                for i in range(nv):
                    tau_app[i] = tau_cmd[i] + (tau_act[i] - tau_cmd[i]) * direct_mean_gain[i]
                    tau_act[i] = tau_cmd[i] + (tau_act[i] - tau_cmd[i]) * direct_decay[i]
            if j == 0:
                gap = 0.0
                for i in range(nv):
                    gap += (tau_app[i] - tau_cmd[i]) ** 2
                o["force_gap"] = max(o["force_gap"], math.sqrt(gap))
            p2 = 0.0
            for i in range(nv):
                p2 += tau_app[i] * tau_app[i]
            o["energy"] += p2 * dt
            o["peak2"] = max(o["peak2"], p2)
            ok = rk4_step(
                info, tb, frames, work, q, v, tau_app, tau_ext, current, dt, q_next, v_next, S, Mw,
                f_ee, Rw, pw,
            )  # fmt: skip
            # pw: the true end-effector at q, for the error metrics
            if j == 0:
                # The lumped disturbance τ_dis = Λ̂ μ̈ + N̂_μ − F_μ with the true μ̈ = J v̇ + J̇ v at the
                # sample, v̇ = S[0] from RK4's first stage.
                _tip_acceleration(info, tb, frames, work, q, v, S[0], current, f_ee, a6)
                for a in range(m):
                    sm = 0.0
                    for b in range(m):
                        sm += Lam[a, b] * a6[rows[b]]
                    tau_dis[a] = sm + Nmu[a] - F[a]  # the planar kernel's order
            if j > 0:
                d = desired3(kind, path, tj)
            en = 0.0
            for a in range(n_pos):
                r = rows[a]
                et[a] = d[r] - pw[r]
                o["e2"][a] += et[a] * et[a] * dt
                en += et[a] * et[a]
            o["e_max"] = max(o["e_max"], math.sqrt(en))
            if pose:
                w0, w1, w2, w3 = rotation_quaternion(Rw)
                et[3], et[4], et[5], eta_abs = orientation_error(qd[0], qd[1], qd[2], qd[3], w0, w1, w2, w3)
                for a in range(3, 6):
                    o["e2"][a] += et[a] * et[a] * dt
                th = rotation_angle(et[3], et[4], et[5], eta_abs)
                o["rot2"] += th * th * dt
                o["rot_max"] = max(o["rot_max"], th)
                if k == 0 and j == 0:
                    th_start = th
            for a in range(m):
                ea = abs(et[a])
                o["iae"][a] += ea * dt
                o["e_abs_max"][a] = max(o["e_abs_max"][a], ea)
                if ea > settle_tol[a]:
                    o["settle"][a] = tj + dt
                if k == 0 and j == 0:
                    e_start[a] = ea
            for i in range(j0, nq):
                o["max_dev"] = max(o["max_dev"], abs(q[i] - posture[i]))
            _speeds(o, inv_speed, v, nvb, nv, dt)
            if base == A.FREE:
                roll, pitch = _tilt(q)
                o["max_tilt"] = max(o["max_tilt"], abs(roll), abs(pitch))
            else:
                roll, pitch = 0.0, 0.0
            if j == 0 and logging:
                row = log[n_rows]
                row["t"] = t
                for i in range(nq):
                    row["q"][i] = q[i]
                for i in range(nv):
                    row["v"][i] = v[i]
                    row["tau_cmd"][i] = tau_cmd[i]
                    row["tau_ach"][i] = tau_app[i]
                for i in range(3):
                    row["mu"][i] = pw[i]
                    row["mu_d"][i] = d[i]
                for a in range(m):
                    row["e"][a] = et[a]
                    row["e_meas"][a] = e[a]
                    row["s"][a] = s[a]
                    row["tau_hat"][a] = tau_hat[a]
                for i in range(nt):
                    row["thrust_cmd"][i] = T_cmd[i]
                    row["thrust"][i] = T_step[i]
                row["roll"] = roll
                row["pitch"] = pitch
                V = 0.0
                for a in range(m):
                    row["tau_dis"][a] = tau_dis[a]
                    V += s[a] * s[a]
                for a in range(m):
                    V += (tau_dis[a] - tau_hat[a]) * (tau_dis[a] - tau_hat[a])
                row["V"] = 0.5 * V  # ½ (sᵀs + τ̃ᵀτ̃), in the planar kernel's order
                n_rows += 1
            for i in range(nq):
                if not abs(q_next[i]) <= bound:
                    ok = False
            for i in range(nv):
                if not abs(v_next[i]) <= bound:
                    ok = False
            if not ok:  # keep the last good state
                status = 1
                t = tj
                break
            for i in range(nq):
                q[i] = q_next[i]
            for i in range(nv):
                v[i] = v_next[i]
        if status != 0:
            break
        for a in range(m):  # the observer's error at the sample
            o["obs2"][a] += (tau_dis[a] - tau_hat[a]) * (tau_dis[a] - tau_hat[a]) * Tc
    if status == 0 and not paused:
        k_at = n_ctrl
        t = n_ctrl * Tc
        # The trapezoid end correction of every integral of the true error over the RK4 steps (the
        # planar kernel's, one rule for every machine): the left sums become the trapezoid rule by
        # + dt/2 (f(T) − f(0)), for f = e_a², |e_a| and (pose task) θ².
        # The poses at the final state by the backend (the planar closed forms fill them too).
        tb = after if payload_k >= 0 and n_ctrl >= payload_k else before
        backend.forward_dynamics(info, tb, work, q, v, tau_app, tau_ext, current, S[0], Mw)
        A.frame_pose(tb, frames, work, f_ee, Rw, pw)
        d = desired3(kind, path, t)
        for a in range(n_pos):
            et[a] = d[rows[a]] - pw[rows[a]]
        if pose:
            w0, w1, w2, w3 = rotation_quaternion(Rw)
            et[3], et[4], et[5], eta_abs = orientation_error(qd[0], qd[1], qd[2], qd[3], w0, w1, w2, w3)
            th = rotation_angle(et[3], et[4], et[5], eta_abs)
            o["rot2"] += 0.5 * dt * (th * th - th_start * th_start)
            o["rot_max"] = max(o["rot_max"], th)
        en = 0.0
        for a in range(n_pos):
            en += et[a] * et[a]
        o["e_max"] = max(o["e_max"], math.sqrt(en))
        for a in range(m):
            o["e2"][a] += 0.5 * dt * (et[a] * et[a] - e_start[a] * e_start[a])
            o["iae"][a] += 0.5 * dt * (abs(et[a]) - e_start[a])
            o["e_abs_max"][a] = max(o["e_abs_max"][a], abs(et[a]))
    wk["k"] = k_at
    wk["ready"] = 1 if paused else 0
    wk["status"] = status
    wk["n_rows"] = n_rows
    wk["t"] = t
    wk["th_start"] = th_start
    o["status"] = status
    o["t_end"] = t
    o["rows"] = n_rows
    for i in range(nq):
        o["q_end"][i] = q[i]
    for i in range(j0, nq):  # the final state too
        o["max_dev"] = max(o["max_dev"], abs(q[i] - posture[i]))
    _speeds(o, inv_speed, v, nvb, nv, 0.0)
    for i in range(nv):
        o["v_end"][i] = v[i]
    return int(status)
