"""TOML model files: read (every error at once, with "did you mean"), write, and the shipped presets.

A model file is :meth:`ModelSpec.to_dict` written as TOML (``docs/model-files.md``). Reading one
goes TOML → pydantic over the frozen dataclasses themselves (``TypeAdapter(ModelSpec)``, unknown
keys forbidden, numbers strict) → the dataclasses' own checks. Every problem is reported, one
line each, with the file, the field path (``bodies[2].joint.axis``), the value and the rule.
"""

from __future__ import annotations

import dataclasses
import difflib
import re
import tomllib
import types
import typing
from collections.abc import Mapping, Sequence
from functools import cache, lru_cache
from importlib import resources
from pathlib import Path
from typing import Any, get_args, get_origin

from pydantic import TypeAdapter, ValidationError

from uvms.fields import format_value, key_text, path_text, show, suggest
from uvms.models.spec import ModelError, ModelSpec

__all__ = ["PRESETS", "from_dict", "load_toml", "loads", "preset", "to_toml"]


@cache
def _adapter() -> TypeAdapter[ModelSpec]:
    return TypeAdapter(ModelSpec)


def from_dict(data: Any, source: str = "<model>") -> ModelSpec:
    """Validate ``data`` (the form of :meth:`ModelSpec.to_dict`) and build the :class:`ModelSpec`.

    Raises
    ------
    ModelError
        With every problem, one line each, prefixed by ``source``.
    """
    if not isinstance(data, Mapping):
        raise ModelError([f"{source}: a model must be a table (dict), not {type(data).__name__}"])
    try:
        return _adapter().validate_python(dict(data))
    except ValidationError as exc:
        messages = [m for e in exc.errors() for m in _messages(source, e)]
        raise ModelError(list(dict.fromkeys(messages))) from None
    except ModelError as exc:  # pragma: no cover - pydantic wraps the dataclasses' errors
        raise ModelError([f"{source}: {m}" for m in exc.messages]) from None


def loads(text: str, source: str = "<string>") -> ModelSpec:
    """Validate and build the model file held in ``text``; ``source`` names it in messages.

    The last few texts' models are kept (a :class:`ModelSpec` is frozen): a spatial run's packing
    reads its scenario's model three times, and parsing and validating it was 70 % of that
    packing's time (0.06 of 0.086 s), which the batch of a sweep (:mod:`uvms.simulation.batch`)
    spends in one thread before its runs spread over the cores. A changed file is a new text.
    """
    return _loads(text, source)


@lru_cache(maxsize=16)
def _loads(text: str, source: str) -> ModelSpec:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ModelError([f"{source}: not valid TOML: {exc}"]) from None
    return from_dict(data, source)


def load_toml(path: str | Path) -> ModelSpec:
    """Read, validate and build the TOML model file ``path`` (``uvms.models.load_file``: URDFs too)."""
    path = Path(path)
    if not path.is_file():
        raise ModelError([f"{path}: no such model file"])
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ModelError(
            [f"{path}: not a model file: not UTF-8 text (a binary file?); give a TOML file or a .urdf"]
        ) from None
    except OSError as exc:
        raise ModelError([f"{path}: cannot read it: {exc}"]) from None
    return loads(text, str(path))


# --- presets -----------------------------------------------------------------------------------


def _preset_files() -> dict[str, Any]:
    folder = resources.files("uvms.models") / "presets"
    return {p.name[: -len(".toml")]: p for p in folder.iterdir() if p.name.endswith(".toml")}


PRESETS: tuple[str, ...] = tuple(sorted(_preset_files()))
"""The names of the shipped model files (``src/uvms/models/presets/NAME.toml``)."""


def preset(name: str) -> ModelSpec:
    """The shipped model ``name`` (one of :data:`PRESETS`)."""
    files = _preset_files()
    if name not in files:
        near = difflib.get_close_matches(str(name), list(files), n=1)
        hint = f"; did you mean {near[0]!r}?" if near else ""
        raise ValueError(f"preset {name!r}: no such model{hint} Presets: {', '.join(sorted(files))}")
    return loads(files[name].read_text(encoding="utf-8"), f"preset {name}")


# --- error messages ----------------------------------------------------------------------------


def _clean(loc: Sequence[int | str]) -> tuple[int | str, ...]:
    """Drop pydantic's union-member tags (``tuple[float, ...]``) from a location."""
    return tuple(p for p in loc if isinstance(p, int) or re.fullmatch(r"\w+", p))


def _dataclass_at(loc: Sequence[int | str], root: type) -> type | None:
    """The dataclass whose field ``loc`` would name (following fields, items, optionals) from ``root``."""
    tp: Any = root
    for part in loc:
        while get_origin(tp) is typing.Annotated:
            tp = get_args(tp)[0]
        args = [a for a in get_args(tp) if a is not type(None)]
        if get_origin(tp) in (typing.Union, types.UnionType) and args:
            tp = args[0]
        if dataclasses.is_dataclass(tp) and isinstance(part, str):
            tp = typing.get_type_hints(tp, include_extras=True).get(part)
        elif get_origin(tp) is tuple and isinstance(part, int):
            tp = get_args(tp)[0]
        elif get_origin(tp) is dict and isinstance(part, str):
            tp = get_args(tp)[1]
        else:
            return None
    while get_origin(tp) is typing.Annotated:
        tp = get_args(tp)[0]
    args = [a for a in get_args(tp) if a is not type(None)]
    if get_origin(tp) in (typing.Union, types.UnionType) and args:
        tp = args[0]
    return tp if isinstance(tp, type) and dataclasses.is_dataclass(tp) else None


def _messages(source: str, error: Any, root: type = ModelSpec) -> list[str]:
    """One pydantic error as message lines: ``source: path = value: rule`` (a misspelt key: the nearest)."""
    loc = _clean(error["loc"])
    kind = error["type"]
    path = path_text(loc)
    if kind in ("unexpected_keyword_argument", "extra_forbidden"):
        cls = _dataclass_at(loc[:-1], root)
        known = [f.name for f in dataclasses.fields(cls)] if cls is not None else []
        return [f"{source}: unknown key {path!r}{suggest(str(loc[-1]), known)}"]
    if kind in ("missing", "missing_argument"):
        return [f"{source}: {path} is missing"]
    if kind == "value_error":
        ctx = error.get("ctx", {}).get("error")
        lines = (
            ctx.messages if isinstance(ctx, ModelError) else [str(error["msg"]).removeprefix("Value error, ")]
        )
        return [f"{source}: {path}: {line}" if path else f"{source}: {line}" for line in lines]
    rule = str(error["msg"]).replace("Input should be", "must be")
    value = error.get("input")
    if kind in ("greater_than", "greater_than_equal") and isinstance(value, int | float) and value < 0:
        rule += " (it is negative)"
    return [f"{source}: {path} = {show(error['input'])}: {rule}"]


# --- writing -----------------------------------------------------------------------------------


def to_toml(spec: ModelSpec) -> str:
    """``spec`` as the text of a model file; :func:`loads` reads it back to an equal spec."""
    d = spec.to_dict()
    lines: list[str] = []
    for key in ("format", "name", "description"):
        lines.append(f"{key} = {format_value(d[key])}")
    if d.get("references"):
        lines.append("references = [")
        lines.extend(f"    {format_value(r)}," for r in d["references"])
        lines.append("]")
    if "thruster_dofs" in d:
        lines.append(f"thruster_dofs = {format_value(d['thruster_dofs'])}")
    for table in ("sources", "water", "base"):
        if d.get(table) or table != "sources":
            lines += ["", f"[{table}]"]
            lines += [f"{key_text(k)} = {format_value(v)}" for k, v in d[table].items()]
    for array in ("bodies", "frames", "thrusters"):
        for item in d.get(array, []):
            lines += ["", f"[[{array}]]"]
            lines += [
                f"{key_text(k)} = {format_value(v)}"
                for k, v in item.items()
                if not (k == "sources" and not v)
            ]
    for name, curve in d.get("curves", {}).items():
        lines += ["", f"[curves.{key_text(name)}]"]
        lines += [f"{key_text(k)} = {format_value(v)}" for k, v in curve.items()]
    return "\n".join(lines) + "\n"
