"""``uvms scenario show|new`` and ``--scenario FILE`` through typer's runner."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import pytest
from typer.testing import CliRunner

from uvms.cli import app
from uvms.config import (
    default_config,
    default_spatial_config,
    load,
    load_file,
    load_spatial,
    loads_general,
    loads_spatial,
)
from uvms.config.convert import general_of
from uvms.controllers import GainWarning

pytestmark = pytest.mark.filterwarnings("ignore::uvms.controllers.GainWarning")

runner = CliRunner()


def _default():  # type: ignore[no-untyped-def]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        return default_config()


def test_show_prints_the_built_in_scenario_as_toml_in_the_general_form() -> None:
    result = runner.invoke(app, ["scenario", "show"])
    assert result.exit_code == 0, result.output
    assert loads_general(result.stdout) == general_of(_default())
    assert 'model = "paper-planar"' in result.stdout
    assert runner.invoke(app, ["scenario", "show", "paper"]).stdout == result.stdout


def test_new_writes_the_paper_in_the_general_form_and_it_runs_the_built_in_loop(tmp_path: Path) -> None:
    path = tmp_path / "g.toml"
    result = runner.invoke(app, ["scenario", "new", str(path)])
    assert result.exit_code == 0, result.output
    text = path.read_text(encoding="utf-8")
    assert text.startswith("# A uvms scenario file")
    assert 'model = "paper-planar"' in text
    assert "[params]" not in text
    assert load(path) == general_of(_default())
    shown = runner.invoke(app, ["scenario", "show", str(path)])
    assert shown.exit_code == 0, shown.output
    assert shown.stdout == runner.invoke(app, ["scenario", "show"]).stdout
    checked = runner.invoke(app, ["scenario", "check", str(path)])
    assert (
        checked.stdout
        == f"{path}: a general scenario: model paper-planar, task_dim 2, paper, current 0.224 m/s, 200 s\n"
    )
    rows = []
    for more in ([], ["--scenario", str(path)]):
        args = ["compare", "--duration", "2", "--seed", "3", "--labels", "csmc,nftsmc+do", "--json", "-q"]
        result = runner.invoke(app, [*args, *more])
        assert result.exit_code == 0, result.output
        rows.append(json.loads(result.stdout)["rows"])
    assert len(rows[0]) == 2
    assert rows[0] == rows[1]  # the built-in paper scenario, run for run, to the last bit
    for noise in ("zero-mean", "paper"):  # --noise: the paper's presets on the file's planar base too
        args = [
            "compare",
            "--duration",
            "1",
            "--seed",
            "3",
            "--labels",
            "csmc",
            "--noise",
            noise,
            "--json",
            "-q",
        ]
        ran = [runner.invoke(app, [*args, *more]) for more in ([], ["--scenario", str(path)])]
        assert [r.exit_code for r in ran] == [0, 0], ran[1].output
        assert json.loads(ran[0].stdout) == json.loads(ran[1].stdout), noise


@pytest.mark.parametrize("model", ["paper-planar", "bluerov2-heavy-alpha"])
def test_compare_on_a_model_without_noise_is_its_run_with_noise_zero_mean(model: str) -> None:
    """The help's default is the run's: ``--model NAME`` alone draws the machine's ``zero-mean``."""
    args = [
        "compare",
        "--model",
        model,
        "--duration",
        "0.5",
        "--seed",
        "3",
        "--labels",
        "csmc",
        "--json",
        "-q",
    ]
    ran = [runner.invoke(app, [*args, *more]) for more in ([], ["--noise", "zero-mean"], ["--noise", "off"])]
    assert [r.exit_code for r in ran] == [0, 0, 0], [r.output for r in ran]
    rows = [json.loads(r.stdout)["rows"] for r in ran]
    assert rows[0] == rows[1]
    assert rows[0] != rows[2]  # the noise reaches the run: without it the rows differ


def test_new_planar_writes_the_paper_planar_form_and_show_round_trips(tmp_path: Path) -> None:
    path = tmp_path / "s.toml"
    result = runner.invoke(app, ["scenario", "new", str(path), "--planar"])
    assert result.exit_code == 0, result.output
    text = path.read_text(encoding="utf-8")
    assert "# Ocean current in the earth frame [m/s]; the paper's (0.1, 0.2)." in text
    assert load_file(path) == _default()
    shown = runner.invoke(app, ["scenario", "show", str(path)])
    assert shown.exit_code == 0, shown.output
    again = tmp_path / "again.toml"
    again.write_text(shown.stdout, encoding="utf-8")
    assert runner.invoke(app, ["scenario", "show", str(again)]).stdout == shown.stdout
    assert load_file(again) == load_file(path)


def test_new_refuses_to_overwrite_unless_forced(tmp_path: Path) -> None:
    path = tmp_path / "s.toml"
    path.write_text("mine", encoding="utf-8")
    result = runner.invoke(app, ["scenario", "new", str(path)])
    assert result.exit_code == 1
    assert "exists; give --force" in result.output
    assert path.read_text(encoding="utf-8") == "mine"
    assert runner.invoke(app, ["scenario", "new", str(path), "--force"]).exit_code == 0
    assert load(path) == general_of(_default())


@pytest.mark.parametrize("other", [["--spatial"], ["--model", "alpha5-fixed"]])
def test_new_planar_goes_with_the_papers_plant_only(tmp_path: Path, other: list[str]) -> None:
    path = tmp_path / "s.toml"
    result = runner.invoke(app, ["scenario", "new", str(path), "--planar", *other])
    assert result.exit_code == 1
    assert f"--planar: goes with neither --spatial nor --model (given {' '.join(other)})" in result.output
    assert not path.exists()


def test_new_model_writes_that_machine_at_its_defaults(tmp_path: Path) -> None:
    path = tmp_path / "arm.toml"
    result = runner.invoke(app, ["scenario", "new", str(path), "--model", "alpha5-fixed"])
    assert result.exit_code == 0, result.output
    assert load(path).scenario.machine == "alpha5-fixed"  # type: ignore[union-attr]


def _bad_file(tmp_path: Path) -> Path:
    path = tmp_path / "bad.toml"
    assert runner.invoke(app, ["scenario", "new", str(path), "--planar"]).exit_code == 0
    text = path.read_text(encoding="utf-8")
    text = text.replace("uncertainty = 0.2", "uncertainty = 1.5").replace("mass = 98.0", "mass = -98.0")
    text = text.replace("current = [0.1, 0.2]", "curent = [0.1, 0.2]")
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize(
    "command",
    [
        ["scenario", "show"],
        ["simulate", "--duration", "1", "--scenario"],
        ["compare", "--duration", "1", "--scenario"],
        ["sweep", "--seeds", "1", "--duration", "1", "--scenario"],
    ],
)
def test_a_bad_file_exits_1_with_every_mistake_one_per_line(tmp_path: Path, command: list[str]) -> None:
    path = _bad_file(tmp_path)
    result = runner.invoke(app, [*command, str(path)])
    assert result.exit_code == 1, result.output
    assert "Traceback" not in result.output
    lines = [line for line in result.stderr.splitlines() if line.startswith("error:")]
    assert f"error: {path}: params.vehicle.mass = -98.0: must be greater than 0" in lines
    assert f"error: {path}: scenario.uncertainty = 1.5: must be less than 1" in lines
    assert f"error: {path}: unknown key 'scenario.curent'; did you mean 'current'?" in lines
    assert f"error: {path}: scenario.current is missing: give a list of 2 finite numbers" in lines


@pytest.mark.parametrize("command", [["scenario", "show"], ["simulate", "--scenario"]])
def test_a_missing_or_broken_file(tmp_path: Path, command: list[str]) -> None:
    result = runner.invoke(app, [*command, str(tmp_path / "nope.toml")])
    assert result.exit_code == 1
    assert "nope.toml: no such file" in result.output
    broken = tmp_path / "broken.toml"
    broken.write_text("[scenario]\ncurrent = = [0.1, 0.2]\n", encoding="utf-8")
    result = runner.invoke(app, [*command, str(broken)])
    assert result.exit_code == 1
    assert "Traceback" not in result.output
    assert f"{broken}: line 2, column 11: not valid TOML: Invalid value" in result.output
    broken.write_text("[scenario]\ncurrent = [0.1, 0.2\n", encoding="utf-8")
    result = runner.invoke(app, [*command, str(broken)])
    assert result.exit_code == 1
    assert f"{broken}: at the end of the file (line 2): not valid TOML: Unclosed array" in result.output


def _metrics(args: list[str]) -> dict[str, float]:
    result = runner.invoke(app, ["simulate", "--duration", "1", "--json", "-q", *args])
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)["metrics"]  # type: ignore[no-any-return]


def test_simulate_with_a_file(tmp_path: Path) -> None:
    default = tmp_path / "default.toml"
    assert runner.invoke(app, ["scenario", "new", str(default), "--planar"]).exit_code == 0
    changed = tmp_path / "current.toml"
    text = default.read_text(encoding="utf-8")
    changed.write_text(text.replace("current = [0.1, 0.2]", "current = [0.5, -0.3]"), encoding="utf-8")
    plain = _metrics([])
    assert _metrics(["--scenario", str(default)]) == plain  # the template is the built-in scenario
    other = _metrics(["--scenario", str(changed)])
    assert other["rms_x"] != plain["rms_x"]
    assert other["observer_rms_x"] > 5 * plain["observer_rms_x"]  # a stronger current to estimate
    # An option given on the command line overrides the file.
    assert _metrics(["--scenario", str(changed), "--noise", "off"]) == _metrics(
        ["--scenario", str(changed), "--noise", "off", "--uncertainty", "0.2"]
    )
    assert _metrics(["--scenario", str(default), "--noise", "off"]) == _metrics(["--noise", "off"])


def test_simulate_uses_the_files_gains(tmp_path: Path) -> None:
    default = tmp_path / "default.toml"
    assert runner.invoke(app, ["scenario", "new", str(default), "--planar"]).exit_code == 0
    gains = tmp_path / "gains.toml"
    text = default.read_text(encoding="utf-8")
    gains.write_text(text.replace("lam = [1.0, 1.0]", "lam = [3.0, 3.0]"), encoding="utf-8")
    args = ["--controller", "csmc", "--observer", "none"]
    assert _metrics([*args, "--scenario", str(gains)])["rms_x"] != _metrics(args)["rms_x"]


def test_compare_with_a_file(tmp_path: Path) -> None:
    default = tmp_path / "default.toml"
    assert runner.invoke(app, ["scenario", "new", str(default), "--planar"]).exit_code == 0
    args = ["compare", "--duration", "1", "--json", "-q", "--labels", "csmc,nftsmc+do"]
    with_file = runner.invoke(app, [*args, "--scenario", str(default)])
    assert with_file.exit_code == 0, with_file.output
    assert json.loads(with_file.stdout) == json.loads(runner.invoke(app, args).stdout)


def test_new_spatial_writes_the_spatial_template_and_show_and_check_read_it(tmp_path: Path) -> None:
    path = tmp_path / "sp.toml"
    result = runner.invoke(app, ["scenario", "new", str(path), "--spatial"])
    assert result.exit_code == 0, result.output
    text = path.read_text(encoding="utf-8")
    assert 'model = "bluerov2-heavy-alpha"' in text
    assert "# Speed of the current [m/s]; 0.3 (0.2-0.5)." in text
    assert load_spatial(path) == default_spatial_config()
    shown = runner.invoke(app, ["scenario", "show", str(path)])
    assert shown.exit_code == 0, shown.output
    assert loads_spatial(shown.stdout) == default_spatial_config()
    assert runner.invoke(app, ["scenario", "show", "spatial"]).stdout == shown.stdout
    checked = runner.invoke(app, ["scenario", "check", str(path)])
    assert checked.exit_code == 0, checked.output
    assert checked.stdout.startswith(
        f"{path}: a general scenario: model bluerov2-heavy-alpha, task_dim 3, helix"
    )
    planar = tmp_path / "p.toml"
    assert runner.invoke(app, ["scenario", "new", str(planar), "--planar"]).exit_code == 0
    assert (
        runner.invoke(app, ["scenario", "check", str(planar)]).stdout
        == f"{planar}: a planar scenario: 200 s (the paper-planar form; `uvms scenario convert FILE "
        "NEW.toml` writes it in the general form)\n"
    )


def test_show_and_check_read_a_pose_file(tmp_path: Path) -> None:
    # The template with task_dim = 6 is a pose task at its defaults; show prints a file that loads back
    # the same, with the observer's form named beside a Γ that is not its default.
    from uvms.config import SpatialConfig
    from uvms.scenario import spatial

    path = tmp_path / "pose.toml"
    assert runner.invoke(app, ["scenario", "new", str(path), "--spatial"]).exit_code == 0
    text = path.read_text(encoding="utf-8").replace("task_dim = 3", "task_dim = 6")
    path.write_text(text, encoding="utf-8")
    checked = runner.invoke(app, ["scenario", "check", str(path)])
    assert checked.exit_code == 0, checked.output
    assert checked.stdout.startswith(
        f"{path}: a general scenario: model bluerov2-heavy-alpha, task_dim 6, helix"
    )
    shown = runner.invoke(app, ["scenario", "show", str(path)])
    assert shown.exit_code == 0, shown.output
    assert loads_spatial(shown.stdout) == load_spatial(path) == SpatialConfig(scenario=spatial(task_dim=6))
    rate = text.replace('# form = "diagonal"', 'form = "rate"').replace(
        "# Gamma = [1.0, 15.0, 25.0]", "Gamma = 3.0"
    )
    path.write_text(rate, encoding="utf-8")
    shown = runner.invoke(app, ["scenario", "show", str(path)])
    assert shown.exit_code == 0, shown.output
    assert 'form = "rate"\nGamma = [3.0, 3.0, 3.0, 3.0, 3.0, 3.0]' in shown.stdout
    assert loads_spatial(shown.stdout).observer_gain == "rate"


def _bad_spatial_file(tmp_path: Path) -> Path:
    path = tmp_path / "bad-spatial.toml"
    assert runner.invoke(app, ["scenario", "new", str(path), "--spatial"]).exit_code == 0
    text = path.read_text(encoding="utf-8")
    text = text.replace('allocation = "pseudo-inverse"', 'allocation = "clip"')
    text = text.replace("# Gamma = [1.0, 15.0, 25.0]", "Gamma = [1.0, 15.0]")
    text = text.replace("current_speed = 0.3", "curent_speed = 0.3")
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize(
    "command",
    [
        ["scenario", "show"],
        ["scenario", "check"],
        ["simulate", "--duration", "1", "--scenario"],
        ["compare", "--duration", "1", "--scenario"],
    ],
)
def test_a_bad_spatial_file_exits_1_with_every_mistake_one_per_line(
    tmp_path: Path, command: list[str]
) -> None:
    path = _bad_spatial_file(tmp_path)
    result = runner.invoke(app, [*command, str(path)])
    assert result.exit_code == 1, result.output
    assert "Traceback" not in result.output
    lines = [line for line in result.stderr.splitlines() if line.startswith("error:")]
    assert sorted(lines) == sorted(
        [
            f'error: {path}: scenario.thrusters.allocation = "clip": must be one of '
            "'pseudo-inverse', 'bounded'",
            f"error: {path}: unknown key 'scenario.curent_speed'; did you mean 'current_speed'?",
            f"error: {path}: scenario.current_speed is missing: give a finite number >= 0",
            f"error: {path}: observer.do.Gamma = [1.0, 15.0]: must be one number or 3 numbers (task_dim = 3: "
            "one per task axis)",
        ]
    )


@pytest.mark.parametrize(
    "command", [["scenario"], ["scenario", "show"], ["scenario", "check"], ["scenario", "new"]]
)
def test_help_has_examples(command: list[str]) -> None:
    result = runner.invoke(app, [*command, "--help"])
    assert result.exit_code == 0
    if command != ["scenario"]:
        assert "uvms scenario" in result.output
