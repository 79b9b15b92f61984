"""from_urdf's frames: a ROS URDF (FLU, z up) becomes an FRD model in a NED world, the right way up.

The public URDF is the BlueROV2 + Reach Alpha 5 of Hinsdale 2023 (Kolano), read from
``../shared/reference`` at test time. Its README says: body x forward towards the arm, y to port,
z up (REP 103), the arm on the starboard side (y = -0.10965 m); its ``parameters.json`` gives the
vehicle's centre of buoyancy 0.02 m above the URDF origin and the stowed ("home") joint angles.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from uvms.model.multibody import Multibody
from uvms.models import ModelError, from_urdf, load_file, loads, to_toml

ROOT = Path(__file__).resolve().parents[2]
HINSDALE = ROOT.parent / "shared" / "reference" / "hinsdale-2023"
if not HINSDALE.is_dir():  # a worktree beside /work/shared, or the repository's own ../shared
    HINSDALE = Path("/work/shared/reference/hinsdale-2023")
ROV = HINSDALE / "model" / "blue_rov_hardware_fixedjaw.urdf"
DATA = Path(__file__).parent / "data"
SMALL = DATA / "small_arm.urdf"
SMALL_HYDRO = DATA / "small_arm_hydro.toml"
F = np.diag([1.0, -1.0, -1.0])
HOME = (3.101 - 3.07, 0.0782, 0.0275, 1.6101 - 2.879)
"""The stowed arm (trials.csv, baseline1: axis e, d, c, b) mapped to the URDF's joints as her
simulator does (parameters.json, joint_mapping_logged_to_model: e - 3.07, d, c, b - 2.879)."""

needs_rov = pytest.mark.skipif(not ROV.is_file(), reason=f"the public URDF {ROV} is not here")


def _q(model: Multibody, joints: tuple[float, ...]) -> np.ndarray:
    q = model.neutral()
    q[7:] = joints
    return q


def _undeclared_small_arm(tmp_path: Path) -> Path:
    """small_arm.urdf without its ``<uvms frame="frd"/>``: the frame is then the caller's to choose."""
    text = SMALL.read_text(encoding="utf-8")
    path = tmp_path / "small_arm.urdf"
    path.write_text(text.replace('<uvms frame="frd"/>', ""), encoding="utf-8")
    assert "<uvms" not in path.read_text(encoding="utf-8")
    return path


@needs_rov
def test_a_ros_urdf_is_read_as_flu_by_default() -> None:
    assert from_urdf(ROV) == from_urdf(ROV, frame="flu") != from_urdf(ROV, frame="frd")


@needs_rov
def test_flu_conversion_is_the_urdf_seen_through_diag_1_m1_m1() -> None:
    """Every frame of the converted arm is the raw one's mapped by F; M is mapped by blockdiag(S, I)."""
    flu, frd = Multibody(from_urdf(ROV, frame="flu")), Multibody(from_urdf(ROV, frame="frd"))
    rng = np.random.default_rng(7)
    S = np.diag([1.0, -1.0, -1.0, 1.0, -1.0, -1.0, 1.0, 1.0, 1.0, 1.0])
    base = flu.spec.base.body
    for _ in range(5):
        q = _q(flu, tuple(rng.uniform(-1.5, 1.5, 4)))
        for name in flu.frame_names:
            Ra, pa = flu.frame_pose(q, name)
            Rb, pb = frd.frame_pose(q, name)
            np.testing.assert_allclose(pa, F @ pb, atol=1e-12)
            if name != base:  # every link keeps its URDF axes; the base's are turned to FRD
                np.testing.assert_allclose(Ra, F @ Rb, atol=1e-12)
        np.testing.assert_allclose(flu.mass_matrix(q), S @ frd.mass_matrix(q) @ S, atol=1e-12)


@needs_rov
def test_the_converted_arm_feels_gravity_as_in_the_urdfs_z_up_world() -> None:
    """g(q) of the FRD model in NED (gravity +z) is Pinocchio's of the raw URDF in a z-up world.

    Read without conversion (frame="frd") the arm would be upside down: its joint torques differ.
    """
    model = pin.buildModelFromUrdf(str(ROV), pin.JointModelFreeFlyer())
    data = model.createData()
    model.gravity.linear = np.array([0.0, 0.0, -9.81])  # REP 103: z up
    qp = np.zeros(model.nq)
    qp[6] = 1.0  # Pinocchio's quaternion is (x, y, z, w)
    qp[7:] = HOME
    g_pin = pin.rnea(model, data, qp, np.zeros(model.nv), np.zeros(model.nv))
    S = np.diag([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])
    for frame, agrees in (("flu", True), ("frd", False)):
        mb = Multibody(from_urdf(ROV, frame=frame))
        g = mb.restoring_forces(_q(mb, HOME))
        if agrees:
            np.testing.assert_allclose(g[6:], g_pin[6:], rtol=1e-10, atol=1e-12)
            np.testing.assert_allclose(g[:6], S @ g_pin[:6], rtol=1e-10, atol=1e-10)
        else:
            assert not np.allclose(g[6:], g_pin[6:], rtol=1e-3, atol=1e-6)


@needs_rov
def test_the_arm_sits_on_starboard_below_the_hull_and_buoyancy_is_above_gravity(tmp_path: Path) -> None:
    """The converted vehicle as the real one: arm to starboard (+y), elbow below (+z), CB above CG (-z)."""
    params = json.loads((HINSDALE / "model" / "parameters.json").read_text(encoding="utf-8"))
    cob = params["vehicle_hydrostatics"]["buoyancy"]["cob_m"]  # in the URDF's FLU vehicle frame
    hydro = tmp_path / "rov_hydro.toml"
    hydro.write_text(f"[links.vehicle_frame]\nvolume = 0.0131\ncob = {cob}\n", encoding="utf-8")
    spec = from_urdf(ROV, hydro)
    vehicle = spec.body("vehicle_frame")
    assert vehicle.cob == pytest.approx((cob[0], -cob[1], -cob[2]))
    assert vehicle.cob[2] < vehicle.com[2]  # buoyancy above gravity: upright is stable
    mb = Multibody(spec)
    q = _q(mb, HOME)
    mount = mb.frame_position(q, "r5m_base_link")
    elbow = mb.frame_position(q, "r5m_forearm_link")
    assert mount[0] > 0.2
    assert mount[1] > 0.1
    assert elbow[2] > 0.05  # the stowed upper arm hangs down (FRD z is down)
    # pitch stiffness: g(q) is on the left-hand side, so a stable hull's pitch moment g_M grows
    # with the pitch angle (the moment on it, -g_M, turns it back); upside down it would fall
    moments = []
    for theta in (-0.1, 0.1):
        q[3:7] = (np.cos(theta / 2), 0.0, np.sin(theta / 2), 0.0)
        moments.append(mb.restoring_forces(q)[4])
    assert moments[1] - moments[0] > 0.0


def test_thrusters_of_a_flu_file_are_converted(tmp_path: Path) -> None:
    """A thruster pushing up and to port in FLU pushes up (-z) and to port (-y) in FRD."""
    urdf = _undeclared_small_arm(tmp_path)
    thrusters = tmp_path / "thrusters.toml"
    thrusters.write_text(
        "thruster_dofs = ['heave']\n"
        "[[thrusters]]\nname = 'up'\nposition = [0.1, 0.2, 0.05]\ndirection = [0.0, 0.6, 0.8]\ncurve = 'c'\n"
        "[curves.c]\ncommand = [-1.0, 1.0]\nthrust = [-10.0, 10.0]\n",
        encoding="utf-8",
    )
    flu = from_urdf(urdf, thrusters=thrusters, frame="flu")
    frd = from_urdf(urdf, thrusters=thrusters, frame="frd")
    assert flu.thrusters[0].position == pytest.approx((0.1, -0.2, -0.05))
    assert flu.thrusters[0].direction == pytest.approx((0.0, -0.6, -0.8))
    assert frd.thrusters[0].direction == pytest.approx((0.0, 0.6, 0.8))
    B = flu.allocation_matrix()[:, 0]
    np.testing.assert_allclose(B, np.diag([1, -1, -1, 1, -1, -1]) @ frd.allocation_matrix()[:, 0], atol=1e-15)


def test_water_terms_of_a_flu_root_are_flipped(tmp_path: Path) -> None:
    """The hull's added mass and damping are the same numbers, its CB at (x, -y, -z); M and D by S."""
    urdf = _undeclared_small_arm(tmp_path)
    flu, frd = from_urdf(urdf, SMALL_HYDRO, frame="flu"), from_urdf(urdf, SMALL_HYDRO, frame="frd")
    a, b = flu.body("vehicle"), frd.body("vehicle")
    assert a.added_mass == b.added_mass
    assert a.hydro_origin is None
    assert a.cob == pytest.approx((b.cob[0], -b.cob[1], -b.cob[2]))
    ma, mb = Multibody(flu), Multibody(frd)
    S = np.diag([1.0, -1.0, -1.0, 1.0, -1.0, -1.0, 1.0, 1.0])
    q = ma.neutral()
    q[7:] = (0.4, 0.05)
    v = np.array([0.3, -0.2, 0.1, 0.05, -0.1, 0.2, 0.4, 0.1])
    np.testing.assert_allclose(ma.mass_matrix(q), S @ mb.mass_matrix(q) @ S, atol=1e-12)
    np.testing.assert_allclose(ma.damping_forces(q, v), S @ mb.damping_forces(q, S @ v), atol=1e-10)


def test_what_the_urdf_says_of_its_frame_is_read_and_kept(tmp_path: Path) -> None:
    assert from_urdf(SMALL) == from_urdf(SMALL, frame="frd")
    with pytest.raises(ModelError, match=r"frame = 'flu': .* says it is 'frd'"):
        from_urdf(SMALL, frame="flu")
    bad = tmp_path / "bad.urdf"
    bad.write_text(SMALL.read_text(encoding="utf-8").replace('frame="frd"', 'frame="nwu"'), encoding="utf-8")
    with pytest.raises(ModelError, match=r"<uvms frame='nwu'>: .* one of flu, frd"):
        from_urdf(bad)
    with pytest.raises(ModelError, match=r"frame = 'ned': must be one of flu, frd"):
        from_urdf(SMALL, frame="ned")


def _every_urdf() -> list[Path]:
    found = sorted((ROOT / "tests").rglob("*.urdf"))
    return [*found, ROV] if ROV.is_file() else found


@pytest.mark.parametrize("urdf", _every_urdf(), ids=lambda p: p.name)
def test_every_urdf_round_trips_through_a_model_file(urdf: Path) -> None:
    hydro = SMALL_HYDRO if urdf == SMALL else None
    for kwargs in ({}, {"thrusters_from": "bluerov2-heavy"}):
        spec = from_urdf(urdf, hydro, **kwargs)  # type: ignore[arg-type]
        text = to_toml(spec)
        assert "np." not in text
        assert loads(text, str(urdf)) == spec


def test_load_file_reads_a_urdf_wherever_a_model_file_goes() -> None:
    assert load_file(SMALL, SMALL_HYDRO) == from_urdf(SMALL, SMALL_HYDRO)
    assert load_file(SMALL) == from_urdf(SMALL)
    with pytest.raises(ModelError, match="a hydro file goes with a URDF"):
        load_file(DATA / "small_arm_hydro.toml", SMALL_HYDRO)


def test_thrusters_from_a_preset_are_copied_as_they_are() -> None:
    from uvms.models import preset

    spec = from_urdf(SMALL, SMALL_HYDRO, thrusters_from="bluerov2-heavy")
    donor = preset("bluerov2-heavy")
    assert spec.thrusters == donor.thrusters
    assert spec.curves == donor.curves
    assert "the thrusters of the preset bluerov2-heavy" in spec.description
    with pytest.raises(ModelError, match=r"thrusters_from = 'bluerov2-hevy': no such preset; did you mean"):
        from_urdf(SMALL, thrusters_from="bluerov2-hevy")


def test_the_ros_urdf_of_the_preset_is_what_its_generator_writes() -> None:
    from tests.models.ros_urdf import HYDRO, URDF, texts

    assert (URDF.read_text(encoding="utf-8"), HYDRO.read_text(encoding="utf-8")) == texts()


def test_the_ros_urdf_of_the_preset_imports_to_the_presets_dynamics() -> None:
    """bluerov2-heavy-alpha written FLU (z up) and imported: M, n(q, v, V_c), frames, thrusters equal.

    Read as it is (frame="frd"), the same file is the vehicle upside down: its g(q) differs.
    """
    from tests.models.ros_urdf import HYDRO, URDF
    from uvms.models import preset

    want = preset("bluerov2-heavy-alpha")
    got = from_urdf(URDF, HYDRO, thrusters_from="bluerov2-heavy")
    assert (got.thrusters, got.curves, got.water) == (want.thrusters, want.curves, want.water)
    a, b = Multibody(got), Multibody(want)
    assert a.frame_names == b.frame_names
    rng = np.random.default_rng(3)
    for _ in range(4):
        q = b.neutral()
        quat = rng.normal(size=4)
        q[:3], q[3:7], q[7:] = rng.normal(size=3), quat / np.linalg.norm(quat), rng.uniform(-2, 2, 4)
        v = rng.normal(size=b.nv)
        current = (0.2, -0.1, 0.05)
        np.testing.assert_allclose(a.mass_matrix(q), b.mass_matrix(q), atol=1e-12)
        np.testing.assert_allclose(a.bias_forces(q, v, current), b.bias_forces(q, v, current), atol=1e-11)
        for name in b.frame_names:
            np.testing.assert_allclose(a.frame_position(q, name), b.frame_position(q, name), atol=1e-12)
    upside_down = Multibody(from_urdf(URDF, HYDRO, frame="frd"))
    q = b.neutral()
    assert not np.allclose(upside_down.restoring_forces(q), b.restoring_forces(q), atol=1e-3)


THRUSTER = (
    "[[thrusters]]\nname = 'up'\nposition = [0.0, 0.0, 0.1]\ndirection = [0.0, 0.0, 1.0]\ncurve = 'c'\n"
)
CURVE = "[curves.c]\ncommand = [-1.0, 1.0]\nthrust = [-10.0, 10.0]\n"


def test_a_hydro_file_may_hold_the_thrusters(tmp_path: Path) -> None:
    hydro = tmp_path / "hydro.toml"
    text = "thruster_dofs = ['heave']\n" + SMALL_HYDRO.read_text(encoding="utf-8") + "\n" + THRUSTER + CURVE
    hydro.write_text(text, encoding="utf-8")
    spec = from_urdf(SMALL, hydro)
    assert [t.name for t in spec.thrusters] == ["up"]
    assert spec.controlled_dofs() == ("heave",)
    assert spec.body("vehicle") == from_urdf(SMALL, SMALL_HYDRO).body("vehicle")
    assert loads(to_toml(spec)) == spec


def test_a_thrusters_file_holds_thrusters_alone(tmp_path: Path) -> None:
    thrusters = tmp_path / "t.toml"
    thrusters.write_text("[water]\ndensity = 1000.0\n" + THRUSTER + CURVE, encoding="utf-8")
    with pytest.raises(ModelError) as caught:
        from_urdf(SMALL, thrusters=thrusters)
    assert caught.value.messages == [
        f"{thrusters}: key 'water': a thrusters file holds thrusters, curves and thruster_dofs alone "
        "(water terms go in the hydro file)"
    ]
    thrusters.write_text(THRUSTER.replace("'c'", "'d'") + CURVE, encoding="utf-8")
    with pytest.raises(ModelError, match=r"thruster 'up'.curve = 'd': no such curve; curves: c"):
        from_urdf(SMALL, thrusters=thrusters)
