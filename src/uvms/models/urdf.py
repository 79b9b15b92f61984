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

or none (``hydro=None``: the bodies in vacuum, gravity on). It may also hold the vehicle's thrusters,
with the keys of a model file (``[[thrusters]]``, ``[curves.NAME]``, ``thruster_dofs``;
``docs/model-files.md``), their positions and directions in the root link's frame; a separate
thrusters file holds those keys alone.

**Frames.** A ROS URDF is forward-left-up (FLU, REP 103: x forward, y to port, z up); uvms is
forward-right-down (FRD) in a north-east-down earth (Fossen). ``frame="flu"`` turns the root link
by 180° about its x axis (y → -y, z → -z) to make the base body's frame: the root's inertia,
centre of mass, water terms and thrusters, and the origins of the joints and fixed links on it,
are mapped by ``F = diag(1, -1, -1)``; every other link keeps its URDF frame (its joint axis and
everything on it unchanged), so the arm's kinematics are the URDF's seen through ``F``.
``frame="frd"`` reads the file as it is. A URDF may say which it is with a ``<uvms frame="frd"/>``
(or ``"flu"``) element under ``<robot>``; when it says nothing, FLU is assumed (ROS's convention),
and ``frame`` given explicitly must agree with what the file says.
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
    ThrustCurve,
    Thruster,
    Vec3,
    Water,
    lump,
    rpy_matrix,
)

__all__ = ["FRAMES", "Hydro", "HydroFile", "from_urdf"]

Array = npt.NDArray[np.float64]

FRAMES = ("flu", "frd")
"""The URDF conventions :func:`from_urdf` reads: ROS's forward-left-up, or forward-right-down."""
DEFAULT_FRAME = "flu"
"""What a URDF that does not say (no ``<uvms frame=.../>``) is taken to be: ROS's REP 103."""
_FLIP = np.diag([1.0, -1.0, -1.0, 1.0])
"""FLU → FRD: a half turn about x (y → -y, z → -z), as a homogeneous transform."""


@dataclass(frozen=True)
class Hydro:
    """The water terms of one URDF link (the fields of :class:`Body` with the same names)."""

    __pydantic_config__ = _FORBID

    added_mass: Six = (0.0,) * 6
    """Added mass M_A [kg, kg m, kg m²]: 6 numbers (diagonal) or 6 × 6, symmetric PSD, at ``hydro_origin``."""
    linear_damping: Six = (0.0,) * 6
    """Linear damping D_l [N s/m, N m s/rad]: 6 numbers or 6 × 6, at ``hydro_origin``."""
    quadratic_damping: tuple[NonNeg, ...] = (0.0,) * 6
    """Quadratic damping d_q [N s²/m², N m s²/rad²]: D_q = diag(d_q,i |ν_r,i|), at ``hydro_origin``."""
    volume: NonNeg = 0.0
    """Displaced volume V [m³]; buoyancy ρ g V acts up at ``cob``."""
    cob: Vec3 = (0.0, 0.0, 0.0)
    """Centre of buoyancy in the link's frame [m]."""
    hydro_origin: Origin | None = None
    """The frame, in the link's frame, of ``added_mass`` and the damping; absent = the link's frame."""
    cylinder: Cylinder | None = None
    """Strip-theory cross-flow drag of a cylinder, in the link's frame; absent = none."""
    sources: dict[str, str] = field(default_factory=dict)
    """Field name → citation of its value."""


@dataclass(frozen=True)
class HydroFile:
    """A ``hydro`` file: the water, and the water terms of each link."""

    __pydantic_config__ = _FORBID

    water: Water = field(default_factory=Water)
    """The water (``[water]``, as a model file's); without a hydro file the model is in vacuum."""
    links: dict[str, Hydro] = field(default_factory=dict)
    """The water terms of each link, by URDF link name (``[links.NAME]``)."""
    thrusters: tuple[Thruster, ...] = ()
    """The vehicle's thrusters, in the URDF root link's frame (converted with it)."""
    curves: dict[str, ThrustCurve] = field(default_factory=dict)
    """Thrust curves by name, referred to by the thrusters."""
    thruster_dofs: tuple[str, ...] | None = None
    """The base's degrees of freedom the thrusters must control; None = all."""


def _hydro(path: str | Path, what: str = "hydro") -> HydroFile:
    """Read a hydro file (``what = "hydro"``) or a thrusters file (its thruster keys alone)."""
    path = Path(path)
    if not path.is_file():
        raise ModelError([f"{path}: no such {what} file"])
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ModelError([f"{path}: cannot read the {what} file: {exc}"]) from None
    except UnicodeDecodeError:
        raise ModelError(
            [f"{path}: not a {what} file: not UTF-8 text (a binary file?); give a TOML file"]
        ) from None
    except tomllib.TOMLDecodeError as exc:
        raise ModelError([f"{path}: not valid TOML: {exc}"]) from None
    if what == "thrusters":
        extra = [k for k in data if k not in ("thrusters", "curves", "thruster_dofs")]
        if extra:
            raise ModelError(
                [
                    f"{path}: key {k!r}: a thrusters file holds thrusters, curves and thruster_dofs alone "
                    "(water terms go in the hydro file)"
                    for k in extra
                ]
            )
    try:
        return TypeAdapter(HydroFile).validate_python(data)
    except ValidationError as exc:
        raise ModelError([m for e in exc.errors() for m in _messages(str(path), e, HydroFile)]) from None
    except ModelError as exc:  # a thruster's or curve's own check
        raise ModelError([f"{path}: {m}" for m in exc.messages]) from None


def _declared_frame(path: Path, root: ElementTree.Element) -> str | None:
    """What the URDF says of its frame: ``<uvms frame="frd"/>`` under ``<robot>``, or None."""
    tags = root.findall("uvms")
    if not tags:
        return None
    value = tags[0].get("frame")
    if len(tags) > 1 or value not in FRAMES:
        raise ModelError(
            [f"{path}: <uvms frame={value!r}>: must be one element, frame one of {', '.join(FRAMES)}"]
        )
    return value


def _thrusters_in(spec_frame: Array, source: HydroFile) -> tuple[Thruster, ...]:
    """The thrusters of ``source`` (in the root link's frame) in the base body's frame."""
    R = spec_frame[:3, :3]
    p0 = spec_frame[:3, 3]
    return tuple(
        replace(
            t,
            position=tuple(float(x) for x in R @ np.asarray(t.position) + p0),  # type: ignore[arg-type]
            direction=tuple(float(x) + 0.0 for x in R @ np.asarray(t.direction)),  # type: ignore[arg-type]
        )
        for t in source.thrusters
    )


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


def from_urdf(
    path: str | Path,
    hydro: str | Path | None = None,
    base: str = "free",
    frame: str | None = None,
    thrusters: str | Path | None = None,
    thrusters_from: str | None = None,
) -> ModelSpec:
    """The model of the URDF ``path`` on a ``base`` joint (free, planar, fixed), water from ``hydro``.

    Parameters
    ----------
    path
        The URDF file.
    hydro
        A TOML file of water terms by link (and optionally thrusters), or None (vacuum).
    base
        How the root link moves: ``free`` (6-DOF), ``planar`` or ``fixed``.
    frame
        The URDF's convention: ``flu`` (ROS, converted to FRD at the root) or ``frd`` (read as it
        is); None = what the file says (``<uvms frame=.../>``), else :data:`DEFAULT_FRAME`.
    thrusters
        A TOML file of ``[[thrusters]]``, ``[curves.NAME]`` and ``thruster_dofs``, in the root link's
        frame (converted like it); it replaces the hydro file's thrusters.
    thrusters_from
        A preset (``uvms model list``) whose thrusters, curves and ``thruster_dofs`` are copied as
        they are (already FRD, in that vehicle's body frame); it replaces the others.

    Raises
    ------
    ModelError
        If the URDF cannot be read or parsed, has loops or branches, a joint type other than
        revolute, continuous, prismatic or fixed, a moving body without mass, if the hydro
        file names a link the URDF does not have (with the nearest name), or ``frame`` disagrees
        with what the file says.
    """
    import yourdfpy  # type: ignore[import-untyped]  # a heavy import, needed only here

    path = Path(path)
    if base not in ("free", "planar", "fixed"):
        raise ModelError([f"base = {base!r}: must be one of free, planar, fixed"])
    if frame is not None and frame not in FRAMES:
        raise ModelError([f"frame = {frame!r}: must be one of {', '.join(FRAMES)} (the URDF's convention)"])
    if thrusters is not None and thrusters_from is not None:
        raise ModelError(["thrusters and thrusters_from: give one source of thrusters, not both"])
    if not path.is_file():
        raise ModelError([f"{path}: no such URDF file"])
    try:  # yourdfpy recovers from broken XML with a log line: check it strictly first
        tree = ElementTree.parse(path)
    except ElementTree.ParseError as exc:
        raise ModelError([f"{path}: cannot parse the URDF: not well-formed XML: {exc}"]) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ModelError([f"{path}: cannot read the URDF: {exc}"]) from None
    declared = _declared_frame(path, tree.getroot())
    if frame is not None and declared is not None and frame != declared:
        raise ModelError(
            [
                f"frame = {frame!r}: {path} says it is {declared!r} (<uvms frame={declared!r}/>); "
                "give that or none"
            ]
        )
    frame = frame or declared or DEFAULT_FRAME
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
    thruster_file = _hydro(thrusters, "thrusters") if thrusters is not None else hydro_file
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
    flip = _FLIP if frame == "flu" else np.eye(4)  # the root link's frame in the base body's
    pose: dict[str, Array] = {root: flip}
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
        mass[b], com[b], inertia[b] = lump(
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
        if h.hydro_origin is None and np.array_equal(T, _FLIP):  # FLU root: the same numbers, flipped
            S = np.diag([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])  # F on [v; ω] (a proper rotation)
            cyl = h.cylinder
            if cyl is not None:
                cyl = replace(cyl, start=_flipped(cyl.start), axis=_flipped(cyl.axis))
            h = replace(
                h,
                added_mass=_conjugated(h.added_mass, S),
                linear_damping=_conjugated(h.linear_damping, S),
                cob=_flipped(h.cob),
                cylinder=cyl,
            )
        elif not np.allclose(T, np.eye(4)):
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
                inertia=Inertia.from_matrix(Ib),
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
    if thrusters_from is not None:
        from uvms.models.files import PRESETS, preset

        if thrusters_from not in PRESETS:
            near = difflib.get_close_matches(thrusters_from, PRESETS, 1)
            hint = f"; did you mean {near[0]!r}?" if near else ""
            raise ModelError(
                [f"thrusters_from = {thrusters_from!r}: no such preset{hint} ({', '.join(PRESETS)})"]
            )
        donor = preset(thrusters_from)
        if not donor.thrusters:
            raise ModelError([f"thrusters_from = {thrusters_from!r}: that preset has no thrusters"])
        kit: tuple[tuple[Thruster, ...], dict[str, ThrustCurve], tuple[str, ...] | None] = (
            donor.thrusters,
            dict(donor.curves),
            donor.thruster_dofs,
        )
        whence = f" and the thrusters of the preset {thrusters_from}"
    else:
        kit = (_thrusters_in(flip, thruster_file), dict(thruster_file.curves), thruster_file.thruster_dofs)
        whence = f" and the thrusters of {Path(thrusters).name}" if thrusters is not None else ""
    description = (
        f"From {path.name}"
        + (f" with the water terms of {Path(hydro).name}" if hydro else "")
        + whence
        + (
            "; read as ROS FLU and turned to FRD (y, z negated at the root)"
            if frame == "flu"
            else "; read as FRD"
        )
    )
    try:
        return ModelSpec(
            name=robot.robot.name or path.stem,
            description=description,
            base=Base(body=root, joint=base),  # type: ignore[arg-type]
            bodies=tuple(bodies),
            frames=tuple(frames),
            water=hydro_file.water if hydro is not None else Water(density=0.0),
            thrusters=kit[0],
            curves=kit[1],
            thruster_dofs=kit[2],
        )
    except ModelError as exc:
        raise ModelError([f"{path}: {m}" for m in exc.messages]) from None


def _flipped(v: Any) -> Any:
    """A 3-vector of the FLU root link in the FRD body frame: (x, -y, -z)."""
    return (float(v[0]), -float(v[1]) + 0.0, -float(v[2]) + 0.0)


def _conjugated(value: Six, S: Array) -> Any:
    """``S A S`` for a 6-vector (a diagonal: unchanged) or a 6 × 6 matrix."""
    if np.ndim(value) == 1:
        return value
    return tuple(tuple(float(x) + 0.0 for x in row) for row in S @ np.asarray(value, dtype=np.float64) @ S)
