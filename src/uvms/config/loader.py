"""Load, validate and build a scenario file: TOML → the dataclasses' own rules (every error at once).

The file's tables are the frozen dataclasses themselves (:mod:`uvms.fields` describes each setting
once): ``[scenario]`` is :class:`uvms.scenario.Scenario` without its ``params``, which sit at the top
as ``[params]``; ``[gains.KEY]`` has one table per controller of :data:`uvms.controllers.REGISTRY`,
``[observer.KEY]`` one per observer of :data:`uvms.observers.OBSERVERS` that has gains. A file is
validated through pydantic over those dataclasses with every key required (except the settings
whose absence means ``None``) and unknown keys refused; all its problems are reported together,
one line each, naming the file, the field (``scenario.noise.std[2]``), the value and the rule, in
the same words as the dataclasses' constructors use.
"""

from __future__ import annotations

import dataclasses
import re
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Annotated, Any

from uvms import fields
from uvms.controllers import REGISTRY
from uvms.fields import Doc, FrozenMap, Problem
from uvms.observers import OBSERVERS, DOGains
from uvms.params import UVMSParams
from uvms.scenario import Scenario, paper

__all__ = [
    "Config",
    "ConfigError",
    "default_config",
    "file_type",
    "from_dict",
    "kind_of",
    "load_file",
    "loads",
    "to_dict",
]


class ConfigError(ValueError):
    """A scenario file (or dict) that cannot be used; ``messages`` holds one line per problem."""

    def __init__(self, messages: Sequence[str]) -> None:
        self.messages: list[str] = list(messages)
        super().__init__("\n".join(self.messages))


@dataclass(frozen=True)
class Config:
    """What a scenario file holds: the scenario, the gains of every controller, the observer's gains."""

    scenario: Scenario = field(default_factory=paper)
    """The scenario (its ``params`` are the true plant)."""
    gains: Mapping[str, Any] = field(default_factory=lambda: {k: s.gains() for k, s in REGISTRY.items()})
    """Controller key (``csmc``, ``ntsmc``, ``nftsmc``) → its gains dataclass (read-only)."""
    observer: DOGains = field(default_factory=DOGains)
    """Gains of the disturbance observer (``do``)."""

    def __post_init__(self) -> None:
        if not isinstance(self.scenario, Scenario):
            raise ValueError(
                f"Config.scenario = a {type(self.scenario).__name__}: must be a Scenario (a "
                "SpatialScenario goes in a SpatialConfig)"
            )
        if not isinstance(self.observer, DOGains):
            raise ValueError(f"Config.observer = {self.observer!r}: must be a DOGains")
        gains = dict(self.gains)
        if set(gains) != set(REGISTRY):
            raise ValueError(f"Config.gains: give the gains of every controller: {', '.join(REGISTRY)}")
        for key, value in gains.items():
            if not isinstance(value, REGISTRY[key].gains):
                raise ValueError(
                    f"Config.gains[{key!r}] = {value!r}: must be a {REGISTRY[key].gains.__name__}"
                )
        object.__setattr__(self, "gains", FrozenMap({key: gains[key] for key in REGISTRY}))


def default_config() -> Config:
    """The built-in configuration: :func:`uvms.scenario.paper` and every default gain.

    ``NFTSMCGains()`` emits a :class:`~uvms.controllers.GainWarning` (the paper's γ = 1.4 ≤ p/q).
    """
    return Config()


# --- the file's tables, from the registries ---------------------------------------------------


@cache
def file_type() -> type:
    """The dataclass of a whole file (``[params]`` aside, which :func:`from_dict` moves into it).

    ``scenario`` is :class:`Scenario`; ``gains`` and ``observer`` are made from the registries.
    """
    gains = dataclasses.make_dataclass(
        "gains", [(key, spec.gains) for key, spec in REGISTRY.items()], frozen=True
    )
    observers = [(key, kind) for key, kind in OBSERVERS.items() if kind is not None]
    observer = dataclasses.make_dataclass("observer", observers, frozen=True)
    scenario_doc = Doc(
        "The working condition (uvms.scenario.Scenario); the defaults are the paper's uncertain working "
        "condition, Section 4 (uvms.scenario.paper())"
    )
    gains_doc = Doc(
        "Gains of each controller of uvms.controllers.REGISTRY, per task axis (x, y): a list of 2 "
        "numbers, or one number for both axes"
    )
    observer_doc = Doc(
        "Gains of each observer of uvms.observers.OBSERVERS, used by the labels ending in +KEY (do: the "
        "disturbance observer of the paper, eq. 17-20)"
    )
    return dataclasses.make_dataclass(
        "file",
        [
            ("scenario", Annotated[Scenario, scenario_doc]),
            ("gains", Annotated[gains, gains_doc]),
            ("observer", Annotated[observer, observer_doc]),
        ],
        frozen=True,
    )


def file_path(path: Sequence[str | int]) -> tuple[str | int, ...]:
    """A path in :func:`file_type` → the path in the file (``scenario.params...`` → ``params...``)."""
    path = tuple(path)
    return path[1:] if path[:2] == ("scenario", "params") else path


ROOT_KEYS = ("scenario", "params", "gains", "observer")
"""The top-level tables of a file, in the order :func:`to_dict` writes them."""


# --- plain dicts -------------------------------------------------------------------------------


def to_dict(config: Config) -> dict[str, Any]:
    """The plain-typed form of ``config``, laid out as the file is (``[scenario]``, ``[params]``, ...).

    ``None`` (``posture``, ``limits``) is left out, as TOML has no null.
    """
    scenario = fields.to_dict(config.scenario, omit_none=True)
    params = scenario.pop("params")
    return {
        "scenario": scenario,
        "params": params,
        "gains": {key: fields.to_dict(gains) for key, gains in config.gains.items()},
        "observer": {
            key: fields.to_dict(config.observer) for key, kind in OBSERVERS.items() if kind is DOGains
        },
    }


def from_dict(data: Any, source: str = "<config>") -> Config:
    """Validate ``data`` (the form of :func:`to_dict`) and build the :class:`Config`.

    Raises
    ------
    ConfigError
        With every problem, one line each, prefixed by ``source``.
    """
    if not isinstance(data, Mapping):
        raise ConfigError([f"{source}: must be a table of {', '.join(ROOT_KEYS)}; got {fields.show(data)}"])
    if kind_of(data) == "spatial":
        raise ConfigError(
            [
                f"{source}: a spatial scenario file (its [scenario] has a model key), where a planar one "
                "is wanted: uvms simulate and uvms compare run it; uvms.config.load_spatial loads it"
            ]
        )
    data, found = _hoist(dict(data))
    built = None
    try:
        built = fields.file_validator(file_type()).validate_python({"value": data}).value
    except ValueError as exc:  # pydantic's ValidationError is a ValueError
        found.extend(fields.problems(exc, file_type()))
    if found or built is None:
        raise ConfigError(list(dict.fromkeys(f"{source}: {_in_file(p).text()}" for p in found)))
    gains = {key: getattr(built.gains, key) for key in REGISTRY}
    (observer,) = (getattr(built.observer, key) for key, kind in OBSERVERS.items() if kind is DOGains)
    return Config(scenario=built.scenario, gains=gains, observer=observer)


def kind_of(data: Any) -> str:
    """``"spatial"`` if the plain form of a scenario file has a ``model`` key in ``[scenario]``.

    A planar file's plant is its top-level ``[params]``; a spatial file names its model instead.
    """
    scenario = data.get("scenario") if isinstance(data, Mapping) else None
    return "spatial" if isinstance(scenario, Mapping) and "model" in scenario else "planar"


def _hoist(data: dict[str, Any]) -> tuple[dict[str, Any], list[Problem]]:
    """Move ``[params]`` into ``[scenario]`` (where :class:`Scenario` holds it)."""
    found: list[Problem] = []
    scenario = data.get("scenario")
    if isinstance(scenario, Mapping):
        scenario = dict(scenario)
        if "params" in scenario:
            found.append(fields.unknown(("scenario", "params"), [], " (the plant is the top-level [params])"))
            del scenario["params"]
        if "params" in data:
            scenario["params"] = data.pop("params")
        data["scenario"] = scenario
    elif "params" in data:  # no [scenario] to move it into: check it on its own
        params = data.pop("params")
        try:
            fields.file_validator(UVMSParams).validate_python({"value": params})
        except ValueError as exc:
            found.extend(p.at(("scenario", "params")) for p in fields.problems(exc, UVMSParams))
    return data, found


def _in_file(problem: Problem) -> Problem:
    """A problem of :func:`file_type` seen in the file: ``params`` at the top, root keys suggested."""
    moved = dataclasses.replace(problem, path=file_path(problem.path))
    if moved.kind == "unknown" and len(moved.path) == 1:
        moved = fields.unknown(moved.path, ROOT_KEYS)
    return moved


def load_file(path: str | Path) -> Config:
    """Read, validate and build the scenario file ``path`` (TOML).

    Raises
    ------
    ConfigError
        If the file does not exist, is not valid TOML, or breaks the schema: every problem, one line
        each, naming the file and the field.
    """
    path = Path(path)
    return loads(read_text(path), str(path))


def read_text(path: Path) -> str:
    """The text of the scenario file ``path`` (planar or spatial), or a one-line :class:`ConfigError`."""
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


def loads(text: str, source: str = "<string>") -> Config:
    """Validate and build the scenario file held in ``text``; ``source`` names it in messages."""
    return from_dict(parse(text, source), source)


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
