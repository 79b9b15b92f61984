"""A URDF to a controlled run in three commands, and the model commands on a URDF.

README's tour: ``uvms model import ROBOT.urdf --hydro H.toml --thrusters-from bluerov2-heavy --out
m.toml``, ``uvms scenario new s.toml --spatial --model m.toml``, ``uvms compare --scenario s.toml``.
The URDF is the preset bluerov2-heavy-alpha written the ROS way (FLU, z up; tests/models/ros_urdf.py),
so the run must be the built-in spatial scenario's, number for number.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from uvms.cli import app
from uvms.models import from_urdf, load_file

runner = CliRunner()
DATA = Path(__file__).resolve().parents[1] / "models" / "data"
ROS = DATA / "bluerov2_alpha_ros.urdf"
ROS_HYDRO = DATA / "bluerov2_alpha_ros_hydro.toml"
SMALL = DATA / "small_arm.urdf"
SMALL_HYDRO = DATA / "small_arm_hydro.toml"
SHORT = ["--duration", "0.5", "--labels", "nftsmc+do", "--json", "-q"]


def _ok(args: list[str]) -> str:
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    return result.stdout


def test_a_ros_urdf_runs_uvms_compare_in_three_commands(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    _ok(
        [
            "model",
            "import",
            str(ROS),
            "--hydro",
            str(ROS_HYDRO),
            "--thrusters-from",
            "bluerov2-heavy",
            "--out",
            "m.toml",
        ]
    )
    _ok(["scenario", "new", "s.toml", "--spatial", "--model", "m.toml"])
    text = (tmp_path / "s.toml").read_text(encoding="utf-8")
    assert 'model = "m.toml"' in text
    # the default posture is a shipped machine's own (PRESET_POSTURES, by preset name); an imported
    # copy of the same machine starts at its model's zero unless its file says the Alpha's stance
    assert "\n# posture = 0.0\n" in text
    (tmp_path / "s.toml").write_text(
        text.replace("\n# posture = 0.0\n", "\nposture = [0.0, -0.5, -0.5, 0.0]\n"), encoding="utf-8"
    )
    ours = json.loads(_ok(["compare", "--scenario", "s.toml", *SHORT]))
    builtin = json.loads(_ok(["compare", "--scenario", "spatial", *SHORT]))
    assert ours["rows"][0]["completed"] is True
    for key in ("rms", "rms_x", "rms_y", "rms_z", "e_max", "thrust_energy", "max_roll_pitch_deg", "tau_rms"):
        assert ours["rows"][0][key] == pytest.approx(builtin["rows"][0][key], rel=1e-9, abs=1e-12), key


def test_import_writes_a_file_that_loads_back_to_the_same_model(tmp_path: Path) -> None:
    out = tmp_path / "m.toml"
    _ok(["model", "import", str(SMALL), "--hydro", str(SMALL_HYDRO), "--out", str(out)])
    assert load_file(out) == from_urdf(SMALL, SMALL_HYDRO)
    again = runner.invoke(app, ["model", "import", str(SMALL), "--out", str(out)])
    assert again.exit_code == 1
    assert "exists; give --force" in again.output


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--frame", "ned"], "--frame 'ned': must be flu (ROS, z up) or frd"),
        (["--frame", "flu"], "says it is 'frd'"),
        (["--base", "hover"], "--base 'hover': must be free, planar or fixed"),
        (["--thrusters-from", "bluerov2-heavy", "--thrusters", "t.toml"], "give one source of thrusters"),
        (["--thrusters-from", "bluerov"], "no such preset"),
        (["--hydro", "missing.toml"], "missing.toml: no such hydro file"),
    ],
)
def test_import_refuses_bad_options_in_one_line(args: list[str], message: str, tmp_path: Path) -> None:
    result = runner.invoke(app, ["model", "import", str(SMALL), *args, "--out", str(tmp_path / "m.toml")])
    assert result.exit_code == 1, result.output
    assert message in result.output
    assert "Traceback" not in result.output
    assert not (tmp_path / "m.toml").exists()


def test_show_and_check_read_a_urdf_with_its_hydro_file() -> None:
    shown = _ok(["model", "show", str(SMALL), "--hydro", str(SMALL_HYDRO)])
    assert "np." not in shown
    assert (
        'description = "From small_arm.urdf with the water terms of small_arm_hydro.toml; read as FRD"'
        in shown
    )
    result = runner.invoke(app, ["model", "check", str(ROS), "--hydro", str(ROS_HYDRO)])
    assert result.exit_code == 0, result.output
    assert "4 joints (nq = 11, nv = 10), no thrusters" in " ".join(result.output.split())
    assert "a scenario runs it with direct actuation" in " ".join(result.output.split())
    assert "--thrusters-from" in result.output


def test_hydro_goes_with_a_urdf_alone() -> None:
    result = runner.invoke(app, ["model", "show", "bluerov2-heavy", "--hydro", str(SMALL_HYDRO)])
    assert result.exit_code == 1
    assert "goes with a URDF" in result.output


def test_scenario_new_refuses_a_model_that_does_not_fit(tmp_path: Path) -> None:
    model = tmp_path / "small.toml"
    _ok(
        [
            "model",
            "import",
            str(SMALL),
            "--hydro",
            str(SMALL_HYDRO),
            "--thrusters-from",
            "bluerov2-heavy",
            "--out",
            str(model),
        ]
    )
    result = runner.invoke(
        app, ["scenario", "new", str(tmp_path / "s.toml"), "--spatial", "--model", str(model)]
    )
    assert result.exit_code == 1
    assert "must be a frame of 'small_arm'" in result.output
    assert not (tmp_path / "s.toml").exists()
    alone = runner.invoke(app, ["scenario", "new", str(tmp_path / "p.toml"), "--model", str(model)])
    assert alone.exit_code == 1  # --model alone: the same check, before the file is written
    assert "must be a frame of 'small_arm'" in alone.output
    assert not (tmp_path / "p.toml").exists()


def test_a_spatial_scenario_takes_a_urdf_as_its_model(tmp_path: Path) -> None:
    """The ``model`` key takes a .urdf; asked for thrusters it lacks, it is refused, saying how to add."""
    _ok(["scenario", "new", str(tmp_path / "s.toml"), "--spatial"])
    text = (tmp_path / "s.toml").read_text(encoding="utf-8")
    assert 'model = "bluerov2-heavy-alpha"' in text
    (tmp_path / "s.toml").write_text(text.replace('"bluerov2-heavy-alpha"', f'"{ROS.as_posix()}"', 1))
    result = runner.invoke(app, ["scenario", "check", str(tmp_path / "s.toml")])
    assert result.exit_code == 1
    assert (
        "has no thrusters (free base): use direct, or a model with thrusters "
        "(a URDF: uvms model import FILE --thrusters-from PRESET)" in " ".join(result.output.split())
    )
    assert "Traceback" not in result.output


@pytest.mark.parametrize("name", ["box.urdf", "box.toml"])
def test_a_missing_model_file_is_named(name: str, tmp_path: Path) -> None:
    result = runner.invoke(app, ["model", "show", str(tmp_path / name)])
    assert result.exit_code == 1
    assert f"{tmp_path / name}: no such file" in " ".join(result.output.split())
