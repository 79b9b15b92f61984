"""The CLI's option help is generated from the single description of the settings, and kept so."""

from __future__ import annotations

from typer.testing import CliRunner

from uvms.cli import _settings, app
from uvms.config.help_text import choices_help, defaults_help, run_help, sweep_help
from uvms.fields import doc_text
from uvms.scenario import Scenario


def test_the_generated_help_equals_the_description() -> None:
    assert run_help() == _settings.RUN, "regenerate: python -m uvms.config.help_text"
    assert sweep_help() == _settings.SWEEP, "regenerate: python -m uvms.config.help_text"
    assert choices_help() == _settings.CHOICES, "regenerate: python -m uvms.config.help_text"
    assert defaults_help() == _settings.DEFAULTS, "regenerate: python -m uvms.config.help_text"


def test_controller_help_lists_the_registry_and_duration_says_it_depends_on_the_scenario() -> None:
    from uvms.controllers import REGISTRY

    shown = " ".join(CliRunner().invoke(app, ["simulate", "--help"], terminal_width=200).output.split())
    assert f"Controller: {', '.join(REGISTRY)}." in shown
    assert "ctc" in REGISTRY  # the registry's fourth, which the old hand-written help left out
    for command in ("simulate", "compare", "sweep"):
        shown = " ".join(CliRunner().invoke(app, [command, "--help"], terminal_width=200).output.split())
        assert "200 s on the paper's scenario, 60 s on the spatial one" in shown, command


def test_simulate_help_shows_each_setting_as_described() -> None:
    shown = " ".join(CliRunner().invoke(app, ["simulate", "--help"], terminal_width=200).output.split())
    for name in ("uncertainty", "duration", "dt"):
        assert doc_text(Scenario, name) in shown, name
