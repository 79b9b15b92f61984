"""A :class:`ModelSpec` from a URDF (kinematics and inertia) and a TOML file of water terms.

The URDF is read with yourdfpy. Its root link is the base body; every revolute, continuous or
prismatic joint starts a new body; a ``fixed`` joint merges its child into the parent body (mass
and inertia lumped, by the parallel-axis theorem) and the child becomes a named frame, so every
link name is a frame. The chain must be serial (one moving child per body).

The water's terms come from ``hydro``, a TOML file keyed by link name::

    [water]                      # optional: density, gravity, drag_points
    drag_points = 4

    [links.vehicle]              # any field of a body's water terms, in that link's frame
    added_mass = [6.36, 7.12, 18.68, 0.189, 0.135, 0.222]
    volume = 0.0134
    cob = [0.0, 0.0, -0.01]
    cylinder = { length = 0.15, diameter = 0.04, cd = 1.2 }

or none (``hydro=None``: the bodies in vacuum, gravity on).
"""

from __future__ import annotations

import difflib
import math
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any
from xml.etree import ElementTree

import numpy as np
import numpy.typing as npt
from pydantic import TypeAdapter, ValidationError

from uvms.models.files import _messages
from uvms.models.spec import (
    _FORBID,
    Base,
    Body,
    Cylinder,
    Frame,
    Inertia,
    Joint,
    ModelError,
    ModelSpec,
    NonNeg,
    Origin,
    Six,
    Vec3,
    Water,
    rpy_matrix,
)

__all__ = ["Hydro", "HydroFile", "from_urdf"]

Array = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Hydro:
    """The water terms of one URDF link (the fields of :class:`Body` with the same names)."""

    __pydantic_config__ = _FORBID

    added_mass: Six = (0.0,) * 6
    linear_damping: Six = (0.0,) * 6
    quadratic_damping: tuple[NonNeg, ...] = (0.0,) * 6
    volume: NonNeg = 0.0
    cob: Vec3 = (0.0, 0.0, 0.0)
    hydro_origin: Origin | None = None
    cylinder: Cylinder | None = None
    sources: dict[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class HydroFile:
    """A ``hydro`` file: the water, and the water terms of each link."""

    __pydantic_config__ = _FORBID

    water: Water = field(default_factory=Water)
    links: dict[str, Hydro] = field(default_factory=dict)


def _hydro(path: str | Path) -> HydroFile:
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ModelError([f"{path}: cannot read the hydro file: {exc}"]) from None
    except tomllib.TOMLDecodeError as exc:
        raise ModelError([f"{path}: not valid TOML: {exc}"]) from None
    try:
        return TypeAdapter(HydroFile).validate_python(data)
    except ValidationError as exc:
        raise ModelError([m for e in exc.errors() for m in _messages(str(path), e, HydroFile)]) from None


def _transform(xyz: Any, rpy: Any) -> Array:
    T = np.eye(4)
    T[:3, :3] = rpy_matrix(rpy)
    T[:3, 3] = xyz
    return T


def _rpy(R: Array) -> tuple[float, float, float]:
    """URDF roll-pitch-yaw of ``R = Rz(y) Ry(p) Rx(r)``."""
    pitch = math.asin(max(-1.0, min(1.0, -R[2, 0])))
    if abs(R[2, 0]) < 1.0 - 1e-12:
        roll = math.atan2(R[2, 1], R[2, 2])
        yaw = math.atan2(R[1, 0], R[0, 0])
    else:  # gimbal lock: put it all in yaw
        roll = 0.0
        yaw = math.atan2(-R[0, 1], R[1, 1])
    return (roll, pitch, yaw)


def _origin(T: Array) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    x, y, z = (float(v) for v in T[:3, 3])
    return (x, y, z), _rpy(T[:3, :3])


def _lump(m1: float, c1: Array, I1: Array, m2: float, c2: Array, I2: Array) -> tuple[float, Array, Array]:
    """Two rigid bodies as one: mass, centre of mass, inertia about it (parallel axes)."""
    m = m1 + m2
    if m == 0.0:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    c = (m1 * c1 + m2 * c2) / m
    out = np.zeros((3, 3))
    for mk, ck, Ik in ((m1, c1, I1), (m2, c2, I2)):
        d = ck - c
        out += Ik + mk * (d @ d * np.eye(3) - np.outer(d, d))
    return m, c, out


def from_urdf(path: str | Path, hydro: str | Path | None = None, base: str = "free") -> ModelSpec:
    """The model of the URDF ``path`` on a ``base`` joint (free, planar, fixed), water from ``hydro``.

    Raises
    ------
    ModelError
        If the URDF cannot be read or parsed, has loops or branches, a joint type other than
        revolute, continuous, prismatic or fixed, a moving body without mass, or if the hydro
        file names a link the URDF does not have (with the nearest name).
    """
    import yourdfpy  # type: ignore[import-untyped]  # a heavy import, needed only here

    path = Path(path)
    if base not in ("free", "planar", "fixed"):
        raise ModelError([f"base = {base!r}: must be one of free, planar, fixed"])
    if not path.is_file():
        raise ModelError([f"{path}: no such URDF file"])
    try:  # yourdfpy recovers from broken XML with a log line: check it strictly first
        ElementTree.parse(path)
    except ElementTree.ParseError as exc:
        raise ModelError([f"{path}: cannot parse the URDF: not well-formed XML: {exc}"]) from None
    try:
        robot = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False)
    except Exception as exc:  # yourdfpy raises several kinds for a bad file
        raise ModelError([f"{path}: cannot parse the URDF: {exc}"]) from None
    links = {link.name: link for link in robot.robot.links}
    joints = list(robot.robot.joints)
    problems: list[str] = []
    parents: dict[str, str] = {}
    for j in joints:
        if j.child in parents:
            problems.append(f"{path}: link {j.child!r} is the child of two joints: the URDF has a loop")
        parents[j.child] = j.parent
        for end in (j.parent, j.child):
            if end not in links:
                problems.append(f"{path}: joint {j.name!r} names link {end!r}, which does not exist")
        if j.type not in ("revolute", "continuous", "prismatic", "fixed"):
            problems.append(
                f"{path}: joint {j.name!r} has type {j.type!r}: "
                "must be revolute, continuous, prismatic or fixed"
            )
    roots = [name for name in links if name not in parents]
    if len(roots) != 1:
        problems.append(
            f"{path}: the URDF must have one root link, it has {len(roots)}: "
            f"{', '.join(roots) or 'none (a loop)'}"
        )
    if problems:
        raise ModelError(problems)
    for name in links:  # a cycle would never reach the root
        seen = [name]
        node = name
        while node in parents:
            node = parents[node]
            if node in seen:
                raise ModelError([f"{path}: the links form a loop: {' -> '.join([*seen, node])}"])
            seen.append(node)
    hydro_file = _hydro(hydro) if hydro is not None else HydroFile()
    unknown = [n for n in hydro_file.links if n not in links]
    if unknown:
        raise ModelError(
            [
                f"{hydro}: link {n!r}: no such link in {path.name}"
                + (
                    f"; did you mean {near[0]!r}?"
                    if (near := difflib.get_close_matches(n, list(links), 1))
                    else ""
                )
                for n in unknown
            ]
        )

    children: dict[str, list[Any]] = {}
    for j in joints:
        children.setdefault(j.parent, []).append(j)

    # Walk from the root: each link maps to (its body, the link frame in the body frame).
    root = roots[0]
    body_of: dict[str, str] = {root: root}
    pose: dict[str, Array] = {root: np.eye(4)}
    order = [root]
    moving: dict[str, tuple[str, Any, Array]] = {}  # body → (parent body, joint, origin in parent body)
    stack = [root]
    while stack:
        name = stack.pop()
        for j in children.get(name, []):
            T_joint = np.asarray(j.origin if j.origin is not None else np.eye(4), dtype=np.float64)
            T = pose[name] @ T_joint
            if j.type == "fixed":
                body_of[j.child] = body_of[name]
                pose[j.child] = T
            else:
                body_of[j.child] = j.child
                pose[j.child] = np.eye(4)
                moving[j.child] = (body_of[name], j, T)
                order.append(j.child)
            stack.append(j.child)
    kids: dict[str, list[str]] = {}
    for child, (parent, _, _) in moving.items():
        kids.setdefault(parent, []).append(child)
    branches = [
        f"{path}: body {p!r} carries {len(c)} moving joints ({', '.join(c)}): a serial chain allows one"
        for p, c in kids.items()
        if len(c) > 1
    ]
    if branches:
        raise ModelError(branches)

    # Lump the inertias of each body's links, in the body frame.
    mass: dict[str, float] = dict.fromkeys(order, 0.0)
    com: dict[str, Array] = {b: np.zeros(3) for b in order}
    inertia: dict[str, Array] = {b: np.zeros((3, 3)) for b in order}
    for name, link in links.items():
        if link.inertial is None or link.inertial.mass is None or link.inertial.mass == 0.0:
            continue
        T = pose[name] @ np.asarray(link.inertial.origin if link.inertial.origin is not None else np.eye(4))
        R = T[:3, :3]
        Ic = R @ np.asarray(link.inertial.inertia, dtype=np.float64) @ R.T
        b = body_of[name]
        mass[b], com[b], inertia[b] = _lump(
            mass[b], com[b], inertia[b], float(link.inertial.mass), T[:3, 3], Ic
        )
    massless = [b for b in order if mass[b] <= 0.0]
    if massless:
        raise ModelError(
            [
                f"{path}: body {b!r} has no mass (give its link, or a link fixed to it, an <inertial>)"
                for b in massless
            ]
        )

    # Water terms: a link's, moved into its body's frame.
    hydro_of: dict[str, Hydro] = {}
    for name, h in hydro_file.links.items():
        b = body_of[name]
        if b in hydro_of:
            raise ModelError(
                [
                    f"{hydro}: links {name!r} and another link of body {b!r} both have water terms: "
                    "give them on one link"
                ]
            )
        T = pose[name]
        if not np.allclose(T, np.eye(4)):
            H = T @ (_transform(h.hydro_origin.xyz, h.hydro_origin.rpy) if h.hydro_origin else np.eye(4))
            xyz, rpy = _origin(H)
            R, p = T[:3, :3], T[:3, 3]
            cyl = h.cylinder
            if cyl is not None:
                start = tuple(float(x) for x in R @ np.asarray(cyl.start) + p)
                direction = tuple(float(x) for x in R @ np.asarray(cyl.axis))
                cyl = replace(cyl, start=start, axis=direction)  # type: ignore[arg-type]
            h = replace(
                h,
                hydro_origin=Origin(xyz=xyz, rpy=rpy),
                cob=tuple(float(x) for x in R @ np.asarray(h.cob) + p),  # type: ignore[arg-type]
                cylinder=cyl,
            )
        hydro_of[b] = h

    bodies = []
    for b in order:
        Ib = inertia[b]
        extra: dict[str, Any] = {}
        if b in moving:
            parent, j, T = moving[b]
            xyz, rpy = _origin(T)
            axis = np.asarray(j.axis if j.axis is not None else (1.0, 0.0, 0.0), dtype=np.float64)
            norm = float(np.linalg.norm(axis))
            if norm > 0.0 and abs(norm - 1.0) < 1e-6:
                axis = axis / norm  # URDF files round their axes
            damping = float(j.dynamics.damping or 0.0) if j.dynamics is not None else 0.0
            # <limit effort> and <limit velocity>: 0 or absent = none (URDF's defaults are 0); a negative
            # value is kept, so the joint's own check refuses it by name (joint.effort, joint.velocity)
            effort = float(j.limit.effort or 0.0) if j.limit is not None else 0.0
            velocity = float(j.limit.velocity or 0.0) if j.limit is not None else 0.0
            # <limit lower upper>: a continuous joint, or both 0 (URDF's defaults), = unlimited
            lower = upper = None
            if j.limit is not None and j.type != "continuous" and (j.limit.lower or j.limit.upper):
                lower, upper = float(j.limit.lower or 0.0), float(j.limit.upper or 0.0)
            extra["parent"] = parent
            extra["joint"] = Joint(
                type="prismatic" if j.type == "prismatic" else "revolute",
                axis=tuple(float(x) for x in axis),  # type: ignore[arg-type]
                xyz=xyz,
                rpy=rpy,
                friction=damping,  # URDF's viscous <dynamics damping>; Coulomb friction is not modelled
                effort=effort if effort != 0.0 else None,  # <limit effort>; 0 or none = unlimited
                velocity=velocity if velocity != 0.0 else None,  # <limit velocity>; 0 or none = not rated
                lower=lower,
                upper=upper,
            )
        water = hydro_of.get(b)
        if water is not None:
            extra.update(
                added_mass=water.added_mass,
                linear_damping=water.linear_damping,
                quadratic_damping=water.quadratic_damping,
                volume=water.volume,
                cob=water.cob,
                hydro_origin=water.hydro_origin,
                cylinder=water.cylinder,
                sources=dict(water.sources),
            )
        try:
            body = Body(
                name=b,
                mass=mass[b],
                com=tuple(float(x) for x in com[b]),  # type: ignore[arg-type]
                inertia=Inertia(
                    ixx=Ib[0, 0], iyy=Ib[1, 1], izz=Ib[2, 2], ixy=Ib[0, 1], ixz=Ib[0, 2], iyz=Ib[1, 2]
                ),
                **extra,
            )
        except ModelError as exc:  # e.g. a negative <limit velocity>: say which file
            raise ModelError([f"{path}: {m}" for m in exc.messages]) from None
        bodies.append(body)
    frames = []
    for name in links:
        if body_of[name] != name:
            xyz, rpy = _origin(pose[name])
            frames.append(Frame(name=name, body=body_of[name], xyz=xyz, rpy=rpy))
    return ModelSpec(
        name=robot.robot.name or path.stem,
        description=f"From {path.name}" + (f" with the water terms of {Path(hydro).name}" if hydro else ""),
        base=Base(body=root, joint=base),  # type: ignore[arg-type]
        bodies=tuple(bodies),
        frames=tuple(frames),
        water=hydro_file.water if hydro is not None else Water(density=0.0),
    )
