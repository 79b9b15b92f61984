"""The scenario file's schema: pydantic models that mirror the frozen dataclasses field by field.

Every model forbids unknown keys and every field is required (except the two that may be absent:
``scenario.null_space.posture`` and ``scenario.actuators.limits``, whose absence means ``None``), so a
file says everything about a run and a typo cannot pass unnoticed. Numbers are strict: a string or a
boolean is not a number, an integer is accepted where a float is expected, and ``inf``/``nan`` are
refused. The checks that need more than one field (a link's ``com`` within its length, whole-number
period ratios, odd exponents) stay in the dataclasses, which :mod:`uvms.config.loader` builds next.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, StrictBool

__all__ = [
    "ActuatorsModel",
    "ArmModel",
    "CSMCModel",
    "DOModel",
    "FileModel",
    "GainsModel",
    "LinkModel",
    "NFTSMCModel",
    "NTSMCModel",
    "NoiseModel",
    "NullSpaceModel",
    "ObserverModel",
    "ParamsModel",
    "ScenarioModel",
    "TrajectoryModel",
    "VehicleModel",
    "WaterModel",
]

Num = Annotated[float, Field(strict=True, allow_inf_nan=False)]
Pos = Annotated[float, Field(strict=True, allow_inf_nan=False, gt=0)]
NonNeg = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=0)]
Two = tuple[Num, Num]
Three = tuple[Num, Num, Num]
Five = tuple[Num, Num, Num, Num, Num]
FiveNonNeg = tuple[NonNeg, NonNeg, NonNeg, NonNeg, NonNeg]
FivePos = tuple[Pos, Pos, Pos, Pos, Pos]
PosInt = Annotated[int, Field(strict=True, gt=0)]


def _both_axes(value: Any) -> Any:
    """A per-axis gain given as one number means the same value on both axes."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        return [value, value]
    return value


PairPos = Annotated[tuple[Pos, Pos], BeforeValidator(_both_axes)]


class _Table(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class VehicleModel(_Table):
    """``[params.vehicle]``: :class:`uvms.params.VehicleParams`."""

    mass: Pos
    inertia_z: Pos
    hull_radius: Pos
    added_mass_x: NonNeg
    added_mass_y: NonNeg
    added_inertia_z: NonNeg
    linear_damping_x: NonNeg
    linear_damping_y: NonNeg
    linear_damping_z: NonNeg
    quadratic_damping_x: NonNeg
    quadratic_damping_y: NonNeg
    quadratic_damping_z: NonNeg


class LinkModel(_Table):
    """``[[params.arm.links]]``: :class:`uvms.params.LinkParams`."""

    length: Pos
    mass: Pos
    inertia: Pos
    com: NonNeg
    radius: Pos
    added_mass_normal: NonNeg
    added_mass_axial: NonNeg
    added_inertia: NonNeg
    drag_coefficient: NonNeg
    joint_friction: NonNeg


class ArmModel(_Table):
    """``[params.arm]``: :class:`uvms.params.ArmParams`."""

    base_offset: Two
    links: tuple[LinkModel, LinkModel]


class WaterModel(_Table):
    """``[params.water]``: :class:`uvms.params.WaterParams`."""

    density: NonNeg
    drag_points: Annotated[int, Field(strict=True, ge=0)]


class ParamsModel(_Table):
    """``[params]``: :class:`uvms.params.UVMSParams`, the true plant."""

    vehicle: VehicleModel
    arm: ArmModel
    water: WaterModel


class NoiseModel(_Table):
    """``[scenario.noise]``: :class:`uvms.scenario.Noise`."""

    mean: Five
    std: FiveNonNeg
    velocity_std: FiveNonNeg


class TrajectoryModel(_Table):
    """``[scenario.trajectory]``: :class:`uvms.scenario.Trajectory`."""

    kind: Literal["paper", "circle", "figure8"]
    params: dict[str, Num]


class NullSpaceModel(_Table):
    """``[scenario.null_space]``: :class:`uvms.scenario.NullSpace`."""

    mode: Literal["none", "damping", "damping+posture"]
    damping: FiveNonNeg
    stiffness: FiveNonNeg
    posture: Five | None = None


class ActuatorsModel(_Table):
    """``[scenario.actuators]``: :class:`uvms.scenario.Actuators`."""

    limits: FivePos | None = None
    time_constant: NonNeg


class ScenarioModel(_Table):
    """``[scenario]``: :class:`uvms.scenario.Scenario` without its ``params`` (``[params]``)."""

    current: Two
    disturbance: Five
    noise: NoiseModel
    uncertainty: Annotated[float, Field(strict=True, ge=0, lt=1)]
    trajectory: TrajectoryModel
    initial_posture: Three
    initial_offset: Two
    initial_velocity: Two
    duration: Pos
    dt: Pos
    control_period: Pos
    log_period: Pos
    null_space: NullSpaceModel
    actuators: ActuatorsModel
    divergence_bound: Pos
    settle_tolerance: Pos


class CSMCModel(_Table):
    """``[gains.csmc]``: :class:`uvms.controllers.CSMCGains`."""

    K: PairPos
    Phi: PairPos
    lam: PairPos


class NTSMCModel(_Table):
    """``[gains.ntsmc]``: :class:`uvms.controllers.NTSMCGains`."""

    K: PairPos
    Phi: PairPos
    beta: PairPos
    p: PosInt
    q: PosInt


class NFTSMCModel(_Table):
    """``[gains.nftsmc]``: :class:`uvms.controllers.NFTSMCGains`."""

    K: PairPos
    Phi: PairPos
    alpha: PairPos
    beta: PairPos
    gamma: Annotated[float, Field(strict=True, allow_inf_nan=False, gt=1)]
    p: PosInt
    q: PosInt


class GainsModel(_Table):
    """``[gains]``: one table per controller key."""

    csmc: CSMCModel
    ntsmc: NTSMCModel
    nftsmc: NFTSMCModel


class DOModel(_Table):
    """``[observer.do]``: :class:`uvms.observers.DOGains`."""

    Gamma: PairPos
    coupling: StrictBool


class ObserverModel(_Table):
    """``[observer]``: one table per observer key."""

    do: DOModel


class FileModel(_Table):
    """A whole scenario file."""

    params: ParamsModel
    scenario: ScenarioModel
    gains: GainsModel
    observer: ObserverModel
