"""The shipped model files: each loads, builds, round-trips, names its sources, and behaves."""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import uvms
from uvms.models import PRESETS, loads, preset, to_toml

REAL = ("bluerov2-heavy", "bluerov2-heavy-alpha", "rexrov")


def test_the_presets_the_issue_names_are_shipped() -> None:
    assert set(PRESETS) >= {"paper-planar", *REAL}


@pytest.mark.parametrize("name", PRESETS)
def test_a_preset_round_trips_through_its_file_form(name: str) -> None:
    spec = preset(name)
    assert loads(to_toml(spec)) == spec


@pytest.mark.parametrize(
    ("name", "nv"), [("bluerov2-heavy", 6), ("bluerov2-heavy-alpha", 10), ("rexrov", 12)]
)
def test_a_preset_builds_a_free_floating_model_with_a_positive_definite_mass_matrix(
    name: str, nv: int
) -> None:
    model = uvms.Multibody(preset(name))
    assert (model.nq, model.nv) == (nv + 1, nv)
    q = np.zeros(model.nq)
    q[3] = 1.0
    M = model.mass_matrix(q)
    assert np.allclose(M, M.T, rtol=0, atol=1e-12 * np.abs(M).max())
    assert np.linalg.eigvalsh(M).min() > 0


@pytest.mark.parametrize("name", REAL)
def test_every_body_of_a_real_preset_names_the_source_of_its_mass(name: str) -> None:
    for body in preset(name).bodies:
        assert "mass" in body.sources, body.name
        assert body.sources["mass"].strip()


def test_bluerov2_heavy_is_von_benzons_table_a1() -> None:
    vehicle = preset("bluerov2-heavy").bodies[0]
    assert vehicle.mass == 13.5
    assert vehicle.volume == 0.0134
    assert tuple(vehicle.cob) == (0.0, 0.0, -0.01)
    assert tuple(vehicle.added_mass) == (6.36, 7.12, 18.68, 0.189, 0.135, 0.222)  # the diagonal form


def test_bluerov2_released_at_20_degrees_of_roll_rights_itself() -> None:
    """Its centre of buoyancy is 1 cm above the centre of gravity: a roll is restored and damped."""
    model = uvms.Multibody(preset("bluerov2-heavy"))
    half = math.radians(20.0) / 2
    q = np.zeros(model.nq)
    q[3], q[4] = math.cos(half), math.sin(half)
    v = np.zeros(model.nv)
    dt, rolls = 0.02, []
    for _ in range(round(20.0 / dt)):  # semi-implicit Euler: ω dt ≈ 0.03 for its 3.7 s roll period
        v = v + model.forward_dynamics(q, v, np.zeros(model.nv)) * dt
        q = model.integrate(q, v, dt)
        w, x, y, z = q[3:7]
        rolls.append(math.degrees(math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))))
    late = np.abs(rolls[-round(5.0 / dt) :])
    assert late.max() < 5.0  # from 20 degrees
    assert min(rolls) < -2.0  # it swings through level, as a restored pendulum does


def test_the_alpha_joints_carry_their_rsdk_ratings() -> None:
    """Reach SDK alpha_5.urdf.xacro: ``<limit effort="9.0" ... velocity="0.5"/>`` on axes E, D, C, B."""
    arm = [b for b in preset("bluerov2-heavy-alpha").bodies if b.joint is not None]
    assert [b.name for b in arm] == ["m2_1_1_link", "m2_joint_link", "m2_1_2_link", "m1_link"]
    for body, axis in zip(arm, "edcb", strict=True):
        assert body.joint is not None
        assert (body.joint.effort, body.joint.velocity) == (9.0, 0.5), body.name
        for key in ("joint.effort", "joint.velocity"):
            assert f"[RSDK] alpha_axis_{axis}" in body.sources[key], (body.name, key)


def test_the_oberon_joints_carry_their_uuv_manipulators_ratings() -> None:
    """uuv_manipulators oberon7 serial_arm.xacro and parallel_gripper.xacro, the active ``<limit>`` lines."""
    arm = [b for b in preset("rexrov").bodies if b.joint is not None]
    ratings = [(b.joint.effort, b.joint.velocity) for b in arm if b.joint is not None]
    assert ratings == [
        (200.0, 0.17),
        (5000.0, 0.17),
        (300.0, 0.15),
        (1000.0, 0.25),
        (50.0, 0.3),
        (10.0, 0.15),
    ]
    for body in arm:
        assert body.sources["joint.effort"].startswith("[O7]"), body.name
        assert body.sources["joint.velocity"].startswith("[O7]"), body.name


@pytest.mark.parametrize(
    ("name", "base", "nv"), [("alpha5-fixed", "fixed", 4), ("paper-planar-thrusters", "planar", 5)]
)
def test_the_other_bases_have_a_preset_with_a_positive_definite_mass_matrix(
    name: str, base: str, nv: int
) -> None:
    spec = preset(name)
    assert spec.base.joint == base
    model = uvms.Multibody(spec)
    assert (model.nq, model.nv) == (nv, nv)
    rng = np.random.default_rng(3)
    for q in (np.zeros(nv), rng.uniform(-math.pi, math.pi, nv)):
        M = model.mass_matrix(q)
        assert np.allclose(M, M.T, rtol=0, atol=1e-12 * np.abs(M).max())
        assert np.linalg.eigvalsh(M).min() > 0


def test_alpha5_fixed_carries_the_datasheet_masses_and_volumes() -> None:
    """Reach Alpha MKII datasheet V7, Tables 2 and 3, links 0-4 (read from the shared transcription)."""
    path = (
        Path(__file__).resolve().parents[2]
        / ".."
        / "shared"
        / "reference"
        / "published"
        / "reach_alpha5_params.json"
    )
    if not path.is_file():
        pytest.skip(f"{path} absent: the shared reference data is needed for this oracle")
    rows = json.loads(path.read_text())["inertial_table2_and_buoyancy_table3"]
    bodies = preset("alpha5-fixed").bodies
    assert [b.name for b in bodies] == ["base", "m2_1_1_link", "m2_joint_link", "m2_1_2_link", "m1_link"]
    for body, row in zip(bodies, rows, strict=True):
        assert body.mass == pytest.approx(row["mass_kg"], rel=1e-12), body.name
        assert body.volume == pytest.approx(row["volume_L"] * 1e-3, rel=1e-9), body.name
        assert f"link {row['link']}" in body.sources["mass"], body.name


def test_alpha5_fixed_shares_the_alpha_arm_of_bluerov2_heavy_alpha() -> None:
    """One arm: the same joints, ratings and end effector; only the mass set and the base differ."""
    fixed = [b for b in preset("alpha5-fixed").bodies if b.joint is not None]
    floating = [b for b in preset("bluerov2-heavy-alpha").bodies if b.joint is not None]
    for a, b in zip(fixed, floating, strict=True):
        assert a.name == b.name
        assert a.joint is not None
        assert b.joint is not None
        assert (a.joint.axis, a.joint.rpy, a.joint.effort, a.joint.velocity) == (
            b.joint.axis,
            b.joint.rpy,
            b.joint.effort,
            b.joint.velocity,
        )
        assert a.com == pytest.approx(b.com, abs=1e-12)
    assert fixed[0].joint is not None
    assert tuple(fixed[0].joint.xyz) == (0.0, 0.0, 0.014)
    limits = [(b.joint.lower, b.joint.upper) for b in fixed if b.joint is not None]
    assert limits == [(0.0, 6.3), (0.0, 3.8), (0.0, 3.5), (0.0, 6.2)]  # RSDK <limit lower upper>, E D C B
    for body in fixed:
        assert body.sources["joint.lower"].startswith("[RSDK]"), body.name
        assert body.sources["joint.upper"].startswith("[RSDK]"), body.name


def test_the_fixed_alpha_hangs_with_the_torque_of_its_wet_weight() -> None:
    """The hanging torque is the wet weight's: Pinocchio is the outside oracle.

    g(q) = g_Pinocchio(weight m at each CG) - g_Pinocchio(buoyancy rho V at each CB): Fossen's g(η)
    per link (Fossen 2011, eq. 4.6) carried along the chain.
    """
    pin = pytest.importorskip("pinocchio")
    from tests.model.multibody_helpers import pin_model

    spec = preset("alpha5-fixed")
    rho = spec.water.density
    floats = dataclasses.replace(
        spec,
        bodies=tuple(dataclasses.replace(b, mass=rho * b.volume, com=b.cob) for b in spec.bodies),
    )
    weight, _, _ = pin_model(spec)
    buoyancy, _, _ = pin_model(floats)
    model = uvms.Multibody(spec)
    rng = np.random.default_rng(11)
    for q in rng.uniform(0.0, 3.0, (4, model.nq)):
        want = pin.computeGeneralizedGravity(weight, weight.createData(), q) - pin.computeGeneralizedGravity(
            buoyancy, buoyancy.createData(), q
        )
        got = model.restoring_forces(q)
        assert np.abs(want).max() > 0.1  # N m: a real load, not zero against zero
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    # joint E's axis is the vertical: gravity and buoyancy give it no torque at any q
    assert abs(model.restoring_forces(rng.uniform(0.0, 3.0, model.nq))[0]) < 1e-12


def test_paper_planar_thrusters_span_surge_sway_and_yaw() -> None:
    """Four at 45 deg round the hull: the allocation on (X, Y, N) has rank 3.

    Full command gives the substitute set's 150 N along x (4 F cos 45 deg).
    """
    spec = preset("paper-planar-thrusters")
    assert spec.controlled_dofs() == ("surge", "sway", "yaw")
    B = spec.allocation_matrix()[[0, 1, 5]]
    assert np.linalg.matrix_rank(B) == 3
    assert np.allclose(spec.allocation_matrix()[[2, 3, 4]], 0.0)
    f_max = spec.curves["uwsim_square"].thrust[-1]
    assert B[0].sum() * f_max == pytest.approx(150.0, rel=1e-9)
    # the vehicle and arm are the paper-planar preset's, unchanged
    assert spec.bodies == preset("paper-planar").bodies


def test_check_py_passes_and_its_self_test_catches_the_new_presets_faults() -> None:
    """docs/presets/check.py (independent of build.py) on the shipped files, with its planted faults."""
    script = Path(__file__).resolve().parents[2] / "docs" / "presets" / "check.py"
    run = subprocess.run(
        [sys.executable, str(script), "--self-test"], capture_output=True, text=True, timeout=120, check=False
    )
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr
    assert run.stdout.rstrip().endswith("all checks passed")
    pairs = [line.rsplit(" caught: ", 1) for line in run.stdout.splitlines() if " caught: " in line]
    caught = {name.strip(): verdict.strip() for name, verdict in pairs}
    for fault in (
        "alpha5 limit not source's",
        "alpha5 limit w/o source",
        "alpha5 rating changed",
        "planar rank 2",
        "planar thruster tilted",
        "planar curve weaker",
    ):
        assert caught.get(fault) == "True", (fault, caught)


def test_the_shipped_presets_are_what_build_py_makes(tmp_path: Path) -> None:
    """docs/presets/build.py regenerates each preset it makes byte for byte: none is stale."""
    root = Path(__file__).resolve().parents[2]
    run = subprocess.run(
        [sys.executable, str(root / "docs" / "presets" / "build.py"), str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert run.returncode == 0, run.stderr
    made = sorted(p.name for p in tmp_path.glob("*.toml"))
    assert set(made) == {f"{n}.toml" for n in PRESETS if n != "paper-planar"}
    for name in made:
        shipped = root / "src" / "uvms" / "models" / "presets" / name
        assert (tmp_path / name).read_text() == shipped.read_text(), name
