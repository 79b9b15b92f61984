"""The planar scenario as a general one: :func:`general_scenario_of` (``Scenario.to_general()``).

The planar :class:`~uvms.scenario.Scenario` (the paper's plant, ``q = (x, y, ψ, θ1, θ2)``) is
written as the :class:`~uvms.scenario.general.GeneralScenario` of the machine
``paper-planar`` that runs the same closed loop in the general kernel, bit for bit
(docs/one-loop.md): every field maps onto its counterpart. The settings that make the general
loop the planar one:

- the machine: ``paper-planar``, or for other parameters ``from_planar_params(params)``;
- ``uncertainty_draw = "planar"``: the controller's model drawn per parameter, as the planar one,
  with the planar ``uncertainty_weights``;
- ``null_weighting = "none"``: the null-space gains in torque units, angles wrapped; no bias
  forces, no integral, no joint servos; the planar posture reference as ``null_base_pose``
  (x, y, yaw) and ``null_posture`` (θ1, θ2);
- ``current_velocity``: the planar ``(V_c,x, V_c,y)`` exactly (not through a speed and an azimuth);
- the noise per coordinate (``noise.coordinate_std``, ``coordinate_bias``, ``rate_std``: the
  planar ``std``, ``mean`` and ``velocity_std`` as they are, ψ in rad);
- the start: ψ as ``initial_attitude``'s yaw, θ1, θ2 as ``posture``, ``initial_offset`` and
  ``initial_velocity`` with z = 0;
- the actuators as direct actuation: the limits of x, y, ψ as ``direct.limit``, of θ1, θ2 as
  ``direct.joint_limit``, the lag on both (the command saturated, as the planar kernel logs it);
- the paper's path kind (``paper``), the circle as a helix with no rise about ``(cx − r, cy)``,
  the figure eight as a lemniscate with no tilt; each period ``2π/ω`` (:func:`_period`: for about
  1 ω in 12 that gives back a neighbouring float, and the run is the planar one but for its last
  bits).

What has no counterpart is refused with one line naming the field, its value and the rule
(:class:`NoCounterpart`): parameters the planar dynamics backend cannot take (``water.drag_points``
> 0: the core's Gauss-Legendre drag is not the planar midpoint rule).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from uvms.params import UVMSParams

if TYPE_CHECKING:
    from uvms.models import ModelSpec
    from uvms.scenario import Scenario
    from uvms.scenario.general import GeneralScenario

__all__ = ["NoCounterpart", "general_scenario_of", "spatial_of"]

MACHINE = "paper-planar"
"""The preset that is :func:`~uvms.models.from_planar_params` of the default parameters."""


class NoCounterpart(ValueError):
    """A planar setting the general scenario has no counterpart for (one line: field, value, rule)."""


def _refuse(field: str, value: Any, rule: str) -> NoCounterpart:
    return NoCounterpart(f"scenario.{field} = {value!r}: {rule} (no counterpart in the general scenario)")


def _period(omega: float) -> float:
    """The period ``2π/ω`` [s] of the general path, which takes ``2π/period`` as its ω.

    For most ω (the paper's, 0.1, 0.5, 1 rad/s, ...) that gives ω back to the last bit, and the
    run is the planar one bit for bit; for some (0.39, 0.77, ... rad/s: about 1 in 12) it gives a
    neighbouring float, 1 ulp (about 1e-16 relative) from ω, and the run differs from the planar
    one in its last bits only.
    """
    return 2.0 * math.pi / omega


def _path(scenario: Scenario) -> tuple[str, dict[str, float]]:
    """The general path kind and parameters of the planar trajectory (z = 0)."""
    tr = scenario.trajectory
    p = dict(tr.params)
    if tr.kind == "paper":
        return "paper", {
            "x0": p["x0"],
            "A": p["A"],
            "y0": p["y0"],
            "B": p["B"],
            "cz": 0.0,
            "period": _period(p["omega"]),
        }
    if tr.kind == "circle":  # x = (cx − r) + r cos ωt: a helix about (cx − r, cy) with no rise
        return "helix", {
            "cx": p["cx"] - p["r"],
            "cy": p["cy"],
            "cz": 0.0,
            "r": p["r"],
            "rise": 0.0,
            "period": _period(p["omega"]),
        }
    if tr.kind == "figure8":  # Gerono's lemniscate with no tilt: y = cy + (½ b sin 2ωt) cos 0
        return "lemniscate", {
            "cx": p["cx"],
            "cy": p["cy"],
            "cz": 0.0,
            "a": p["a"],
            "b": p["b"],
            "tilt": 0.0,
            "period": _period(p["omega"]),
        }
    raise _refuse("trajectory.kind", tr.kind, "must be paper, circle or figure8")


def _start(scenario: Scenario) -> dict[str, Any]:
    """The start: the planar ψ as the base's yaw, the joints' posture, the offset and velocity (z = 0)."""
    psi, th1, th2 = scenario.initial_posture
    (ox, oy), (vx, vy) = scenario.initial_offset, scenario.initial_velocity
    return {
        "posture": (th1, th2),
        "initial_attitude": (0.0, 0.0, psi),
        "initial_offset": (ox, oy, 0.0),
        "initial_velocity": (vx, vy, 0.0),
    }


def _direct(scenario: Scenario) -> Any:
    """The planar actuators as direct actuation: x, y, ψ's limits on the base, θ1, θ2's on the joints."""
    from uvms.scenario.general import DirectSettings

    a = scenario.actuators
    T = a.time_constant
    if a.limits is None:
        return DirectSettings(time_constant=T, joint_time_constant=T)
    return DirectSettings(
        limit=a.limits[:3], time_constant=T, joint_limit=a.limits[3:], joint_time_constant=T
    )


def _null_space(scenario: Scenario) -> dict[str, Any]:
    """The null-space settings: torque units, the planar mode's gains and reference, nothing else."""
    ns = scenario.null_space
    D = ns.damping if ns.mode != "none" else (0.0,) * 5
    K = ns.stiffness if ns.mode == "damping+posture" else (0.0,) * 5
    return {
        "null_weighting": "none",
        "null_damping": (D[0], D[1], 0.0, 0.0, 0.0, D[2]),
        "null_stiffness": (K[0], K[1], 0.0, 0.0, 0.0, K[2]),
        "joint_damping": (D[3], D[4]),
        "joint_stiffness": (K[3], K[4]),
        "null_integral": (0.0,) * 6,
        "null_bias": False,
        "joint_servo": False,
        "roll_pitch_hold": False,
        **_null_reference(ns.posture),
    }


def _null_reference(posture: tuple[float, ...] | None) -> dict[str, Any]:
    """The planar posture reference (x, y, ψ, θ1, θ2) as the base's station (x, y, yaw) and the joints'."""
    if posture is None:
        return {}
    x, y, psi, th1, th2 = posture
    return {"null_base_pose": (x, y, 0.0, 0.0, 0.0, psi), "null_posture": (th1, th2)}


def _machine(params: UVMSParams) -> str | ModelSpec:
    """The machine of the planar ``params``: :data:`MACHINE` or :func:`~uvms.models.from_planar_params`.

    The preset for the default parameters, else the spec of the others (a
    :class:`~uvms.models.ModelSpec` that the planar dynamics backend takes as it takes the preset,
    :func:`~uvms.model.multibody.backend.planar_record`); refused where that backend cannot take
    them (``water.drag_points`` > 0: the core's Gauss-Legendre drag is not the planar midpoint rule).
    """
    if params == UVMSParams.default():
        return MACHINE
    from uvms.model.multibody.backend import planar_record
    from uvms.models import from_planar_params

    spec = from_planar_params(params)
    record, _, why = planar_record(spec)
    if record is None:  # the core's drag rule is not the planar kernel's midpoint rule
        raise _refuse("params", "(not the default)", f"must have the planar backend's form: {why}")
    return spec


def general_scenario_of(scenario: Scenario) -> GeneralScenario:
    """The general scenario that runs ``scenario`` (the planar one) on ``paper-planar``, bit for bit.

    Parameters other than the default become the machine ``from_planar_params(params)`` (a
    :class:`~uvms.models.ModelSpec`), and ``uncertainty_weights`` the planar draw's weights.
    Refused (:class:`NoCounterpart`, a ``ValueError``, one line): parameters the planar dynamics
    backend cannot take (``water.drag_points`` > 0, :func:`_machine`).
    """
    from uvms.scenario.general import GeneralScenario, planar_sensors

    sc = scenario
    path, path_params = _path(sc)
    X, Y, N, t1, t2 = sc.disturbance
    return GeneralScenario(
        model=_machine(sc.params),
        end_effector="end_effector",
        task_dim=2,
        path=path,
        path_params=path_params,
        current_velocity=(sc.current[0], sc.current[1], 0.0),
        disturbance=(X, Y, 0.0, 0.0, 0.0, N),
        joint_disturbance=(t1, t2),
        noise=planar_sensors(sc.noise),
        uncertainty=sc.uncertainty,
        uncertainty_model=sc.uncertainty_model or "uniform",
        uncertainty_draw="planar",
        **_start(sc),
        uncertainty_weights=sc.uncertainty_weights,
        actuation="direct",
        direct=_direct(sc),
        duration=sc.duration,
        dt=sc.dt,
        control_period=sc.control_period,
        log_period=sc.log_period,
        divergence_bound=sc.divergence_bound,
        settle_tolerance=sc.settle_tolerance,
        hf_cutoff=sc.hf_cutoff,
        **_null_space(sc),
    )


spatial_of = general_scenario_of
"""The old name of :func:`general_scenario_of`."""
