"""The one entry point of scenario files: read a file, tell its form by one rule, build it.

Every scenario file has one layout, ``[scenario]``, ``[gains.KEY]`` and ``[observer.do]``, and
one of two versioned forms of it, told apart by :func:`form_of` (the one mapping from a file's
keys to its form):

``general`` (form 2)
    ``[scenario]`` names its machine, ``model = NAME|FILE`` (a preset of ``uvms model list``,
    ``paper-planar`` among them, or a model file): :class:`~uvms.config.GeneralConfig`
    (:mod:`uvms.config.general`).
``paper-planar`` (form 1)
    No ``model``: the machine is ``paper-planar``, its parameters the top-level ``[params]``
    table (:class:`~uvms.params.UVMSParams`), the scenario the paper's planar fields:
    :class:`~uvms.config.Config` (:mod:`uvms.config.loader`). Today's planar files are this form
    and load unchanged.

A file holding keys of both forms (say ``model`` and ``[params]``) is refused in one line naming
the keys of each, before any field is checked. :func:`uvms.config.load` (:mod:`uvms.config.entry`)
reads either form; :func:`uvms.config.load_file` and :func:`uvms.config.load_general` want one
(a file of the other is refused in one line).
"""

from __future__ import annotations

import dataclasses
import re
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

from uvms import fields
from uvms.fields import Problem

__all__ = [
    "FORMS",
    "ConfigError",
    "Form",
    "file_path",
    "form_of",
    "in_file",
    "parse",
    "read_text",
    "scenario_kind",
    "table_form",
]


class ConfigError(ValueError):
    """A scenario file (or dict) that cannot be used; ``messages`` holds one line per problem."""

    def __init__(self, messages: Sequence[str]) -> None:
        self.messages: list[str] = list(messages)
        super().__init__("\n".join(self.messages))


@dataclass(frozen=True)
class Form:
    """One form of the scenario file: its name, its top-level tables, what it is in words."""

    name: str
    """``general`` or ``paper-planar``."""
    root_keys: tuple[str, ...]
    """The top-level tables, in the order the file is written."""
    says: str
    """What the form is, for the one-line refusals."""


FORMS: dict[str, Form] = {
    "general": Form(
        "general",
        ("scenario", "gains", "observer"),
        "a general scenario file (its [scenario] names its machine: model)",
    ),
    "paper-planar": Form(
        "paper-planar",
        ("scenario", "params", "gains", "observer"),
        "a paper-planar scenario file (no model: its plant is the top-level [params])",
    ),
}
"""The forms of a scenario file by name (:func:`form_of` tells which a file has)."""


@cache
def _marks() -> tuple[frozenset[str], frozenset[str]]:
    """The ``[scenario]`` keys only the general form has, and those only the paper-planar form has."""
    from uvms.scenario import GeneralScenario, Scenario

    planar = {f.name for f in dataclasses.fields(Scenario)} - {"params"}
    general = {f.name for f in dataclasses.fields(GeneralScenario)}
    return frozenset(general - planar), frozenset(planar - general)


def form_of(data: Any, source: str = "<config>", want: str | None = None) -> str:
    """The form of the plain data of a scenario file: ``general`` or ``paper-planar``.

    A ``[scenario]`` key only the general form has (``model``, ``thrusters``, ...) makes it
    general; the top-level ``[params]`` or a key only the planar form has (``trajectory``,
    ``actuators``, ...) makes it paper-planar; with neither, ``want`` (or paper-planar).

    Raises
    ------
    ConfigError
        In one line naming the keys, if ``data`` holds keys of both forms, or (``want`` given) of
        the other form only.
    """
    general_only, planar_only = _marks()
    scenario = data.get("scenario") if isinstance(data, Mapping) else None
    keys = set(scenario) if isinstance(scenario, Mapping) else set()
    general = sorted(f"scenario.{k}" for k in keys & general_only)
    planar = sorted(f"scenario.{k}" for k in keys & planar_only)
    if isinstance(data, Mapping) and "params" in data:
        planar.insert(0, "params")
    if general and planar:
        raise ConfigError(
            [
                f"{source}: mixes the two forms of a scenario file: {_shown(general)} (general: "
                f"[scenario] model names the machine) with {_shown(planar)} (paper-planar: the plant "
                "is [params]); keep one form (`uvms scenario new FILE --spatial --model paper-planar` "
                "writes the general one of the paper's machine)"
            ]
        )
    found = "general" if general else "paper-planar" if planar else want or "paper-planar"
    if want is not None and found != want:
        raise ConfigError(
            [
                f"{source}: {FORMS[found].says}, where {FORMS[want].says} is wanted "
                f"({_shown(general or planar)}); uvms.config.load reads either form"
            ]
        )
    return found


def _shown(marks: list[str]) -> str:
    """The keys that mark a form, as a refusal names them: ``model`` alone, or the first three."""
    if "scenario.model" in marks:
        return "scenario.model"
    return ", ".join(marks[:3]) + (", ..." if len(marks) > 3 else "")


def table_form(data: Any, source: str, want: str | None = None) -> str:
    """:func:`form_of` of ``data``, which must be a table (a one-line :class:`ConfigError` if not)."""
    if not isinstance(data, Mapping):
        roots = FORMS[want or "general"].root_keys
        raise ConfigError([f"{source}: must be a table of {', '.join(roots)}; got {fields.show(data)}"])
    return form_of(data, source, want)


def file_path(path: Sequence[str | int]) -> tuple[str | int, ...]:
    """A path in a file's dataclass → the path in the file (``scenario.params...`` → ``params...``)."""
    path = tuple(path)
    return path[1:] if path[:2] == ("scenario", "params") else path


def in_file(problem: Problem, root_keys: Sequence[str]) -> Problem:
    """A problem of a file's dataclass as the file shows it: ``params`` at the top, root keys suggested."""
    moved = dataclasses.replace(problem, path=file_path(problem.path))
    if moved.kind == "unknown" and len(moved.path) == 1:
        moved = fields.unknown(moved.path, root_keys)
    return moved


def scenario_kind(path: str | Path) -> str:
    """``"spatial"`` for a general scenario file, ``"planar"`` for a paper-planar one (:func:`form_of`).

    Raises
    ------
    ConfigError
        If the file cannot be read, is not valid TOML, or mixes the two forms.
    """
    path = Path(path)
    return "spatial" if form_of(parse(read_text(path), str(path)), str(path)) == "general" else "planar"


def read_text(path: Path) -> str:
    """The text of the scenario file ``path``, or a one-line :class:`ConfigError`."""
    if not path.exists():
        raise ConfigError([f"{path}: no such file (`uvms scenario new {path}` writes a template)"])
    if path.is_dir():
        raise ConfigError([f"{path}: is a directory, not a scenario file"])
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError([f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start})"]) from None
    except OSError as exc:
        raise ConfigError([f"{path}: cannot read it: {exc.strerror or exc}"]) from None


def parse(text: str, source: str) -> dict[str, Any]:
    """The TOML ``text`` as plain data, or a :class:`ConfigError` giving the line and column."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError([_toml_message(source, exc, text)]) from None


def _toml_message(source: str, exc: tomllib.TOMLDecodeError, text: str) -> str:
    message = str(exc)
    line, col = getattr(exc, "lineno", None), getattr(exc, "colno", None)  # Python >= 3.14
    match = re.search(r"\s*\(at line (\d+), column (\d+)\)", message)
    if match:
        line, col = int(match.group(1)), int(match.group(2))
        message = message[: match.start()] + message[match.end() :]
    elif line is None:
        match = re.search(r"\s*\(at end of document\)", message)
        if match:
            message = message[: match.start()] + message[match.end() :]
            last = text.count("\n") + (0 if text.endswith("\n") else 1)
            return f"{source}: at the end of the file (line {last}): not valid TOML: {message}"
    where = f"line {line}, column {col}: " if line is not None else ""
    return f"{source}: {where}not valid TOML: {message}"
