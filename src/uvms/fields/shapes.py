"""The rules of settings: one validator per shape of value, used by constructors and by pydantic alike."""

from __future__ import annotations

import math
import typing
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from numbers import Integral, Real
from typing import Any

import numpy as np
from typing_extensions import override

from uvms.fields.messages import Invalid, Problem, fail

_K = typing.TypeVar("_K", str, int)


class Shape:
    """The rule of a setting. ``check(value)`` returns the stored value or raises :class:`Invalid`."""

    def describe(self, plural: bool = False) -> str:
        """What a value must be, in words (``a finite number > 0``; ``finite numbers > 0``)."""
        raise NotImplementedError

    def check(self, value: Any) -> Any:
        """The value to store, or :class:`Invalid` naming the rule."""
        raise NotImplementedError

    def __get_pydantic_core_schema__(self, source: Any, handler: Any) -> Any:
        """Pydantic validates this setting with :meth:`check` itself: the same rule, the same words."""
        from pydantic_core import core_schema

        return core_schema.no_info_plain_validator_function(self.check)


def _is_number(value: Any) -> bool:
    if isinstance(value, bool):
        return False
    return isinstance(value, Real) and math.isfinite(float(value))


@dataclass(frozen=True)
class Number(Shape):
    """A finite number (an integer is fine), or an integer if ``integer``, within optional bounds."""

    gt: float | None = None
    ge: float | None = None
    lt: float | None = None
    integer: bool = False

    def _bounds(self) -> list[tuple[str, str, float]]:
        pairs = (
            ("gt", ">", "greater than"),
            ("ge", ">=", "greater than or equal to"),
            ("lt", "<", "less than"),
        )
        return [(sign, words, b) for attr, sign, words in pairs if (b := getattr(self, attr)) is not None]

    @override
    def describe(self, plural: bool = False) -> str:
        noun = "integer" if self.integer else "finite number"
        article = "" if plural else ("an " if self.integer else "a ")
        text = f"{article}{noun}{'s' if plural else ''}"
        bounds = " and ".join(f"{sign} {b:g}" for sign, _, b in self._bounds())
        return f"{text} {bounds}" if bounds else text

    @override
    def check(self, value: Any) -> Any:
        ok = isinstance(value, Integral) if self.integer else _is_number(value)
        if not ok or isinstance(value, bool):
            raise fail(value, "must be " + self.describe())
        x = int(value) if self.integer else float(value)
        for sign, words, b in self._bounds():
            if not {">": x > b, ">=": x >= b, "<": x < b}[sign]:
                raise fail(value, f"must be {words} {b:g}")
        return x


FINITE = Number()
POSITIVE = Number(gt=0)
NON_NEGATIVE = Number(ge=0)


def _each(shape: Shape, items: Iterable[tuple[_K, Any]]) -> dict[_K, Any]:
    """Each item checked by ``shape``; every bad one reported, at its key or index."""
    out: dict[_K, Any] = {}
    found: list[Problem] = []
    for key, item in items:
        try:
            out[key] = shape.check(item)
        except Invalid as exc:
            found.extend(p.at((key,)) for p in exc.problems)
    if found:
        raise Invalid(found)
    return out


@dataclass(frozen=True)
class OddInteger(Shape):
    """A positive odd integer (the exponents p, q of the terminal surfaces)."""

    @override
    def describe(self, plural: bool = False) -> str:
        return "positive odd integers" if plural else "a positive odd integer"

    @override
    def check(self, value: Any) -> int:
        if isinstance(value, bool) or not isinstance(value, Integral) or value <= 0 or value % 2 == 0:
            raise fail(value, "must be " + self.describe())
        return int(value)


def exponent_ratio(p: int, q: int) -> Problem | None:
    """The rule ``1 < p/q < 2`` on two odd exponents: ``None``, or the problem (path ``p/q``)."""
    if 1 < p / q < 2:
        return None
    return Problem(("p/q",), f"{p}/{q} = {p / q:.6g}", "the rule is 1 < p/q < 2")


@dataclass(frozen=True)
class Vector(Shape):
    """``n`` numbers, each obeying ``element`` (a list in a file, any sequence in Python)."""

    n: int
    element: Number = FINITE

    @override
    def describe(self, plural: bool = False) -> str:
        return f"{'lists' if plural else 'a list'} of {self.n} {self.element.describe(plural=True)}"

    @override
    def check(self, value: Any) -> tuple[Any, ...]:
        if isinstance(value, str | bytes | Mapping) or not isinstance(value, Sequence | np.ndarray):
            raise fail(value, "must be " + self.describe())
        items = list(typing.cast(Sequence[Any], value))
        if len(items) != self.n:
            raise fail(value, "must be " + self.describe())
        return tuple(_each(self.element, enumerate(items)).values())


@dataclass(frozen=True)
class PerAxis(Shape):
    """A per-axis gain on (x, y): two numbers, or one number meaning both axes."""

    element: Number = POSITIVE

    @override
    def describe(self, plural: bool = False) -> str:
        return Vector(2, self.element).describe(plural) + " (or one number for both axes)"

    @override
    def check(self, value: Any) -> tuple[Any, ...]:
        if not isinstance(value, bool) and isinstance(value, Real):
            x = self.element.check(value)
            return (x, x)
        try:
            return Vector(2, self.element).check(value)
        except Invalid as exc:
            if any(p.path for p in exc.problems):
                raise
            raise fail(value, "must be " + self.describe()) from None


@dataclass(frozen=True)
class PerJoint(Shape):
    """A per-joint setting: one number (every joint), or a list of one number per joint.

    How many joints is the machine's, so a list of any length passes here; the setting's owner
    checks it against the machine (1 or its joint count) once the machine is known.
    """

    element: Number = FINITE

    @override
    def describe(self, plural: bool = False) -> str:
        each = self.element.describe(plural=False)
        return f"{each}, or a list of one per joint (as many as the machine has)"

    @override
    def check(self, value: Any) -> float | tuple[float, ...]:
        if not isinstance(value, bool) and isinstance(value, Real):
            return float(self.element.check(value))
        if isinstance(value, str | bytes | Mapping) or not isinstance(value, Sequence | np.ndarray):
            raise fail(value, "must be " + self.describe())
        items = list(typing.cast(Sequence[Any], value))
        if not items:
            raise fail(value, "must be " + self.describe())
        return tuple(float(x) for x in _each(self.element, enumerate(items)).values())


@dataclass(frozen=True)
class OneOf(Shape):
    """One of a registry's names (``KINDS``, ``NULL_MODES``)."""

    choices: tuple[str, ...]

    @override
    def describe(self, plural: bool = False) -> str:
        return "one of " + ", ".join(repr(c) for c in self.choices)

    @override
    def check(self, value: Any) -> str:
        if not isinstance(value, str) or value not in self.choices:
            raise fail(value, "must be " + self.describe())
        return value


@dataclass(frozen=True)
class Flag(Shape):
    """``true`` or ``false`` (not 0 or 1)."""

    @override
    def describe(self, plural: bool = False) -> str:
        return "true or false"

    @override
    def check(self, value: Any) -> bool:
        if not isinstance(value, bool):
            raise fail(value, "must be true or false")
        return value


@dataclass(frozen=True)
class Optional(Shape):
    """``shape``, or ``None`` (in a file: the key left out).

    Without a ``shape``, on a field typed by a dataclass (a table): that table, or ``None`` (in a
    file: the table left out), its owner's ``__post_init__`` resolving it as a ``task_dim`` left
    out. The table's own checks are the table setting's (:func:`uvms.fields.check`,
    :class:`uvms.fields.Setting`): this is only the mark that it may be absent.
    """

    shape: Shape | None = None

    @override
    def describe(self, plural: bool = False) -> str:
        inner = "a table" if self.shape is None else self.shape.describe(plural)
        return inner + " (or leave it out)"

    @override
    def check(self, value: Any) -> Any:
        return value if value is None or self.shape is None else self.shape.check(value)

    @override
    def __get_pydantic_core_schema__(self, source: Any, handler: Any) -> Any:
        """A shape's rule (:meth:`check`), or without one the table's own schema, ``None`` allowed."""
        if self.shape is not None:
            return super().__get_pydantic_core_schema__(source, handler)
        from pydantic_core import core_schema

        return core_schema.nullable_schema(handler(source))


_V = typing.TypeVar("_V")


class FrozenMap(Mapping[str, _V]):
    """A read-only, hashable mapping (a dict's contents, frozen)."""

    __slots__ = ("_items",)

    def __init__(self, items: Mapping[str, _V] | None = None) -> None:
        self._items = dict(items or {})

    def __getitem__(self, key: str) -> _V:
        return self._items[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._items)

    def __len__(self) -> int:
        return len(self._items)

    def __hash__(self) -> int:
        return hash(frozenset(self._items.items()))

    def __repr__(self) -> str:
        return f"FrozenMap({self._items!r})"

    def __reduce__(self) -> tuple[type, tuple[dict[str, _V]]]:
        return FrozenMap, (self._items,)


@dataclass(frozen=True)
class NumberMap(Shape):
    """A table of named finite numbers (a trajectory's parameters), stored as a :class:`FrozenMap`."""

    @override
    def describe(self, plural: bool = False) -> str:
        return "tables of finite numbers" if plural else "a table of finite numbers"

    @override
    def check(self, value: Any) -> FrozenMap[float]:
        if not isinstance(value, Mapping) or not all(isinstance(k, str) for k in value):
            raise fail(value, "must be " + self.describe())
        return FrozenMap(_each(FINITE, value.items()))
