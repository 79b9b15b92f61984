"""The parameters an identification fits: a path into the machine's description, a start, bounds.

A :class:`Parameter` names one number of a :class:`~uvms.models.ModelSpec` by a path
(:class:`SpecSpace`): dot-separated fields, a body by its name after ``bodies``, indices in
brackets::

    bodies.vehicle.cob[0]                 r_b, x [m]
    bodies.vehicle.volume                 ∇ [m³] (buoyancy ρ g ∇)
    bodies.vehicle.linear_damping[4]      -M_q [N m s/rad] (diagonal; [i][j] for a 6 × 6 entry)
    bodies.vehicle.added_mass[4]          -M_q̇ [kg m²]
    bodies.vehicle.inertia.iyy            I_y [kg m²]
    water.density                         ρ [kg/m³]

The perturbed machine is rebuilt with :func:`dataclasses.replace` at every level, so the spec's own
validation runs on every value tried (a negative volume, a matrix that is not PSD: refused there).
Setting an off-diagonal ``[i][j]`` of a 6 × 6 matrix sets ``[j][i]`` too (the matrices are symmetric).

Other descriptions of a machine (the Hinsdale trial machine is built from its pack by a function)
plug in through the same two methods, :meth:`ParameterSpace.value` and :meth:`ParameterSpace.build`.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from uvms.models import ModelError, ModelSpec

__all__ = ["FunctionSpace", "Parameter", "ParameterError", "ParameterSpace", "SpecSpace", "parse_parameter"]


class ParameterError(ValueError):
    """A parameter the machine does not have, or bounds that do not hold its start: one line."""


@dataclass(frozen=True)
class Parameter:
    """One fitted number: its ``path``, the ``start`` of the search and its bounds ``[lower, upper]``.

    ``start = None`` takes the machine's own value (:meth:`ParameterSpace.value`). The bounds must
    hold the start (``lower <= start <= upper``) and ``lower < upper``; units are the path's.
    """

    path: str
    lower: float
    upper: float
    start: float | None = None

    def __post_init__(self) -> None:
        for name in ("lower", "upper") + (("start",) if self.start is not None else ()):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ParameterError(f"parameter {self.path!r}: {name} = {v!r}: must be a finite number")
            object.__setattr__(self, name, float(v))
        if not self.lower < self.upper:
            raise ParameterError(
                f"parameter {self.path!r}: bounds [{self.lower:g}, {self.upper:g}]: lower must be < upper"
            )
        if self.start is not None:
            self.check_start(self.start)

    def check_start(self, start: float) -> None:
        """Refuse a start outside ``[lower, upper]`` in one line."""
        if not self.lower <= start <= self.upper:
            raise ParameterError(
                f"parameter {self.path!r}: start {start:g} is outside its bounds "
                f"[{self.lower:g}, {self.upper:g}]; "
                "the bounds must hold the start"
            )


def parse_parameter(text: str) -> Parameter:
    """``PATH=START:LOWER:UPPER`` (or ``PATH=:LOWER:UPPER``, start = the machine's value) → Parameter."""
    path, eq, rest = text.partition("=")
    parts = rest.split(":")
    if not eq or not path.strip() or len(parts) != 3:
        raise ParameterError(
            f"parameter {text!r}: must be PATH=START:LOWER:UPPER or PATH=:LOWER:UPPER "
            "(e.g. bodies.vehicle.cob[0]=0.0:-0.02:0.02)"
        )
    try:
        start = float(parts[0]) if parts[0].strip() else None
        lower, upper = float(parts[1]), float(parts[2])
    except ValueError:
        raise ParameterError(f"parameter {text!r}: START, LOWER and UPPER must be numbers") from None
    return Parameter(path.strip(), lower, upper, start)


class ParameterSpace(Protocol):
    """A machine whose numbers can be named by paths: the current value of one, the machine with some set."""

    def value(self, path: str) -> float:
        """The machine's own value at ``path``; :class:`ParameterError` if it has none."""
        ...

    def build(self, values: Mapping[str, float]) -> ModelSpec:
        """The machine with ``values`` (path → number) set; :class:`ModelError` if they make it invalid."""
        ...


_SINGULAR = {"bodies": "body", "frames": "frame", "thrusters": "thruster"}

_SEGMENT = re.compile(r"^([^\[\]]+)((?:\[\d+\])*)$")


def _split(path: str) -> list[tuple[str, tuple[int, ...]]]:
    out = []
    for seg in path.split("."):
        m = _SEGMENT.match(seg)
        if not m:
            raise ParameterError(
                f"parameter {path!r}: {seg!r} is not a field name with optional [index]es "
                "(e.g. bodies.vehicle.cob[0])"
            )
        out.append((m.group(1), tuple(int(i) for i in re.findall(r"\d+", m.group(2)))))
    return out


def _hint(word: str, options: Sequence[str]) -> str:
    near = difflib.get_close_matches(word, options, n=1)
    return f"did you mean {near[0]!r}? " if near else ""


class SpecSpace:
    """Paths into a :class:`~uvms.models.ModelSpec` (see the module's docstring)."""

    def __init__(self, spec: ModelSpec) -> None:
        self.spec = spec

    def value(self, path: str) -> float:
        """The number at ``path`` in the spec."""
        return float(self._walk(self.spec, path, _split(path), None))

    def build(self, values: Mapping[str, float]) -> ModelSpec:
        """The spec with every ``path → value`` set, rebuilt (and validated) by ``dataclasses.replace``."""
        spec = self.spec
        for path, v in values.items():
            spec = self._walk(spec, path, _split(path), float(v))
        return spec

    def _walk(self, obj: Any, path: str, segs: list[tuple[str, tuple[int, ...]]], new: float | None) -> Any:
        """The value at ``segs`` (``new is None``) or ``obj`` with it replaced by ``new``."""
        name, idx = segs[0]
        rest = segs[1:]
        if not dataclasses.is_dataclass(obj):
            raise ParameterError(f"parameter {path!r}: {name!r}: the value before it has no fields")
        names = [f.name for f in dataclasses.fields(obj)]
        if name not in names:
            raise ParameterError(
                f"parameter {path!r}: {type(obj).__name__} has no field {name!r}; {_hint(name, names)}"
                f"fields: {', '.join(names)}"
            )
        field_value = getattr(obj, name)
        named = (
            isinstance(field_value, tuple) and field_value and all(hasattr(x, "name") for x in field_value)
        )
        if named and not idx:  # bodies.<name>, frames.<name>, thrusters.<name>
            if not rest:
                raise ParameterError(
                    f"parameter {path!r}: {name} needs a name after it (e.g. {name}.vehicle)"
                )
            (item_name, item_idx), rest = rest[0], rest[1:]
            items = [x.name for x in field_value]
            if item_name not in items:
                raise ParameterError(
                    f"parameter {path!r}: the model has no {_SINGULAR.get(name, name)} "
                    f"{item_name!r}; {_hint(item_name, items)}{name}: {', '.join(items)}"
                )
            k = items.index(item_name)
            item = field_value[k]
            if item_idx or not rest:
                raise ParameterError(
                    f"parameter {path!r}: {item_name!r} needs a field after it (e.g. .volume)"
                )
            if new is None:
                return self._walk(item, path, rest, None)
            changed = self._walk(item, path, rest, new)
            return self._replace(obj, path, name, (*field_value[:k], changed, *field_value[k + 1 :]))
        if rest:
            if idx:
                raise ParameterError(f"parameter {path!r}: {name}{list(idx)} holds numbers, not fields")
            if new is None:
                return self._walk(field_value, path, rest, None)
            return self._replace(obj, path, name, self._walk(field_value, path, rest, new))
        current = self._number(field_value, idx, path, name)
        if new is None:
            return current
        if isinstance(current, bool) or (isinstance(field_value, int) and not idx):
            raise ParameterError(f"parameter {path!r}: {name} is an integer, not a fitted number")
        return self._replace(obj, path, name, _set(field_value, idx, new))

    @staticmethod
    def _number(value: Any, idx: tuple[int, ...], path: str, name: str) -> float:
        v = value
        for depth, i in enumerate(idx):
            if not isinstance(v, tuple) or i >= len(v):
                size = len(v) if isinstance(v, tuple) else 0
                raise ParameterError(
                    f"parameter {path!r}: index {list(idx[: depth + 1])} is out of range for {name} "
                    f"({'a number' if size == 0 else f'{size} entries'})"
                )
            v = v[i]
        if isinstance(v, tuple):
            raise ParameterError(
                f"parameter {path!r}: {name}{''.join(f'[{i}]' for i in idx)} is {len(v)} numbers; "
                "index it down to one number"
            )
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise ParameterError(f"parameter {path!r}: {name} = {v!r} is not a number")
        return float(v)

    @staticmethod
    def _replace(obj: Any, path: str, name: str, value: Any) -> Any:
        try:
            return dataclasses.replace(obj, **{name: value})
        except ModelError as exc:
            raise ModelError([f"parameter {path!r}: {m}" for m in exc.messages]) from None


def _set(value: Any, idx: tuple[int, ...], new: float) -> Any:
    """``value`` (a number or nested tuples) with the entry at ``idx`` replaced by ``new``."""
    if not idx:
        return new
    if len(idx) == 2 and idx[0] != idx[1]:  # a symmetric matrix: keep it so
        i, j = idx
        rows = [list(r) for r in value]
        rows[i][j] = rows[j][i] = new
        return tuple(tuple(r) for r in rows)
    i = idx[0]
    return (*value[:i], _set(value[i], idx[1:], new), *value[i + 1 :])


class FunctionSpace:
    """A machine built by a function of named overrides (e.g. :func:`uvms.models.hinsdale.build_model`).

    ``build(values)`` calls ``builder(values)``; ``value(path)`` reads ``defaults[path]`` (the
    builder's own value of each path the caller can name), refusing any other path.
    """

    def __init__(
        self, builder: Callable[[Mapping[str, float]], ModelSpec], defaults: Mapping[str, float]
    ) -> None:
        self.builder = builder
        self.defaults = dict(defaults)

    def value(self, path: str) -> float:
        """The builder's value at ``path``."""
        if path not in self.defaults:
            raise ParameterError(
                f"parameter {path!r}: the model has no such parameter; {_hint(path, list(self.defaults))}"
                f"{len(self.defaults)} paths, e.g. {', '.join(list(self.defaults)[:4])}"
            )
        return float(self.defaults[path])

    def build(self, values: Mapping[str, float]) -> ModelSpec:
        """``builder(values)``."""
        return self.builder(values)
