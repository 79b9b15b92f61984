"""Thrusters and thrust curves in a model: the BlueROV2 Heavy's layout, files, and bad input."""

from __future__ import annotations

import copy
import dataclasses
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from uvms.models import ModelError, from_dict, from_urdf, load_file, preset
from uvms.models.files import to_toml

DATA = Path(__file__).parent / "data"

# The BlueROV2 Heavy's allocation matrix as docs/presets.md §4 prints it (rows X, Y, Z, K, M, N);
# its T1-T4 columns and moment arms (0.06 / 0.1888 m) agree with an independent model of the
# vehicle (OsloMet-OceanLab/BlueROV2, BlueRov_m_script.m, Wu 2018 geometry).
B_HEAVY = np.array(
    [
        [0.7071, 0.7071, -0.7071, -0.7071, 0.0, 0.0, 0.0, 0.0],
        [-0.7071, 0.7071, -0.7071, 0.7071, 0.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, -1.0, -1.0, -1.0, -1.0],
        [0.0601, -0.0601, 0.0601, -0.0601, -0.218, 0.218, -0.218, 0.218],
        [0.0601, 0.0601, -0.0601, -0.0601, 0.12, 0.12, -0.12, -0.12],
        [-0.1888, 0.1888, 0.1888, -0.1888, 0.0, 0.0, 0.0, 0.0],
    ]
)


def test_bluerov2_heavy_allocation_matrix_is_the_published_layout() -> None:
    for name in ("bluerov2-heavy", "bluerov2-heavy-alpha"):
        spec = preset(name)
        assert [t.name for t in spec.thrusters] == [f"T{i}" for i in range(1, 9)]
        assert np.allclose(spec.allocation_matrix(), B_HEAVY, atol=6e-5)
        assert spec.controlled_dofs() == ("surge", "sway", "heave", "roll", "pitch", "yaw")


def test_allocation_column_is_the_wrench_of_a_unit_thrust() -> None:
    """Column i = [d; r × d]: the moment of the force d at r, from its definition as a determinant."""
    spec = preset("bluerov2-heavy")
    B = spec.allocation_matrix()
    for i, t in enumerate(spec.thrusters):
        r, d = np.array(t.position), np.array(t.direction)
        moment = [np.linalg.det(np.array([np.eye(3)[k], r, d])) for k in range(3)]
        assert np.allclose(B[:3, i], d, atol=0.0)
        assert np.allclose(B[3:, i], moment, atol=1e-15)


def test_t200_curve_limits_and_inverse() -> None:
    curve = preset("bluerov2-heavy").curves["t200_16v"]
    assert curve.max_forward == pytest.approx(51.4362)
    assert curve.max_reverse == pytest.approx(39.9079)
    # Each tabulated thrust outside the dead band maps back to its command; zero to the dead band's middle.
    for c, f in zip(curve.command, curve.thrust, strict=True):
        if f != 0.0:
            assert float(curve.command_for(f)) == pytest.approx(c)
    assert float(curve.command_for(0.0)) == pytest.approx(1500.0)
    assert float(curve.command_for(1e6)) == pytest.approx(curve.command[-1])


def test_model_with_thrusters_round_trips_through_a_file(tmp_path: Path) -> None:
    spec = preset("bluerov2-heavy-alpha")
    path = tmp_path / "m.toml"
    path.write_text(to_toml(spec))
    assert load_file(path) == spec
    rexrov = preset("rexrov")  # UUV Simulator's eight thrusters and their one linear curve
    (tmp_path / "r.toml").write_text(to_toml(rexrov))
    assert load_file(tmp_path / "r.toml") == rexrov
    # A model without thrusters writes no thruster keys.
    bare = dataclasses.replace(rexrov, thrusters=(), curves={}, sources={})
    assert "thrusters" not in to_toml(bare)


def test_urdf_effort_limit_becomes_the_joint_limit() -> None:
    spec = from_urdf(DATA / "small_arm.urdf")
    efforts = {b.name: b.joint.effort for b in spec.bodies if b.joint is not None}
    assert efforts == {"link1": None, "link2": 10.0}


def heavy() -> dict[str, Any]:
    return copy.deepcopy(preset("bluerov2-heavy").to_dict())


def refused(d: dict[str, Any]) -> str:
    with pytest.raises(ModelError) as info:
        from_dict(d)
    return str(info.value)


def _all_surge(d: dict[str, Any]) -> None:
    for t in d["thrusters"]:
        t["direction"] = [1.0, 0.0, 0.0]


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (
            lambda d: d["thrusters"][2].update(direction=[0.0, 0.0, 0.0]),
            r"thruster 'T3'.direction = \[0.0, 0.0, 0.0\]: must be a unit vector, not zero",
        ),
        (
            lambda d: d["curves"]["t200_16v"]["thrust"].__setitem__(5, 100.0),
            r"curve.thrust = .*must be monotone \(non-decreasing\): thrust\[6\] = .* < thrust\[5\] = 100.0",
        ),
        (
            lambda d: d["curves"]["t200_16v"]["command"].__setitem__(1, 1000.0),
            r"curve.command = .*must be strictly increasing",
        ),
        (
            _all_surge,
            r"allocation matrix has rank 3 on the controlled degrees of freedom \(surge, sway, heave, roll, "
            r"pitch, yaw\)",
        ),
        (lambda d: d["thrusters"][0].update(curve="t300"), r"thruster 'T1'.curve = 't300': no such curve"),
        (lambda d: d["thrusters"][1].update(name="T1"), r"thruster 'T1': name clash"),
        (
            lambda d: d.update(thruster_dofs=["surge", "warp"]),
            r"thruster_dofs: 'warp' is not a degree of freedom",
        ),
        (
            lambda d: d["thrusters"][0].update(time_constant=-0.1),
            r"thrusters\[0\].time_constant = -0.1: must be greater than or equal to 0",
        ),
        (lambda d: d["base"].update(joint="fixed"), r"a fixed base cannot move, so it has no thrusters"),
        (lambda d: d["thrusters"][0].update(thrust=1.0), r"unknown key 'thrusters\[0\].thrust'"),
    ],
)
def test_bad_thrusters_are_refused(edit: Any, match: str) -> None:
    d = heavy()
    edit(d)
    with pytest.raises(ModelError, match=match):
        from_dict(d)


def test_narrower_controlled_dofs_accept_an_underactuated_layout() -> None:
    """Four horizontal thrusters cannot heave, nor roll or pitch on their own.

    Refused for all six DOFs; fine for surge, sway and yaw.
    """
    d = heavy()
    d["thrusters"] = d["thrusters"][:4]
    assert "rank 3" in refused(d)
    d["thruster_dofs"] = ["surge", "sway", "yaw"]
    spec = from_dict(d)
    assert spec.controlled_dofs() == ("surge", "sway", "yaw")


def test_joint_effort_must_be_positive() -> None:
    d = copy.deepcopy(preset("bluerov2-heavy-alpha").to_dict())
    d["bodies"][1]["joint"]["effort"] = 0.0
    assert "bodies[1].joint.effort = 0.0: must be greater than 0" in refused(d)
