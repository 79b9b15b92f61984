"""Every command's ``--help`` shows what its source says: units in brackets and ``A:B:N`` survive.

Rich reads ``[s]`` as markup and ``:B:`` as an emoji; the help is therefore printed without markup.
This test walks every command, renders its help, and checks each bracketed unit and each ``A:B:N``
written in an option's help (and in the command's docstring) literally in the output.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import pytest
import typer
from typer.testing import CliRunner

from uvms.cli import app

TOKENS = re.compile(r"\[[^\]\s][^\]]*\]|A:B:N")


def _commands() -> list[tuple[list[str], Any]]:
    root = typer.main.get_command(app)  # typer's own click: walk by duck typing
    found: list[tuple[list[str], Any]] = []

    def walk(path: list[str], command: Any) -> None:
        found.append((path, command))
        for name, sub in getattr(command, "commands", {}).items():
            walk([*path, name], sub)

    walk([], root)
    return found


COMMANDS = _commands()


def _flat(text: str) -> str:
    return " ".join(text.split())


@pytest.mark.parametrize(("path", "command"), COMMANDS, ids=[" ".join(p) or "uvms" for p, _ in COMMANDS])
def test_help_shows_every_unit_and_range_syntax(path: list[str], command: Any) -> None:
    result = CliRunner().invoke(app, [*path, "--help"], terminal_width=80)
    assert result.exit_code == 0, result.output
    shown = _flat(result.output)
    wanted = set(TOKENS.findall(command.help or ""))
    for param in command.params:
        wanted |= set(TOKENS.findall(getattr(param, "help", None) or ""))
    missing = sorted(token for token in wanted if token not in shown)
    assert not missing, f"uvms {' '.join(path)} --help lost {missing}"
    assert "🅱" not in result.output


def test_the_check_sees_units_where_there_are_some() -> None:
    """The walk is not empty-handed: the run options' units are among the checked tokens."""
    tokens = {
        token
        for _, command in COMMANDS
        for param in command.params
        for token in TOKENS.findall(getattr(param, "help", None) or "")
    }
    assert {"[s]", "[m/s]", "A:B:N"} <= tokens


@pytest.mark.parametrize(("path", "command"), COMMANDS, ids=[" ".join(p) or "uvms" for p, _ in COMMANDS])
def test_every_help_screen_fits_80_columns(path: list[str], command: Any) -> None:
    shown = CliRunner().invoke(app, [*path, "--help"], terminal_width=80, env={"COLUMNS": "80"})
    assert shown.exit_code == 0, shown.output
    wide = [line for line in shown.output.splitlines() if len(line) > 80]
    assert not wide, wide


def test_version_prints_the_installed_version() -> None:
    from importlib.metadata import version

    shown = CliRunner().invoke(app, ["--version"])
    assert shown.exit_code == 0
    assert shown.output == f"uvms {version('uvms')}\n"


def test_one_spelling_of_out_and_the_old_one_hidden() -> None:
    for path, command in COMMANDS:
        names = {name for param in command.params for name in param.opts}
        assert "--output" not in names or any(
            "--output" in param.opts and param.hidden for param in command.params
        ), path
        helped = CliRunner().invoke(app, [*path, "--help"], terminal_width=200).output
        assert "--output" not in helped, path


def test_every_option_the_docs_show_a_command_with_is_an_option_of_that_command() -> None:
    root = Path(__file__).resolve().parents[2]
    options = {
        tuple(path): {o for p in command.params for o in (*p.opts, *p.secondary_opts)}
        for path, command in COMMANDS
    }
    shown = re.compile(r"uvms ((?:scenario|model) )?([a-z-]+)((?: [^`|#&]*)?)")
    checked = 0
    for doc in [root / "README.md", *sorted((root / "docs").glob("*.md"))]:
        for line in doc.read_text(encoding="utf-8").splitlines():
            for match in shown.finditer(line):
                group, name, rest = match.groups()
                path = (*([group.strip()] if group else []), name)
                if path not in options:
                    continue
                for option in re.findall(r"(?<![\w-])--[a-z][a-z0-9-]*", rest):
                    checked += 1
                    assert option in options[path] | {"--help"}, f"{doc.name}: uvms {' '.join(path)} {option}"
    assert checked > 50  # the scan sees the docs' commands
