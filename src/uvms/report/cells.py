"""The report's cells and figures: numbers formatted once, each with the exact value behind it.

Every page of the package (the report, :mod:`uvms.report.page`; the leaderboard) shows numbers
through these records: :class:`Num` is a table cell with its text and its ``data-*`` values,
:class:`Fig` an embedded figure (a PNG data URI) or the one line that says why it is not shown.
:func:`fmt` is the readable text of any value, :func:`num` of a metric, :func:`summary_cell` and
:func:`count_cell` of a sweep summary's median and band and its counts (diverged, saturated runs),
:func:`machine_of` the name of the machine a stored scenario runs.
"""

from __future__ import annotations

import base64
import math
import struct
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from uvms.plots.fingerprint import figure_run_set

__all__ = [
    "PAPER_MACHINE",
    "Fig",
    "Num",
    "count_cell",
    "figure",
    "fmt",
    "gains",
    "machine_of",
    "num",
    "number",
    "summary_cell",
]

_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@dataclass(frozen=True)
class Num:
    """A numeric table cell: its text, its classes and the exact value behind it (``data-value``)."""

    text: str
    col: str
    css: str = "num"
    value: str | None = None
    """``repr`` of the number (``"inf"`` for a diverged statistic), None for an empty cell."""
    label: str = ""


@dataclass(frozen=True)
class Fig:
    """An embedded figure, or (``uri`` empty) why it is not shown and how to draw it.

    ``note`` is empty for a missing file; for a figure left out, the one-line reason (its run set
    is not the table's).
    """

    id: str
    name: str
    title: str
    caption: str
    command: str
    uri: str = ""
    width: int = 0
    height: int = 0
    note: str = ""


PAPER_MACHINE = "paper-planar"
"""The machine of a scenario that names none: the paper's planar stack's (``Scenario`` has ``params``,
no ``model``). The one place that names it, until that stack is a scenario of the general loop."""


def machine_of(scenario: Mapping[str, Any]) -> str:
    """The machine a scenario (plain form) runs: its ``model``, else :data:`PAPER_MACHINE`."""
    model = scenario.get("model")
    return PAPER_MACHINE if model is None else Path(str(model)).name


def fmt(value: Any) -> str:
    """Readable text of a value: 6 significant digits, lists comma-separated, None as '-'."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float | np.floating):
        return "-" if math.isnan(value) else f"{float(value):.6g}"
    if isinstance(value, list | tuple):
        return "(" + ", ".join(fmt(v) for v in value) + ")" if value else "()"
    return str(value)


def number(value: Any) -> float | None:
    """``value`` as a float if it is a number (not a bool, not NaN), else None."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        return None
    out = float(value)
    return None if math.isnan(out) else out


def num(
    value: float | None, column: str, digits: int, extra: str = "", label: str = "", factor: float = 1.0
) -> Num:
    """A metric's cell: ``factor × value`` to ``digits`` significant digits; "diverged" for inf.

    ``data-value`` is the exact value, unscaled (SI); ``extra`` adds classes (`` better``).
    """
    if value is None:
        return Num("-", column, label=label)
    if math.isinf(value):
        return Num("diverged", column, css="num worse", value="inf", label=label)
    return Num(f"{factor * value:.{digits}g}", column, css=f"num{extra}", value=repr(value), label=label)


def summary_cell(row: dict[str, Any] | None, column: str, label: str, factor: float = 1.0) -> Num:
    """A summary's median and 5-95 % band of ``column``, shown times ``factor`` (1e3: m → mm)."""
    if row is None:
        return Num("-", column, label=label)
    if not row["completed"]:
        return Num("all diverged", column, css="num worse", label=label)
    median = float(row[f"{column}_median"])
    band = f"{factor * float(row[f'{column}_p05']):.3g}–{factor * float(row[f'{column}_p95']):.3g}"
    return Num(f"{factor * median:.4g} ({band})", column, value=repr(median), label=label)


def count_cell(row: dict[str, Any] | None, key: str, label: str) -> Num:
    """A summary's count ``key`` (diverged, saturated runs) as "n of runs", marked when not zero."""
    count = None if row is None else int(row[key])
    text = "-" if row is None else f"{count} of {row['runs']}" if count else "0"
    css = "num worse" if count else "num"
    return Num(text, key, css=css, value=None if count is None else str(count), label=label)


def gains(values: Mapping[str, Any] | None) -> list[tuple[str, str]]:
    """``(name, text)`` of each gain (a pair or a task axis' row as a list)."""
    return [(str(name), fmt(value)) for name, value in (values or {}).items()]


def figure(path: Path, title: str, caption: str, command: str, check: tuple[str | None, str] | None) -> Fig:
    """The figure at ``path`` if its run set is ``check[0]`` (that of the table ``check[1]``).

    ``check`` None embeds the figure as it is (one written with its table, in the same folder).
    """
    if not path.is_file():
        return Fig(path.stem, path.name, title, caption, command)
    expected, table = check if check is not None else (None, "")
    found = figure_run_set(path)
    redraw = f"run `{command}` to draw it from them"
    note = ""
    if check is None:
        pass
    elif expected is None:
        note = (
            f"{path.name} is left out: a run of {table} has no run.json, so its run set is unknown; {redraw}"
        )
    elif found is None:
        note = (
            f"{path.name} is left out: it carries no run-set fingerprint, so nothing shows it was drawn "
            f"from the runs of {table} ({expected}); {redraw}"
        )
    elif found != expected:
        note = (
            f"{path.name} is left out: it was drawn from run set {found}, but {table} is run set "
            f"{expected}; {redraw}"
        )
    if note:
        return Fig(path.stem, path.name, title, caption, command, note=note)
    data = path.read_bytes()
    width = height = 0
    if data[:8] == _PNG_SIGNATURE and len(data) >= 24:
        width, height = struct.unpack(">II", data[16:24])
    uri = "data:image/png;base64," + base64.b64encode(data).decode("ascii")
    return Fig(path.stem, path.name, title, caption, command, uri, width, height)
