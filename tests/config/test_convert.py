"""``uvms scenario convert``: a paper-planar file in the general form runs the same loop, run for run."""

from __future__ import annotations

import dataclasses
import json
import warnings
from pathlib import Path

import pytest
from typer.testing import CliRunner

from uvms.cli import app
from uvms.config import Config, GeneralConfig, default_config, load, load_general, to_toml
from uvms.config.convert import general_of
from uvms.controllers import GainWarning
from uvms.observers import DOGains
from uvms.scenario.from_planar import NoCounterpart

pytestmark = pytest.mark.filterwarnings("ignore::uvms.controllers.GainWarning")

runner = CliRunner()


def _default() -> Config:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        return default_config()


def _heavier(config: Config) -> Config:
    """The paper's plant with a 10 % heavier vehicle: not a preset, so it needs a model file."""
    params = config.scenario.params
    vehicle = dataclasses.replace(params.vehicle, mass=params.vehicle.mass * 1.1)
    return dataclasses.replace(
        config, scenario=config.scenario.replace(params=dataclasses.replace(params, vehicle=vehicle))
    )


def _convert(source: Path, target: Path, *more: str) -> str:
    result = runner.invoke(app, ["scenario", "convert", str(source), str(target), *more])
    assert result.exit_code == 0, result.output
    return result.output


def test_the_general_form_holds_every_planar_setting() -> None:
    """The scenario is ``to_general``'s, every gain by name, Γ and its form; its TOML reads back equal."""
    config = _default()
    general = general_of(config)
    assert general.scenario == config.scenario.to_general()
    for key, gains in config.gains.items():
        assert dict(general.gains[key]) == {f.name: getattr(gains, f.name) for f in dataclasses.fields(gains)}
    assert general.observer_gamma == config.observer.Gamma
    assert general.observer_gain == config.observer.form
    from uvms.config import loads_general

    assert loads_general(to_toml(general)) == general


def test_a_converted_file_runs_the_planar_file_bit_for_bit(tmp_path: Path) -> None:
    """A planar file with its own plant and gains, and its conversion: the same rows, to the last bit."""
    config = _heavier(_default())
    gains = dict(config.gains)
    gains["csmc"] = dataclasses.replace(gains["csmc"], K=(2.5, 1.5))
    config = dataclasses.replace(
        config,
        gains=gains,
        observer=DOGains(Gamma=(150.0, 250.0)),
        scenario=config.scenario.replace(current=(0.05, -0.1)),
    )
    planar, general = tmp_path / "planar.toml", tmp_path / "general.toml"
    planar.write_text(to_toml(config), encoding="utf-8")
    said = _convert(planar, general)
    model = tmp_path / "general.model.toml"
    assert "wrote" in said
    assert model.is_file()
    assert 'model = "general.model.toml"' in general.read_text(encoding="utf-8")
    assert isinstance(load(general), GeneralConfig)
    rows = []
    for file in (planar, general):
        result = runner.invoke(
            app, ["compare", "--scenario", str(file), "--duration", "2", "--seed", "3", "--json", "-q"]
        )
        assert result.exit_code == 0, result.output
        rows.append(json.loads(result.stdout)["rows"])
    assert len(rows[0]) == 3
    assert rows[0] == rows[1]


def test_the_paper_converts_to_its_preset(tmp_path: Path) -> None:
    planar, general = tmp_path / "p.toml", tmp_path / "g.toml"
    planar.write_text(to_toml(_default()), encoding="utf-8")
    _convert(planar, general)
    assert not (tmp_path / "g.model.toml").exists()
    assert load_general(general).scenario.model == "paper-planar"
    assert load_general(general).scenario == _default().scenario.to_general()


def test_check_says_how_to_convert_a_planar_file(tmp_path: Path) -> None:
    planar = tmp_path / "p.toml"
    planar.write_text(to_toml(_default()), encoding="utf-8")
    result = runner.invoke(app, ["scenario", "check", str(planar)])
    assert result.exit_code == 0, result.output
    assert "uvms scenario convert FILE NEW.toml" in result.stdout


def test_what_the_general_form_cannot_hold_is_refused_in_one_line(tmp_path: Path) -> None:
    config = dataclasses.replace(_default(), observer=DOGains(coupling=False))
    with pytest.raises(NoCounterpart, match=r"^observer\.do\.coupling = False: "):
        general_of(config)
    planar, general = tmp_path / "p.toml", tmp_path / "g.toml"
    planar.write_text(to_toml(config), encoding="utf-8")
    result = runner.invoke(app, ["scenario", "convert", str(planar), str(general)])
    assert result.exit_code == 1
    assert result.output.count("\n") == 1
    assert "observer.do.coupling = False" in result.output
    assert not general.exists()


def test_a_general_file_or_an_existing_target_is_refused(tmp_path: Path) -> None:
    planar, general = tmp_path / "p.toml", tmp_path / "g.toml"
    planar.write_text(to_toml(_default()), encoding="utf-8")
    _convert(planar, general)
    again = runner.invoke(app, ["scenario", "convert", str(general), str(tmp_path / "h.toml")])
    assert again.exit_code == 1
    assert "is a general scenario file already" in again.output
    exists = runner.invoke(app, ["scenario", "convert", str(planar), str(general)])
    assert exists.exit_code == 1
    assert "exists; give --force" in exists.output
    _convert(planar, general, "--force")
