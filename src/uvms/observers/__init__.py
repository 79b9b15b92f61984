"""The observer registry: any observer attaches to any controller (label ``controller+observer``).

Adding an observer is one file plus one entry here, in the controllers' form
(:mod:`uvms.controllers`). The file holds its ``KEY``; its gains dataclass as ``GAINS`` (each gain
described once with its unit and rule, :mod:`uvms.fields`; None for an observer without gains);
and three compiled functions with one signature for every observer (:mod:`uvms.observers.base`):

- ``init(p, x, T_c, μ, μ̇, m, Λ̂, J, Y, nv)`` at the first sample;
- ``estimate(p, x, μ, μ̇, m, Λ̂, τ̂_dis)``: the estimate the law subtracts (eq. 17), each sample;
- ``step(p, x, T_c, F_μ, τ̂_dis, N̂_μ, Λ̂, J, Y, μ, μ̇, s, ∂s/∂ė, m, nv, w, y)``: the state after the
  control period, from the task force applied.

``p`` are its settings and ``x`` its state, per task axis, in the kernel's fixed slots
(``MAX_AXES × OBS_GAIN_SLOTS`` and ``MAX_AXES × OBS_STATE_SLOTS``, :mod:`uvms.observers.base`: the
kernel's records do not depend on which observers are registered), ``μ`` and ``μ̇`` the measured
task coordinates and velocities (m), ``Y = M̂⁻¹ Jᵀ``, ``w`` (m) and ``y`` (nv) work arrays. The
entry is the module in :data:`OBSERVERS`; the kernel calls it by its index through the dispatch
:mod:`uvms.observers._dispatch`, written by ``python -m uvms.observers.generate`` (a test fails until
it is). ``none`` (``τ̂_dis = 0``) is an entry like the others: the kernel calls an observer every
period without asking whether there is one. ``eso`` was added this way:
``git log -p -- src/uvms/observers``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from uvms.observers import do, eso, none
from uvms.observers.disturbance import DOGains
from uvms.observers.eso import ESOGains

__all__ = [
    "OBSERVERS",
    "REGISTRY",
    "DOGains",
    "ESOGains",
    "ObserverSpec",
    "estimate",
    "init",
    "observer_gains_type",
    "observer_spec",
    "step",
]


@dataclass(frozen=True)
class ObserverSpec:
    """One registered observer: its short key, its gains type (None: none), its kernel index, its module."""

    key: str
    gains: type | None
    index: int
    module: Any


OBSERVERS = (none, do, eso)
"""The registered observers' modules; an observer's kernel index is its place here."""

REGISTRY: dict[str, ObserverSpec] = {
    m.KEY: ObserverSpec(m.KEY, m.GAINS, i, m) for i, m in enumerate(OBSERVERS)
}
"""Observer key → :class:`ObserverSpec`, in the order of :data:`OBSERVERS`."""

from uvms.observers._dispatch import estimate, init, step  # noqa: E402 - it imports the modules above


def observer_spec(key: str) -> ObserverSpec:
    """The registered observer ``key``, or a ``ValueError`` listing the known ones."""
    try:
        return REGISTRY[key]
    except KeyError:
        raise ValueError(f"unknown observer {key!r}; known: {', '.join(REGISTRY)}") from None


def observer_gains_type(key: str) -> type | None:
    """The gains type of observer ``key`` (None for ``none``), or a ``ValueError`` listing the known ones."""
    return observer_spec(key).gains
