"""Model files: TOML round trip, presets, and file-level errors."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import pytest

from uvms import UVMSParams
from uvms.models import PRESETS, ModelError, from_planar_params, load_file, loads, preset, to_toml


def test_paper_planar_preset_is_todays_default_parameters() -> None:
    """The shipped file is what from_planar_params(UVMSParams.default()) gives: it cannot drift."""
    assert "paper-planar" in PRESETS
    assert preset("paper-planar") == from_planar_params(UVMSParams.default())


@pytest.mark.parametrize("name", PRESETS)
def test_every_preset_round_trips(name: str) -> None:
    spec = preset(name)
    assert loads(to_toml(spec)) == spec


def test_round_trip_through_a_file(tmp_path: Path) -> None:
    spec = from_planar_params(UVMSParams.default())
    path = tmp_path / "m.toml"
    path.write_text(to_toml(spec), encoding="utf-8")
    assert load_file(path) == spec


def test_file_errors(tmp_path: Path) -> None:
    with pytest.raises(ModelError, match="no such model file"):
        load_file(tmp_path / "missing.toml")
    with pytest.raises(ModelError, match="not valid TOML"):
        loads("name = ", "f.toml")
    text = to_toml(preset("paper-planar")).replace("quadratic_damping", "quadratic_dampin", 1)
    with pytest.raises(
        ModelError,
        match=r"f.toml: unknown key 'bodies\[0\].quadratic_dampin'; did you mean 'quadratic_damping'\?",
    ):
        loads(text, "f.toml")
    with pytest.raises(
        ValueError, match=r"preset 'paper-planr': no such model; did you mean 'paper-planar'\?"
    ):
        preset("paper-planr")


def _rated_joint_text(velocity: str) -> str:
    """The shipped bluerov2-heavy-alpha file with its first arm joint's velocity written as ``velocity``."""
    text = (resources.files("uvms.models") / "presets" / "bluerov2-heavy-alpha.toml").read_text(
        encoding="utf-8"
    )
    old = "effort = 9.0, velocity = 0.5 }"
    assert old in text
    return text.replace(old, f"effort = 9.0, velocity = {velocity} }}", 1)


@pytest.mark.parametrize("velocity", ["0.0", "-0.5"])
def test_a_model_file_refuses_a_joint_velocity_not_above_zero(velocity: str, tmp_path: Path) -> None:
    path = tmp_path / "m.toml"
    path.write_text(_rated_joint_text(velocity), encoding="utf-8")
    with pytest.raises(
        ModelError, match=rf"bodies\[1\]\.joint\.velocity = {velocity}: must be greater than 0"
    ):
        load_file(path)


def test_a_model_file_keeps_a_joint_velocity(tmp_path: Path) -> None:
    path = tmp_path / "m.toml"
    path.write_text(_rated_joint_text("0.25"), encoding="utf-8")
    spec = load_file(path)
    joint = spec.bodies[1].joint
    assert joint is not None
    assert joint.velocity == 0.25
    assert loads(to_toml(spec)).bodies[1].joint == joint  # written back with its velocity


def test_a_model_file_keeps_a_joint_range(tmp_path: Path) -> None:
    path = tmp_path / "m.toml"
    path.write_text(_rated_joint_text("0.5, lower = -1.5, upper = 2.5"), encoding="utf-8")
    spec = load_file(path)
    joint = spec.bodies[1].joint
    assert joint is not None
    assert (joint.lower, joint.upper) == (-1.5, 2.5)
    assert loads(to_toml(spec)).bodies[1].joint == joint  # written back with its range
    path.write_text(_rated_joint_text("0.5, lower = 1.0, upper = 1.0"), encoding="utf-8")
    with pytest.raises(
        ModelError, match=r"body 'm2_1_1_link'\.joint\.upper = 1\.0: must be above joint\.lower = 1\.0"
    ):
        load_file(path)


def _preset_text(name: str = "bluerov2-heavy") -> str:
    return (resources.files("uvms.models") / "presets" / f"{name}.toml").read_text(encoding="utf-8")


def test_a_negative_mass_is_called_negative(tmp_path: Path) -> None:
    text = _preset_text()
    assert "\nmass = 13.5\n" in text
    with pytest.raises(ModelError) as caught:
        loads(text.replace("\nmass = 13.5\n", "\nmass = -13.5\n", 1), "m.toml")
    assert caught.value.messages == [
        "m.toml: bodies[0].mass = -13.5: must be greater than 0 (it is negative)"
    ]


def test_one_nan_is_one_error() -> None:
    text = _preset_text()
    assert "\nvolume = " in text
    with pytest.raises(ModelError) as caught:
        loads(text.replace("\nvolume = ", "\nvolume = nan # ", 1), "m.toml")
    assert caught.value.messages == ["m.toml: bodies[0].volume = nan: must be a finite number"]


@pytest.mark.parametrize("kind", ["model", "hydro"])
def test_a_binary_file_is_a_model_error(kind: str, tmp_path: Path) -> None:
    from uvms.models import from_urdf

    binary = tmp_path / "x.toml"
    binary.write_bytes(bytes(range(256)))
    urdf = Path(__file__).parent / "data" / "small_arm.urdf"
    with pytest.raises(ModelError) as caught:
        load_file(binary) if kind == "model" else from_urdf(urdf, binary)
    assert caught.value.messages == [
        f"{binary}: not a {kind} file: not UTF-8 text (a binary file?); give a TOML file"
        + (" or a .urdf" if kind == "model" else "")
    ]
