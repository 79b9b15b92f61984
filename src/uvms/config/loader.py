"""Load, validate and build a scenario file: TOML → schema (every error at once) → frozen dataclasses.

A file is checked against :mod:`uvms.config.schema` before anything is built; all its problems are
reported together, one line each, naming the file, the field (``scenario.noise.std[2]``), the value
and what is allowed. Only a file that passes the schema is built into the dataclasses, whose own
checks (those that need several fields) are reported the same way.
"""

from __future__ import annotations

import difflib
import re
import tomllib
import types
import typing
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, TypeVar, Union, get_args, get_origin

import annotated_types
from pydantic import BaseModel, BeforeValidator, ValidationError

from uvms.config.schema import FileModel, TrajectoryModel
from uvms.controllers import REGISTRY, CSMCGains, NFTSMCGains, NTSMCGains
from uvms.controllers.base import gains_to_dict
from uvms.observers import DOGains
from uvms.params import ArmParams, LinkParams, UVMSParams, VehicleParams, WaterParams
from uvms.scenario import KINDS, Actuators, Noise, NullSpace, Scenario, Trajectory, paper

__all__ = ["Config", "ConfigError", "default_config", "from_dict", "load_file", "to_dict"]

T = TypeVar("T")
Gains = CSMCGains | NTSMCGains | NFTSMCGains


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
    """Controller key (``csmc``, ``ntsmc``, ``nftsmc``) → its gains dataclass."""
    observer: DOGains = field(default_factory=DOGains)
    """Gains of the disturbance observer (``do``)."""

    def __post_init__(self) -> None:
        if not isinstance(self.scenario, Scenario):
            raise ValueError(f"Config.scenario = {self.scenario!r}: must be a Scenario")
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
        object.__setattr__(self, "gains", {key: gains[key] for key in REGISTRY})


def default_config() -> Config:
    """The built-in configuration: :func:`uvms.scenario.paper` and every default gain.

    ``NFTSMCGains()`` emits a :class:`~uvms.controllers.GainWarning` (the paper's γ = 1.4 ≤ p/q).
    """
    return Config()


# --- plain dicts -------------------------------------------------------------------------------


def to_dict(config: Config) -> dict[str, Any]:
    """The plain-typed form of ``config``, laid out as the file is (``[scenario]``, ``[params]``, ...).

    ``None`` (``posture``, ``limits``) is left out, as TOML has no null.
    """
    scenario = config.scenario.to_dict()
    params = scenario.pop("params")
    for table in ("null_space", "actuators"):
        scenario[table] = {k: v for k, v in scenario[table].items() if v is not None}
    return {
        "scenario": scenario,
        "params": params,
        "gains": {key: gains_to_dict(gains) for key, gains in config.gains.items()},
        "observer": {"do": gains_to_dict(config.observer)},
    }


def from_dict(data: Any, source: str = "<config>") -> Config:
    """Validate ``data`` (the form of :func:`to_dict`) and build the :class:`Config`.

    Raises
    ------
    ConfigError
        With every problem, one line each, prefixed by ``source``.
    """
    try:
        model = FileModel.model_validate(data)
    except ValidationError as exc:
        messages = [_pydantic_message(source, e) for e in exc.errors()]
        raise ConfigError(list(dict.fromkeys(messages))) from None  # one line for a short list
    return _build(model, source)


def load_file(path: str | Path) -> Config:
    """Read, validate and build the scenario file ``path`` (TOML).

    Raises
    ------
    ConfigError
        If the file does not exist, is not valid TOML, or breaks the schema: every problem, one line
        each, naming the file and the field.
    """
    path = Path(path)
    if not path.exists():
        raise ConfigError([f"{path}: no such file (`uvms scenario new {path}` writes a template)"])
    if path.is_dir():
        raise ConfigError([f"{path}: is a directory, not a scenario file"])
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError([f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start})"]) from None
    except OSError as exc:
        raise ConfigError([f"{path}: cannot read it: {exc.strerror or exc}"]) from None
    return loads(text, str(path))


def loads(text: str, source: str = "<string>") -> Config:
    """Validate and build the scenario file held in ``text``; ``source`` names it in messages."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError([_toml_message(source, exc, text)]) from None
    return from_dict(data, source)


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


# --- building the dataclasses ------------------------------------------------------------------


def _build(model: FileModel, source: str) -> Config:
    errors: list[str] = []

    def make(path: str, build: Callable[[], T]) -> T | None:
        try:
            return build()
        except ValueError as exc:
            errors.append(_dataclass_message(source, path, exc))
            return None

    p, s = model.params, model.scenario
    vehicle = make("params.vehicle", lambda: VehicleParams(**p.vehicle.model_dump()))
    links = [
        make(f"params.arm.links[{i}]", lambda link=link: LinkParams(**link.model_dump()))  # type: ignore[misc]
        for i, link in enumerate(p.arm.links)
    ]
    water = make("params.water", lambda: WaterParams(**p.water.model_dump()))
    noise = make("scenario.noise", lambda: Noise(**s.noise.model_dump()))
    names = _trajectory_names(source, s.trajectory)
    errors.extend(names)
    trajectory = (
        None
        if names
        else make("scenario.trajectory", lambda: Trajectory(s.trajectory.kind, dict(s.trajectory.params)))
    )
    null_space = make("scenario.null_space", lambda: NullSpace(**s.null_space.model_dump()))
    actuators = make("scenario.actuators", lambda: Actuators(**s.actuators.model_dump()))
    g = model.gains
    gains = {
        "csmc": make("gains.csmc", lambda: CSMCGains(**g.csmc.model_dump())),
        "ntsmc": make("gains.ntsmc", lambda: NTSMCGains(**g.ntsmc.model_dump())),
        "nftsmc": make("gains.nftsmc", lambda: NFTSMCGains(**g.nftsmc.model_dump())),
    }
    observer = make("observer.do", lambda: DOGains(**model.observer.do.model_dump()))
    parts = (vehicle, *links, water, noise, trajectory, null_space, actuators)
    if errors or vehicle is None or water is None or links[0] is None or links[1] is None:
        raise ConfigError(errors)
    if any(part is None for part in parts):  # pragma: no cover - every None above has its message
        raise ConfigError(errors)
    arm = ArmParams(base_offset=p.arm.base_offset, links=(links[0], links[1]))
    params = UVMSParams(vehicle=vehicle, arm=arm, water=water)
    scalars = s.model_dump(exclude={"noise", "trajectory", "null_space", "actuators"})
    scenario = make(
        "scenario",
        lambda: Scenario(
            params=params,
            noise=noise,  # type: ignore[arg-type]
            trajectory=trajectory,  # type: ignore[arg-type]
            null_space=null_space,  # type: ignore[arg-type]
            actuators=actuators,  # type: ignore[arg-type]
            **scalars,
        ),
    )
    if errors or scenario is None or observer is None:
        raise ConfigError(errors)
    return Config(scenario=scenario, gains=gains, observer=observer)


def _trajectory_names(source: str, trajectory: TrajectoryModel) -> list[str]:
    """Unknown parameter names of the trajectory's kind, each with the nearest known one."""
    _, names, _ = KINDS[trajectory.kind]
    out = []
    for name in trajectory.params:
        if name not in names:
            out.append(
                f"{source}: unknown key 'scenario.trajectory.params.{name}' for kind {trajectory.kind!r}"
                + _suggest(name, list(names))
            )
    return out


_OWNER = re.compile(r"^[A-Z]\w*\.([\w./]+)(\s*(?:=|:).*)$", re.DOTALL)


def _dataclass_message(source: str, path: str, exc: ValueError) -> str:
    """``Owner.field = value: reason`` from a dataclass → ``source: path.field = value: reason``."""
    message = " ".join(str(exc).split())
    match = _OWNER.match(message)
    if match:
        return f"{source}: {path}.{match.group(1)}{match.group(2)}"
    return f"{source}: {path}: {message}"


# --- schema errors -----------------------------------------------------------------------------


def _path(loc: Sequence[int | str]) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _show(value: Any) -> str:
    from uvms.config.toml import format_value

    try:
        text = format_value(value)
    except (TypeError, ValueError):
        text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _suggest(key: str, known: list[str]) -> str:
    near = difflib.get_close_matches(key, known, n=1, cutoff=0.6)
    if near:
        return f"; did you mean {near[0]!r}?"
    return f"; known keys: {', '.join(known)}" if known else ""


_TYPE_ERRORS = {
    "missing",
    "model_type",
    "model_attributes_type",
    "dict_type",
    "tuple_type",
    "too_long",
    "too_short",
    "float_type",
    "float_parsing",
    "int_type",
    "int_from_float",
    "int_parsing",
    "bool_type",
    "bool_parsing",
    "literal_error",
}


def _pydantic_message(source: str, error: Any) -> str:
    loc = tuple(error["loc"])
    kind = error["type"]
    if kind == "missing" and loc and isinstance(loc[-1], int):  # a list too short: about the list
        loc, kind = loc[:-1], "too_short"
    path = _path(loc)
    if kind == "extra_forbidden":
        known = _known_keys(loc[:-1])
        return f"{source}: unknown key {path!r}" + _suggest(str(loc[-1]), known)
    expected = _expected(loc)
    if kind == "missing":
        return f"{source}: {path} is missing: give {expected}" if expected else f"{source}: {path} is missing"
    if kind in _TYPE_ERRORS and expected:
        allowed = f"must be {expected}"
    else:
        allowed = str(error["msg"]).replace("Input should be", "must be")
    return f"{source}: {path} = {_show(error['input'])}: {allowed}"


def _strip(tp: Any) -> tuple[Any, list[Any]]:
    """``Annotated[T, ...]`` → ``(T, metadata)`` (FieldInfo metadata flattened)."""
    meta: list[Any] = []
    while get_origin(tp) is typing.Annotated:
        base, *extra = get_args(tp)
        for item in extra:
            meta.extend(getattr(item, "metadata", None) or [item])
        tp = base
    return tp, meta


def _optional(tp: Any) -> tuple[Any, bool]:
    if get_origin(tp) in (Union, types.UnionType):
        args = [a for a in get_args(tp) if a is not type(None)]
        return args[0], len(args) < len(get_args(tp))
    return tp, False


def _type_at(loc: Sequence[int | str]) -> Any:
    """The schema's annotation (with its metadata) at ``loc``, or ``None``."""
    tp: Any = FileModel
    for part in loc:
        base, _ = _strip(tp)
        base, _ = _optional(base)
        base, _ = _strip(base)
        if isinstance(base, type) and issubclass(base, BaseModel):
            info = base.model_fields.get(part) if isinstance(part, str) else None
            if info is None:
                return None
            tp = typing.Annotated[info.annotation, *info.metadata] if info.metadata else info.annotation
        elif get_origin(base) is tuple and isinstance(part, int) and part < len(get_args(base)):
            tp = get_args(base)[part]
        elif get_origin(base) is dict and isinstance(part, str):
            tp = get_args(base)[1]
        else:
            return None
    return tp


def _known_keys(loc: Sequence[int | str]) -> list[str]:
    base, _ = _strip(_type_at(loc))
    base, _ = _optional(base)
    if isinstance(base, type) and issubclass(base, BaseModel):
        return list(base.model_fields)
    return []


def _expected(loc: Sequence[int | str]) -> str:
    tp = _type_at(loc)
    return "" if tp is None else describe(tp)


def describe(tp: Any, plural: bool = False) -> str:
    """What a value of schema type ``tp`` must be, in words (``a list of 5 numbers >= 0``)."""
    tp, meta = _strip(tp)
    tp, optional = _optional(tp)
    inner, more = _strip(tp)
    meta += more
    text = _describe(inner, meta, plural)
    if any(isinstance(m, BeforeValidator) for m in meta):
        text += " (or one number for both axes)"
    if optional:
        text += " (or leave it out)"
    return text


def _describe(tp: Any, meta: list[Any], plural: bool) -> str:
    s = "s" if plural else ""
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return (
            f"table{s} of {', '.join(tp.model_fields)}"
            if plural
            else f"a table ({', '.join(tp.model_fields)})"
        )
    origin = get_origin(tp)
    if origin is tuple:
        args = get_args(tp)
        return f"{'' if plural else 'a '}list{s} of {len(args)} {describe(args[0], plural=True)}"
    if origin is dict:
        return f"{'' if plural else 'a '}table{s} of finite numbers"
    if origin is Literal:
        return "one of " + ", ".join(repr(a) for a in get_args(tp))
    if tp is bool:
        return "true or false"
    bounds = []
    for m in meta:
        for attr, sign in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")):
            if isinstance(m, getattr(annotated_types, attr.capitalize())):
                bounds.append(f"{sign} {getattr(m, attr):g}")
    noun = "integer" if tp is int else "finite number"
    article = "" if plural else ("an " if tp is int else "a ")
    text = f"{article}{noun}{s}"
    return f"{text} {' and '.join(bounds)}" if bounds else text
