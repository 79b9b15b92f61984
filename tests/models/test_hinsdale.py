"""The Hinsdale 2023 trial machine, built from the pack, against her numbers and the pool.

Each check can fail for the right reason: the net weight sums every one of her weights and
buoyancies (her pack derives +0.028 N of net buoyancy); the mass matrix must be her URDF's exactly,
which fails if the added-mass split or the FLU → FRD turn is wrong; the resting attitude at the
stowed poses must match the pool (the sign of pitch fails if the turn is forgotten); the pitch
period from the linearisation must lie near her rough 2.1 s and the pool's 2.5-2.7 s.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest

from tests.scripts import load_script
from uvms.model.equilibrium import resting_attitude, rocking_periods
from uvms.model.multibody import Multibody
from uvms.models import ModelError, from_urdf, loads, to_toml
from uvms.models.hinsdale import ARM_JOINTS, build_model, parameter_paths, trial_parameters

PACK = Path(__file__).resolve().parents[2] / ".." / "shared" / "reference" / "hinsdale-2023"
pytestmark = pytest.mark.skipif(
    not (PACK / "model" / "parameters.json").is_file(),
    reason=f"the Hinsdale 2023 pack is not at {PACK} (it is in CI: ../shared/reference/hinsdale-2023)",
)


@pytest.fixture(scope="module")
def published() -> Multibody:
    return Multibody(build_model(PACK, "published"))


@pytest.fixture(scope="module")
def trials() -> pd.DataFrame:
    return pd.read_csv(PACK / "trials.csv").set_index("name")


def _joints(row: pd.Series, when: str) -> np.ndarray:
    return np.array([row[f"{col[5]}_{when}_rad"] + off for _, col, off in ARM_JOINTS.values()])


def test_net_vertical_force_is_her_derived_buoyancy(published: Multibody) -> None:
    # parameters.json derived_here.net_vertical_force_N = 0.028 (buoyancy up); g(q) is on the left,
    # NED: its Z is the net buoyancy (B - W) at a level vehicle
    g = published.restoring_forces(published.neutral())
    assert g[2] == pytest.approx(0.028, abs=0.0005)


def test_the_mass_matrix_is_her_urdfs(published: Multibody) -> None:
    # her mass matrix is the URDF's (added mass lumped in); ours is rigid body + point added mass,
    # in FRD: the URDF model's matrix as written (FLU) seen through diag(1, -1, -1) on the base, and
    # the same as from_urdf's own FLU -> FRD reading of the file (the default), with no T
    path = PACK / "model" / "blue_rov_hardware_fixedjaw.urdf"
    urdf = Multibody(from_urdf(path, frame="frd"))
    turned = Multibody(from_urdf(path))
    T = np.diag([1.0, -1.0, -1.0, 1.0, -1.0, -1.0, 1.0, 1.0, 1.0, 1.0])
    for joints in ([0.02, 0.08, 0.027, -1.27], [-1.3, 2.4, 3.1, 0.8]):
        q = published.neutral()
        q[7:] = joints
        qu = urdf.neutral()
        qu[7:] = joints
        np.testing.assert_allclose(published.mass_matrix(q), T @ urdf.mass_matrix(qu) @ T, atol=1e-12)
        np.testing.assert_allclose(published.mass_matrix(q), turned.mass_matrix(qu), atol=1e-12)


@pytest.mark.parametrize("pose", ["home", "otherhome"])
def test_the_resting_attitude_is_the_pools(published: Multibody, trials: pd.DataFrame, pose: str) -> None:
    # the pack: at rest the vehicle sits at roll ~+4 deg, pitch +1..2 deg (home) or ~+4 deg (otherhome);
    # her cob x and foams were tuned to it. Pack pitch is nose down positive: pitch_pack = -pitch_NED.
    # The median over the logs that start still at the pose, against the pack's +-1.5 deg (mocap-IMU).
    rows = trials[(trials["home_start"] == pose) & (trials["arm_still_start"] == 1)]
    ours = np.array([resting_attitude(published, _joints(row, "start")) for _, row in rows.iterrows()])
    assert np.degrees(np.median(ours[:, 0])) == pytest.approx(rows["roll_start_deg"].median(), abs=1.5)
    assert -np.degrees(np.median(ours[:, 1])) == pytest.approx(rows["pitch_start_deg"].median(), abs=1.5)
    assert -np.degrees(np.median(ours[:, 1])) > 0.5  # nose down, as in the pool: fails if FLU is kept


def test_pitch_period_from_the_linearisation(published: Multibody, trials: pd.DataFrame) -> None:
    # her rough 2.1 s (K = 3.83 N m/rad, Iyy ~0.42: arm and coupling ignored); the pool rocks at
    # 2.5-2.7 s in traj_alt_009-0. Ours adds the arm's inertia and frees the translations.
    rocking = rocking_periods(published, _joints(trials.loc["baseline1"], "start"))
    pitch_mode = int(np.argmax(np.abs(rocking.modes[1])))
    assert np.diag(rocking.stiffness) == pytest.approx([3.83, 3.83], rel=0.05)
    assert 2.1 <= rocking.periods[pitch_mode] <= 2.7


def test_the_machine_writes_as_a_model_file_and_reads_back_equal() -> None:
    # the route of `uvms identify MODEL` and `uvms model show`: the trial machine as a TOML model file
    spec = build_model(PACK, "as-applied")
    assert loads(to_toml(spec), "hinsdale.toml") == spec


def test_damping_as_applied_is_on_the_other_axes() -> None:
    as_written = trial_parameters(PACK, "published")["vehicle"]["linear_damping"]
    spec = build_model(PACK, "as-applied")
    applied = spec.body("vehicle_frame").linear_damping
    assert as_written == [4.03, 6.22, 5.18, 0.07, 0.07, 0.07]
    assert list(applied) == [0.07, 0.07, 0.07, 4.03, 6.22, 5.18]


def test_overrides_move_the_model_and_refuse_unknown_paths() -> None:
    params = trial_parameters(PACK)
    assert "buoyancies.foamR.point[1]" in parameter_paths(params)
    base = build_model(PACK)
    moved = build_model(PACK, overrides={"buoyancies.foamL.force": 8.46 + 1.0})
    rho, g = params["water"]["rho"], params["water"]["g"]
    added = moved.body("vehicle_frame").volume - base.body("vehicle_frame").volume
    assert added == pytest.approx(1.0 / (rho * g), rel=1e-9)
    with pytest.raises(ModelError, match=r"'vehicle.cobx': no such parameter; did you mean 'vehicle.cob\["):
        build_model(PACK, overrides={"vehicle.cobx": 0.01})


def test_same_model_same_answer_on_one_log() -> None:
    # her simulator (sim/traj_alt_009-0.csv) is the oracle: with her parameters as her code applied
    # them and her simulated joints prescribed, after her 10 s settle, our attitude must be hers.
    # It fails if the damping axes, the weights, the mass split, the frames or the joint map are wrong.
    from uvms.simulation.joint_trajectory import JointTrajectory
    from uvms.simulation.prescribed import initial_pose, replay

    spec = build_model(PACK, "as-applied")
    hers = pd.read_csv(PACK / "sim" / "traj_alt_009-0.csv")
    hers = hers[hers["t"] <= 12.0]  # the arm's big move and her pitch's rise to +10 deg
    joints = {b: hers[col].to_numpy() + off for b, (_, col, off) in ARM_JOINTS.items()}
    roll0, pitch0 = resting_attitude(spec, [joints[b][0] for b in ARM_JOINTS])
    q0 = initial_pose(spec, rpy_deg=(np.degrees(roll0), np.degrees(pitch0), 0.0))
    t = hers["t"].to_numpy()
    res = replay(spec, JointTrajectory.from_samples(t, joints), settle=10.0, q0=q0, log_period=0.04)
    keep = res.t >= t[0] - 1e-9
    pitch = np.interp(t, res.t[keep], -np.asarray(res.pitch)[keep])  # pack: nose down positive
    roll = np.interp(t, res.t[keep], np.asarray(res.roll)[keep])
    assert np.ptp(hers["pitch_deg"]) > 4.0  # the stretch does move
    assert np.sqrt(np.mean((pitch - hers["pitch_deg"].to_numpy()) ** 2)) < 0.1
    assert np.sqrt(np.mean((roll - hers["roll_deg"].to_numpy()) ** 2)) < 0.1


@pytest.fixture(scope="module")
def script() -> Any:
    return load_script("validation/hinsdale_2023.py")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--parameters", "identified"], "--parameters identified: needs --identified FILE"),
        (["--identified", "x.json"], "--identified x.json: only with --parameters identified"),
        (["--logs", "traj999-0"], "--logs: 'traj999-0' is not a log of the pack"),
        (
            ["--joints", "hers", "--logs", "traj012-3"],
            "'traj012-3' is not a log of the pack with her simulation",
        ),
        (["--dt", "0.003"], "--dt 0.003: must divide the logs' 0.04 s grid"),
        (["--smoothing", "soft"], "--smoothing soft: must be smooth, cubic or a number lambda >= 0"),
        (["--data", "/nonexistent"], "--data /nonexistent: no trials.csv there"),
    ],
)
def test_the_script_refuses_bad_input_in_one_line(
    script: Any, tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], message: str
) -> None:
    argv = ["--data", str(PACK), "--out", str(tmp_path / "out"), *args]
    with pytest.raises(SystemExit) as exit_:
        script.main(argv)
    err = capsys.readouterr().err.strip()
    assert exit_.value.code == 1
    assert message in err
    assert len(err.splitlines()) == 1
    assert not (tmp_path / "out").exists()  # refused before any work
