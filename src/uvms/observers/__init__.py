"""Disturbance observers that attach to any controller: ``"none"`` or ``"do"`` (eq. 19-20)."""

from __future__ import annotations

from uvms.observers.disturbance import DOGains

OBSERVERS: dict[str, type | None] = {"none": None, "do": DOGains}
"""Observer keys and their gains types; ``"none"`` has no gains."""

__all__ = ["OBSERVERS", "DOGains", "observer_gains_type"]


def observer_gains_type(key: str) -> type | None:
    """The gains type of observer ``key``, or a ``ValueError`` listing the known ones."""
    if key not in OBSERVERS:
        raise ValueError(f"unknown observer {key!r}; known: {', '.join(OBSERVERS)}")
    return OBSERVERS[key]
