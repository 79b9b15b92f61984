"""The plant's parameters as a record for the kernels, and as one value (a named tuple) inside them.

:data:`PARAMS` is the NumPy structured dtype of the parameters the compiled model reads, one field
per :class:`Plant` field, and :func:`pack` fills one record of it from a
:class:`~uvms.params.UVMSParams`. Hydrodynamic magnitudes keep the sign convention of
:mod:`uvms.params` (all non-negative); the link drag is stored already reduced to its per-length
factor ``k = ½ ρ C_D (2 r)`` [kg/m²], so that the force per unit length normal to the link is
``-k |v_n| v_n``.

Inside the time loop the kernels read the parameters from :class:`Plant`, the record unpacked once
per run by :func:`plant`: a value, not an array, so that handing it to the (inlined) model
functions costs no reference counting, and the compiler keeps what it needs in registers. Fields
are read by name (``P["mass"]``, ``p.mass``) both compiled and as plain Python
(``NUMBA_DISABLE_JIT=1``).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from uvms._jit import jit_inline
from uvms.params import UVMSParams

Array = npt.NDArray[np.float64]
Record = np.void
"""One record of a structured array (``array[i]``): the kernels read and write it by field name."""
Vec5 = tuple[float, float, float, float, float]
"""A generalised vector (``q``, ``q̇``, ``τ``) as a value: ``(x, y, ψ, θ1, θ2)`` components."""


class Plant(NamedTuple):
    """The model's parameters (SI units), the fields of :data:`PARAMS` as values."""

    mass: float
    inertia_z: float
    added_x: float
    added_y: float
    added_z: float
    lin_x: float
    lin_y: float
    lin_z: float
    quad_x: float
    quad_y: float
    quad_z: float
    base_x: float
    base_y: float
    length1: float
    mass1: float
    inertia1: float
    com1: float
    added_normal1: float
    added_axial1: float
    added_inertia1: float
    drag1: float
    friction1: float
    length2: float
    mass2: float
    inertia2: float
    com2: float
    added_normal2: float
    added_axial2: float
    added_inertia2: float
    drag2: float
    friction2: float
    drag_points: int


PARAMS = np.dtype([(name, np.int64 if name == "drag_points" else np.float64) for name in Plant._fields])
"""The parameter record: one field per :class:`Plant` field, in its order (``drag_points`` an integer)."""


def pack(params: UVMSParams) -> Record:
    """The parameter record of ``params`` (one :data:`PARAMS` record)."""
    v = params.vehicle
    P: Record = np.zeros(1, PARAMS)[0]
    P["mass"] = v.mass
    P["inertia_z"] = v.inertia_z
    P["added_x"] = v.added_mass_x
    P["added_y"] = v.added_mass_y
    P["added_z"] = v.added_inertia_z
    P["lin_x"] = v.linear_damping_x
    P["lin_y"] = v.linear_damping_y
    P["lin_z"] = v.linear_damping_z
    P["quad_x"] = v.quadratic_damping_x
    P["quad_y"] = v.quadratic_damping_y
    P["quad_z"] = v.quadratic_damping_z
    P["base_x"], P["base_y"] = params.arm.base_offset
    for i, link in enumerate(params.arm.links, start=1):
        P[f"length{i}"] = link.length
        P[f"mass{i}"] = link.mass
        P[f"inertia{i}"] = link.inertia
        P[f"com{i}"] = link.com
        P[f"added_normal{i}"] = link.added_mass_normal
        P[f"added_axial{i}"] = link.added_mass_axial
        P[f"added_inertia{i}"] = link.added_inertia
        P[f"drag{i}"] = params.water.density * link.drag_coefficient * link.radius
        P[f"friction{i}"] = link.joint_friction
    P["drag_points"] = params.water.drag_points
    return P


@jit_inline
def plant(P: Record) -> Plant:
    """The parameter record ``P`` (:data:`PARAMS`) as a :class:`Plant`."""
    return Plant(
        P["mass"],
        P["inertia_z"],
        P["added_x"],
        P["added_y"],
        P["added_z"],
        P["lin_x"],
        P["lin_y"],
        P["lin_z"],
        P["quad_x"],
        P["quad_y"],
        P["quad_z"],
        P["base_x"],
        P["base_y"],
        P["length1"],
        P["mass1"],
        P["inertia1"],
        P["com1"],
        P["added_normal1"],
        P["added_axial1"],
        P["added_inertia1"],
        P["drag1"],
        P["friction1"],
        P["length2"],
        P["mass2"],
        P["inertia2"],
        P["com2"],
        P["added_normal2"],
        P["added_axial2"],
        P["added_inertia2"],
        P["drag2"],
        P["friction2"],
        P["drag_points"],
    )


@jit_inline
def vec5(a: Array) -> Vec5:
    """The first five entries of the array ``a`` as a value."""
    return (a[0], a[1], a[2], a[3], a[4])
