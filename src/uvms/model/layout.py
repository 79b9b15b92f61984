"""Packing of :class:`uvms.params.UVMSParams` into the flat ``float64`` array the kernels read.

This module is the only place that knows the layout. Hydrodynamic magnitudes keep the sign
convention of :mod:`uvms.params` (all non-negative); the link drag is stored already reduced to
its per-length factor ``k = ½ ρ C_D (2 r)`` [kg/m²], so that the force per unit length normal to
the link is ``-k |v_n| v_n``.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from uvms.params import UVMSParams

# vehicle
MASS = 0
INERTIA_Z = 1
ADDED_X = 2
ADDED_Y = 3
ADDED_Z = 4
LIN_X = 5
LIN_Y = 6
LIN_Z = 7
QUAD_X = 8
QUAD_Y = 9
QUAD_Z = 10
# arm base in the body frame
BASE_X = 11
BASE_Y = 12
# link i starts at LINK0 + i * LINK_STRIDE; offsets within a link
LINK0 = 13
LINK_STRIDE = 9
L_LENGTH = 0
L_MASS = 1
L_INERTIA = 2
L_COM = 3
L_ADDED_NORMAL = 4
L_ADDED_AXIAL = 5
L_ADDED_INERTIA = 6
L_DRAG = 7
L_FRICTION = 8
# water
DRAG_POINTS = LINK0 + 2 * LINK_STRIDE
SIZE = DRAG_POINTS + 1

Packed = npt.NDArray[np.float64]


def pack(params: UVMSParams) -> Packed:
    """Return the flat parameter array of ``params`` (length :data:`SIZE`)."""
    v = params.vehicle
    out = np.zeros(SIZE)
    out[MASS] = v.mass
    out[INERTIA_Z] = v.inertia_z
    out[ADDED_X] = v.added_mass_x
    out[ADDED_Y] = v.added_mass_y
    out[ADDED_Z] = v.added_inertia_z
    out[LIN_X] = v.linear_damping_x
    out[LIN_Y] = v.linear_damping_y
    out[LIN_Z] = v.linear_damping_z
    out[QUAD_X] = v.quadratic_damping_x
    out[QUAD_Y] = v.quadratic_damping_y
    out[QUAD_Z] = v.quadratic_damping_z
    out[BASE_X], out[BASE_Y] = params.arm.base_offset
    for i, link in enumerate(params.arm.links):
        o = LINK0 + i * LINK_STRIDE
        out[o + L_LENGTH] = link.length
        out[o + L_MASS] = link.mass
        out[o + L_INERTIA] = link.inertia
        out[o + L_COM] = link.com
        out[o + L_ADDED_NORMAL] = link.added_mass_normal
        out[o + L_ADDED_AXIAL] = link.added_mass_axial
        out[o + L_ADDED_INERTIA] = link.added_inertia
        out[o + L_DRAG] = params.water.density * link.drag_coefficient * link.radius
        out[o + L_FRICTION] = link.joint_friction
    out[DRAG_POINTS] = params.water.drag_points
    return out
