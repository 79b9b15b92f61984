"""The description of a machine as data: bodies, joints, frames and the water's terms.

A :class:`ModelSpec` is a base body (the vehicle) and a serial chain of links, in Fossen's
conventions: the earth frame is NED and gravity acts along +z; body frames are forward-right-down
(an arm link's frame is its URDF link frame); 6-vectors and 6 × 6 matrices are ordered
[linear; angular]. Hydrodynamic coefficients are non-negative magnitudes (``added_mass`` holds
Fossen's ``M_A = -[X_u̇ ...]``, ``linear_damping`` ``-[X_u ...]``, ``quadratic_damping``
``-[X_u|u| ...]``).

Every object is frozen and checks itself when it is made: each problem is reported with the
body or field it belongs to, the value and the rule (:class:`ModelError` holds them all, one per
line), before any computation uses the model. The TOML model file (``docs/model-files.md``, made
from these classes' field docstrings) is this structure written out; :mod:`uvms.models.files` reads it.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from typing import Annotated, Any, Literal

import numpy as np
import numpy.typing as npt
from pydantic import ConfigDict, Field

__all__ = [
    "BASE_JOINTS",
    "THRUSTER_DOFS",
    "Base",
    "Body",
    "Cylinder",
    "Frame",
    "Inertia",
    "Joint",
    "ModelError",
    "ModelSpec",
    "Origin",
    "ThrustCurve",
    "Thruster",
    "Water",
    "lump",
    "matrix6",
    "rpy_matrix",
]

Array = npt.NDArray[np.float64]
Num = Annotated[float, Field(strict=True, allow_inf_nan=False)]
Pos = Annotated[float, Field(strict=True, allow_inf_nan=False, gt=0)]
NonNeg = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=0)]
Int = Annotated[int, Field(strict=True)]
Vec3 = tuple[Num, Num, Num]
Six = tuple[Num, ...] | tuple[tuple[Num, ...], ...]
"""Six numbers (a diagonal) or a 6 × 6 nested list."""

BASE_JOINTS = ("free", "planar", "fixed")
"""How the base body moves: 6-DOF, in the horizontal plane (x, y, ψ), or not at all."""

_FORBID = ConfigDict(extra="forbid")
_UNIT_TOL = 1e-9
"""How far from 1 the norm of a unit axis may be."""


class ModelError(ValueError):
    """A model that cannot be used; ``messages`` holds one line per problem."""

    def __init__(self, messages: Sequence[str]) -> None:
        self.messages: list[str] = list(messages)
        super().__init__("\n".join(self.messages))

    def __reduce__(self) -> tuple[type[ModelError], tuple[list[str]]]:
        """Pickle with the messages (a worker process's error arrives whole, not split into letters)."""
        return (type(self), (self.messages,))


def _fmt(value: Any) -> str:
    if isinstance(value, tuple):
        return "[" + ", ".join(_fmt(v) for v in value) + "]"
    if isinstance(value, float):
        return repr(value)
    return repr(value)


class _Problems:
    """Collects the problems of one object: ``where.field = value: rule``."""

    def __init__(self, where: str) -> None:
        self.where = where
        self.items: list[str] = []

    def add(self, name: str, value: Any, rule: str) -> None:
        self.items.append(f"{self.where}.{name} = {_fmt(value)}: {rule}")

    def finite(self, name: str, value: Any, *, ge: float | None = None, gt: float | None = None) -> bool:
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            self.add(name, value, "must be a finite number")
            return False
        if gt is not None and not value > gt:
            self.add(name, value, f"must be > {gt:g}" + (" (it is negative)" if value < 0 else ""))
            return False
        if ge is not None and not value >= ge:
            self.add(name, value, f"must be >= {ge:g}" + (" (it is negative)" if value < 0 else ""))
            return False
        return True

    def vector(self, name: str, value: Any, size: int, *, ge: float | None = None) -> bool:
        if not isinstance(value, tuple) or len(value) != size:
            self.add(name, value, f"must be {size} numbers")
            return False
        return all([self.finite(f"{name}[{i}]", v, ge=ge) for i, v in enumerate(value)])  # noqa: C419 - report every entry

    def unit(self, name: str, value: Any) -> bool:
        if not self.vector(name, value, 3):
            return False
        norm = math.sqrt(sum(v * v for v in value))
        if norm == 0.0:
            self.add(name, value, "must be a unit vector, not zero")
            return False
        if abs(norm - 1.0) > _UNIT_TOL:
            self.add(name, value, f"must be a unit vector (its norm is {norm:.12g})")
            return False
        return True

    def raise_if_any(self) -> None:
        if self.items:
            raise ModelError(self.items)


def _tuple(value: Any) -> Any:
    """Lists (nested) → tuples, so that frozen objects compare and hash by value."""
    if isinstance(value, list | tuple | np.ndarray):
        return tuple(_tuple(v) for v in value)
    if isinstance(value, np.floating | np.integer):
        return value.item()
    return value


def _tuples(obj: Any, *names: str) -> None:
    for name in names:
        object.__setattr__(obj, name, _tuple(getattr(obj, name)))


def matrix6(value: Six) -> Array:
    """A 6-vector (the diagonal) or a 6 × 6 nested sequence, as a 6 × 6 array."""
    arr = np.asarray(value, dtype=np.float64)
    return np.diag(arr) if arr.ndim == 1 else arr


def rpy_matrix(rpy: Sequence[float]) -> Array:
    """URDF's roll-pitch-yaw: ``R = Rz(yaw) Ry(pitch) Rx(roll)`` (child axes in the parent's)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


@dataclass(frozen=True)
class Water:
    """The water: density, gravity and how finely the cylinder drag is integrated."""

    __pydantic_config__ = _FORBID

    density: NonNeg = 1000.0
    """Water density ρ [kg/m³]; 1025 for sea water, 0 for vacuum."""
    gravity: NonNeg = 9.81
    """Gravitational acceleration g [m/s²], along +z (NED, down)."""
    drag_points: Int = 4
    """Gauss-Legendre points of the strip-theory cylinder drag along each cylinder; 0 = the exact
    closed form, which needs a planar model (a cylinder's normal velocity then keeps one direction)."""

    def __post_init__(self) -> None:
        _tuples(self, "density", "gravity")
        p = _Problems("water")
        p.finite("density", self.density, ge=0.0)
        p.finite("gravity", self.gravity, ge=0.0)
        if isinstance(self.drag_points, bool) or not isinstance(self.drag_points, int):
            p.add("drag_points", self.drag_points, "must be an integer from 0 to 16")
        elif not 0 <= self.drag_points <= 16:
            p.add("drag_points", self.drag_points, "must be an integer from 0 to 16 (0 = exact, planar)")
        p.raise_if_any()


@dataclass(frozen=True)
class Base:
    """How the base body (the vehicle) is joined to the earth."""

    __pydantic_config__ = _FORBID

    body: str
    """Name of the base body."""
    joint: Literal["free", "planar", "fixed"] = "free"
    """``free``: q = [x, y, z, qw, qx, qy, qz], v = ν = [u, v, w, p, q, r] (body frame);
    ``planar``: q = [x, y, ψ], v = q̇; ``fixed``: no coordinates."""

    def __post_init__(self) -> None:
        if self.joint not in BASE_JOINTS:
            raise ModelError([f"base.joint = {self.joint!r}: must be one of {', '.join(BASE_JOINTS)}"])


@dataclass(frozen=True)
class Inertia:
    """Inertia about the centre of mass, in the body's axes [kg m²]."""

    __pydantic_config__ = _FORBID

    ixx: Num
    """I_xx [kg m²]."""
    iyy: Num
    """I_yy [kg m²]."""
    izz: Num
    """I_zz [kg m²]."""
    ixy: Num = 0.0
    """I_xy [kg m²] (URDF's sign: the matrix holds +ixy)."""
    ixz: Num = 0.0
    """I_xz [kg m²]."""
    iyz: Num = 0.0
    """I_yz [kg m²]."""

    def __post_init__(self) -> None:
        _tuples(self, "ixx", "iyy", "izz", "ixy", "ixz", "iyz")  # NumPy scalars → plain floats

    def matrix(self) -> Array:
        """The symmetric 3 × 3 inertia matrix [kg m²]."""
        return np.array(
            [[self.ixx, self.ixy, self.ixz], [self.ixy, self.iyy, self.iyz], [self.ixz, self.iyz, self.izz]]
        )

    @classmethod
    def from_matrix(cls, I: Array) -> Inertia:  # noqa: E741 - the inertia's symbol
        """The inverse of :meth:`matrix`: a symmetric 3 × 3 inertia [kg m²] (its upper triangle read)."""
        return cls(
            ixx=float(I[0, 0]),
            iyy=float(I[1, 1]),
            izz=float(I[2, 2]),
            ixy=float(I[0, 1]),
            ixz=float(I[0, 2]),
            iyz=float(I[1, 2]),
        )


def lump(m1: float, c1: Array, I1: Array, m2: float, c2: Array, I2: Array) -> tuple[float, Array, Array]:
    """Two rigid bodies as one: mass [kg], centre of mass [m] and inertia about it [kg m²].

    Each body's inertia ``I_k`` is about its own centre of mass ``c_k``; the parallel-axis theorem
    moves it to the common one, ``I = Σ I_k + m_k (|d_k|² I₃ − d_k d_kᵀ)``, ``d_k = c_k − c``
    (a point mass is a body with ``I_k = 0``).
    """
    m = m1 + m2
    if m == 0.0:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    c = (m1 * c1 + m2 * c2) / m
    out = np.zeros((3, 3))
    for mk, ck, Ik in ((m1, c1, I1), (m2, c2, I2)):
        d = ck - c
        out += Ik + mk * (d @ d * np.eye(3) - np.outer(d, d))
    return m, c, out


@dataclass(frozen=True)
class Origin:
    """A frame in another one: position ``xyz`` [m] and URDF roll-pitch-yaw ``rpy`` [rad]."""

    __pydantic_config__ = _FORBID

    xyz: Vec3 = (0.0, 0.0, 0.0)
    """Position [m]."""
    rpy: Vec3 = (0.0, 0.0, 0.0)
    """Orientation, URDF roll-pitch-yaw ``R = Rz(yaw) Ry(pitch) Rx(roll)`` [rad]."""

    def __post_init__(self) -> None:
        _tuples(self, "xyz", "rpy")


@dataclass(frozen=True)
class Joint:
    """The joint that carries a body on its parent (URDF's ``<joint>``)."""

    __pydantic_config__ = _FORBID

    type: Literal["revolute", "prismatic"]
    """``revolute`` (q in rad) or ``prismatic`` (q in m)."""
    axis: Vec3 = (0.0, 0.0, 1.0)
    """Unit axis in the child's frame."""
    xyz: Vec3 = (0.0, 0.0, 0.0)
    """Position of the child frame in the parent's frame at q = 0 [m]."""
    rpy: Vec3 = (0.0, 0.0, 0.0)
    """Orientation of the child frame in the parent's frame at q = 0 (URDF rpy) [rad]."""
    friction: NonNeg = 0.0
    """Viscous friction [N m s/rad, or N s/m for a prismatic joint]."""
    effort: Pos | None = None
    """The actuator's torque (or force) limit [N m, or N for a prismatic joint], URDF's
    ``<limit effort>``; None = unlimited."""
    velocity: Pos | None = None
    """The actuator's rated speed [rad/s, or m/s for a prismatic joint], URDF's ``<limit velocity>``;
    None = not rated. The plant does not limit the speed (its torque-speed curve is not modelled);
    a run reports how far its joints exceed it (``max_joint_speed_ratio``, ``overspeed_share``)."""
    lower: Num | None = None
    """The lowest position [rad, or m for a prismatic joint], URDF's ``<limit lower>``; None = unlimited.
    The plant does not stop a joint at its limits; a replay refuses a trajectory beyond them."""
    upper: Num | None = None
    """The highest position [rad or m], URDF's ``<limit upper>``; None = unlimited; above ``lower``."""

    def __post_init__(self) -> None:
        _tuples(self, "axis", "xyz", "rpy", "friction", "effort", "velocity", "lower", "upper")


@dataclass(frozen=True)
class Cylinder:
    """A slender cylinder on a body for strip-theory cross-flow drag (axial drag neglected).

    The drag per unit length at a point of the axis is ``-½ ρ C_d D |v_n| v_n``, with ``v_n`` the
    part of the water-relative velocity normal to the axis (Fossen 2011, §6.6, cross-flow drag).
    """

    __pydantic_config__ = _FORBID

    length: Pos
    """Length [m]."""
    diameter: Pos
    """Diameter D [m]."""
    cd: NonNeg
    """Cross-flow drag coefficient C_d [-]."""
    start: Vec3 = (0.0, 0.0, 0.0)
    """One end of the axis, in the body frame [m]."""
    axis: Vec3 = (1.0, 0.0, 0.0)
    """Unit direction from ``start`` along the cylinder, in the body frame."""

    def __post_init__(self) -> None:
        _tuples(self, "start", "axis", "length", "diameter", "cd")


@dataclass(frozen=True)
class Body:
    """One rigid body with its water terms; every non-base body hangs from a ``parent`` by a ``joint``."""

    __pydantic_config__ = _FORBID

    name: str
    """Name of the body (unique among bodies and frames; a frame of its own)."""
    mass: Pos
    """Rigid-body mass m [kg]."""
    inertia: Inertia
    """Inertia about the centre of mass, body axes [kg m²]."""
    com: Vec3 = (0.0, 0.0, 0.0)
    """Centre of mass r_g in the body frame [m]."""
    parent: str | None = None
    """Name of the parent body (None for the base)."""
    joint: Joint | None = None
    """The joint to the parent (None for the base)."""
    added_mass: Six = (0.0,) * 6
    """Added mass M_A [kg, kg m, kg m²]: 6 numbers (diagonal) or 6 × 6, symmetric PSD, at ``hydro_origin``."""
    linear_damping: Six = (0.0,) * 6
    """Linear damping D_l [N s/m, N m s/rad]: 6 numbers (diagonal) or 6 × 6, at ``hydro_origin``."""
    quadratic_damping: tuple[NonNeg, ...] = (0.0,) * 6
    """Quadratic damping d_q [N s²/m², N m s²/rad²]: D_q = diag(d_q,i |ν_r,i|) on the relative velocity,
    at ``hydro_origin``."""
    volume: NonNeg = 0.0
    """Displaced volume V [m³]; buoyancy ρ g V acts up (-z) at ``cob``."""
    cob: Vec3 = (0.0, 0.0, 0.0)
    """Centre of buoyancy r_b in the body frame [m]."""
    hydro_origin: Origin | None = None
    """The frame (in the body frame) in which ``added_mass`` and the damping are given; None = body frame."""
    cylinder: Cylinder | None = None
    """Strip-theory cross-flow drag of a cylinder on this body, or None."""
    sources: Mapping[str, str] = field(default_factory=dict)
    """Field name → citation of its value."""

    def __post_init__(self) -> None:
        _tuples(self, "mass", "com", "added_mass", "linear_damping", "quadratic_damping", "volume", "cob")
        object.__setattr__(self, "sources", dict(self.sources))
        p = _Problems(f"body {self.name!r}")
        if not isinstance(self.name, str) or not self.name:
            p.add("name", self.name, "must be a non-empty string")
        p.finite("mass", self.mass, gt=0.0)
        p.vector("com", self.com, 3)
        p.vector("cob", self.cob, 3)
        p.finite("volume", self.volume, ge=0.0)
        p.vector("quadratic_damping", self.quadratic_damping, 6, ge=0.0)
        _check_inertia(p, self.inertia)
        _check_six(p, "added_mass", self.added_mass, psd=True)
        _check_six(p, "linear_damping", self.linear_damping, psd=False)
        if self.hydro_origin is not None:
            p.vector("hydro_origin.xyz", self.hydro_origin.xyz, 3)
            p.vector("hydro_origin.rpy", self.hydro_origin.rpy, 3)
        if self.joint is not None:
            j = self.joint
            p.unit("joint.axis", j.axis)
            p.vector("joint.xyz", j.xyz, 3)
            p.vector("joint.rpy", j.rpy, 3)
            p.finite("joint.friction", j.friction, ge=0.0)
            if j.effort is not None:
                p.finite("joint.effort", j.effort, gt=0.0)
            if j.velocity is not None:
                p.finite("joint.velocity", j.velocity, gt=0.0)
            lo_ok = j.lower is None or p.finite("joint.lower", j.lower)
            hi_ok = j.upper is None or p.finite("joint.upper", j.upper)
            if lo_ok and hi_ok and j.lower is not None and j.upper is not None and not j.lower < j.upper:
                p.add("joint.upper", j.upper, f"must be above joint.lower = {_fmt(j.lower)}")
            kind: str = j.type  # typed, but built from a dict without pydantic it may be anything
            if kind not in ("revolute", "prismatic"):
                p.add("joint.type", j.type, "must be revolute or prismatic")
        if self.cylinder is not None:
            c = self.cylinder
            p.finite("cylinder.length", c.length, gt=0.0)
            p.finite("cylinder.diameter", c.diameter, gt=0.0)
            p.finite("cylinder.cd", c.cd, ge=0.0)
            p.vector("cylinder.start", c.start, 3)
            p.unit("cylinder.axis", c.axis)
        for key, value in self.sources.items():
            if not isinstance(value, str):  # pragma: no cover - refused by the schema first
                p.add(f"sources.{key}", value, "must be a citation string")  # type: ignore[unreachable]
        p.raise_if_any()

    def spatial_inertia(self) -> Array:
        """Rigid-body inertia M_RB at the body origin (Fossen 2011, eq. 3.44), 6 × 6 [lin; ang]."""
        m = self.mass
        S = _skew(self.com)
        out = np.zeros((6, 6))
        out[:3, :3] = m * np.eye(3)
        out[:3, 3:] = -m * S
        out[3:, :3] = m * S
        out[3:, 3:] = self.inertia.matrix() - m * S @ S
        return out

    def hydro_transform(self) -> tuple[Array, Array]:
        """``(R, p)``: the hydrodynamic frame's axes and origin in the body frame."""
        if self.hydro_origin is None:
            return np.eye(3), np.zeros(3)
        return rpy_matrix(self.hydro_origin.rpy), np.array(self.hydro_origin.xyz, dtype=np.float64)

    def added_mass_matrix(self) -> Array:
        """Added mass M_A at the body origin in body axes (moved from ``hydro_origin``), 6 × 6."""
        X = motion_transform(*self.hydro_transform())
        return X.T @ matrix6(self.added_mass) @ X


def motion_transform(R: Array, p: Sequence[float] | Array) -> Array:
    """The 6 × 6 map of a motion [v; ω] at a frame to the child frame with axes R at position p."""
    X = np.zeros((6, 6))
    X[:3, :3] = R.T
    X[:3, 3:] = -R.T @ _skew(tuple(float(x) for x in p))
    X[3:, 3:] = R.T
    return X


def _skew(v: Sequence[float]) -> Array:
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def _check_inertia(p: _Problems, inertia: Inertia) -> None:
    values = [getattr(inertia, f.name) for f in fields(inertia)]
    if not all([p.finite(f"inertia.{f.name}", v) for f, v in zip(fields(inertia), values, strict=True)]):  # noqa: C419
        return
    eig = np.linalg.eigvalsh(inertia.matrix())
    if eig[0] <= 0.0:
        p.add(
            "inertia",
            _tuple(values),
            f"must be symmetric positive definite (eigenvalues {_fmt(_tuple(eig))})",
        )
        return
    a, b, c = eig
    if a + b < c * (1.0 - 1e-12):
        p.add(
            "inertia",
            _tuple(values),
            f"breaks the triangle inequality of a rigid body (principal moments {_fmt(_tuple(eig))}: "
            "each must be at most the sum of the other two)",
        )


def _check_six(p: _Problems, name: str, value: Any, psd: bool) -> None:
    shape = np.shape(value) if isinstance(value, tuple) else ()
    if shape not in ((6,), (6, 6)):
        p.add(name, value, "must be 6 numbers (a diagonal) or a 6 × 6 nested list")
        return
    flat = np.asarray(value, dtype=np.float64).ravel()
    if not np.all(np.isfinite(flat)):
        p.add(name, value, "every entry must be a finite number")
        return
    A = matrix6(value)
    if shape == (6,) and np.any(flat < 0.0):
        p.add(name, value, "must be >= 0 (magnitudes, Fossen's -X_u̇ ...)")
        return
    if not np.allclose(A, A.T, rtol=1e-12, atol=1e-12 * max(1.0, float(np.abs(A).max()))):
        p.add(name, value, "must be symmetric")
        return
    if psd:
        eig = np.linalg.eigvalsh(A)
        if eig[0] < -1e-12 * max(1.0, float(eig[-1])):
            p.add(name, value, f"must be positive semi-definite (smallest eigenvalue {eig[0]:.6g})")
    elif np.any(np.diag(A) < 0.0):
        p.add(name, value, "must have a non-negative diagonal (magnitudes)")


@dataclass(frozen=True)
class Frame:
    """A named frame fixed to a body (an end-effector, a sensor)."""

    __pydantic_config__ = _FORBID

    name: str
    """Name of the frame (unique among bodies and frames)."""
    body: str
    """The body it is fixed to."""
    xyz: Vec3 = (0.0, 0.0, 0.0)
    """Origin in the body frame [m]."""
    rpy: Vec3 = (0.0, 0.0, 0.0)
    """Orientation in the body frame (URDF rpy) [rad]."""

    def __post_init__(self) -> None:
        _tuples(self, "xyz", "rpy")
        p = _Problems(f"frame {self.name!r}")
        p.vector("xyz", self.xyz, 3)
        p.vector("rpy", self.rpy, 3)
        p.raise_if_any()


THRUSTER_DOFS: dict[str, tuple[str, ...]] = {
    "free": ("surge", "sway", "heave", "roll", "pitch", "yaw"),
    "planar": ("surge", "sway", "yaw"),
    "fixed": (),
}
"""The base's degrees of freedom that thrusters can act on, by base joint, in the order of the
body-frame wrench [X, Y, Z, K, M, N] (Fossen 2011, Table 2.1)."""


@dataclass(frozen=True)
class ThrustCurve:
    """The static (bollard) thrust of one kind of thruster against its command, from a data sheet.

    Between the tabulated points the thrust is linear in the command. The largest forward thrust
    is the last entry, the largest reverse thrust the first: thrust is limited to
    ``[-max_reverse, max_forward]``.
    """

    __pydantic_config__ = _FORBID

    command: tuple[Num, ...]
    """Commands, strictly increasing, in ``command_unit`` (e.g. PWM µs)."""
    thrust: tuple[Num, ...]
    """Thrust [N] at each command: non-decreasing (monotone), <= 0 first and >= 0 last."""
    command_unit: str = ""
    """What a command is, e.g. ``PWM us (1500 = stop)``."""
    voltage: Pos | None = None
    """Supply voltage the curve was measured at [V], for the record."""

    def __post_init__(self) -> None:
        _tuples(self, "command", "thrust", "voltage")
        p = _Problems("curve")
        ok = p.vector("command", self.command, len(self.command)) and p.vector(
            "thrust", self.thrust, len(self.thrust)
        )
        if ok and (len(self.command) < 2 or len(self.command) != len(self.thrust)):
            p.add(
                "thrust",
                self.thrust,
                f"must have as many points as command ({len(self.command)}), at least 2",
            )
        elif ok:
            c, t = self.command, self.thrust
            bad = [i for i in range(1, len(c)) if not c[i] > c[i - 1]]
            if bad:
                p.add("command", c, f"must be strictly increasing (not at index {bad[0]}: {c[bad[0]]!r})")
            bad = [i for i in range(1, len(t)) if t[i] < t[i - 1]]
            if bad:
                i = bad[0]
                p.add(
                    "thrust",
                    t,
                    f"must be monotone (non-decreasing): thrust[{i}] = {t[i]!r} < "
                    f"thrust[{i - 1}] = {t[i - 1]!r}",
                )
            elif not (t[0] <= 0.0 <= t[-1]):
                p.add("thrust", t, "must run from a reverse thrust (<= 0) to a forward thrust (>= 0)")
        p.raise_if_any()

    @property
    def max_forward(self) -> float:
        """Largest forward thrust [N]."""
        return float(self.thrust[-1])

    @property
    def max_reverse(self) -> float:
        """Largest reverse thrust, as a magnitude [N]."""
        return float(-self.thrust[0])

    def command_for(self, thrust: Any) -> Array:
        """The command that gives ``thrust`` [N], clipped to the limits.

        In a flat stretch of the curve (a dead band), the middle of the stretch.
        """
        c = np.asarray(self.command, dtype=np.float64)
        t = np.asarray(self.thrust, dtype=np.float64)
        f = np.clip(np.asarray(thrust, dtype=np.float64), t[0], t[-1])
        low = np.interp(f, t, c)  # np.interp takes the first of equal abscissae ...
        high = -np.interp(-f, -t[::-1], -c[::-1])  # ... and this the last
        return np.asarray(0.5 * (low + high))


@dataclass(frozen=True)
class Thruster:
    """A thruster on the vehicle (the base body): where it is, where it pushes, what it can do.

    A thrust ``T`` [N] acts along ``direction`` at ``position``, so on the vehicle it is the
    body-frame wrench ``T [d; r × d]`` (Fossen 2011, §11.2.1: a column of the allocation matrix).
    """

    __pydantic_config__ = _FORBID

    name: str
    """Name of the thruster (unique)."""
    position: Vec3
    """Point of action r in the vehicle's body frame [m]."""
    direction: Vec3
    """Unit direction d of the thrust for a positive command, body frame."""
    curve: str
    """Name of its thrust curve in the model's ``curves``."""
    time_constant: NonNeg = 0.0
    """First-order lag of the thrust behind its command [s], ``T_c Ṫ + T = T_cmd``; 0 = none."""

    def __post_init__(self) -> None:
        _tuples(self, "position", "direction", "time_constant")
        p = _Problems(f"thruster {self.name!r}")
        if not isinstance(self.name, str) or not self.name:
            p.add("name", self.name, "must be a non-empty string")
        p.vector("position", self.position, 3)
        p.unit("direction", self.direction)
        p.finite("time_constant", self.time_constant, ge=0.0)
        p.raise_if_any()

    def wrench(self) -> Array:
        """The body-frame wrench ``[d; r × d]`` of a unit thrust, [X, Y, Z, K, M, N]."""
        d = np.asarray(self.direction, dtype=np.float64)
        return np.concatenate([d, np.cross(np.asarray(self.position, dtype=np.float64), d)])


@dataclass(frozen=True)
class ModelSpec:
    """A whole machine: a base body, a serial chain of links, named frames, the water.

    Bodies are listed base first; each later body hangs from an earlier one by its joint, and
    (for now) every body has at most one child. Names are unique across bodies and frames;
    every body is also a frame of its own name.
    """

    __pydantic_config__ = _FORBID

    name: str
    """Name of the machine."""
    base: Base
    """The base body and how it moves (``[base]``)."""
    bodies: tuple[Body, ...]
    """The bodies, base first (``[[bodies]]``)."""
    water: Water = field(default_factory=Water)
    """The water (``[water]``)."""
    frames: tuple[Frame, ...] = ()
    """Named frames fixed to bodies (``[[frames]]``)."""
    description: str = ""
    """One line on what the machine is and where its numbers come from."""
    references: tuple[str, ...] = ()
    """Full references; fields cite them in their ``sources``."""
    sources: Mapping[str, str] = field(default_factory=dict)
    """Field path → citation of its value (``[sources]``)."""
    format: Int = 1
    """Version of the model-file format."""
    thrusters: tuple[Thruster, ...] = ()
    """The vehicle's thrusters (on the base body); none = ideal generalised forces."""
    curves: Mapping[str, ThrustCurve] = field(default_factory=dict)
    """Thrust curves by name, referred to by the thrusters."""
    thruster_dofs: tuple[str, ...] | None = None
    """The base's degrees of freedom the thrusters must control (of :data:`THRUSTER_DOFS`: surge, sway,
    heave, roll, pitch, yaw; a planar base surge, sway, yaw);
    None = all of them. The allocation matrix must have full rank on these."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "bodies", tuple(self.bodies))
        object.__setattr__(self, "frames", tuple(self.frames))
        object.__setattr__(self, "references", tuple(self.references))
        object.__setattr__(self, "sources", dict(self.sources))
        object.__setattr__(self, "thrusters", tuple(self.thrusters))
        object.__setattr__(self, "curves", dict(self.curves))
        if self.thruster_dofs is not None:
            object.__setattr__(self, "thruster_dofs", tuple(self.thruster_dofs))
        problems = _chain_problems(self) + _thruster_problems(self)
        if problems:
            raise ModelError(problems)
        object.__setattr__(self, "bodies", _ordered(self))
        cylinders = any(b.cylinder is not None for b in self.bodies)
        if self.water.drag_points == 0 and cylinders and not _planar(self.base.joint, self.bodies, True):
            raise ModelError(
                [
                    "water.drag_points = 0: the exact closed-form drag needs a planar model (planar or "
                    "fixed base, z-axis revolute joints, cylinders in the horizontal plane); give 1..16"
                ]
            )

    @property
    def chain(self) -> tuple[Body, ...]:
        """The bodies from the base to the tip."""
        return self.bodies

    def body(self, name: str) -> Body:
        """The body called ``name``."""
        for b in self.bodies:
            if b.name == name:
                return b
        raise KeyError(f"no body {name!r}; bodies: {', '.join(b.name for b in self.bodies)}")

    def controlled_dofs(self) -> tuple[str, ...]:
        """The base's degrees of freedom the thrusters control (``thruster_dofs`` or all)."""
        if not self.thrusters:
            return ()
        return self.thruster_dofs or THRUSTER_DOFS[self.base.joint]

    def allocation_matrix(self) -> Array:
        """The thrust allocation matrix B (6 × thrusters), rows [X, Y, Z, K, M, N].

        The body-frame wrench of the thrusts T [N] is ``τ = B T`` (Fossen 2011, eq. 11.7 with unit
        gains).
        """
        B = np.zeros((6, len(self.thrusters)))
        for i, t in enumerate(self.thrusters):
            B[:, i] = t.wrench()
        return B

    def frame_names(self) -> tuple[str, ...]:
        """Every frame: the bodies, then the named frames."""
        return tuple(b.name for b in self.bodies) + tuple(f.name for f in self.frames)

    def is_planar(self) -> bool:
        """Whether every motion stays in the horizontal plane: planar or fixed base, z-axis joints."""
        return _planar(self.base.joint, self.bodies, cylinders=False)

    def rigid_body_only(self) -> ModelSpec:
        """The same bodies in vacuum: no added mass, damping, drag, buoyancy or friction; gravity stays."""
        bodies = tuple(
            replace(
                b,
                added_mass=(0.0,) * 6,
                linear_damping=(0.0,) * 6,
                quadratic_damping=(0.0,) * 6,
                volume=0.0,
                cylinder=None,
                hydro_origin=None,
                joint=None if b.joint is None else replace(b.joint, friction=0.0),
            )
            for b in self.bodies
        )
        return replace(self, bodies=bodies, water=replace(self.water, density=0.0))

    def to_dict(self) -> dict[str, Any]:
        """Plain nested dicts, lists, numbers and strings (what TOML holds); ``None`` fields left out."""
        out = _plain(dataclasses.asdict(self))
        order = (
            "format",
            "name",
            "description",
            "references",
            "sources",
            "water",
            "base",
            "bodies",
            "frames",
            "thruster_dofs",
            "thrusters",
            "curves",
        )
        return {k: out[k] for k in order if k in out and not (k in _OPTIONAL and not out[k])}


_OPTIONAL = ("thrusters", "curves")
"""Top-level keys left out of :meth:`ModelSpec.to_dict` when empty, so that a model without
thrusters writes as it always did."""


def _thruster_problems(spec: ModelSpec) -> list[str]:
    """Thruster names, curves, the DOFs they control and the rank of the allocation: every problem."""
    out: list[str] = []
    if spec.thruster_dofs is not None:
        known = THRUSTER_DOFS.get(spec.base.joint, ())
        for d in spec.thruster_dofs:
            if d not in known:
                out.append(
                    f"thruster_dofs: {d!r} is not a degree of freedom of a {spec.base.joint} base "
                    f"(allowed: {', '.join(known) or 'none'})"
                )
        if len(set(spec.thruster_dofs)) != len(spec.thruster_dofs):
            out.append(f"thruster_dofs = {list(spec.thruster_dofs)}: each degree of freedom once")
    if not spec.thrusters:
        return out
    if spec.base.joint == "fixed":
        return [*out, "thrusters: a fixed base cannot move, so it has no thrusters"]
    seen: set[str] = set()
    for t in spec.thrusters:
        if t.name in seen:
            out.append(f"thruster {t.name!r}: name clash: another thruster has this name")
        seen.add(t.name)
        if t.curve not in spec.curves:
            out.append(
                f"thruster {t.name!r}.curve = {t.curve!r}: no such curve; curves: "
                f"{', '.join(spec.curves) or 'none'}"
            )
    if out:
        return out
    dofs = spec.controlled_dofs()
    rows = [THRUSTER_DOFS["free"].index(d) for d in dofs]
    B = spec.allocation_matrix()[rows]
    rank = int(np.linalg.matrix_rank(B, tol=1e-9 * max(1.0, float(np.abs(B).max()))))
    if rank < len(dofs):
        out.append(
            f"thrusters: the allocation matrix has rank {rank} on the controlled degrees of freedom "
            f"({', '.join(dofs)}): the {len(spec.thrusters)} thrusters cannot produce every wrench "
            "there; move or turn a thruster, or narrow thruster_dofs"
        )
    return out


def _plain(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items() if v is not None}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value


def _chain_problems(spec: ModelSpec) -> list[str]:
    """Names, parents, the chain's shape, frames and the drag setting: every problem at once."""
    out: list[str] = []
    names: dict[str, str] = {}
    for b in spec.bodies:
        if b.name in names:
            out.append(f"body {b.name!r}: name clash: another {names[b.name]} has this name")
        names.setdefault(b.name, "body")
    for f in spec.frames:
        if f.name in names:
            out.append(f"frame {f.name!r}: name clash: a {names[f.name]} has this name")
        names.setdefault(f.name, "frame")
    if not spec.bodies:
        return [*out, "bodies = []: a model needs at least its base body"]
    if out:
        return out  # the rest would be about ambiguous names
    bodies = {b.name: b for b in spec.bodies}
    if spec.base.body not in bodies:
        out.append(f"base.body = {spec.base.body!r}: no such body; bodies: {', '.join(bodies)}")
    for b in spec.bodies:
        where = f"body {b.name!r}"
        if b.name == spec.base.body:
            if b.parent is not None:
                out.append(f"{where}.parent = {b.parent!r}: the base body has no parent")
            if b.joint is not None:
                out.append(f"{where}.joint: the base body's joint is base.joint, not a joint table")
            continue
        if b.parent is None:
            out.append(f"{where}.parent is missing: every body but the base ({spec.base.body!r}) has one")
        elif b.parent not in bodies:
            out.append(f"{where}.parent = {b.parent!r}: no such body; bodies: {', '.join(bodies)}")
        if b.joint is None:
            out.append(f"{where}.joint is missing: every body but the base hangs from its parent by a joint")
    children: dict[str, list[str]] = {}
    for b in spec.bodies:
        if b.parent is not None:
            children.setdefault(b.parent, []).append(b.name)
    for parent, kids in children.items():
        if len(kids) > 1:
            out.append(
                f"body {parent!r}: has {len(kids)} children ({', '.join(kids)}): a serial chain allows one"
            )
    for b in spec.bodies:  # cycles: following parents must reach the base
        seen = [b.name]
        node = b
        while node.parent is not None and node.parent in bodies:
            if node.parent in seen:
                out.append(f"body {b.name!r}: its parents form a cycle: {' -> '.join([*seen, node.parent])}")
                break
            seen.append(node.parent)
            node = bodies[node.parent]
    for f in spec.frames:
        if f.body not in bodies:
            out.append(f"frame {f.name!r}.body = {f.body!r}: no such body; bodies: {', '.join(bodies)}")
    return out


def _planar(base_joint: str, bodies: Sequence[Body], cylinders: bool) -> bool:
    """Whether every motion stays in the horizontal plane (and, with ``cylinders``, every cylinder too).

    ``bodies`` run from the base to the tip: a planar or fixed base, revolute joints about the
    vertical, prismatic joints along the horizontal plane.
    """
    if base_joint == "free":
        return False
    R = np.eye(3)
    for b in bodies:
        if b.joint is not None:
            R = R @ rpy_matrix(b.joint.rpy)
            axis = R @ np.asarray(b.joint.axis)
            if abs(abs((R @ np.array([0.0, 0.0, 1.0]))[2]) - 1.0) > 1e-12:
                return False
            if b.joint.type == "revolute" and abs(abs(axis[2]) - 1.0) > 1e-12:
                return False
            if b.joint.type == "prismatic" and abs(axis[2]) > 1e-12:
                return False
        if cylinders and b.cylinder is not None and abs((R @ np.asarray(b.cylinder.axis))[2]) > 1e-12:
            return False
    return True


def _ordered(spec: ModelSpec) -> tuple[Body, ...]:
    """The bodies from the base to the tip (a checked serial chain)."""
    child = {b.parent: b for b in spec.bodies if b.parent is not None}
    node = spec.body(spec.base.body)
    out = [node]
    while node.name in child:
        node = child[node.name]
        out.append(node)
    if len(out) != len(spec.bodies):
        reached = {b.name for b in out}
        lost = [b.name for b in spec.bodies if b.name not in reached]
        raise ModelError([f"bodies {lost}: not connected to the base {spec.base.body!r}"])
    return tuple(out)
