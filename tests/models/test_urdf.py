"""from_urdf: the shipped small URDF gives the model written by hand; bad files are refused."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from uvms.model.multibody import Multibody
from uvms.models import Base, Body, Cylinder, Frame, Inertia, Joint, ModelError, ModelSpec, Water
from uvms.models.urdf import from_urdf

DATA = Path(__file__).parent / "data"
URDF = DATA / "small_arm.urdf"
HYDRO = DATA / "small_arm_hydro.toml"


def by_hand() -> ModelSpec:
    """small_arm.urdf + small_arm_hydro.toml, written out; the camera lumped into the vehicle."""
    m1, c1, I1 = (
        10.0,
        np.array([0.0, 0.0, 0.02]),
        np.array([[0.3, 0.01, 0.0], [0.01, 0.25, 0.0], [0.0, 0.0, 0.4]]),
    )
    m2, c2, I2 = 1.0, np.array([0.3, 0.0, -0.1]), 0.001 * np.eye(3)
    m = m1 + m2
    c = (m1 * c1 + m2 * c2) / m
    Ic = sum(
        Ik + mk * ((ck - c) @ (ck - c) * np.eye(3) - np.outer(ck - c, ck - c))
        for mk, ck, Ik in ((m1, c1, I1), (m2, c2, I2))
    )
    vehicle = Body(
        name="vehicle",
        mass=m,
        com=tuple(c),  # type: ignore[arg-type]
        inertia=Inertia(ixx=Ic[0, 0], iyy=Ic[1, 1], izz=Ic[2, 2], ixy=Ic[0, 1], ixz=Ic[0, 2], iyz=Ic[1, 2]),
        added_mass=(5.0, 6.0, 12.0, 0.1, 0.12, 0.2),
        linear_damping=(10.0, 12.0, 30.0, 0.5, 0.8, 0.6),
        quadratic_damping=(100.0, 150.0, 180.0, 1.0, 0.5, 1.5),
        volume=0.0111,
        cob=(0.0, 0.0, -0.01),
    )
    link1 = Body(
        name="link1",
        parent="vehicle",
        joint=Joint(
            type="revolute", axis=(0.0, 0.0, 1.0), xyz=(0.2, 0.0, 0.15), rpy=(0.0, 0.0, 0.3), friction=0.4
        ),
        mass=0.5,
        com=(0.1, 0.0, 0.0),
        inertia=Inertia(ixx=0.0002, iyy=0.002, izz=0.002),
    )
    link2 = Body(
        name="link2",
        parent="link1",
        joint=Joint(type="prismatic", axis=(1.0, 0.0, 0.0), xyz=(0.2, 0.0, 0.0), rpy=(0.5, 0.0, 0.0)),
        mass=0.3,
        com=(0.05, 0.0, 0.0),
        inertia=Inertia(ixx=0.0001, iyy=0.001, izz=0.001),
        added_mass=(0.05, 0.3, 0.3, 0.0, 0.001, 0.001),
        volume=0.0003,
        cylinder=Cylinder(length=0.1, diameter=0.04, cd=1.1),
    )
    return ModelSpec(
        name="small_arm",
        base=Base(body="vehicle", joint="free"),
        bodies=(vehicle, link1, link2),
        frames=(
            Frame(name="camera", body="vehicle", xyz=(0.3, 0.0, -0.1)),
            Frame(name="tool", body="link2", xyz=(0.1, 0.0, 0.0), rpy=(0.0, np.pi / 2, 0.0)),
        ),
        water=Water(density=1000.0, gravity=9.81, drag_points=4),
    )


def test_urdf_with_hydro_matches_the_model_by_hand() -> None:
    a = Multibody(from_urdf(URDF, HYDRO))
    b = Multibody(by_hand())
    assert set(a.frame_names) == set(b.frame_names) == {"vehicle", "link1", "link2", "camera", "tool"}
    rng = np.random.default_rng(0)
    for _ in range(5):
        q = b.neutral()
        q[:3] = rng.normal(size=3)
        quat = rng.normal(size=4)
        q[3:7] = quat / np.linalg.norm(quat)
        q[7:] = rng.uniform(-1, 1, 2)
        v = rng.uniform(-1, 1, b.nv)
        tau = rng.uniform(-3, 3, b.nv)
        current = (0.2, -0.1, 0.05)
        np.testing.assert_allclose(a.mass_matrix(q), b.mass_matrix(q), rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(
            a.forward_dynamics(q, v, tau, current),
            b.forward_dynamics(q, v, tau, current),
            rtol=1e-10,
            atol=1e-12,
        )
        for name in b.frame_names:
            Ra, pa = a.frame_pose(q, name)
            Rb, pb = b.frame_pose(q, name)
            np.testing.assert_allclose(pa, pb, atol=1e-12)
            np.testing.assert_allclose(Ra, Rb, atol=1e-12)


def test_rigid_urdf_matches_pinocchio_reading_the_same_file() -> None:
    spec = from_urdf(URDF, base="fixed")
    mb = Multibody(spec)
    model = pin.buildModelFromUrdf(str(URDF))
    data = model.createData()
    q = np.array([0.4, 0.05])
    qp = np.array([np.cos(0.4), np.sin(0.4), 0.05])  # Pinocchio's continuous joint: (cos, sin)
    v = np.array([0.3, -0.2])
    M = pin.crba(model, data, qp)
    np.testing.assert_allclose(mb.mass_matrix(q), np.triu(M) + np.triu(M, 1).T, rtol=1e-12, atol=1e-14)
    tau_rigid = pin.rnea(model, data, qp, v, np.zeros(2))
    friction = np.array([0.4 * v[0], 0.0])  # the URDF's joint damping, which Pinocchio's rnea leaves out
    np.testing.assert_allclose(mb.bias_forces(q, v), tau_rigid + friction, rtol=1e-12, atol=1e-12)


def test_bad_urdf_files(tmp_path: Path) -> None:
    with pytest.raises(ModelError, match="no such URDF file"):
        from_urdf(tmp_path / "none.urdf")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'>", encoding="utf-8")
    with pytest.raises(ModelError, match="cannot parse the URDF"):
        from_urdf(bad)
    loop = tmp_path / "loop.urdf"
    loop.write_text(
        URDF.read_text(encoding="utf-8").replace(
            "</robot>",
            '<joint name="back" type="fixed"><parent link="link2"/><child link="vehicle"/></joint></robot>',
        ),
        encoding="utf-8",
    )
    with pytest.raises(ModelError, match="loop"):
        from_urdf(loop)
    hydro = tmp_path / "h.toml"
    hydro.write_text("[links.lnk1]\nvolume = 0.1\n", encoding="utf-8")
    with pytest.raises(
        ModelError, match=r"link 'lnk1': no such link in small_arm.urdf; did you mean 'link1'\?"
    ):
        from_urdf(URDF, hydro)
    hydro.write_text("[links.link1]\nvolme = 0.1\n", encoding="utf-8")
    with pytest.raises(ModelError, match=r"unknown key 'links.link1.volme'; did you mean 'volume'\?"):
        from_urdf(URDF, hydro)


def test_urdf_limit_velocity_becomes_the_joint_rating() -> None:
    """``<limit velocity="1">`` on the slide gives 1.0; the shoulder has no ``<limit>``: None."""
    spec = from_urdf(URDF)
    ratings = {b.name: (b.joint.effort, b.joint.velocity) for b in spec.bodies if b.joint is not None}
    assert ratings == {"link1": (None, None), "link2": (10.0, 1.0)}


def _with_limit(tmp_path: Path, limit: str) -> Path:
    path = tmp_path / "arm.urdf"
    text = URDF.read_text(encoding="utf-8")
    old = '<limit lower="0" upper="0.1" effort="10" velocity="1"/>'
    assert old in text
    path.write_text(text.replace(old, limit), encoding="utf-8")
    return path


def test_urdf_zero_or_absent_velocity_is_not_rated(tmp_path: Path) -> None:
    for limit in ('<limit lower="0" upper="0.1" effort="10" velocity="0"/>', '<limit effort="10"/>'):
        link2 = from_urdf(_with_limit(tmp_path, limit)).bodies[2]
        assert link2.joint is not None
        assert (link2.joint.effort, link2.joint.velocity) == (10.0, None), limit


@pytest.mark.parametrize(
    ("limit", "field"),
    [('effort="10" velocity="-2"', "velocity"), ('effort="-2" velocity="1"', "effort")],
)
def test_urdf_negative_rating_is_refused_by_name(tmp_path: Path, limit: str, field: str) -> None:
    """A negative ``<limit>`` is not read as "none" (as 0 is): the joint's check refuses it."""
    path = _with_limit(tmp_path, f'<limit lower="0" upper="0.1" {limit}/>')
    with pytest.raises(ModelError, match=rf"arm\.urdf: body 'link2'\.joint\.{field} = -2\.0: must be > 0"):
        from_urdf(path)


def test_urdf_limit_lower_upper_become_the_joint_range(tmp_path: Path) -> None:
    """``<limit lower upper>`` is the joint's range; both 0 (URDF's defaults) or a reversed range."""
    link2 = from_urdf(URDF).bodies[2]
    assert link2.joint is not None
    assert (link2.joint.lower, link2.joint.upper) == (0.0, 0.1)
    for limit in ('<limit lower="0" upper="0" effort="10"/>', '<limit effort="10"/>'):
        joint = from_urdf(_with_limit(tmp_path, limit)).bodies[2].joint
        assert joint is not None
        assert (joint.lower, joint.upper) == (None, None), limit
    path = _with_limit(tmp_path, '<limit lower="0.2" upper="0.1" effort="10"/>')
    with pytest.raises(
        ModelError, match=r"body 'link2'\.joint\.upper = 0\.1: must be above joint\.lower = 0\.2"
    ):
        from_urdf(path)
