"""The dynamics backend of a model's tables: the general core, or the paper's closed-form planar model.

The compiled closed loop (:mod:`uvms.simulation.kernel`) asks a model for its forward
dynamics (4 times per RK4 step) and its task-space quantities (once per control sample) through
:func:`forward_dynamics` and :func:`task_space`. They have the signatures of the core's
:func:`~uvms.model.multibody.algorithms.forward_dynamics_aba` and
:func:`~uvms.model.multibody.algorithms.task_space` and route on ``info["backend"]``:

- :data:`CORE` (0): the core's recursive algorithms, for every machine;
- :data:`PLANAR` (1): the hand-written closed forms of the paper's planar system
  (:mod:`uvms.model.dynamics`, eq. 1; :mod:`uvms.model.task_space`, eq. 8;
  :mod:`uvms.model.kinematics`, eq. 2-3) on the parameter record ``info["planar"]``
  (:data:`uvms.model.plant.PARAMS`). They are the same physics term by term
  (``tests/model/test_multibody_planar.py``: equal to 1e-10) and about 6× faster.

:func:`~uvms.model.multibody.tables.compile_spec` sets the planar backend when
:func:`planar_record` maps the spec onto that record, which it does for ``paper-planar``, any
``from_planar_params(params)`` and any perturbation of them by
:func:`~uvms.scenario.general.perturbed_spec` (it scales masses, inertias, added mass and
damping, which stay in the record's form), and only for the exact drag integral
(``drag_points = 0``: the core's Gauss-Legendre rule and the planar midpoint rule differ).

The closed forms fill the body poses ``R`` and ``p`` of the work array (and nothing else of it), so
the core's :func:`~uvms.model.multibody.algorithms.frame_pose` after either function reads the
pose of any frame as after the core. The planar task space serves the task of the paper, rows
``(0, 1)`` (x, y) of its end-effector frame ``info["planar_tip"]``; any other frame or rows go to
the core. The current's vertical component has no effect on this plant in either backend (the
drag of the exact integral acts in the plane, and the plant's added mass and damping have no
heave terms), so the closed forms take ``(V_c,x, V_c,y)``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from uvms._jit import jit_borrowed, jit_inline
from uvms.model.dynamics import forward_dynamics_inline
from uvms.model.kinematics import Frames, frames_of
from uvms.model.multibody import algorithms as A
from uvms.model.plant import PARAMS, Vec5, plant, vec5
from uvms.model.task_space import null_projector_entry, task_space_parts
from uvms.models.spec import Body, ModelSpec, matrix6

__all__ = ["BACKENDS", "CORE", "PLANAR", "forward_dynamics", "planar_record", "poses", "task_space"]

Array = npt.NDArray[np.float64]
Table = Any
"""A structured array (or one record) of :mod:`uvms.model.multibody.tables`, read by field name."""

CORE, PLANAR = 0, 1
BACKENDS = {"core": CORE, "planar": PLANAR}
"""``info["backend"]`` by name."""


def _zero(x: Any) -> bool:
    return not np.any(np.asarray(x, dtype=np.float64) != 0.0)


def _plane_diagonal(value: Any) -> tuple[float, float, float] | None:
    """``(a_u, a_v, a_r)`` if the 6 × 6 (or 6-vector) ``value`` is ``diag(a_u, a_v, 0, 0, 0, a_r)``."""
    D = matrix6(value)
    if not _zero(D - np.diag(np.diag(D))) or not _zero(np.diag(D)[2:5]):
        return None
    return float(D[0, 0]), float(D[1, 1]), float(D[5, 5])


def _plane_vector(value: Any) -> tuple[float, float, float] | None:
    v = np.asarray(value, dtype=np.float64)
    if v.shape != (6,) or not _zero(v[2:5]):
        return None
    return float(v[0]), float(v[1]), float(v[5])


def _upright(b: Body) -> bool:
    """No products of inertia and the centre of mass on the body's x axis."""
    i = b.inertia
    return _zero((i.ixy, i.ixz, i.iyz)) and _zero(b.com[1:])


def planar_record(spec: ModelSpec) -> tuple[np.void | None, int, str]:
    """``(record, tip, why)``: the spec as the planar model's parameter record, or ``None`` and why not.

    The record (:data:`uvms.model.plant.PARAMS`) holds the numbers that
    :func:`~uvms.models.from_planar_params` writes into the spec, read back (the inverse of that
    map): the vehicle's mass, yaw inertia, added mass, linear and quadratic damping (surge, sway,
    yaw); the arm base; each link's length, mass, inertia about its centre of mass, centre of mass,
    added mass (axial, normal, rotational), drag factor ``k = ½ ρ C_d D`` [kg/m²] and joint friction.
    The spec must have that form exactly: a planar base and two z-axis revolute links in a chain,
    each link's added mass at mid-link and its drag cylinder along its x axis over its whole length,
    the next joint at its end, no heave, roll or pitch terms in the in-plane bodies' water terms and
    the exact drag integral (``drag_points = 0``). What the plane does not see is not read: the
    inertia about the x and y axes, weight and buoyancy (vertical forces), joint limits, thrusters.
    ``tip`` is the index of the frame at the end of link 2 (the paper's end-effector; −1 if the spec
    has none). ``why`` is empty when the record is given.
    """
    if spec.base.joint != "planar":
        return None, -1, f"the base is {spec.base.joint!r}, not planar"
    if spec.water.drag_points != 0:
        return None, -1, f"drag_points = {spec.water.drag_points}: the closed form is the exact integral (0)"
    if len(spec.bodies) != 3:
        return None, -1, f"{len(spec.bodies) - 1} links, not 2"
    vehicle, *links = spec.bodies
    P = np.zeros(1, PARAMS)[0]
    added = _plane_diagonal(vehicle.added_mass)
    linear = _plane_diagonal(vehicle.linear_damping)
    quadratic = _plane_vector(vehicle.quadratic_damping)
    hydro = vehicle.hydro_origin
    if (
        added is None
        or linear is None
        or quadratic is None
        or not _upright(vehicle)
        or vehicle.com[0] != 0.0
        or vehicle.cylinder is not None
        or (hydro is not None and not _zero((*hydro.xyz, *hydro.rpy)))
    ):
        return None, -1, f"body {vehicle.name!r}: not the planar model's vehicle"
    P["mass"] = vehicle.mass
    P["inertia_z"] = vehicle.inertia.izz
    P["added_x"], P["added_y"], P["added_z"] = added
    P["lin_x"], P["lin_y"], P["lin_z"] = linear
    P["quad_x"], P["quad_y"], P["quad_z"] = quadratic
    parent = vehicle.name
    for k, b in enumerate(links, start=1):
        j = b.joint
        c = b.cylinder
        h = b.hydro_origin
        am = _plane_diagonal(b.added_mass)
        if (
            b.parent != parent
            or j is None
            or j.type != "revolute"
            or tuple(j.axis) != (0.0, 0.0, 1.0)
            or not _zero((*j.rpy, j.xyz[2]))
            or am is None
            or not _upright(b)
            or not _zero(b.linear_damping)
            or not _zero(b.quadratic_damping)
            or c is None
            or tuple(c.axis) != (1.0, 0.0, 0.0)
            or not _zero(c.start)
            or h is None
            or tuple(h.xyz) != (0.5 * c.length, 0.0, 0.0)
            or not _zero(h.rpy)
        ):
            return None, -1, f"body {b.name!r}: not a link of the planar model"
        if k == 1:
            P["base_x"], P["base_y"] = j.xyz[0], j.xyz[1]
        elif tuple(j.xyz) != (P["length1"], 0.0, 0.0):
            return None, -1, f"body {b.name!r}: its joint is not at the end of link 1"
        P[f"length{k}"] = c.length
        P[f"mass{k}"] = b.mass
        P[f"inertia{k}"] = b.inertia.izz
        P[f"com{k}"] = b.com[0]
        P[f"added_axial{k}"], P[f"added_normal{k}"], P[f"added_inertia{k}"] = am
        P[f"drag{k}"] = 0.5 * spec.water.density * c.cd * c.diameter
        P[f"friction{k}"] = j.friction
        parent = b.name
    P["drag_points"] = 0
    tip = -1
    for k, f in enumerate(spec.frames, start=len(spec.bodies)):
        if f.body == links[1].name and tuple(f.xyz) == (P["length2"], 0.0, 0.0) and _zero(f.rpy):
            tip = k
            break
    return P, tip, ""


@jit_inline
def poses(work: Table, q: Vec5, f: Frames) -> None:
    """The planar bodies' axes ``R`` and origins ``p`` (earth frame) at ``q``, from its frames ``f``.

    What the planar backend's functions write into the work array (and all they write), so that
    :func:`~uvms.model.multibody.algorithms.frame_pose` reads any frame's pose after them.
    """
    c0, s0, c1, s1, c2, s2, rbx, rby, rjx, rjy = f
    _pose(work[0], c0, s0, q[0], q[1])
    _pose(work[1], c1, s1, q[0] + rbx, q[1] + rby)
    _pose(work[2], c2, s2, q[0] + rjx, q[1] + rjy)


@jit_inline
def _pose(w: Table, c: float, s: float, x: float, y: float) -> None:
    R = w["R"]
    R[0, 0] = c
    R[0, 1] = -s
    R[0, 2] = 0.0
    R[1, 0] = s
    R[1, 1] = c
    R[1, 2] = 0.0
    R[2, 0] = 0.0
    R[2, 1] = 0.0
    R[2, 2] = 1.0
    p = w["p"]
    p[0] = x
    p[1] = y
    p[2] = 0.0


@jit_borrowed
def forward_dynamics(
    info: Table,
    bodies: Table,
    work: Table,
    q: Array,
    v: Array,
    tau: Array,
    tau_ext: Array,
    current: Array,
    vdot: Array,
    M: Array,
) -> bool:
    """``v̇ = M⁻¹ (τ + τ_ext − n)`` into ``vdot`` by the model's backend; ``False`` if M is not PD.

    The arguments of :func:`~uvms.model.multibody.algorithms.forward_dynamics_aba`. The planar
    backend: eq. 1 in closed form (:func:`uvms.model.dynamics.forward_dynamics_inline`) at
    ``q = (x, y, ψ, θ1, θ2)``, ``v = (ẋ, ẏ, ψ̇, θ̇1, θ̇2)`` (the planar base's coordinates are the
    paper's) and the current ``(V_c,x, V_c,y)`` [m/s]; ``M`` is not used.
    """
    i0 = info[0]
    if i0["backend"] != PLANAR:
        return A.forward_dynamics_aba(info, bodies, work, q, v, tau, tau_ext, current, vdot, M)
    p = plant(i0["planar"])
    qv = vec5(q)
    f = frames_of(p, qv)
    poses(work, qv, f)
    ok, a = forward_dynamics_inline(p, f, vec5(v), vec5(tau), current[0], current[1], vec5(tau_ext))
    for i in range(5):
        vdot[i] = a[i]
    return ok


# Inlined into the kernel, its one caller: a call passes its 19 arrays field by field, and the paper's
# closed loop ran 12 % faster without it (docs/one-loop.md, "Speed, stop 38").
@jit_inline
def task_space(
    info: Table,
    bodies: Table,
    frames: Table,
    work: Table,
    q: Array,
    v: Array,
    current: Array,
    f: int,
    rows: Array,
    Lam: Array,
    N_mu: Array,
    J: Array,
    J_bar: Array,
    P_N: Array,
    M: Array,
    Y: Array,
    Aw: Array,
    n: Array,
    J6: Array,
    jdv: Array,
) -> bool:
    """The operational-space quantities of frame ``f``'s task rows, by the model's backend.

    The arguments and outputs of :func:`~uvms.model.multibody.algorithms.task_space`: ``Λ, N_μ,
    J, J̄, P_N``, and as there ``M``'s lower triangle the Cholesky factor ``L`` of the mass matrix
    (``M = L Lᵀ``), ``Y = M⁻¹ Jᵀ``, ``n`` the whole bias ``h + d`` [N, N m], ``J6`` the frame's
    6 × nv Jacobian and ``jdv`` its ``J̇ v`` (6). The planar backend (eq. 8,
    :func:`uvms.model.task_space.task_space_of`) serves frame ``info["planar_tip"]`` with rows
    ``(0, 1)``; ``Aw`` is not used there.
    """
    i0 = info[0]
    if i0["backend"] != PLANAR or f != i0["planar_tip"] or rows.shape[0] != 2 or rows[0] != 0 or rows[1] != 1:
        return A.task_space(
            info, bodies, frames, work, q, v, current, f, rows, Lam, N_mu, J, J_bar, P_N, M, Y, Aw, n, J6, jdv
        )
    p = plant(i0["planar"])
    qv = vec5(q)
    fr = frames_of(p, qv)
    poses(work, qv, fr)
    ok, Lv, Nv, Jv, Bv, R, h, d, Yv, jd = task_space_parts(p, fr, vec5(v), current[0], current[1])
    if not ok:
        return False
    i0r, r01, r02, r03, r04, i1r, r12, r13, r14, i2r, r23, r24, i3r, r34, i4r = R
    L = (  # M = Rᵀ R (diagonal stored as reciprocals): L = Rᵀ, lower triangle
        (1.0 / i0r, 0.0, 0.0, 0.0, 0.0),
        (r01, 1.0 / i1r, 0.0, 0.0, 0.0),
        (r02, r12, 1.0 / i2r, 0.0, 0.0),
        (r03, r13, r23, 1.0 / i3r, 0.0),
        (r04, r14, r24, r34, 1.0 / i4r),
    )
    for i in range(5):
        for j in range(i + 1):
            M[i, j] = L[i][j]
    y0, y1 = Yv  # the columns of M⁻¹ Jᵀ, from the task space's own solves
    jdv[0], jdv[1] = jd
    for r in range(2, 6):
        jdv[r] = 0.0
    for k in range(5):
        n[k] = h[k] + d[k]
        Y[k, 0] = y0[k]
        Y[k, 1] = y1[k]
        J[0, k] = Jv[k]
        J[1, k] = Jv[5 + k]
        J6[0, k] = Jv[k]
        J6[1, k] = Jv[5 + k]
        J6[2, k] = 0.0
        J6[3, k] = 0.0
        J6[4, k] = 0.0
        J6[5, k] = 0.0 if k < 2 else 1.0  # ω_z: ψ̇ + θ̇1 + θ̇2
        J_bar[k, 0] = Bv[2 * k]
        J_bar[k, 1] = Bv[2 * k + 1]
    Lam[0, 0] = Lv[0]
    Lam[0, 1] = Lv[1]
    Lam[1, 0] = Lv[2]
    Lam[1, 1] = Lv[3]
    N_mu[0] = Nv[0]
    N_mu[1] = Nv[1]
    for i in range(5):
        for j in range(5):
            P_N[i, j] = null_projector_entry(Jv, Bv, i, j)
    return True
