"""How settings' problems are worded: values in TOML notation, paths, one :class:`Problem` per bad value."""

from __future__ import annotations

import dataclasses
import difflib
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from numbers import Integral, Real
from typing import Any

Path = tuple[str | int, ...]


# --- how values are shown ----------------------------------------------------------------------


def format_value(value: Any) -> str:
    """A value in TOML notation: ``true``, ``3``, ``0.2``, ``"paper"``, ``[1.0, 2.0]``, ``{a = 1}``."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, Integral):
        return str(int(value))
    if isinstance(value, float):
        if not math.isfinite(value):
            return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
        return repr(float(value))  # a NumPy float's repr is np.float64(...), not TOML
    if isinstance(value, Real):
        return format_value(float(value))
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(format_value(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{key_text(str(k))} = {format_value(v)}" for k, v in value.items()) + "}"
    raise TypeError(f"cannot write {value!r} as TOML")


def key_text(key: str) -> str:
    """A TOML key: bare if it can be, quoted otherwise."""
    bare = key and all(c.isascii() and (c.isalnum() or c in "-_") for c in key)
    return key if bare else json.dumps(key)


def show(value: Any) -> str:
    """A value as messages show it: TOML notation (the same for a file and for Python), 80 chars at most."""
    try:
        text = format_value(value)
    except TypeError:
        text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def path_text(path: Sequence[str | int]) -> str:
    """``("scenario", "noise", "std", 2)`` → ``scenario.noise.std[2]``."""
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


# --- problems ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Problem:
    """One bad value: where (relative to whoever reports it), the value shown, and the rule.

    ``kind`` is ``"value"`` (``path = value: rule``), ``"unknown"`` (``unknown key 'path'`` and a
    hint) or ``"missing"`` (``path is missing: give ...``).
    """

    path: Path
    shown: str
    rule: str
    kind: str = "value"

    def at(self, prefix: Sequence[str | int]) -> Problem:
        """The same problem, seen from ``prefix`` up."""
        return dataclasses.replace(self, path=(*prefix, *self.path))

    def text(self, root: str = "") -> str:
        """The message, with ``root`` (a class name) in front of the path."""
        where = path_text(self.path)
        if root:
            where = f"{root}.{where}" if where and not where.startswith("[") else f"{root}{where}"
        if self.kind == "unknown":
            return f"unknown key {where!r}{self.rule}"
        if self.kind == "missing":
            return f"{where} is missing: give {self.rule}"
        return f"{where} = {self.shown}: {self.rule}"


class Invalid(ValueError):
    """Bad values: one :class:`Problem` each; the message has one line per problem."""

    def __init__(self, problems: Sequence[Problem], root: str = "") -> None:
        self.problems = tuple(problems)
        self.root = root
        super().__init__("\n".join(p.text(root) for p in self.problems))


def fail(value: Any, rule: str, path: Path = ()) -> Invalid:
    """:class:`Invalid` for one bad ``value`` and its ``rule`` (at ``path`` under the setting)."""
    return Invalid([Problem(path, show(value), rule)])


def suggest(key: str, known: Sequence[str]) -> str:
    """``"; did you mean 'x'?"``, or the known keys."""
    near = difflib.get_close_matches(key, list(known), n=1, cutoff=0.6)
    if near:
        return f"; did you mean {near[0]!r}?"
    return f"; known keys: {', '.join(known)}" if known else ""


def unknown(path: Path, known: Sequence[str], context: str = "") -> Problem:
    """An unknown key at ``path``, with the nearest of ``known``."""
    return Problem(path, "", context + suggest(str(path[-1]), known), kind="unknown")
