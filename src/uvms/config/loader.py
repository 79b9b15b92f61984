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
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Annotated, Any

from uvms import fields
from uvms.config.files import FORMS, ConfigError, in_file, parse, read_text, table_form
from uvms.controllers import REGISTRY
from uvms.fields import Doc, FrozenMap, Problem
from uvms.observers import REGISTRY as OBSERVERS
from uvms.observers import DOGains
from uvms.params import UVMSParams
from uvms.plugins import on_change
from uvms.scenario import Scenario, planar_paper

__all__ = [
    "Config",
    "ConfigError",
    "build_planar",
    "default_config",
    "file_type",
    "from_dict",
    "load_file",
    "loads",
    "to_dict",
]


@dataclass(frozen=True)
class Config:
    """What a scenario file holds: the scenario, the gains of every controller, the observer's gains."""

    scenario: Scenario = field(default_factory=planar_paper)
    """The scenario (its ``params`` are the true plant)."""
    gains: Mapping[str, Any] = field(default_factory=lambda: {k: s.gains() for k, s in REGISTRY.items()})
    """Controller key (``csmc``, ``ntsmc``, ``nftsmc``) → its gains dataclass (read-only)."""
    observer: DOGains = field(default_factory=DOGains)
    """Gains of the disturbance observer (``do``)."""

    def __post_init__(self) -> None:
        if not isinstance(self.scenario, Scenario):
            raise ValueError(
                f"Config.scenario = a {type(self.scenario).__name__}: must be a Scenario (a "
                "GeneralScenario goes in a GeneralConfig)"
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

    def summary(self) -> str:
        """What the configuration holds, in a few words (``uvms scenario check``)."""
        return (
            f"a planar scenario: {self.scenario.duration:g} s (the paper-planar form; "
            "`uvms scenario convert FILE NEW.toml` writes it in the general form)"
        )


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
    observers = [(key, o.gains) for key, o in OBSERVERS.items() if o.gains is DOGains]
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


on_change(file_type.cache_clear)  # a controller registered later has its [gains.KEY] table


ROOT_KEYS = FORMS["paper-planar"].root_keys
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
            key: fields.to_dict(config.observer) for key, o in OBSERVERS.items() if o.gains is DOGains
        },
    }


def from_dict(data: Any, source: str = "<config>") -> Config:
    """Validate ``data`` (the form of :func:`to_dict`) and build the :class:`Config`.

    The paper-planar form is wanted (:func:`uvms.config.files.form_of`): a general file is
    refused in one line.

    Raises
    ------
    ConfigError
        With every problem, one line each, prefixed by ``source``.
    """
    table_form(data, source, "paper-planar")
    return build_planar(data, source)


def build_planar(data: Mapping[str, Any], source: str) -> Config:
    """The :class:`Config` of the paper-planar form's plain data (its form told by ``files.form_of``)."""
    data, found = _hoist(dict(data))
    built = None
    try:
        built = fields.file_validator(file_type()).validate_python({"value": data}).value
    except ValueError as exc:  # pydantic's ValidationError is a ValueError
        found.extend(fields.problems(exc, file_type()))
    if found or built is None:
        raise ConfigError(list(dict.fromkeys(f"{source}: {in_file(p, ROOT_KEYS).text()}" for p in found)))
    gains = {key: getattr(built.gains, key) for key in REGISTRY}
    (observer,) = (getattr(built.observer, key) for key, o in OBSERVERS.items() if o.gains is DOGains)
    return Config(scenario=built.scenario, gains=gains, observer=observer)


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


def loads(text: str, source: str = "<string>") -> Config:
    """Validate and build the scenario file held in ``text``; ``source`` names it in messages."""
    return from_dict(parse(text, source), source)
