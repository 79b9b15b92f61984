"""Task-space PID with restoring-force feed-forward, a clamped integral and a derivative on the measurement.

    u   = K_p e + K_i I + K_d (c_d μ̇_d − μ̇_m) + r̂_μ,     I = ∫ e dt,  |K_i I| <= I_max
    F_μ = u − τ̂_dis

per task axis, a force law (``OUTPUT = "force"``, :mod:`uvms.controllers.base`): ``u`` is the
task-space force [N; N m on a pose task's orientation rows], not an acceleration, so the kernel
neither multiplies it by Λ̂ nor adds N̂_μ. ``e = μ_d − μ_m`` [m; rad] is the measured task error,
``μ̇_m`` the measured task rate, ``μ̇_d`` the path's own rate and ``r̂_μ = J̄ᵀ ĝ(q_m)`` the weight and
buoyancy of the controller's nominal model carried into task space (``RESTORING = True``: the
kernel computes it for this law only; it is exactly 0 on the paper's planar machine, which moves in
the horizontal plane, where weight and buoyancy have no component). It is the operational-space PD
control with gravity compensation (Siciliano et al., *Robotics: Modelling, Planning and Control*,
2009, §8.6.2) with an integral action, the model-free baseline of UVMS control: no model beyond ĝ,
no feed-forward of μ̈_d.

**Derivative on the measurement.** The D term acts on the measured rate ``μ̇_m`` and takes the
desired rate only with the set-point weight ``c_d`` (Åström and Hägglund, *Advanced PID Control*,
ISA 2006, ch. 3, "Set-point weighting"): ``c_d = 0`` is the pure derivative on the measurement;
the default ``c_d = 1`` adds ``K_d μ̇_d`` as a rate feed-forward, so that a path moving at constant
speed is tracked without a lag. Neither differentiates the set point: ``μ̇_d`` is the path's
analytic rate, so a step of ``μ_d`` changes only the P term (no derivative kick).

**Anti-windup: clamping.** ``I`` is integrated by explicit Euler at ``T_c`` after ``u`` is formed,
``I_{k+1} = clamp(I_k + T_c e_k, ±I_max/K_i)``, so the integral action ``K_i I`` never exceeds
``I_max`` [N] in magnitude however long the error lasts (a limit on the integrator, Åström and
Hägglund 2006, ch. 3, "Integrator windup"). The actuators' own limits are not fed back (no
back-calculation): ``I_max`` should hold the largest steady force the integral is for (the constant
disturbance and the current's drag on the axis) and stay below the axis' share of the actuators'
limits. ``K_i = 0`` is a PD law (``I`` stays 0).

**What it reports.** ``s = ė + (K_p/K_d) e`` [m/s] and ``∂s/∂ė = 1``, computed-torque
control's way (:func:`uvms.controllers.ctc.surface`): the disturbance observer's coupling term (eq.
20) and the reaching-time metric (the first ``|s| <= Φ``) read them; at ``c_d = 1``, ``K_p e + K_d
ė = K_d s``: ``s = 0`` is where the PD part of the feedback vanishes.

Default gains, per axis: K_p = 400 N/m, K_d = 150 N s/m, K_i = 100 N/(m s), I_max = 50 N, chosen on
the paper's machine (task inertia Λ̂ about diag(22, 5) kg at the start: ω_n = √(K_p/Λ̂) of 4.3 and
8.9 rad/s, damping ratios 0.8 and 1.7; the integral's corner K_i/K_p = 0.25 rad/s, well below;
I_max above the paper's 8 N and 6 N base disturbance and the current's drag): on seed 0, 20 s, an
RMS of 0.90 mm at CSMC's chattering and control energy (K_p = 200, K_d = 80: 1.5 mm at half of
them; K_p = 1600, K_d = 300: 0.85 mm at four times). The spatial machine's are in
:data:`uvms.scenario.general.SPATIAL_GAINS` (docs/controllers.md gives the runs).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

import numpy as np
import numpy.typing as npt

from uvms._jit import jit
from uvms.controllers import ctc
from uvms.controllers.base import GAIN_SLOTS, AxisView, GainRow, PerAxisGain, State, check_gains
from uvms.fields import NON_NEGATIVE, Doc, Number, PerAxis, Problem, refuse

KEY = "pid"
OUTPUT = "force"
"""``u`` is the task-space force (:data:`uvms.controllers.base.OUTPUTS`)."""
RESTORING = True
"""The law reads ``r̂_μ`` (:attr:`uvms.controllers.base.AxisView.r`)."""


@dataclass(frozen=True)
class PIDGains:
    """Gains of :mod:`uvms.controllers.pid`, per task axis; a number means every axis.

    Units on position rows; on a pose task's orientation rows N m/rad, N m/(rad s), N m s/rad, N m.
    """

    Kp: Annotated[PerAxisGain, Doc("Proportional gain K_p on the task error e", "N/m")] = (400.0, 400.0)
    Ki: Annotated[
        Annotated[tuple[float, float], PerAxis(NON_NEGATIVE)],
        Doc("Integral gain K_i on ∫ e dt (0: a PD law)", "N/(m s)"),
    ] = (100.0, 100.0)
    Kd: Annotated[
        PerAxisGain, Doc("Derivative gain K_d on the measured rate, K_d (c_d μ̇_d − μ̇_m)", "N s/m")
    ] = (150.0, 150.0)
    I_max: Annotated[
        PerAxisGain,
        Doc("Anti-windup limit on the integral action, |K_i ∫ e dt| <= I_max", "N", "clamping"),
    ] = (50.0, 50.0)
    c_d: Annotated[
        float,
        Number(ge=0),
        Doc("Set-point weight c_d of the desired rate in the D term, 0 <= c_d <= 1 (0: on μ̇_m alone)", "-"),
    ] = 1.0
    Phi: Annotated[
        PerAxisGain,
        Doc("Band Φ on s = ė + (K_p/K_d) e that counts as reached (reaching-time metric)", "m/s"),
    ] = (0.05, 0.05)

    def __post_init__(self) -> None:
        check_gains(self)
        if self.c_d > 1.0:
            raise refuse(self, Problem(("c_d",), repr(self.c_d), "must be less than or equal to 1"))

    def pack(self) -> npt.NDArray[np.float64]:
        """Kernel layout: ``[K = 0, Φ, K_p, K_d, K_i, I_max/K_i (0 if K_i = 0), c_d]`` per axis.

        K_p and K_d in computed-torque control's slots (2, 3), which :func:`surface` reads.
        """
        out = np.zeros((2, GAIN_SLOTS))
        for axis in range(2):
            ki = self.Ki[axis]
            bound = self.I_max[axis] / ki if ki > 0.0 else 0.0
            out[axis, :7] = (0.0, self.Phi[axis], self.Kp[axis], self.Kd[axis], ki, bound, self.c_d)
        return out


GAINS = PIDGains
"""The gains type the registry takes from this module."""

surface = ctc.surface
"""``(s, a, ∂s/∂ė)`` on one axis: ``s = ė + (K_p/K_d) e``, ``∂s/∂ė = 1`` (``a`` is not used here)."""


@jit
def step(g: GainRow, x: State, a: AxisView) -> tuple[float, float, float, State]:
    """``(s, u, ∂s/∂ė, x')`` on one axis: ``u = K_p e + K_i I + K_d (c_d μ̇_d − μ̇_m) + r̂`` [N].

    ``x = (I, 0, 0, 0)``, ``I`` [m s] the clamped integral of the error, returned advanced by one
    explicit Euler step and clamped to ``±I_max/K_i``.
    """
    kp = g[2]
    kd = g[3]
    ki = g[4]
    bound = g[5]
    i = x[0]
    u = kp * a.e + ki * i + kd * (g[6] * a.mu_dot_d - a.mu_dot) + a.r
    i_next = min(max(i + a.Tc * a.e, -bound), bound)
    return a.ed + kp / kd * a.e, u, 1.0, (i_next, x[1], x[2], x[3])
