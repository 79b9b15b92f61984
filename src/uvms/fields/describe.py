"""Reading the description: each field's :class:`Setting` (rule, text, unit, default), and the checks."""

from __future__ import annotations

import dataclasses
import typing
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache
from typing import Any

from uvms.fields.messages import Invalid, Problem, fail, show
from uvms.fields.shapes import Number, Optional, PerAxis, Shape

# --- the text of a setting ---------------------------------------------------------------------


@dataclass(frozen=True)
class Doc:
    """What a setting is: ``text``, its ``unit`` and the ``source`` of its default (or a note).

    Rendered ``text [unit]. Source.`` when the source starts with a capital letter (a sentence of its
    own), ``text [unit]; source.`` otherwise. A table of numbers may give a unit per key (a mapping).
    ``example`` is a value to show for an optional setting that is absent by default.
    """

    text: str
    unit: str | Mapping[str, str] | None = None
    source: str | None = None
    example: Any = None

    def render(self) -> str:
        """The setting's sentence, e.g. ``Rigid-body mass m [kg]. ODIN dynamics file.``."""
        out = self.text
        if isinstance(self.unit, str) and self.unit:
            out += f" [{self.unit}]"
        if self.source:
            out += (". " if self.source[0].isupper() else "; ") + self.source
        return out if out.endswith((".", "?", "!")) else out + "."


# --- reading the description -------------------------------------------------------------------


@dataclass(frozen=True)
class Setting:
    """One field of a described dataclass, as the description gives it."""

    owner: type
    name: str
    type: Any
    shape: Shape | None
    """The rule; ``None`` for a table (``table`` is set)."""
    doc: Doc | None
    default: Any
    """The default value (``dataclasses.MISSING`` if none)."""
    table: type | None = None
    """The dataclass of a table field (or of each table of a list of them)."""
    count: int | None = None
    """For a list of tables: how many."""
    optional: bool = False
    """For a table: whether it may be left out (``None``, marked ``Optional()``), its owner resolving it."""

    def describe(self) -> str:
        """What a value must be, in words."""
        if self.shape is not None:
            return self.shape.describe()
        assert self.table is not None
        names = ", ".join(f.name for f in dataclasses.fields(self.table))
        if self.count is not None:
            return f"a list of {self.count} tables ({self.table.__name__}: {names})"
        return f"a table ({self.table.__name__}: {names})" + (" (or leave it out)" if self.optional else "")


def _strip(tp: Any) -> tuple[Any, list[Any]]:
    meta: list[Any] = []
    while typing.get_origin(tp) is typing.Annotated:
        tp, *extra = typing.get_args(tp)
        meta.extend(extra)
    return tp, meta


@cache
def settings(cls: type) -> tuple[Setting, ...]:
    """The settings of the dataclass ``cls``, in field order.

    A field typed by a dataclass is a table; marked ``Optional()`` (no shape), a table that may be
    left out (``None``).
    """
    hints = typing.get_type_hints(cls, include_extras=True)
    out = []
    for f in dataclasses.fields(cls):
        tp, meta = _strip(hints[f.name])
        shape = next((m for m in meta if isinstance(m, Shape)), None)
        doc = next((m for m in meta if isinstance(m, Doc)), None)
        default = f.default
        if f.default_factory is not dataclasses.MISSING:
            default = f.default_factory()
        table, count = None, None
        optional = isinstance(shape, Optional) and shape.shape is None
        if optional:
            if not dataclasses.is_dataclass(tp):
                raise TypeError(f"{cls.__name__}.{f.name}: Optional() without a shape is for a table's field")
            shape = None
        if shape is None:
            args = typing.get_args(tp)
            if dataclasses.is_dataclass(tp):
                table = tp
            elif typing.get_origin(tp) is tuple and args and all(dataclasses.is_dataclass(a) for a in args):
                table, count = args[0], len(args)
            else:
                raise TypeError(f"{cls.__name__}.{f.name}: give it a Shape or a dataclass type")
        out.append(Setting(cls, f.name, tp, shape, doc, default, table, count, optional))
    return tuple(out)


def setting(cls: type, name: str) -> Setting:
    """The setting ``name`` of ``cls``."""
    for s in settings(cls):
        if s.name == name:
            return s
    raise KeyError(f"{cls.__name__} has no setting {name!r}")


def doc_text(cls: type, name: str) -> str:
    """The sentence of a setting (its :class:`Doc`), or ``""``."""
    s = setting(cls, name)
    return s.doc.render() if s.doc else ""


def help_text(cls: type, name: str) -> str:
    """Help for a command-line option: ``Simulated time [s]; the paper's 200. Default 200.0.``."""
    s = setting(cls, name)
    text = doc_text(cls, name)
    if s.table is None and s.default is not dataclasses.MISSING and s.default is not None:
        text += f" Default {show(s.default)}."
    return text.strip()


def unit(cls: type, name: str) -> str:
    """The unit of a setting (``""`` if it has none)."""
    s = setting(cls, name)
    return s.doc.unit if s.doc and isinstance(s.doc.unit, str) else ""


def real_settings(cls: type) -> dict[str, bool]:
    """The real-valued settings of ``cls``, name → whether per axis, in field order.

    A :class:`~uvms.fields.shapes.PerAxis` setting (True) or a :class:`~uvms.fields.shapes.Number`
    that is not an integer (False); switches, words, integers and tables are not real values.
    """
    out = {}
    for s in settings(cls):
        if isinstance(s.shape, PerAxis):
            out[s.name] = True
        elif isinstance(s.shape, Number) and not s.shape.integer:
            out[s.name] = False
    return out


def units(cls: type, prefix: str = "") -> dict[str, str]:
    """``{dotted path: unit}`` of every setting under ``cls`` (tables opened, lists indexed ``[i]``).

    ``units(Scenario)`` has ``"duration": "s"``, ``"params.vehicle.mass": "kg"``,
    ``"params.arm.links[0].length": "m"``, ``"trajectory.params.omega": "rad/s"``, ...
    """
    out: dict[str, str] = {}
    for s in settings(cls):
        path = f"{prefix}.{s.name}" if prefix else s.name
        if s.table is not None:
            if s.count is None:
                out.update(units(s.table, path))
            else:
                for i in range(s.count):
                    out.update(units(s.table, f"{path}[{i}]"))
        elif s.doc is not None and isinstance(s.doc.unit, Mapping):
            out.update({f"{path}.{key}": u for key, u in s.doc.unit.items()})
        else:
            out[path] = s.doc.unit if s.doc and isinstance(s.doc.unit, str) else ""
    return out


# --- constructing: the checks every described dataclass runs -----------------------------------


def check(obj: Any) -> None:
    """Validate and store (normalised) every setting of the frozen dataclass ``obj``.

    Called by each ``__post_init__``; raises :class:`Invalid` listing every bad setting,
    ``Owner.name = value: rule`` one per line.
    """
    found: list[Problem] = []
    owner: type = type(obj)
    for s in settings(owner):
        value = getattr(obj, s.name)
        try:
            if s.shape is not None:
                stored = s.shape.check(value)
            elif s.count is None:
                assert s.table is not None
                if not isinstance(value, s.table) and not (value is None and s.optional):
                    raise fail(value, "must be " + s.describe())
                stored = value
            else:
                kind = s.table
                assert kind is not None
                items = tuple(value) if isinstance(value, list | tuple) else ()
                if len(items) != s.count or not all(isinstance(v, kind) for v in items):
                    raise fail(value, "must be " + s.describe())
                stored = items
        except Invalid as exc:
            found.extend(p.at((s.name,)) for p in exc.problems)
            continue
        if stored is not value:
            object.__setattr__(obj, s.name, stored)
    if found:
        raise Invalid(found, type(obj).__name__)


def refuse(obj: Any, problem: Problem) -> Invalid:
    """A rule that involves several fields, broken: :class:`Invalid` from ``obj``'s class."""
    return Invalid([problem], type(obj).__name__)
