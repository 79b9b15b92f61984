"""The paper's planar system as a :class:`ModelSpec`: a planar base and two z-axis revolute links.

:func:`from_planar_params` writes today's :class:`uvms.params.UVMSParams` in the general
description, term by term as :mod:`uvms.model.dynamics` treats them:

- the vehicle: mass and yaw inertia at its origin (a sphere: the same inertia about every axis),
  added mass (surge, sway, yaw) and linear + quadratic damping at its origin;
- each link: a uniform cylinder along its x axis from the joint; the rigid body at ``com``; the
  added mass (axial, normal, rotational) at mid-link (``hydro_origin``); strip-theory cross-flow
  drag on the whole length with ``k = ½ ρ C_D (2 r)``; viscous joint friction;
- restoring forces vanish in the horizontal plane whatever the volumes (they are those of the
  sphere and the cylinders, for the record).

The exact closed-form drag (``drag_points = 0``, today's default) is the same integral in both.
Today's ``drag_points = N >= 1`` is the midpoint rule; the general core uses N Gauss-Legendre
points, so those settings agree only to the quadrature error.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np

from uvms.models.spec import Base, Body, Cylinder, Frame, Inertia, Joint, ModelSpec, Origin, Water, matrix6
from uvms.params import ArmParams, LinkParams, UVMSParams, VehicleParams, WaterParams

__all__ = ["from_planar_params", "planar_params"]

_SOURCE = "[S] uvms.UVMSParams.default()"
_VEHICLE_FIELDS = ("mass", "inertia", "added_mass", "linear_damping", "quadratic_damping", "volume")
_LINK_FIELDS = ("mass", "inertia", "com", "added_mass", "volume", "cylinder", "joint")


def _cite(what: str, names: tuple[str, ...]) -> dict[str, str]:
    return dict.fromkeys(names, f"{_SOURCE}: {what}")


def from_planar_params(params: UVMSParams, name: str = "paper-planar") -> ModelSpec:
    """The general description of the planar system ``params`` (same dynamics, same numbers)."""
    if not isinstance(params, UVMSParams):
        raise ValueError(f"params = {params!r}: must be a uvms.UVMSParams")
    v = params.vehicle
    rho = params.water.density
    vehicle = Body(
        name="vehicle",
        mass=v.mass,
        inertia=Inertia(ixx=v.inertia_z, iyy=v.inertia_z, izz=v.inertia_z),
        added_mass=(v.added_mass_x, v.added_mass_y, 0.0, 0.0, 0.0, v.added_inertia_z),
        linear_damping=(v.linear_damping_x, v.linear_damping_y, 0.0, 0.0, 0.0, v.linear_damping_z),
        quadratic_damping=(
            v.quadratic_damping_x,
            v.quadratic_damping_y,
            0.0,
            0.0,
            0.0,
            v.quadratic_damping_z,
        ),
        volume=4.0 / 3.0 * math.pi * v.hull_radius**3,
        sources=_cite("ODIN-class vehicle (Girona 500 / UWSim files)", _VEHICLE_FIELDS),
    )
    bodies = [vehicle]
    parent, origin = "vehicle", (params.arm.base_offset[0], params.arm.base_offset[1], 0.0)
    for k, link in enumerate(params.arm.links, start=1):
        half = 0.5 * link.length
        axial = min(0.5 * link.mass * link.radius**2, 2.0 * link.inertia)  # any value keeps the plane
        bodies.append(
            Body(
                name=f"link{k}",
                parent=parent,
                joint=Joint(type="revolute", axis=(0.0, 0.0, 1.0), xyz=origin, friction=link.joint_friction),
                mass=link.mass,
                com=(link.com, 0.0, 0.0),
                inertia=Inertia(ixx=axial, iyy=link.inertia, izz=link.inertia),
                added_mass=(link.added_mass_axial, link.added_mass_normal, 0.0, 0.0, 0.0, link.added_inertia),
                hydro_origin=Origin(xyz=(half, 0.0, 0.0)),
                volume=math.pi * link.radius**2 * link.length,
                cob=(half, 0.0, 0.0),
                cylinder=Cylinder(length=link.length, diameter=2.0 * link.radius, cd=link.drag_coefficient),
                sources=_cite("uniform cylinder, strip theory (Antonelli, Underwater Robots)", _LINK_FIELDS),
            )
        )
        parent, origin = f"link{k}", (link.length, 0.0, 0.0)
    return ModelSpec(
        name=name,
        description="The paper's system (Londhe et al., AIR '17): a planar vehicle (x, y, psi) with a "
        "2R arm, the documented substitute parameters (ODIN-class vehicle, cylindrical links)",
        references=(
            "[L17] Londhe, Mohan, Santhakumar, Dhar, Ananthapadmanabha, Robust nonlinear control of an "
            "underwater vehicle-manipulator system, AIR '17",
            "[S] shared/research/substitute-parameters.md (the substitute set of uvms.UVMSParams.default())",
        ),
        base=Base(body="vehicle", joint="planar"),
        bodies=tuple(bodies),
        frames=(
            Frame(
                name="end_effector",
                body=f"link{len(params.arm.links)}",
                xyz=(params.arm.links[-1].length, 0.0, 0.0),
            ),
        ),
        water=Water(density=rho, gravity=9.81, drag_points=params.water.drag_points),
    )


def planar_params(spec: ModelSpec) -> UVMSParams:
    """The :class:`~uvms.params.UVMSParams` that :func:`from_planar_params` turns into ``spec``: its inverse.

    Read term by term from the vehicle and the two links, then checked by the round trip: the
    bodies, base and water of ``from_planar_params`` of the result must equal the spec's (their
    sources aside, and the vehicle's volume, a sphere's of the hull radius read back through a cube
    root; neither enters the dynamics in the plane). Raises ``ValueError`` with the reason for a
    spec of another form (another base, number of links, a link's shape or water terms).
    """
    if spec.base.joint != "planar":
        raise ValueError(f"the base is {spec.base.joint!r}, not planar")
    if len(spec.bodies) != 3:
        raise ValueError(f"{len(spec.bodies) - 1} links, not 2")
    v, *links = spec.bodies

    def diag(
        value: Any,
    ) -> list[float]:  # a 6-vector, or the diagonal of a 6 × 6 (the round trip checks the rest)
        return [float(x) for x in np.diag(matrix6(value))]

    try:
        arm_links = []
        for b in links:
            c = b.cylinder
            am = diag(b.added_mass)
            if b.joint is None or c is None:
                raise ValueError(
                    f"body {b.name!r}: a link of the planar model has a joint and a drag cylinder"
                )
            arm_links.append(
                LinkParams(
                    length=c.length,
                    mass=b.mass,
                    inertia=b.inertia.izz,
                    com=b.com[0],
                    radius=0.5 * c.diameter,
                    added_mass_normal=am[1],
                    added_mass_axial=am[0],
                    added_inertia=am[5],
                    drag_coefficient=c.cd,
                    joint_friction=b.joint.friction,
                )
            )
        first = links[0].joint
        assert first is not None
        va, vl, vq = diag(v.added_mass), diag(v.linear_damping), [float(x) for x in v.quadratic_damping]
        params = UVMSParams(
            vehicle=VehicleParams(
                mass=v.mass,
                inertia_z=v.inertia.izz,
                hull_radius=(3.0 * v.volume / (4.0 * math.pi)) ** (1.0 / 3.0),
                added_mass_x=va[0],
                added_mass_y=va[1],
                added_inertia_z=va[5],
                linear_damping_x=vl[0],
                linear_damping_y=vl[1],
                linear_damping_z=vl[5],
                quadratic_damping_x=vq[0],
                quadratic_damping_y=vq[1],
                quadratic_damping_z=vq[5],
            ),
            arm=ArmParams(base_offset=(first.xyz[0], first.xyz[1]), links=tuple(arm_links)),  # type: ignore[arg-type]
            water=WaterParams(density=spec.water.density, drag_points=spec.water.drag_points),
        )
    except (TypeError, IndexError) as exc:
        raise ValueError(f"not the planar model's form ({exc})") from None
    back = from_planar_params(params, spec.name)

    def plain(bodies: tuple[Body, ...]) -> tuple[Body, ...]:
        return tuple(replace(b, sources={}, volume=0.0 if b.parent is None else b.volume) for b in bodies)

    if plain(back.bodies) != plain(spec.bodies):
        diff = next(a.name for a, b in zip(plain(back.bodies), plain(spec.bodies), strict=True) if a != b)
        raise ValueError(f"body {diff!r} is not of the planar model's form (from_planar_params)")
    if back.base != spec.base or back.water != spec.water:
        raise ValueError("the base or the water is not of the planar model's form (from_planar_params)")
    return params
