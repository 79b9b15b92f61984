"""Physical parameters of the planar underwater vehicle-manipulator system.

Every field carries its unit and the source of its default. The paper (Londhe et al., AIR '17)
takes its numbers from a reference we could not obtain, so the defaults are the documented
substitute set of ``shared/research/substitute-parameters.md``: an ODIN-class neutrally buoyant
spherical vehicle (the public Girona 500 / UWSim vehicle files) carrying a planar 2R arm of
uniform cylindrical links (slender-body strip theory, Antonelli, *Underwater Robots*).

Hydrodynamic coefficients are stored as non-negative magnitudes: ``added_mass_x`` is Fossen's
``-X_u̇``, ``linear_damping_x`` is ``-X_u``, ``quadratic_damping_x`` is ``-X_u|u|``, and so on.

The objects are frozen and validated when they are made: a non-positive mass, length or inertia,
a negative damping or added mass, or a non-finite number raises a ``ValueError`` naming the field
and the value.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field, fields, replace
from typing import Any, Self

import numpy as np

__all__ = [
    "UNCERTAIN_FIELDS",
    "ArmParams",
    "LinkParams",
    "UVMSParams",
    "VehicleParams",
    "WaterParams",
]

_WATER_DENSITY = 1000.0  # kg/m^3, fresh water, as in the UWSim vehicle files
_LINK_RADIUS = 0.05  # m
_LINK_LENGTH = 1.0  # m
_LINK_MASS = 8.0  # kg


def _check_positive(owner: str, name: str, value: float) -> None:
    if not (isinstance(value, int | float) and math.isfinite(value) and value > 0.0):
        raise ValueError(f"{owner}.{name} = {value!r}: must be a finite number > 0")


def _check_non_negative(owner: str, name: str, value: float) -> None:
    if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0.0):
        raise ValueError(f"{owner}.{name} = {value!r}: must be a finite number >= 0")


def _check_finite(owner: str, name: str, value: float) -> None:
    if not (isinstance(value, int | float) and math.isfinite(value)):
        raise ValueError(f"{owner}.{name} = {value!r}: must be a finite number")


def _validate(obj: Any, positive: tuple[str, ...], non_negative: tuple[str, ...]) -> None:
    owner = type(obj).__name__
    for f in fields(obj):
        value = getattr(obj, f.name)
        if isinstance(value, bool):
            raise ValueError(f"{owner}.{f.name} = {value!r}: must be a number, not a boolean")
        if f.name in positive:
            _check_positive(owner, f.name, value)
        elif f.name in non_negative:
            _check_non_negative(owner, f.name, value)


@dataclass(frozen=True, slots=True)
class VehicleParams:
    """The hovering vehicle, in Fossen's horizontal-plane (surge, sway, yaw) model.

    The body frame has its origin at the centre of gravity, which is also the centre of buoyancy.
    Defaults: the ODIN vehicle of the public Girona 500 / UWSim dynamics files (a sphere).
    """

    mass: float = 98.0
    """Rigid-body mass m [kg]. ODIN dynamics file."""
    inertia_z: float = 8.0
    """Yaw moment of inertia I_z about the centre of gravity [kg m^2]. ODIN dynamics file."""
    hull_radius: float = 0.286
    """Radius of the spherical hull [m]; used for drawing. (4/3) pi r^3 rho = 98 kg: neutral."""
    added_mass_x: float = 49.0
    """Surge added mass -X_u̇ [kg]. Half the displaced mass, the sphere's value."""
    added_mass_y: float = 49.0
    """Sway added mass -Y_v̇ [kg]. Half the displaced mass, the sphere's value."""
    added_inertia_z: float = 0.0
    """Yaw added inertia -N_ṙ [kg m^2]. Zero for a sphere."""
    linear_damping_x: float = 0.0
    """Linear surge damping -X_u [N s/m]. ODIN dynamics file."""
    linear_damping_y: float = 0.0
    """Linear sway damping -Y_v [N s/m]. ODIN dynamics file."""
    linear_damping_z: float = 130.0
    """Linear yaw damping -N_r [N m s/rad]. ODIN dynamics file."""
    quadratic_damping_x: float = 148.0
    """Quadratic surge damping -X_u|u| [kg/m]. ODIN dynamics file."""
    quadratic_damping_y: float = 148.0
    """Quadratic sway damping -Y_v|v| [kg/m]. ODIN dynamics file."""
    quadratic_damping_z: float = 180.0
    """Quadratic yaw damping -N_r|r| [kg m^2 / rad^2]. ODIN dynamics file."""

    def __post_init__(self) -> None:
        _validate(
            self,
            positive=("mass", "inertia_z", "hull_radius"),
            non_negative=tuple(f.name for f in fields(self))[3:],
        )


@dataclass(frozen=True, slots=True)
class LinkParams:
    """One link of the planar arm: a uniform cylinder by default.

    Rigid-body terms act at the centre of mass (``com`` from the joint); the hydrodynamic terms
    (added mass, cross-flow drag) act on the link's geometry, whose centre is mid-link.
    """

    length: float = _LINK_LENGTH
    """Joint-to-joint length l [m]. Fits the end-effector path of the paper's Fig. 4."""
    mass: float = _LINK_MASS
    """Rigid-body mass [kg]. About neutrally buoyant: rho pi r^2 l = 7.85 kg."""
    inertia: float = _LINK_MASS * (3 * _LINK_RADIUS**2 + _LINK_LENGTH**2) / 12
    """Moment of inertia about the centre of mass [kg m^2]: m (3 r^2 + l^2) / 12, solid cylinder."""
    com: float = _LINK_LENGTH / 2
    """Distance of the centre of mass from the link's joint, along the link [m]. Mid-link."""
    radius: float = _LINK_RADIUS
    """Radius r of the cylinder [m]; the drag acts on the diameter 2 r."""
    added_mass_normal: float = _WATER_DENSITY * math.pi * _LINK_RADIUS**2 * _LINK_LENGTH
    """Added mass normal to the link [kg]: C_a rho pi r^2 l with C_a = 1 (strip theory)."""
    added_mass_axial: float = 0.1 * _LINK_MASS
    """Added mass along the link [kg]: 0.1 m (Antonelli, Underwater Robots)."""
    added_inertia: float = _WATER_DENSITY * math.pi * _LINK_RADIUS**2 * _LINK_LENGTH**3 / 12
    """Added rotational inertia about mid-link [kg m^2]: C_a rho pi r^2 l^3 / 12 (strip theory)."""
    drag_coefficient: float = 1.2
    """Cross-flow drag coefficient C_D on the diameter 2 r [-] (Fossen's cross-flow drag)."""
    joint_friction: float = 0.5
    """Viscous friction of the joint that drives this link [N m s/rad]. Our choice; 0 disables."""

    def __post_init__(self) -> None:
        _validate(
            self,
            positive=("length", "mass", "inertia", "radius"),
            non_negative=(
                "com",
                "added_mass_normal",
                "added_mass_axial",
                "added_inertia",
                "drag_coefficient",
                "joint_friction",
            ),
        )
        if self.com > self.length:
            raise ValueError(
                f"LinkParams.com = {self.com!r}: must lie on the link, 0 <= com <= length "
                f"(length = {self.length!r})"
            )


@dataclass(frozen=True, slots=True)
class ArmParams:
    """The planar 2R arm mounted on the vehicle.

    ``base_offset`` is the position (x, y) [m] of the first joint in the vehicle body frame;
    default (0.30, 0): just outside the hull. ``links`` holds the two links, base first.
    """

    base_offset: tuple[float, float] = (0.30, 0.0)
    links: tuple[LinkParams, LinkParams] = field(default_factory=lambda: (LinkParams(), LinkParams()))

    def __post_init__(self) -> None:
        offset = tuple(self.base_offset)
        if len(offset) != 2:
            raise ValueError(f"ArmParams.base_offset = {self.base_offset!r}: must be (x, y) in metres")
        for name, value in zip(("x", "y"), offset, strict=True):
            _check_finite("ArmParams", f"base_offset.{name}", value)
        object.__setattr__(self, "base_offset", (float(offset[0]), float(offset[1])))
        links = tuple(self.links)
        if len(links) != 2 or not all(isinstance(link, LinkParams) for link in links):
            raise ValueError(
                f"ArmParams.links = {self.links!r}: must be two LinkParams (the model is a planar 2R arm)"
            )
        object.__setattr__(self, "links", links)


@dataclass(frozen=True, slots=True)
class WaterParams:
    """The water, and how finely the link drag is integrated."""

    density: float = _WATER_DENSITY
    """Water density rho [kg/m^3]. 1000 (fresh, as the UWSim files); 1025 for sea water. 0 = vacuum."""
    drag_points: int = 0
    """How the cross-flow drag is integrated along each link: 0 (default) exactly, in closed form
    (the normal velocity is linear along a link); N >= 1 by the midpoint rule with N points."""

    def __post_init__(self) -> None:
        _validate(self, positive=(), non_negative=("density",))
        if (
            isinstance(self.drag_points, bool)
            or not isinstance(self.drag_points, int)
            or self.drag_points < 0
        ):
            raise ValueError(
                f"WaterParams.drag_points = {self.drag_points!r}: "
                "must be an integer >= 0 (0 = exact integral)"
            )


UNCERTAIN_FIELDS: dict[str, tuple[str, ...]] = {
    "vehicle": (
        "mass",
        "inertia_z",
        "added_mass_x",
        "added_mass_y",
        "added_inertia_z",
        "linear_damping_x",
        "linear_damping_y",
        "linear_damping_z",
        "quadratic_damping_x",
        "quadratic_damping_y",
        "quadratic_damping_z",
    ),
    "link": (
        "mass",
        "inertia",
        "added_mass_normal",
        "added_mass_axial",
        "added_inertia",
        "drag_coefficient",
        "joint_friction",
    ),
}
"""The parameters that :meth:`UVMSParams.perturbed` scales: inertial and hydrodynamic ones.

Geometry (lengths, centre-of-mass positions, radii, base offset) and the water density are taken
as known: the task is measured through the kinematics, and the drag's uncertainty is carried by
its coefficient.
"""


@dataclass(frozen=True, slots=True)
class UVMSParams:
    """The whole system: ``UVMSParams(vehicle=..., arm=..., water=...)``."""

    vehicle: VehicleParams = field(default_factory=VehicleParams)
    arm: ArmParams = field(default_factory=ArmParams)
    water: WaterParams = field(default_factory=WaterParams)

    def __post_init__(self) -> None:
        for name, kind in (("vehicle", VehicleParams), ("arm", ArmParams), ("water", WaterParams)):
            if not isinstance(getattr(self, name), kind):
                raise ValueError(f"UVMSParams.{name} = {getattr(self, name)!r}: must be a {kind.__name__}")

    @classmethod
    def default(cls) -> Self:
        """The documented substitute parameter set (``substitute-parameters.md``)."""
        return cls()

    def rigid_body_only(self) -> UVMSParams:
        """The same bodies in vacuum: no added mass, damping, drag or buoyancy; frictionless joints."""
        v = self.vehicle
        vehicle = replace(
            v,
            **{f.name: 0.0 for f in fields(v) if f.name not in ("mass", "inertia_z", "hull_radius")},
        )
        links = tuple(
            replace(
                link,
                added_mass_normal=0.0,
                added_mass_axial=0.0,
                added_inertia=0.0,
                drag_coefficient=0.0,
                joint_friction=0.0,
            )
            for link in self.arm.links
        )
        return UVMSParams(
            vehicle=vehicle,
            arm=replace(self.arm, links=links),  # type: ignore[arg-type]
            water=replace(self.water, density=0.0),
        )

    def perturbed(self, fraction: float, rng: np.random.Generator | int | None = None) -> UVMSParams:
        """Model uncertainty: scale each parameter of :data:`UNCERTAIN_FIELDS` by ``1 + δ``.

        Each ``δ`` is drawn independently from the uniform distribution on ``[-fraction, fraction]``
        (vehicle fields first, in the order listed, then link 1's, then link 2's). Zero-valued
        parameters stay zero.

        Parameters
        ----------
        fraction
            Relative half-width of the uncertainty, ``0 <= fraction < 1`` (0.2 is the paper's 20 %).
        rng
            A ``numpy.random.Generator``, or a seed for ``numpy.random.default_rng``. ``None`` draws
            a fresh seed, which makes the result unrepeatable: pass one for reproducible runs.
        """
        if isinstance(fraction, bool) or not isinstance(fraction, int | float) or not (0.0 <= fraction < 1.0):
            raise ValueError(f"fraction = {fraction!r}: must be a number with 0 <= fraction < 1")
        gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)

        def scale(obj: Any, names: tuple[str, ...]) -> Any:
            factors = 1.0 + gen.uniform(-fraction, fraction, size=len(names))
            return replace(
                obj,
                **{n: float(getattr(obj, n) * k) for n, k in zip(names, factors, strict=True)},
            )

        vehicle = scale(self.vehicle, UNCERTAIN_FIELDS["vehicle"])
        links = tuple(scale(link, UNCERTAIN_FIELDS["link"]) for link in self.arm.links)
        return replace(self, vehicle=vehicle, arm=replace(self.arm, links=links))

    def to_dict(self) -> dict[str, Any]:
        """Plain nested dict (floats, ints, lists) that a TOML or JSON file can hold."""
        d = dataclasses.asdict(self)
        d["arm"]["base_offset"] = list(self.arm.base_offset)
        d["arm"]["links"] = [dataclasses.asdict(link) for link in self.arm.links]
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> UVMSParams:
        """Inverse of :meth:`to_dict`; missing fields take their defaults, unknown ones are refused."""
        top = _table(cls, d, "params")
        vehicle = VehicleParams(**_table(VehicleParams, top.get("vehicle", {}), "params.vehicle"))
        water = WaterParams(**_table(WaterParams, top.get("water", {}), "params.water"))
        arm_data = _table(ArmParams, top.get("arm", {}), "params.arm")
        if "base_offset" in arm_data:
            arm_data["base_offset"] = tuple(arm_data["base_offset"])
        if "links" in arm_data:
            links = arm_data["links"]
            if not isinstance(links, list | tuple):
                raise ValueError(f"params.arm.links = {links!r}: must be a list of two link tables")
            arm_data["links"] = tuple(
                LinkParams(**_table(LinkParams, link, f"params.arm.links[{i}]"))
                for i, link in enumerate(links)
            )
        return cls(vehicle=vehicle, arm=ArmParams(**arm_data), water=water)


def _table(kind: Any, data: Any, path: str) -> dict[str, Any]:
    """Check that ``data`` is a dict holding only fields of the dataclass ``kind``; return a copy."""
    if not isinstance(data, dict):
        raise ValueError(f"{path} = {data!r}: must be a table (dict)")
    known = {f.name for f in fields(kind)}
    unknown = sorted(set(data) - known)
    if unknown:
        raise ValueError(f"{path}: unknown field(s) {unknown}; known: {sorted(known)}")
    return dict(data)
