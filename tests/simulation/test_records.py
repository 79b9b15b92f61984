"""The planar plant's parameter record: each field filled."""

from __future__ import annotations

import numpy as np

from uvms.model.plant import PARAMS, Plant, pack, plant
from uvms.params import UVMSParams


def test_the_parameter_record_has_one_field_per_plant_field_and_pack_fills_them() -> None:
    assert PARAMS.names == Plant._fields
    params = UVMSParams.default()
    p = plant(pack(params))
    assert p.mass == params.vehicle.mass
    assert p.added_y == params.vehicle.added_mass_y
    assert (p.base_x, p.base_y) == tuple(params.arm.base_offset)
    for i, link in enumerate(params.arm.links, start=1):
        assert getattr(p, f"length{i}") == link.length
        assert getattr(p, f"friction{i}") == link.joint_friction
        # the drag per unit length, ½ ρ C_D (2 r)
        assert getattr(p, f"drag{i}") == params.water.density * link.drag_coefficient * link.radius
    assert p.drag_points == params.water.drag_points
    assert isinstance(p.drag_points, int | np.integer)
