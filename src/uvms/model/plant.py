"""The packed parameters as one value (a named tuple) for the compiled hot path.

The kernels receive the parameters as the flat array of :mod:`uvms.model.layout`. Inside the time
loop they read them from :class:`Plant`, a named tuple of floats unpacked once per run by
:func:`plant`: a value, not an array, so that handing it to the (inlined) model functions costs no
reference counting, and the compiler keeps what it needs in registers. Fields are read by name
(``p.mass``) both compiled and as plain Python (``NUMBA_DISABLE_JIT=1``).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from uvms._jit import jit_inline
from uvms.model import layout as L

Array = npt.NDArray[np.float64]
Vec5 = tuple[float, float, float, float, float]
"""A generalised vector (``q``, ``q̇``, ``τ``) as a value: ``(x, y, ψ, θ1, θ2)`` components."""


class Plant(NamedTuple):
    """The model's parameters (SI units), as :func:`uvms.model.layout.pack` lays them out."""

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
    drag_points: float


_L1 = L.LINK0
_L2 = L.LINK0 + L.LINK_STRIDE


@jit_inline
def plant(P: Array) -> Plant:
    """The packed parameter array ``P`` (:func:`uvms.model.layout.pack`) as a :class:`Plant`."""
    return Plant(
        P[L.MASS],
        P[L.INERTIA_Z],
        P[L.ADDED_X],
        P[L.ADDED_Y],
        P[L.ADDED_Z],
        P[L.LIN_X],
        P[L.LIN_Y],
        P[L.LIN_Z],
        P[L.QUAD_X],
        P[L.QUAD_Y],
        P[L.QUAD_Z],
        P[L.BASE_X],
        P[L.BASE_Y],
        P[_L1 + L.L_LENGTH],
        P[_L1 + L.L_MASS],
        P[_L1 + L.L_INERTIA],
        P[_L1 + L.L_COM],
        P[_L1 + L.L_ADDED_NORMAL],
        P[_L1 + L.L_ADDED_AXIAL],
        P[_L1 + L.L_ADDED_INERTIA],
        P[_L1 + L.L_DRAG],
        P[_L1 + L.L_FRICTION],
        P[_L2 + L.L_LENGTH],
        P[_L2 + L.L_MASS],
        P[_L2 + L.L_INERTIA],
        P[_L2 + L.L_COM],
        P[_L2 + L.L_ADDED_NORMAL],
        P[_L2 + L.L_ADDED_AXIAL],
        P[_L2 + L.L_ADDED_INERTIA],
        P[_L2 + L.L_DRAG],
        P[_L2 + L.L_FRICTION],
        P[L.DRAG_POINTS],
    )


@jit_inline
def vec5(a: Array) -> Vec5:
    """The first five entries of the array ``a`` as a value."""
    return (a[0], a[1], a[2], a[3], a[4])
