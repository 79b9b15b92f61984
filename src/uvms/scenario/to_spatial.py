"""The planar scenario as a general one: :func:`spatial_of` (``Scenario.to_spatial()``).

The planar :class:`~uvms.scenario.Scenario` (the paper's plant, ``q = (x, y, ψ, θ1, θ2)``) is
written as the :class:`~uvms.scenario.spatial_scenario.SpatialScenario` of the machine
``paper-planar`` that runs the same closed loop in the general kernel, bit for bit
(docs/one-loop.md): every field maps onto its counterpart, and what has none is refused with one
line naming the field, its value and the rule. The settings that make the general loop the
planar one:

- the machine: ``paper-planar``, or for other parameters ``from_planar_params(params)``;
- ``uncertainty_draw = "planar"``: the controller's model drawn per parameter, as the planar one,
  with the planar ``uncertainty_weights``;
- ``null_weighting = "none"``: the null-space gains in torque units, angles wrapped; no bias
  forces, no integral, no joint servos;
- ``current_velocity``: the planar ``(V_c,x, V_c,y)`` exactly (not through a speed and an azimuth);
- ``noise.position_bias``: the planar noise's mean on x, y (the noise preset ``paper``);
- the paper's path kind (``paper``), the circle as a helix with no rise about ``(cx − r, cy)``,
  the figure eight as a lemniscate with no tilt; each period ``2π/ω``, checked to give ω back.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from uvms.params import UVMSParams

if TYPE_CHECKING:
    from uvms.models import ModelSpec
    from uvms.scenario import Scenario
    from uvms.scenario.spatial_scenario import SpatialScenario

__all__ = ["NoCounterpart", "spatial_of"]

MACHINE = "paper-planar"
"""The preset that is :func:`~uvms.models.from_planar_params` of the default parameters."""


class NoCounterpart(ValueError):
    """A planar setting the general scenario has no counterpart for (one line: field, value, rule)."""


def _refuse(field: str, value: Any, rule: str) -> NoCounterpart:
    return NoCounterpart(f"scenario.{field} = {value!r}: {rule} (no counterpart in the general scenario)")


def _same(field: str, value: tuple[float, ...], pairs: tuple[tuple[int, int], ...], what: str) -> None:
    for i, j in pairs:
        if value[i] != value[j]:
            raise _refuse(field, value, f"{what} must be equal")


def _period(field: str, omega: float) -> float:
    """The period ``2π/ω`` [s] from which the general path's ``2π/period`` gives ``ω`` back exactly."""
    period = 2.0 * math.pi / omega
    if 2.0 * math.pi / period != omega:
        raise _refuse(field, omega, "2π/(2π/ω) must give ω back to the last bit")
    return period


def _path(scenario: Scenario) -> tuple[str, dict[str, float]]:
    """The general path kind and parameters of the planar trajectory (z = 0)."""
    tr = scenario.trajectory
    p = dict(tr.params)
    where = "trajectory.params.omega"
    if tr.kind == "paper":
        return "paper", {
            "x0": p["x0"],
            "A": p["A"],
            "y0": p["y0"],
            "B": p["B"],
            "cz": 0.0,
            "period": _period(where, p["omega"]),
        }
    if tr.kind == "circle":  # x = (cx − r) + r cos ωt: a helix about (cx − r, cy) with no rise
        return "helix", {
            "cx": p["cx"] - p["r"],
            "cy": p["cy"],
            "cz": 0.0,
            "r": p["r"],
            "rise": 0.0,
            "period": _period(where, p["omega"]),
        }
    if tr.kind == "figure8":  # Gerono's lemniscate with no tilt: y = cy + (½ b sin 2ωt) cos 0
        return "lemniscate", {
            "cx": p["cx"],
            "cy": p["cy"],
            "cz": 0.0,
            "a": p["a"],
            "b": p["b"],
            "tilt": 0.0,
            "period": _period(where, p["omega"]),
        }
    raise _refuse("trajectory.kind", tr.kind, "must be paper, circle or figure8")


def _null_space(scenario: Scenario) -> dict[str, Any]:
    """The null-space settings: torque units, the planar mode's gains, nothing else."""
    ns = scenario.null_space
    if ns.posture is not None:
        raise _refuse("null_space.posture", ns.posture, "must be left out (the general posture is the start)")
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
    }


def _noise(scenario: Scenario) -> Any:
    """The planar noise as the general sensors of a planar base (x, y: position; ψ: yaw; joints)."""
    from uvms.scenario.spatial_scenario import SensorNoise

    n = scenario.noise
    if any(n.mean[2:]):
        raise _refuse("noise.mean", n.mean, "a bias on ψ or the joints has none: it must be 0 there")
    _same("noise.mean", n.mean, ((0, 1),), "the biases of x and y")
    _same("noise.std", n.std, ((0, 1), (3, 4)), "the spreads of x and y, and of θ1 and θ2,")
    _same("noise.velocity_std", n.velocity_std, ((0, 1), (3, 4)), "the spreads of ẋ and ẏ, and of θ̇1 and θ̇2,")
    yaw = math.degrees(n.std[2])
    if math.radians(yaw) != n.std[2]:
        raise _refuse("noise.std", n.std, "ψ's spread must come back from degrees to the last bit")
    return SensorNoise(
        position=n.std[0],
        depth=0.0,
        roll_pitch=0.0,
        yaw=yaw,
        dvl=n.velocity_std[0],
        gyro=n.velocity_std[2],
        joint=n.std[3],
        joint_rate=n.velocity_std[3],
        position_bias=n.mean[0],
    )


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


def spatial_of(scenario: Scenario) -> SpatialScenario:
    """The general scenario that runs ``scenario`` (the planar one) on ``paper-planar``, bit for bit.

    Parameters other than the default become the machine ``from_planar_params(params)`` (a
    :class:`~uvms.models.ModelSpec`), and ``uncertainty_weights`` the planar draw's weights.
    Refused (:class:`NoCounterpart`, a ``ValueError``, one line): an initial ψ,
    offset or velocity other than 0, a null-space posture, actuator limits or lag (the planar ones
    act on all five coordinates and clip the logged command), a noise bias other than on x = y,
    spreads that differ where the general sensors share one (x and y; θ1 and θ2), a path period that
    does not give ω back exactly.
    """
    from uvms.scenario.spatial_scenario import SpatialScenario

    sc = scenario
    psi, th1, th2 = sc.initial_posture
    if psi != 0.0:
        raise _refuse(
            "initial_posture", sc.initial_posture, "ψ must be 0 (a planar base starts facing north)"
        )
    for name in ("initial_offset", "initial_velocity"):
        if tuple(getattr(sc, name)) != (0.0, 0.0):
            raise _refuse(name, getattr(sc, name), "must be (0, 0)")
    if sc.actuators.limits is not None or sc.actuators.time_constant != 0.0:
        raise _refuse(
            "actuators",
            sc.actuators,
            "must have neither limits nor lag (the planar ones act on the joints too and clip the logged τ)",
        )
    path, path_params = _path(sc)
    X, Y, N, t1, t2 = sc.disturbance
    return SpatialScenario(
        model=_machine(sc.params),
        end_effector="end_effector",
        task_dim=2,
        path=path,
        path_params=path_params,
        current_velocity=(sc.current[0], sc.current[1], 0.0),
        disturbance=(X, Y, 0.0, 0.0, 0.0, N),
        joint_disturbance=(t1, t2),
        noise=_noise(sc),
        uncertainty=sc.uncertainty,
        uncertainty_model=sc.uncertainty_model or "uniform",
        uncertainty_draw="planar",
        uncertainty_weights=sc.uncertainty_weights,
        posture=(th1, th2),
        actuation="direct",
        duration=sc.duration,
        dt=sc.dt,
        control_period=sc.control_period,
        log_period=sc.log_period,
        divergence_bound=sc.divergence_bound,
        settle_tolerance=sc.settle_tolerance,
        hf_cutoff=sc.hf_cutoff,
        **_null_space(sc),
    )
