"""The Hinsdale 2023 trial machine (BlueROV2 + Reach Alpha 5, H. Kolano), built from the data pack.

The pack (``../shared/reference/hinsdale-2023``, not shipped with uvms) holds her URDF
(``model/blue_rov_hardware_fixedjaw.urdf``) and every other number her simulator used
(``model/parameters.json``, each with its ``file:line``). :func:`build_model` reads both at run
time and gives a :class:`~uvms.models.ModelSpec`: :func:`~uvms.models.from_urdf` on the URDF with a
hydrodynamics file generated from ``parameters.json`` (:func:`hydro_toml`), then her weights and
buoyancies. ``docs/validation.md`` explains the mapping; in short:

- **Weights and buoyancies.** Her simulator parsed the URDF with zero gravity and applied every
  weight and buoyancy from her dictionaries, at her points (pure vertical forces). uvms applies
  ``m g`` at each body's ``com`` and ``ρ g V`` at its ``cob``. Parallel vertical forces on one body
  are one force at their weighted centroid, at every attitude, so each body gets the sum of its
  weights as ``mass = ΣW/g`` at their centroid, and the sum of its buoyancies as
  ``volume = ΣB/(ρ g)`` at theirs. The vehicle body holds the vehicle, its five extra weights
  (in-water weights, as she applied them), both foams and the arm base (fixed to it); the wrist
  body holds the wrist and the jaw.
- **Inertia.** Her URDF masses include the added mass ("Actual + added"; vehicle 25.14 kg =
  14.24 kg dry + ~10.9 kg). Her mass matrix is the URDF's. uvms keeps it exactly: the rigid body is
  the weight's mass at the weights' centroid, with the rotational inertia that makes the total
  right, and the rest of the URDF mass, ``m_a = M − ΣW/g``, is an isotropic point mass at the
  point that keeps the first moment (``added_mass``, a 6 × 6 at the hydrodynamic origin). With no
  current, added mass enters uvms's dynamics as ``M_A v̇ + v ×* M_A v``, which for a point mass is
  rigid-body dynamics (Fossen 2011, eq. 6.43 and §3.3): so the sum is her URDF body exactly.
- **Damping.** ``published``: the Wu (2018) vectors on the axes their names give ([X Y Z K M N]).
  ``as-applied``: what her ``HydroCalc.jl:125-128`` did, the same vectors on RigidBodyDynamics'
  [p q r u v w] order, i.e. 4.03/6.22/5.18 N m s/rad on roll/pitch/yaw and 0.07 N s/m on surge,
  sway and heave. Arm links: ``F = −c |v| v`` per link axis at the link's centre of buoyancy
  (``quadratic_damping`` at a ``hydro_origin`` there), force only, as she did.
- **Frames.** The URDF's vehicle frame is x forward, y left, z up (FLU) and her world z up; uvms is
  Fossen's NED with a forward-right-down body. The vehicle body is turned 180° about its x axis:
  every vehicle-frame vector ``(x, y, z)`` becomes ``(x, −y, −z)``, its inertia ``R I R`` with
  ``R = diag(1, −1, −1)``, and the first arm joint's origin ``R T``. The arm links keep their URDF
  frames, so the joint angles mean what they meant to her. Attitudes convert as
  ``roll_pack = roll_NED``, ``pitch_pack = −pitch_NED`` (``yaw_pack = −yaw_NED``).

Every number can be overridden by its path in :func:`trial_parameters` (``overrides``), e.g.
``{"vehicle.cob[0]": 0.008, "buoyancies.foamL.force": 9.0, "vehicle.linear_damping[4]": 0.5}``;
:func:`parameter_paths` lists them.
"""

from __future__ import annotations

import copy
import difflib
import json
import math
import re
import tempfile
from collections.abc import Mapping
from dataclasses import fields, replace
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from uvms.models.spec import Body, Inertia, ModelError, ModelSpec, _skew
from uvms.models.urdf import _origin, _transform, from_urdf

__all__ = [
    "ARM_JOINTS",
    "DEFAULT_PACK",
    "PARAMETER_SETS",
    "VEHICLE",
    "build_model",
    "hydro_toml",
    "parameter_paths",
    "trial_parameters",
]

Array = npt.NDArray[np.float64]
ParameterSet = Literal["published", "as-applied"]

PARAMETER_SETS: tuple[str, ...] = ("published", "as-applied")
"""``published``: her parameters as she meant them (damping on the axes their names give);
``as-applied``: what her code applied (the damping vectors on the wrong axes)."""

DEFAULT_PACK = Path("../shared/reference/hinsdale-2023")
"""The pack, relative to a worktree of the repository."""

URDF = "model/blue_rov_hardware_fixedjaw.urdf"
PARAMETERS = "model/parameters.json"

VEHICLE = "vehicle_frame"
"""The base body (the URDF's root link)."""

ARM_JOINTS: dict[str, tuple[str, str, float]] = {
    "r5m_shoulder_link": ("base", "axis_e_rad", -3.07),
    "r5m_upper_arm_link": ("shoulder", "axis_d_rad", 0.0),
    "r5m_forearm_link": ("elbow", "axis_c_rad", 0.0),
    "r5m_wrist_link": ("wrist", "axis_b_rad", -2.879),
}
"""uvms body (the link its joint carries) → (her joint name, logged column, offset [rad]):
``q_model = column + offset`` (``MainPitchValidation.jl:115-118``)."""

_LINK_OF = {
    "armbase": "r5m_base_link",
    "shoulder": "r5m_shoulder_link",
    "upperarm": "r5m_upper_arm_link",
    "elbow": "r5m_forearm_link",
    "wrist": "r5m_wrist_link",
    "jaw": "r5m_wrist_link",  # her jaw_wrt_wrist: a point of the wrist link's frame
}
"""Her arm-link names → the URDF link whose frame her points are in."""

_HER_LINK = {
    "r5m_shoulder_link": "shoulder",
    "r5m_upper_arm_link": "upperarm",
    "r5m_forearm_link": "elbow",
    "r5m_wrist_link": "wrist",
}
"""uvms arm body → her link name (its drag coefficients, its own centre of buoyancy)."""

_FLIP = np.diag([1.0, -1.0, -1.0])
"""FLU → FRD: 180° about x."""


def trial_parameters(
    pack: str | Path = DEFAULT_PACK, parameters: ParameterSet = "published"
) -> dict[str, Any]:
    """Her numbers from ``parameters.json`` as one nested dict, in her frames (FLU), SI units.

    Keys (every leaf is a number or a list of numbers; :func:`parameter_paths` lists the paths):

    - ``water``: ``rho`` [kg/m³], ``g`` [m/s²];
    - ``vehicle``: ``weight`` [N] at ``weight_point`` [m], ``buoyancy`` [N] at ``cob`` [m] (vehicle
      frame), ``linear_damping`` [N s/m, N m s/rad] and ``quadratic_damping`` [N s²/m², N m s²/rad²]
      in uvms's order [X Y Z K M N], ``added_inertia`` [kg m²] extra rotational added mass on
      K, M, N (0: she had none);
    - ``weights``: ``weightCA`` … ``dvlbracket``: ``force`` [N, down] at ``point`` [m], vehicle frame;
    - ``buoyancies``: ``foamL``, ``foamR``: ``force`` [N, up] at ``point`` [m], vehicle frame;
    - ``links``: ``armbase``, ``shoulder``, ``upperarm``, ``elbow``, ``wrist``, ``jaw``: ``mass``
      [kg] at ``com`` [m], ``volume`` [m³] at ``cob`` [m], in the link's frame;
    - ``arm_drag``: ``shoulder`` … ``wrist``: the three coefficients ``c`` [N s²/m²] of
      ``F = −c |v| v``.

    ``parameters``: ``published`` or ``as-applied`` (see :data:`PARAMETER_SETS`); only the
    vehicle's damping differs.
    """
    if parameters not in PARAMETER_SETS:
        raise ModelError([f"parameters = {parameters!r}: must be one of {', '.join(PARAMETER_SETS)}"])
    path = Path(pack) / PARAMETERS
    try:
        raw = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ModelError([f"{path}: cannot read the pack's parameters: {exc}"]) from None
    hs = raw["vehicle_hydrostatics"]
    rho = float(raw["water"]["rho_kg_m3"]["value"])
    g = float(raw["water"]["g_m_s2"]["value"])
    damping = raw["vehicle_damping"]["as_written"]
    lin = [float(x) for x in damping["linear"]]
    quad = [float(x) for x in damping["quadratic"]]
    if parameters == "as-applied":  # her vector [X Y Z K M N] multiplied RigidBodyDynamics' [p q r u v w]
        lin = lin[3:] + lin[:3]
        quad = quad[3:] + quad[:3]
    links = raw["arm_hydrostatics"]["links"]
    return {
        "water": {"rho": rho, "g": g},
        "vehicle": {
            "weight": float(hs["weight"]["value_N"]),
            "weight_point": [float(x) for x in hs["weight"]["point_m"]],
            "buoyancy": float(hs["buoyancy"]["value_N"]),
            "cob": [float(x) for x in hs["buoyancy"]["cob_m"]],
            "linear_damping": lin,
            "quadratic_damping": quad,
            "added_inertia": [0.0, 0.0, 0.0],
        },
        "weights": {
            k: {"force": float(v["value_N"]), "point": [float(x) for x in v["point_m"]]}
            for k, v in hs["extras_weight_in_water_N"].items()
        },
        "buoyancies": {
            k: {"force": float(v["value_N"]), "point": _foam_point(k, v, hs["extras_buoyancy_N"])}
            for k, v in hs["extras_buoyancy_N"].items()
            if isinstance(v, dict)
        },
        "links": {
            k: {
                "mass": float(v["mass_kg"]),
                "com": [float(x) for x in v["com_m"]],
                "volume": float(v["volume_L"]) * 1e-3,
                "cob": [float(x) for x in v["cob_m"]],
            }
            for k, v in links.items()
        },
        "arm_drag": {
            k: [float(x) for x in v]
            for k, v in raw["vehicle_damping"]["arm_link_drag"]["coefficients_per_axis"].items()
            if k != "jaw"  # her jaw entry is unused: the jaw is no body of her model
        },
    }


def _foam_point(name: str, foam: Mapping[str, Any], foams: Mapping[str, Any]) -> list[float]:
    """Her foam's point [m]; the pack omits foamR's (``MagicNumBlueROVHardware.jl:48``).

    Our choice: foamL's point mirrored to starboard, ``(x, −y, z)``, as the two foams are a pair
    (8.46 and 8.86 N, the BlueROV2's side floats). Override ``buoyancies.foamR.point[i]`` to change it.
    """
    if "point_m" in foam:
        return [float(x) for x in foam["point_m"]]
    mate = {"foamR": "foamL", "foamL": "foamR"}.get(name)
    if mate is None or "point_m" not in foams.get(mate, {}):
        raise ModelError([f"parameters.json: buoyancy {name!r} has no point_m, and no mirrored mate"])
    x, y, z = (float(v) for v in foams[mate]["point_m"])
    return [x, -y, z]


def parameter_paths(params: Mapping[str, Any]) -> list[str]:
    """Every overridable path of ``params`` (:func:`trial_parameters`): ``vehicle.cob[0]`` etc."""
    out: list[str] = []

    def walk(prefix: str, value: Any) -> None:
        if isinstance(value, Mapping):
            for k, v in value.items():
                walk(f"{prefix}.{k}" if prefix else k, v)
        elif isinstance(value, list):
            out.extend(f"{prefix}[{i}]" for i in range(len(value)))
        else:
            out.append(prefix)

    walk("", params)
    return out


_PATH = re.compile(r"^([A-Za-z_][\w.]*?)(?:\[(\d+)\])?$")


def apply_overrides(params: Mapping[str, Any], overrides: Mapping[str, float]) -> dict[str, Any]:
    """A copy of ``params`` with each ``path → value`` of ``overrides`` set.

    Raises
    ------
    ModelError
        One line per unknown path (with the nearest known one) or non-finite value.
    """
    out = copy.deepcopy(dict(params))
    known = parameter_paths(out)
    problems = []
    for path, value in overrides.items():
        if path not in known:
            near = difflib.get_close_matches(path, known, 1)
            problems.append(
                f"override {path!r}: no such parameter" + (f"; did you mean {near[0]!r}?" if near else "")
            )
            continue
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            problems.append(f"override {path!r} = {value!r}: must be a finite number")
            continue
        m = _PATH.match(path)
        assert m is not None  # every known path matches
        node: Any = out
        keys = m.group(1).split(".")
        for k in keys[:-1]:
            node = node[k]
        if m.group(2) is None:
            node[keys[-1]] = float(value)
        else:
            node[keys[-1]][int(m.group(2))] = float(value)
    if problems:
        raise ModelError(problems)
    return out


def _toml_value(v: Any) -> str:
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list | tuple | np.ndarray):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return repr(float(v))


def _centroid(items: list[tuple[float, Array]]) -> tuple[float, Array]:
    """Sum of parallel forces and the point of their resultant (their force-weighted centroid)."""
    total = sum(f for f, _ in items)
    if total == 0.0:
        return 0.0, np.zeros(3)
    return total, sum((f * p for f, p in items), np.zeros(3)) / total


def _link_point(frames: Mapping[str, Array], link: str, point: Any) -> Array:
    """A point of ``link``'s frame in its body's frame."""
    T = frames[link]
    return np.asarray(T[:3, :3] @ np.asarray(point, dtype=np.float64) + T[:3, 3])


def _groups(params: Mapping[str, Any], frames: Mapping[str, Array]) -> dict[str, dict[str, Any]]:
    """Per uvms body: weights and buoyancies as (force [N], point in the body frame [m]) lists."""
    g = params["water"]["g"]
    rho = params["water"]["rho"]
    v = params["vehicle"]
    out: dict[str, dict[str, Any]] = {b: {"weights": [], "buoyancies": []} for b in (VEHICLE, *ARM_JOINTS)}
    veh = out[VEHICLE]
    veh["weights"].append((v["weight"], np.asarray(v["weight_point"], dtype=np.float64)))
    veh["buoyancies"].append((v["buoyancy"], np.asarray(v["cob"], dtype=np.float64)))
    for w in params["weights"].values():
        veh["weights"].append((w["force"], np.asarray(w["point"], dtype=np.float64)))
    for b in params["buoyancies"].values():
        veh["buoyancies"].append((b["force"], np.asarray(b["point"], dtype=np.float64)))
    for name, link in params["links"].items():
        frame = _LINK_OF[name]
        body = VEHICLE if frame == "r5m_base_link" else frame
        out[body]["weights"].append((link["mass"] * g, _link_point(frames, frame, link["com"])))
        out[body]["buoyancies"].append((rho * g * link["volume"], _link_point(frames, frame, link["cob"])))
    return out


def hydro_toml(params: Mapping[str, Any], frames: Mapping[str, Array]) -> str:
    """The hydrodynamics file of :func:`~uvms.models.from_urdf` for her numbers (FLU frames).

    Per body: the buoyancy (``volume``, ``cob``: the sum and centroid of her buoyancies), the
    vehicle's damping at its origin, each arm link's drag as ``quadratic_damping`` at a
    ``hydro_origin`` on its centre of buoyancy. Weights and the added mass are not water terms of
    the URDF's kind; :func:`build_model` sets them after the import. ``frames`` maps each URDF link
    to its 4 × 4 pose in its body's frame (from the import).
    """
    rho, g = params["water"]["rho"], params["water"]["g"]
    groups = _groups(params, frames)
    lines = [
        "# Generated by uvms.models.hinsdale from the Hinsdale 2023 pack's model/parameters.json",
        "# (H. Kolano, github.com/hkolano/UVMS-SysID-with-EAs @ 18d9b2f, MIT). Frames: the URDF's (FLU).",
        "[water]",
        f"density = {_toml_value(rho)}",
        f"gravity = {_toml_value(g)}",
        "drag_points = 4",
    ]
    src = "parameters.json"
    for body, group in groups.items():
        B, cob = _centroid(group["buoyancies"])
        lines += [
            "",
            f"[links.{body}]",
            f"volume = {_toml_value(B / (rho * g))}",
            f"cob = {_toml_value(cob)}",
        ]
        sources = {
            "volume": f"{src}: sum of her buoyancies on this body / (rho g)",
            "cob": f"{src}: the centroid of her buoyancies (their points are '# guess' for the foams)",
        }
        if body == VEHICLE:
            v = params["vehicle"]
            lines += [
                f"linear_damping = {_toml_value(v['linear_damping'])}",
                f"quadratic_damping = {_toml_value(v['quadratic_damping'])}",
            ]
            sources["linear_damping"] = (
                f"{src} vehicle_damping (MagicNumBlueROVHardware.jl:51-54; as applied: HydroCalc.jl:125-128)"
            )
            sources["quadratic_damping"] = sources["linear_damping"]
        else:
            own = _HER_LINK[body]
            lines += [
                f"quadratic_damping = {_toml_value([*params['arm_drag'][own], 0.0, 0.0, 0.0])}",
                f"hydro_origin = {{ xyz = {_toml_value(params['links'][own]['cob'])} }}",
            ]
            sources["quadratic_damping"] = (
                f"{src} arm_link_drag (MagicNumAlpha.jl:50-54, HydroCalc.jl:137-147): F = -c|v|v at the COB"
            )
        lines.append("[links." + body + ".sources]")
        lines += [f"{k} = {_toml_value(s)}" for k, s in sources.items()]
    return "\n".join(lines) + "\n"


def _J(c: Array) -> Array:
    """``|c|² I − c cᵀ``: a unit point mass's inertia about the origin [m²]."""
    return np.asarray(float(c @ c) * np.eye(3) - np.outer(c, c))


def _point_mass(m: float, r: Array) -> Array:
    """Spatial inertia [lin; ang] of a point mass ``m`` [kg] at ``r`` [m] (Fossen 2011, eq. 3.44)."""
    S = _skew(tuple(float(x) for x in r))
    out = np.zeros((6, 6))
    out[:3, :3] = m * np.eye(3)
    out[:3, 3:] = -m * S
    out[3:, :3] = m * S
    out[3:, 3:] = -m * S @ S
    return out


def _split(body: Body, weights: list[tuple[float, Array]], g: float, added_inertia: Any) -> Body:
    """``body`` (URDF mass M, com, inertia) as her weight's rigid body plus a point added mass."""
    W, c_w = _centroid(weights)
    m_w = W / g
    M = body.mass
    c_U = np.asarray(body.com, dtype=np.float64)
    m_a = M - m_w
    if m_a < 0.0:
        raise ModelError(
            [f"body {body.name!r}: her weights ({m_w:.4g} kg) exceed the URDF's mass ({M:.4g} kg)"]
        )
    c_a = (M * c_U - m_w * c_w) / m_a if m_a > 0.0 else np.zeros(3)
    I_origin = body.inertia.matrix() + M * _J(c_U)
    I_rb = I_origin - m_w * _J(c_w) - m_a * _J(c_a)  # about c_w (m_w J(c_w) is its parallel-axis term)
    R_h, o_h = body.hydro_transform()
    if not np.allclose(R_h, np.eye(3)):  # pragma: no cover - her hydro origins have no rotation
        raise ModelError([f"body {body.name!r}: a rotated hydro_origin is not supported here"])
    MA = _point_mass(m_a, c_a - o_h)
    MA[3:, 3:] += np.diag(np.asarray(added_inertia, dtype=np.float64))
    sources = dict(body.sources)
    sources["mass"] = "parameters.json: the sum of her weights on this body / g (her applied weights)"
    sources["com"] = "parameters.json: the centroid of her weights on this body"
    sources["inertia"] = (
        "blue_rov_hardware_fixedjaw.urdf <inertial> (her mass matrix, added mass lumped in) less the "
        "point added mass"
    )
    sources["added_mass"] = (
        "blue_rov_hardware_fixedjaw.urdf mass beyond her weights ('Actual + added'), as a point mass that "
        "keeps the URDF's first and second moments"
    )
    return replace(
        body,
        mass=m_w,
        com=tuple(float(x) for x in c_w),  # type: ignore[arg-type]
        inertia=Inertia.from_matrix(I_rb),
        added_mass=tuple(tuple(float(x) for x in row) for row in MA),
        sources=sources,
    )


def _tuple3(x: Array) -> tuple[float, float, float]:
    return (float(x[0]), float(x[1]), float(x[2]))


def _flu_to_frd(spec: ModelSpec) -> ModelSpec:
    """The base body turned 180° about its x axis: FLU (z up) → Fossen's FRD (z down).

    Vectors of the base frame map by ``R = diag(1, −1, −1)``, its inertia and 6 × 6 terms by
    congruence, its named frames and its child's joint origin by ``R T``. Diagonal damping is
    unchanged (each entry acts on one axis, whose sign flips on both sides). Local to this machine
    (a general FLU → FRD option of ``from_urdf`` is being added separately).
    """
    R = _FLIP
    T6 = np.zeros((6, 6))
    T6[:3, :3] = R
    T6[3:, 3:] = R
    R4 = np.eye(4)
    R4[:3, :3] = R
    base = spec.body(spec.base.body)
    if base.hydro_origin is not None:  # pragma: no cover - hers is at the origin
        raise ModelError(["the base body's hydro_origin must be its origin for the FLU → FRD turn"])

    def six(value: Any) -> Any:
        arr = np.asarray(value, dtype=np.float64)
        if arr.ndim == 1:
            return value
        return tuple(tuple(float(x) for x in row) for row in T6 @ arr @ T6)

    new_base = replace(
        base,
        com=_tuple3(R @ np.asarray(base.com)),
        cob=_tuple3(R @ np.asarray(base.cob)),
        inertia=Inertia.from_matrix(R @ base.inertia.matrix() @ R),
        added_mass=six(base.added_mass),
        linear_damping=six(base.linear_damping),
    )
    bodies = []
    for b in spec.bodies:
        if b.name == base.name:
            bodies.append(new_base)
        elif b.parent == base.name and b.joint is not None:
            xyz, rpy = _origin(R4 @ _transform(b.joint.xyz, b.joint.rpy))
            bodies.append(replace(b, joint=replace(b.joint, xyz=xyz, rpy=rpy)))
        else:
            bodies.append(b)
    frames = []
    for f in spec.frames:
        if f.body == base.name:
            xyz, rpy = _origin(R4 @ _transform(f.xyz, f.rpy))
            f = replace(f, xyz=xyz, rpy=rpy)
        frames.append(f)
    return replace(spec, bodies=tuple(bodies), frames=tuple(frames))


def _without_limits(body: Body) -> Body:
    """``body`` with no joint position limits.

    Her URDF's ``<limit lower upper>`` are in the logged axes' zero (``axis_e`` in [0, 6.2]), not in
    the model's (``axis_e − 3.07``), and her simulator never applied them (``parameters.json``,
    ``not_used_by_this_script``: "used only to generate random trajectories"). The effort and speed
    limits stay.
    """
    if body.joint is None:
        return body
    names = {f.name for f in fields(body.joint)}
    clear: dict[str, Any] = {k: None for k in ("lower", "upper") if k in names}
    return replace(body, joint=replace(body.joint, **clear)) if clear else body


def _frames_of(spec: ModelSpec) -> dict[str, Array]:
    out = {b.name: np.eye(4) for b in spec.bodies}
    for f in spec.frames:
        out[f.name] = _transform(f.xyz, f.rpy)
    return out


def build_model(
    pack: str | Path = DEFAULT_PACK,
    parameters: ParameterSet = "published",
    overrides: Mapping[str, float] | None = None,
    hydro_out: str | Path | None = None,
) -> ModelSpec:
    """The trial machine as a :class:`ModelSpec` (free base, NED/FRD), from the pack at ``pack``.

    Parameters
    ----------
    pack
        The Hinsdale 2023 pack (its ``model/`` is read).
    parameters
        ``published`` or ``as-applied`` (:data:`PARAMETER_SETS`).
    overrides
        ``path → value`` on :func:`trial_parameters` (``vehicle.cob[0]``, ``buoyancies.foamL.force``,
        ``vehicle.linear_damping[4]``, ``vehicle.added_inertia[1]``, ...), in her units and frames.
    hydro_out
        Where to keep the generated hydrodynamics file; None = a temporary file, removed.

    Raises
    ------
    ModelError
        A missing pack, an unknown parameter set or override path, or a model that fails its checks.
    """
    pack = Path(pack)
    urdf = pack / URDF
    if not urdf.is_file():
        raise ModelError([f"pack = {str(pack)!r}: no {URDF} there (the Hinsdale 2023 data pack)"])
    params = apply_overrides(trial_parameters(pack, parameters), overrides or {})
    bare = from_urdf(urdf, frame="frd")  # the link frames as written (FLU), to place her points
    frames = _frames_of(bare)
    text = hydro_toml(params, frames)
    if hydro_out is not None:
        Path(hydro_out).write_text(text, encoding="utf-8")
        spec = from_urdf(urdf, hydro=hydro_out, frame="frd")
    else:
        with tempfile.TemporaryDirectory() as tmp:
            hydro = Path(tmp) / "hinsdale_hydro.toml"
            hydro.write_text(text, encoding="utf-8")
            spec = from_urdf(urdf, hydro=hydro, frame="frd")
    groups = _groups(params, frames)
    g = params["water"]["g"]
    bodies = tuple(
        _split(
            _without_limits(b),
            groups[b.name]["weights"],
            g,
            params["vehicle"]["added_inertia"] if b.name == VEHICLE else (0.0, 0.0, 0.0),
        )
        for b in spec.bodies
    )
    spec = replace(
        spec,
        name="hinsdale-2023",
        description=(
            f"Hinsdale 2023 trials: BlueROV2 + Reach Alpha 5 (H. Kolano), {parameters} parameters, "
            "from the pack's URDF and parameters.json; NED/FRD (the URDF's FLU vehicle frame turned "
            "180 deg about x)"
        ),
        bodies=bodies,
        references=(
            "H. Kolano, UVMS-SysID-with-EAs, github.com/hkolano/UVMS-SysID-with-EAs @ "
            "18d9b2f5e9b687c535b6d69f70860fe6a9fff270 (MIT, Copyright (c) 2023 Hannah Kolano)",
        ),
    )
    return _flu_to_frd(spec)
