"""The reference of the model file and the hydro file (``docs/model-files.md``), from the one description.

Every key is a field of the frozen dataclasses of :mod:`uvms.models.spec` (and the hydro file's of
:mod:`uvms.models.urdf`); its unit and meaning are the field's docstring, its rule comes from its
type (the pydantic constraints the loader enforces), its default from the dataclass. Nothing here is
written twice: ``tests/models/test_model_docs.py`` keeps the docs equal to :func:`reference`.
"""

from __future__ import annotations

import ast
import dataclasses
import inspect
import itertools
import re
import textwrap
import types
import typing
from functools import cache
from typing import Any, get_args, get_origin

from uvms.fields import format_value
from uvms.models.spec import (
    Base,
    Body,
    Cylinder,
    Frame,
    Inertia,
    Joint,
    ModelSpec,
    Origin,
    ThrustCurve,
    Thruster,
    Water,
)
from uvms.models.urdf import Hydro, HydroFile

__all__ = ["TABLES", "field_docs", "reference"]

TABLES: tuple[tuple[str, type, str], ...] = (
    ("(top level)", ModelSpec, "The keys outside any table."),
    ("[water]", Water, "The water the machine is in."),
    ("[base]", Base, "The base body (the vehicle) and how it is joined to the earth."),
    ("[[bodies]]", Body, "One table per rigid body, the base first, then down the chain."),
    ("bodies.inertia", Inertia, "An inline table: the inertia about the centre of mass, in body axes."),
    ("bodies.joint", Joint, "An inline table: the joint to the parent (every body but the base)."),
    ("bodies.hydro_origin", Origin, "An inline table: the frame of the added mass and damping."),
    ("bodies.cylinder", Cylinder, "An inline table: a slender cylinder for strip-theory cross-flow drag."),
    ("[[frames]]", Frame, "Named frames fixed to a body (an end-effector, a sensor)."),
    ("[[thrusters]]", Thruster, "The vehicle's thrusters, on the base body."),
    ("[curves.NAME]", ThrustCurve, "A thrust curve, named by the thrusters' curve key."),
)
"""The model file's tables, in the order of the reference."""

HYDRO_TABLES: tuple[tuple[str, type, str], ...] = (
    ("(top level)", HydroFile, "The keys outside any table (thrusters and curves as a model file's)."),
    ("[links.NAME]", Hydro, "The water terms of the URDF link NAME, in that link's frame."),
)
"""The hydro file's tables (``uvms model import --hydro``, :func:`uvms.models.from_urdf`)."""


@cache
def field_docs(cls: type) -> dict[str, str]:
    """The docstrings written under the fields of the dataclass ``cls``, by field name."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
    body = tree.body[0].body  # type: ignore[attr-defined]
    out: dict[str, str] = {}
    for node, after in itertools.pairwise(body):
        if (
            isinstance(node, ast.AnnAssign)
            and isinstance(node.target, ast.Name)
            and isinstance(after, ast.Expr)
            and isinstance(after.value, ast.Constant)
            and isinstance(after.value.value, str)
        ):
            out[node.target.id] = " ".join(inspect.cleandoc(after.value.value).split())
    return out


def _rule(tp: Any) -> str:
    """What a value of type ``tp`` must be, in words (the loader's constraints)."""
    origin = get_origin(tp)
    if origin is typing.Annotated:
        base, *meta = get_args(tp)
        words = _rule(base)
        for m in meta:
            for c in getattr(m, "metadata", [m]):
                if getattr(c, "gt", None) is not None:  # pydantic's annotated-types Gt, Ge
                    words += f" > {c.gt:g}"
                elif getattr(c, "ge", None) is not None:
                    words += f" >= {c.ge:g}"
        return words
    if origin in (typing.Union, types.UnionType):
        args = get_args(tp)
        if type(None) in args:
            rest = [a for a in args if a is not type(None)]
            return " or ".join(_rule(a) for a in rest) + "; may be left out"
        return " or ".join(_rule(a) for a in args)
    if origin is typing.Literal:
        return "one of " + ", ".join(f'"{a}"' for a in get_args(tp))
    if origin is tuple:
        args = get_args(tp)
        if len(args) == 2 and args[1] is Ellipsis:
            inner = _rule(args[0])
            if inner.startswith("a list"):
                return "a 6 × 6 nested list"
            return f"a list of {_plural(inner)}"
        return f"a list of {len(args)} {_plural(_rule(args[0]))}"
    if origin in (dict, typing.Mapping) or (
        origin is not None and getattr(origin, "__name__", "") == "Mapping"
    ):
        return f"a table of {_plural(_rule(get_args(tp)[1]))} by name"
    if dataclasses.is_dataclass(tp):
        return f"a table ({tp.__name__})"  # type: ignore[union-attr]
    return {float: "a finite number", int: "an integer", str: "a string", bool: "true or false"}.get(
        tp, str(tp)
    )


def _plural(words: str) -> str:
    for one, many in (
        ("a finite number", "finite numbers"),
        ("an integer", "integers"),
        ("a string", "strings"),
        ("a table", "tables"),
    ):
        if words.startswith(one):
            return many + words[len(one) :]
    return words.removeprefix("a ").removeprefix("an ")


def _default(f: dataclasses.Field[Any]) -> str:
    if f.default is not dataclasses.MISSING:
        value = f.default
    elif f.default_factory is not dataclasses.MISSING:
        value = f.default_factory()
    else:
        return "required"
    if value is None:
        return "(absent)"
    if dataclasses.is_dataclass(value):
        return "the defaults below"
    if isinstance(value, dict) and not value:
        return "none"
    if isinstance(value, tuple) and not value:
        return "none"
    return f"`{format_value(value)}`"


def _table(title: str, cls: type, doc: str) -> list[str]:
    hints = typing.get_type_hints(cls, include_extras=True)
    docs = field_docs(cls)
    lines = [f"### `{title}`" if not title.startswith("(") else f"### {title}", "", doc, ""]
    lines += ["| key | must be | default | meaning [unit] |", "|---|---|---|---|"]
    for f in dataclasses.fields(cls):
        meaning = _markdown(docs.get(f.name, ""))
        lines.append(f"| `{f.name}` | {_rule(hints[f.name])} | {_default(f)} | {meaning} |")
    return [*lines, ""]


def _markdown(text: str) -> str:
    """A docstring's reST as Markdown in a table cell: ``x`` → `x`, None → absent, | escaped."""
    text = re.sub(r":\w+:`~?([^`]+)`", r"`\1`", text).replace("``", "`")
    return re.sub(r"\bNone\b", "absent", text).replace("|", "\\|")


def reference() -> str:
    """The generated part of ``docs/model-files.md``: every key of both files (Markdown)."""
    lines = ["## Every key of a model file", ""]
    for title, cls, doc in TABLES:
        lines += _table(title, cls, doc)
    lines += ["## Every key of a hydro file", ""]
    for title, cls, doc in HYDRO_TABLES:
        lines += _table(title, cls, doc)
    return "\n".join(lines).rstrip("\n") + "\n"
