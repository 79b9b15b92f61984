"""A small TOML writer: tables, arrays of tables, numbers, booleans, strings and flat arrays.

Floats are written with ``repr``, which reads back to the same float. With ``docs`` (file path →
text) each key and table gets a comment above it, and ``optional`` keys absent from the data are
shown commented out with an example value.
"""

from __future__ import annotations

import re
import textwrap
from collections.abc import Mapping
from typing import Any

from uvms.fields import format_value, key_text

__all__ = ["dumps", "format_value"]

Path = tuple[str, ...]


def _is_table_array(value: Any) -> bool:
    return isinstance(value, list) and bool(value) and all(isinstance(v, Mapping) for v in value)


def dumps(
    data: Mapping[str, Any],
    docs: Mapping[Path, str] | None = None,
    optional: Mapping[Path, Mapping[str, Any]] | None = None,
) -> str:
    """``data`` as TOML; with ``docs`` (path → text), each key and table gets a comment above it."""
    lines: list[str] = []
    _table(lines, (), data, docs, optional or {}, header=None)
    return "\n".join(lines).strip("\n") + "\n"


def _comment(lines: list[str], docs: Mapping[Path, str] | None, path: Path) -> None:
    text = docs.get(path) if docs is not None else None
    if text:  # a bracketed unit ("[N m/(rad s)]") is never split across lines
        glued = re.sub(r"\[[^\]]*\]", lambda m: m.group(0).replace(" ", "\0"), text)
        wrapped = textwrap.wrap(glued, 100, initial_indent="# ", subsequent_indent="# ")
        lines.extend(line.replace("\0", " ") for line in wrapped)


def _table(
    lines: list[str],
    path: Path,
    data: Mapping[str, Any],
    docs: Mapping[Path, str] | None,
    optional: Mapping[Path, Mapping[str, Any]],
    header: str | None,
) -> None:
    scalars = {k: v for k, v in data.items() if not isinstance(v, Mapping) and not _is_table_array(v)}
    if header is not None:
        lines.append("")
        _comment(lines, docs, path)
        if scalars or header.startswith("[[") or not data:
            lines.append(header)  # a table with only sub-tables needs no header of its own
    for key, value in scalars.items():
        _comment(lines, docs, (*path, key))
        lines.append(f"{key_text(key)} = {format_value(value)}")
    if docs is not None:
        for key, example in optional.get(path, {}).items():
            if key not in data:
                _comment(lines, docs, (*path, key))
                lines.append(f"# {key} = {format_value(example)}")
    for key, value in data.items():
        name = ".".join(key_text(p) for p in (*path, key))
        if isinstance(value, Mapping):
            _table(lines, (*path, key), value, docs, optional, f"[{name}]")
        elif _is_table_array(value):
            for i, item in enumerate(value):
                _table(lines, (*path, key), item, docs if i == 0 else None, optional, f"[[{name}]]")
