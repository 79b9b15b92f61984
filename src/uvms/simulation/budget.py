"""Guards before work: what a run or a sweep will hold in memory, checked before it is allocated.

The budget is ``$UVMS_MEMORY_BUDGET`` when set (bytes, or with a unit: ``512MiB``, ``4GiB``),
else half of the memory the machine has available now (``MemAvailable`` of ``/proc/meminfo``, or
the free physical pages where that file does not exist). A request above it raises
:class:`MemoryBudgetError` naming what was asked, the estimate and the setting that changes it.
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

__all__ = ["MemoryBudgetError", "available_memory", "check_memory", "format_bytes", "memory_budget"]

_UNITS = {
    "": 1,
    "B": 1,
    "KIB": 2**10,
    "MIB": 2**20,
    "GIB": 2**30,
    "TIB": 2**40,
    "KB": 10**3,
    "MB": 10**6,
    "GB": 10**9,
}


class MemoryBudgetError(ValueError):
    """A run or sweep would need more memory than the budget, or the budget's setting is not valid.

    Nothing was allocated.
    """


def available_memory() -> int:
    """The memory the machine can give now [bytes]."""
    meminfo = Path("/proc/meminfo")
    if meminfo.exists():
        for line in meminfo.read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    return int(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))


def memory_budget() -> int:
    """The memory a run or a sweep may take [bytes]: ``$UVMS_MEMORY_BUDGET``, else half the available.

    A setting that is not a number > 0, with or without a unit, raises :class:`MemoryBudgetError`
    (one line naming it), as an estimate above the budget does.
    """
    text = os.environ.get("UVMS_MEMORY_BUDGET", "").strip()
    if not text:
        return available_memory() // 2
    match = re.fullmatch(r"([-+]?[0-9.]+(?:e[-+]?[0-9]+)?)\s*([A-Za-z]*)", text, re.IGNORECASE)
    unit = match.group(2).upper() if match else ""
    try:
        number = float(match.group(1)) if match else math.nan
    except ValueError:  # "1.2.3"
        number = math.nan
    if match is None or unit not in _UNITS or not math.isfinite(number):
        raise MemoryBudgetError(
            f"UVMS_MEMORY_BUDGET = {text!r}: give bytes, or a number with KiB, MiB, GiB, TiB, KB, MB or GB "
            "(e.g. 4GiB), or leave it unset for half the available memory"
        )
    if number <= 0:
        raise MemoryBudgetError(
            f"UVMS_MEMORY_BUDGET = {text!r}: must be more than 0 (e.g. 4GiB), or leave it unset for half "
            "the available memory"
        )
    return int(number * _UNITS[unit])


def format_bytes(n: float) -> str:
    """``23_000_000_000`` → ``'21.4 GiB'``."""
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if abs(n) < 1024 or unit == "TiB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024
    raise AssertionError("unreachable")  # pragma: no cover


def check_memory(n_bytes: float, what: str, remedy: str) -> None:
    """Raise :class:`MemoryBudgetError` if ``what`` (needing ``n_bytes``) exceeds the budget.

    ``remedy`` says which setting makes it smaller; the message also names ``UVMS_MEMORY_BUDGET``.
    """
    budget = memory_budget()
    if n_bytes > budget:
        source = (
            "$UVMS_MEMORY_BUDGET"
            if os.environ.get("UVMS_MEMORY_BUDGET", "").strip()
            else "half the available"
        )
        raise MemoryBudgetError(
            f"{what} would need {format_bytes(n_bytes)}, more than the memory budget of "
            f"{format_bytes(budget)} ({source}; set UVMS_MEMORY_BUDGET to change it); {remedy}"
        )
