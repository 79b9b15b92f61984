"""The compiled tables of a multibody model: NumPy structured arrays read by field name.

A :class:`~uvms.models.ModelSpec` becomes three arrays whose dtypes do not depend on the model's
size, so the compiled algorithms are compiled once for every model:

- ``info`` (one record, :data:`INFO`): sizes, the base joint, the water, the Gauss-Legendre rule,
  the dynamics backend (:mod:`uvms.model.multibody.backend`) and its parameter record;
- ``bodies`` (one record per body, base first, :data:`BODY`): joint, inertias, water terms;
- ``frames`` (one record per frame, bodies first, :data:`FRAME`): its body and pose in it.

The work array (:data:`WORK`, one record per body) holds what one state's kinematics gives (the
poses, velocities, accelerations and forces of every body); it is filled once per state and read
by every algorithm after that.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from uvms.model.multibody.backend import BACKENDS, CORE, PLANAR, planar_record
from uvms.model.plant import PARAMS
from uvms.models.spec import ModelSpec, matrix6, rpy_matrix

__all__ = ["BASE_CODE", "BODY", "FRAME", "INFO", "MAX_DRAG_POINTS", "WORK", "Tables", "compile_spec"]

Array = npt.NDArray[np.float64]

MAX_DRAG_POINTS = 16
BASE_CODE = {"free": 0, "planar": 1, "fixed": 2}
"""``info["base"]``: 0 free (6 DOF), 1 planar (x, y, ψ), 2 fixed."""
JOINT_BASE, JOINT_REVOLUTE, JOINT_PRISMATIC = 0, 1, 2

INFO = np.dtype(
    [
        ("nb", np.int64),  # bodies
        ("nq", np.int64),
        ("nv", np.int64),
        ("base", np.int64),  # BASE_CODE
        ("nv_base", np.int64),  # 6, 3 or 0
        ("nq_base", np.int64),  # 7, 3 or 0
        ("gravity", np.float64),  # m/s^2
        ("density", np.float64),  # kg/m^3
        ("drag_points", np.int64),  # 0 = exact (planar)
        ("gl_s", np.float64, (MAX_DRAG_POINTS,)),  # Gauss-Legendre nodes on [0, 1]
        ("gl_w", np.float64, (MAX_DRAG_POINTS,)),  # and weights (sum 1)
        ("backend", np.int64),  # uvms.model.multibody.backend: 0 the core, 1 the planar closed forms
        ("planar", PARAMS),  # the planar backend's parameter record (uvms.model.plant)
        ("planar_tip", np.int64),  # the frame its task space serves (-1: none)
    ]
)

BODY = np.dtype(
    [
        ("parent", np.int64),  # -1 for the base
        ("joint", np.int64),  # JOINT_*
        ("qi", np.int64),  # index of the joint coordinate in q
        ("vi", np.int64),  # index of the first velocity coordinate in v
        ("axis", np.float64, (3,)),  # joint axis, child frame
        ("Ro", np.float64, (3, 3)),  # joint origin: child axes in the parent frame at q = 0
        ("po", np.float64, (3,)),  # joint origin position in the parent frame [m]
        ("friction", np.float64),  # viscous joint friction
        ("RB", np.float64, (6, 6)),  # rigid-body inertia at the body origin
        ("MA", np.float64, (6, 6)),  # added mass at the body origin
        ("I", np.float64, (6, 6)),  # RB + MA
        ("added", np.int64),  # 1 if MA != 0
        ("weight", np.float64),  # m g [N]
        ("com", np.float64, (3,)),
        ("buoyancy", np.float64),  # rho g V [N]
        ("cob", np.float64, (3,)),
        ("damped", np.int64),  # 1 if any damping
        ("Rh", np.float64, (3, 3)),  # hydrodynamic frame in the body frame
        ("ph", np.float64, (3,)),
        ("Dl", np.float64, (6, 6)),  # linear damping at the hydrodynamic frame
        ("diagonal", np.int64),  # 1 if Dl is diagonal
        ("Dq", np.float64, (6,)),  # quadratic damping at the hydrodynamic frame
        ("cyl", np.int64),  # 1 if a drag cylinder
        ("cs", np.float64, (3,)),  # cylinder start, body frame [m]
        ("ce", np.float64, (3,)),  # cylinder axis (unit)
        ("cl", np.float64),  # cylinder length [m]
        ("ck", np.float64),  # 1/2 rho C_d D [kg/m^2]
    ]
)

FRAME = np.dtype([("body", np.int64), ("R", np.float64, (3, 3)), ("p", np.float64, (3,))])

WORK = np.dtype(
    [
        ("R", np.float64, (3, 3)),  # body axes in the earth frame
        ("p", np.float64, (3,)),  # body origin in the earth frame [m]
        ("Rp", np.float64, (3, 3)),  # body axes in the parent's frame
        ("pp", np.float64, (3,)),  # body origin in the parent's frame
        ("v", np.float64, (6,)),  # spatial velocity, body coordinates
        ("a", np.float64, (6,)),  # spatial acceleration, body coordinates
        ("c", np.float64, (6,)),  # the joint's velocity-product acceleration v × S q̇ (Ṡ q̇ at the base)
        ("pb", np.float64, (6,)),  # the body's own bias force (all but I a)
        ("f", np.float64, (6,)),  # force transmitted to the parent, body coordinates
        ("U", np.float64, (6,)),  # ABA: I^A S
        ("D", np.float64),  # ABA: Sᵀ I^A S
        ("u", np.float64),  # ABA: τ − Sᵀ p^A
        ("Ic", np.float64, (6, 6)),  # composite inertia
    ]
)


@dataclass(frozen=True)
class Tables:
    """The compiled form of a model: the three tables and the frame names."""

    info: np.ndarray
    bodies: np.ndarray
    frames: np.ndarray
    frame_index: dict[str, int]


def _gauss_legendre(n: int) -> tuple[Array, Array]:
    s = np.zeros(MAX_DRAG_POINTS)
    w = np.zeros(MAX_DRAG_POINTS)
    if n > 0:
        x, wx = np.polynomial.legendre.leggauss(n)
        s[:n] = 0.5 * (x + 1.0)
        w[:n] = 0.5 * wx
    return s, w


def compile_spec(spec: ModelSpec, backend: str = "auto") -> Tables:
    """The tables of ``spec`` (bodies in chain order, base first).

    ``backend`` (:mod:`uvms.model.multibody.backend`): ``"auto"`` takes the paper's closed-form
    planar model where the spec is that plant (:func:`~uvms.model.multibody.backend.planar_record`)
    and the general core elsewhere; ``"core"`` always the core; ``"planar"`` the closed forms, or a
    ``ValueError`` naming why the spec is not that plant.
    """
    if backend not in ("auto", *BACKENDS):
        raise ValueError(f"backend = {backend!r}: must be one of auto, {', '.join(BACKENDS)}")
    base = spec.base.joint
    nv_base, nq_base = {"free": (6, 7), "planar": (3, 3), "fixed": (0, 0)}[base]
    nb = len(spec.bodies)
    info = np.zeros(1, INFO)
    i0 = info[0]
    i0["nb"] = nb
    i0["nq"] = nq_base + nb - 1
    i0["nv"] = nv_base + nb - 1
    i0["base"] = BASE_CODE[base]
    i0["nv_base"] = nv_base
    i0["nq_base"] = nq_base
    i0["gravity"] = spec.water.gravity
    i0["density"] = spec.water.density
    i0["drag_points"] = spec.water.drag_points
    i0["gl_s"], i0["gl_w"] = _gauss_legendre(spec.water.drag_points)
    i0["backend"] = CORE
    i0["planar_tip"] = -1
    if backend != "core":
        record, tip, why = planar_record(spec)
        if record is not None:
            i0["backend"] = PLANAR
            i0["planar"] = record
            i0["planar_tip"] = tip
        elif backend == "planar":
            raise ValueError(
                f"backend = 'planar': model {spec.name!r} is not the paper's planar plant: {why}"
            )

    rho, g = spec.water.density, spec.water.gravity
    bodies = np.zeros(nb, BODY)
    index = {b.name: k for k, b in enumerate(spec.bodies)}
    for k, b in enumerate(spec.bodies):
        r = bodies[k]
        r["parent"] = -1 if b.parent is None else index[b.parent]
        if b.joint is None:
            r["joint"] = JOINT_BASE
            r["Ro"] = np.eye(3)
            r["qi"] = 0
            r["vi"] = 0
        else:
            r["joint"] = JOINT_REVOLUTE if b.joint.type == "revolute" else JOINT_PRISMATIC
            r["axis"] = b.joint.axis
            r["Ro"] = rpy_matrix(b.joint.rpy)
            r["po"] = b.joint.xyz
            r["friction"] = b.joint.friction
            r["qi"] = nq_base + k - 1
            r["vi"] = nv_base + k - 1
        RB = b.spatial_inertia()
        MA = b.added_mass_matrix()
        MA = 0.5 * (MA + MA.T)
        r["RB"] = RB
        r["MA"] = MA
        r["I"] = RB + MA
        r["added"] = int(bool(np.any(MA != 0.0)))
        r["weight"] = b.mass * g
        r["com"] = b.com
        r["buoyancy"] = rho * g * b.volume
        r["cob"] = b.cob
        Rh, ph = b.hydro_transform()
        r["Rh"] = Rh
        r["ph"] = ph
        r["Dl"] = matrix6(b.linear_damping)
        r["diagonal"] = int(bool(np.all(r["Dl"] == np.diag(np.diag(r["Dl"])))))
        r["Dq"] = b.quadratic_damping
        r["damped"] = int(bool(np.any(r["Dl"] != 0.0) or np.any(r["Dq"] != 0.0)))
        if b.cylinder is not None and rho > 0.0:
            c = b.cylinder
            r["cyl"] = 1
            r["cs"] = c.start
            r["ce"] = c.axis
            r["cl"] = c.length
            r["ck"] = 0.5 * rho * c.cd * c.diameter
    names = spec.frame_names()
    frames = np.zeros(len(names), FRAME)
    for k in range(nb):
        frames[k]["body"] = k
        frames[k]["R"] = np.eye(3)
    for k, f in enumerate(spec.frames, start=nb):
        frames[k]["body"] = index[f.body]
        frames[k]["R"] = rpy_matrix(f.rpy)
        frames[k]["p"] = f.xyz
    for arr in (info, bodies, frames):
        arr.setflags(write=False)
    return Tables(info, bodies, frames, {n: k for k, n in enumerate(names)})


def work_array(tables: Tables) -> np.ndarray:
    """A fresh work array for ``tables`` (one :data:`WORK` record per body)."""
    return np.zeros(int(tables.info[0]["nb"]), WORK)
