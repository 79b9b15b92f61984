"""The one log schema (:mod:`uvms.simulation.log`).

Every producer names each quantity once, by the table; a file with the old names loads with the
new ones.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pytest

from uvms.controllers import GainWarning
from uvms.io import load_log, save_run, save_spatial_run, spatial_log_frame, write_run_files
from uvms.models import preset
from uvms.scenario import paper, spatial
from uvms.simulation import Result
from uvms.simulation.closed_loop import simulate
from uvms.simulation.general import SpatialResult, simulate_general
from uvms.simulation.joint_trajectory import JointTrajectory
from uvms.simulation.log import (
    ALIASES,
    PLANAR_ALIASES,
    SCHEMA,
    columns_of,
    old_name,
    quantity_of,
    upgrade,
)
from uvms.simulation.prescribed import coordinate_names, replay

OLD_PLANAR = (
    "t", "x", "y", "psi", "theta1", "theta2", "dx", "dy", "dpsi", "dtheta1", "dtheta2",
    "mu_x", "mu_y", "mu_d_x", "mu_d_y", "e_x", "e_y", "e_meas_x", "e_meas_y", "s_x", "s_y",
    "tau_X", "tau_Y", "tau_N", "tau_1", "tau_2", "tau_dis_hat_x", "tau_dis_hat_y",
    "tau_dis_x", "tau_dis_y", "V",
)  # fmt: skip
"""The planar run.parquet header of the versions before the schema (uvms 25083ed)."""


@pytest.fixture(scope="module")
def planar() -> Result:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)  # the paper's γ = 1.4 <= p/q
        return simulate(paper(duration=0.2), "nftsmc+do", seed=1)


@pytest.fixture(scope="module", params=["bluerov2-heavy-alpha", "paper-planar", "alpha5-fixed"])
def general(request: pytest.FixtureRequest) -> SpatialResult:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        return simulate_general(spatial(model=request.param, duration=0.2), "nftsmc+do", seed=0)


def _replay_frame() -> pd.DataFrame:
    rov = preset("bluerov2-heavy-alpha")
    t = np.linspace(0.0, 0.4, 41)
    traj = JointTrajectory.from_samples(t, {"m1_link": 0.2 * t}, smoothing="cubic")
    return replay(rov, traj, dt=0.01, hold=("p",)).to_frame()


def _check_schema(columns: list[str]) -> None:
    """Every column is of a quantity of the table, none is an old name, none repeats."""
    assert len(set(columns)) == len(columns)
    for c in columns:
        assert quantity_of(c) in SCHEMA, c
        assert old_name(c, planar=True) is None, c


def test_the_paper_run_file_is_a_general_one_with_the_schema_names(planar: Result, tmp_path: Path) -> None:
    log = load_log(save_run(planar, tmp_path / "run"))
    _check_schema(list(log.columns))
    assert all(SCHEMA[str(quantity_of(c))].unit for c in log.columns)  # each column has its unit
    # each name is the quantity it says, the joints by their body's name (the machine's coordinates)
    assert columns_of(log.columns, "q") == ["q_x", "q_y", "q_yaw", "q_link1", "q_link2"]
    np.testing.assert_array_equal(log[columns_of(log.columns, "q")].to_numpy(), planar.q)
    # ν is the kernel's v, τ_cmd its commanded τ (its own field names)
    nu = log[columns_of(log.columns, "nu")].to_numpy()
    np.testing.assert_array_equal(nu, planar.v)
    np.testing.assert_array_equal(log[columns_of(log.columns, "tau_cmd")].to_numpy(), planar.tau_commanded)
    assert np.all(nu[0] == 0.0)  # the paper's run starts at rest


def test_every_general_frame_uses_only_schema_names_sized_to_its_machine(general: SpatialResult) -> None:
    frame = spatial_log_frame(general)
    _check_schema(list(frame.columns))
    assert upgrade(frame) is frame  # nothing to rename in what this version writes
    qn, vn = coordinate_names(general.spec)
    assert columns_of(frame.columns, "q") == [f"q_{n}" for n in qn]
    assert columns_of(frame.columns, "nu") == [f"nu_{n}" for n in vn]
    np.testing.assert_array_equal(frame[columns_of(frame.columns, "nu")].to_numpy(), general.v)
    np.testing.assert_array_equal(frame[columns_of(frame.columns, "tau")].to_numpy(), general.tau_achieved)
    np.testing.assert_array_equal(
        frame[columns_of(frame.columns, "tau_cmd")].to_numpy(), general.tau_commanded
    )
    m = general.run.scenario.task_dim
    for q in ("e", "e_meas", "s", "tau_dis", "tau_dis_hat"):
        assert len(columns_of(frame.columns, q)) == m, q
    assert len(columns_of(frame.columns, "thrust")) == len(general.spec.thrusters)
    np.testing.assert_allclose(
        frame[["roll_deg", "pitch_deg"]].to_numpy(), general.roll_pitch_deg, rtol=1e-15, atol=0
    )
    # the observer's estimate is the kernel's τ̂_dis: V = ½ sᵀs + ½ (τ_dis − τ̂_dis)ᵀ(…) (26)
    s = frame[columns_of(frame.columns, "s")].to_numpy()
    tilde = (
        frame[columns_of(frame.columns, "tau_dis")].to_numpy()
        - frame[columns_of(frame.columns, "tau_dis_hat")].to_numpy()
    )
    np.testing.assert_allclose(frame["V"], 0.5 * ((s * s).sum(1) + (tilde * tilde).sum(1)), rtol=1e-9)


def test_the_replay_frame_uses_only_schema_names() -> None:
    frame = _replay_frame()
    _check_schema(list(frame.columns))
    assert upgrade(frame) is frame
    assert {"nu_u", "nu_m1_link", "tau_m1_link", "tau_hold_p", "roll_deg"} <= set(frame.columns)


def _write_old(folder: Path, frame: pd.DataFrame) -> Path:
    write_run_files(folder, pa.Table.from_pandas(frame, preserve_index=False), {"label": "csmc"})
    return folder


def test_an_old_planar_file_loads_with_the_new_names(planar: Result, tmp_path: Path) -> None:
    assert set(PLANAR_ALIASES) <= set(OLD_PLANAR)
    frame = planar.log_frame()
    quantities = ("t", "q", "nu", "mu", "mu_d", "e", "e_meas", "s", "tau_cmd", "tau_dis_hat", "tau_dis", "V")
    taken = [c for q in quantities for c in columns_of(frame.columns, q) if not c.endswith("_z")]
    old = pd.DataFrame(frame[taken].to_numpy(), columns=list(OLD_PLANAR))  # the planar file of before
    log = load_log(_write_old(tmp_path / "old", old))
    renamed = [PLANAR_ALIASES.get(c, c) for c in OLD_PLANAR]
    assert list(log.columns) == renamed
    assert renamed[4:6] == ["q_theta1", "q_theta2"]  # the old file's names, by the schema's quantities
    np.testing.assert_array_equal(log.to_numpy(), frame[taken].to_numpy())
    assert np.array_equal(planar.column("tau_X"), planar.column("tau_cmd_x"))  # the old name still answers
    with pytest.raises(ValueError, match=r"unknown log column 'tau_Z'; known: t, q_x"):
        planar.column("tau_Z")


def test_an_old_general_file_loads_with_the_new_names_and_units(
    general: SpatialResult, tmp_path: Path
) -> None:
    new = spatial_log_frame(general)
    old = pd.DataFrame({"t": new["t"]})
    for i, n in enumerate(columns_of(new.columns, "q")):
        old[f"q_{i}"] = new[n]
    for i, n in enumerate(columns_of(new.columns, "nu")):
        old[f"v_{i}"] = new[n]
    for i, n in enumerate(columns_of(new.columns, "tau")):
        old[f"tau_ach_{i}"] = new[n]
    for i, n in enumerate(columns_of(new.columns, "tau_cmd")):
        old[f"tau_cmd_{i}"] = new[n]
    old["roll"] = np.radians(new["roll_deg"])
    old["pitch"] = np.radians(new["pitch_deg"])
    log = load_log(_write_old(tmp_path / "old", old))
    assert all(quantity_of(c) in SCHEMA for c in log.columns)  # index components (q_0) stay
    assert not {"v_0", "tau_ach_0", "roll", "pitch"} & set(log.columns)
    np.testing.assert_array_equal(log[columns_of(log.columns, "nu")].to_numpy(), general.v)
    np.testing.assert_array_equal(log[columns_of(log.columns, "tau")].to_numpy(), general.tau_achieved)
    np.testing.assert_array_equal(log[columns_of(log.columns, "q")].to_numpy(), general.q)
    np.testing.assert_allclose(log[["roll_deg", "pitch_deg"]].to_numpy(), general.roll_pitch_deg, rtol=1e-14)


def test_a_saved_general_run_reads_back_as_written(general: SpatialResult, tmp_path: Path) -> None:
    log = load_log(save_spatial_run(general, tmp_path / "run"))
    pd.testing.assert_frame_equal(log, spatial_log_frame(general))


def test_an_old_replay_file_loads_with_nu() -> None:
    frame = _replay_frame()
    old = frame.rename(columns={c: "v_" + c[3:] for c in columns_of(frame.columns, "nu")})
    pd.testing.assert_frame_equal(upgrade(old), frame)


def test_the_aliases_name_schema_quantities_and_no_new_name_is_old() -> None:
    for old, (new, factor) in ALIASES.items():
        target = new + "x" if new.endswith("_") else new
        assert quantity_of(target) in SCHEMA, old
        assert math.isfinite(factor)
        assert factor > 0
    for new in PLANAR_ALIASES.values():
        assert quantity_of(new) in SCHEMA
