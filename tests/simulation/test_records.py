"""The planar records (parameters, log): each field filled, the log's columns the run files'."""

from __future__ import annotations

import numpy as np

from uvms.model.plant import PARAMS, Plant, pack, plant
from uvms.params import UVMSParams
from uvms.simulation.log import LOG, LOG_COLUMNS, LOG_WIDTH, as_table, span

RUN_PARQUET_COLUMNS = (
    "t",
    "q_x", "q_y", "q_yaw", "q_theta1", "q_theta2",
    "nu_x", "nu_y", "nu_yaw", "nu_theta1", "nu_theta2",
    "mu_x", "mu_y", "mu_d_x", "mu_d_y", "e_x", "e_y", "e_meas_x", "e_meas_y", "s_x", "s_y",
    "tau_cmd_x", "tau_cmd_y", "tau_cmd_yaw", "tau_cmd_theta1", "tau_cmd_theta2",
    "tau_dis_hat_x", "tau_dis_hat_y", "tau_dis_x", "tau_dis_y",
    "V",
)  # fmt: skip
"""The columns of ``run.parquet`` (docs/results.md, docs/logs.md), a public format."""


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


def test_the_log_is_a_float_table_whose_columns_are_the_run_files() -> None:
    assert LOG_COLUMNS == RUN_PARQUET_COLUMNS
    assert LOG.itemsize == 8 * LOG_WIDTH  # float64 fields, no padding: a plain table view
    log = np.zeros(3, LOG)
    log["tau"][1] = (1.0, 2.0, 3.0, 4.0, 5.0)
    log["V"][2] = 7.0
    table = as_table(log)
    assert table.shape == (3, LOG_WIDTH)
    np.testing.assert_array_equal(table[1, span("tau")], (1.0, 2.0, 3.0, 4.0, 5.0))
    assert table[2, LOG_COLUMNS.index("V")] == 7.0
    assert LOG_COLUMNS[span("q")] == ("q_x", "q_y", "q_yaw", "q_theta1", "q_theta2")
