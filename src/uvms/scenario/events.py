"""Scenario events: what happens to the machine during a run, at a time, unknown to the controller.

A general scenario (:class:`uvms.scenario.GeneralScenario`) lists them in ``events``, each a table
with its ``kind``:

:class:`Payload` (``kind = "payload"``)
    A point payload of mass ``m`` [kg] and displaced volume ``V`` [m³] attaches to a frame of the
    model (default the task's, ``end_effector``) at an offset in that frame [m]. From then on the
    true plant's body that holds the frame carries it (mass, centre of mass, inertia by the
    parallel-axis theorem, buoyancy and centre of buoyancy: :func:`uvms.models.payload.with_payload`);
    the controller's model does not (it is neither told nor re-trimmed).
:class:`ThrusterLoss` (``kind = "thruster_loss"``)
    Thruster ``thruster`` (its 0-based index, or its name) gives no thrust from then on. ``told =
    false``: the allocation does not know and keeps commanding it; ``told = true``: the allocation
    knows, drops its column and shares the wrench among the others.

**When.** The closed loop is sampled: an event acts from the start of the control period that holds
its ``time``, ``k_e = ⌊time / control_period⌋`` (a time on the sample grid acts there exactly),
for the rest of the run. The rules that need the machine (the frame, the thruster, the allocation's
rank, ``time < duration``) are :class:`~uvms.scenario.GeneralScenario`'s; docs/spatial.md, "Events
during a run".
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from numbers import Integral
from typing import Annotated, Any

import numpy as np
from typing_extensions import override

from uvms.fields import (
    FINITE,
    NON_NEGATIVE,
    POSITIVE,
    Doc,
    Flag,
    Invalid,
    OneOf,
    Problem,
    Vector,
    check,
    show,
)
from uvms.fields.messages import fail
from uvms.fields.shapes import Optional, Shape

__all__ = ["EVENT_KINDS", "EventList", "Payload", "PayloadWarning", "Text", "ThrusterLoss", "event_period"]


class PayloadWarning(UserWarning):
    """A payload makes the machine heavier in water than its actuators can hold up: it will sink."""


@dataclass(frozen=True)
class Text(Shape):
    """A non-empty string (a name or a file path)."""

    @override
    def describe(self, plural: bool = False) -> str:
        return "non-empty strings" if plural else "a non-empty string"

    @override
    def check(self, value: Any) -> str:
        if not isinstance(value, str) or not value:
            raise fail(value, "must be " + self.describe())
        return value


@dataclass(frozen=True)
class ThrusterRef(Shape):
    """A thruster: its index in the model's thrusters (an integer >= 0) or its name."""

    @override
    def describe(self, plural: bool = False) -> str:
        return "a thruster's index (an integer >= 0, the model's order) or its name"

    @override
    def check(self, value: Any) -> int | str:
        if not isinstance(value, bool) and isinstance(value, Integral) and int(value) >= 0:
            return int(value)
        if isinstance(value, str) and value:
            return value
        raise fail(value, "must be " + self.describe())


WHEN = Doc(
    "When the event happens; it acts from the start of the control period that holds it "
    "(floor(time / control_period)), to the end of the run",
    "s",
    "inside the run: 0 < time < duration",
)


@dataclass(frozen=True)
class Payload:
    """A point payload picked up during the run: the true plant carries it, the controller's model not."""

    time: Annotated[float, POSITIVE, WHEN]
    mass: Annotated[float, POSITIVE, Doc("The payload's mass m", "kg", "the issue's example: 0.5")]
    volume: Annotated[
        float,
        NON_NEGATIVE,
        Doc(
            "The payload's displaced volume V; its wet weight is (m − ρ V) g",
            "m³",
            "0 (a dense payload); 0.5 kg with 3 N of wet weight: 1.94e-4 in the presets' water (1000 kg/m³)",
        ),
    ] = 0.0
    frame: Annotated[
        str | None,
        Optional(Text()),
        Doc(
            "The frame of the model it attaches to (a body's name or a frame's); the body that holds "
            "the frame carries it",
            "-",
            "left out: the task frame, end_effector",
            example="end_effector",
        ),
    ] = None
    offset: Annotated[
        tuple[float, float, float],
        Vector(3, FINITE),
        Doc(
            "Where the payload's centre is, from the frame's origin in the frame's axes", "m", "at the origin"
        ),
    ] = (0.0, 0.0, 0.0)
    kind: Annotated[str, OneOf(("payload",)), Doc("The event's kind")] = "payload"

    def __post_init__(self) -> None:
        check(self)

    def wet_weight(self, density: float, gravity: float) -> float:
        """``(m − ρ V) g`` [N]: what the payload adds to the machine's weight in water (down, +z)."""
        return (self.mass - density * self.volume) * gravity


@dataclass(frozen=True)
class ThrusterLoss:
    """A thruster that stops giving thrust during the run, the allocation told of it or not."""

    time: Annotated[float, POSITIVE, WHEN]
    thruster: Annotated[
        int | str,
        ThrusterRef(),
        Doc("The thruster that fails: its index (0-based, the model's order) or its name", "-"),
    ]
    told: Annotated[
        bool,
        Flag(),
        Doc(
            "Whether the allocation knows: false, it keeps commanding the thruster (the plant gets "
            "nothing from it); true, it drops the thruster's column and the others take its share"
        ),
    ] = False
    kind: Annotated[str, OneOf(("thruster_loss",)), Doc("The event's kind")] = "thruster_loss"

    def __post_init__(self) -> None:
        check(self)

    def index(self, names: Sequence[str]) -> int:
        """The thruster's index among the model's thrusters ``names`` (−1 if it has no such thruster)."""
        if isinstance(self.thruster, str):
            return list(names).index(self.thruster) if self.thruster in names else -1
        return self.thruster if self.thruster < len(names) else -1


EVENT_KINDS: Mapping[str, type] = {"payload": Payload, "thruster_loss": ThrusterLoss}
"""The event types by their ``kind``."""

Event = Payload | ThrusterLoss


def event_period(time: float, control_period: float) -> int:
    """``k_e = ⌊time / control_period⌋``: the control period an event at ``time`` [s] acts from."""
    return math.floor(time / control_period + 1e-9)


@dataclass(frozen=True)
class EventList(Shape):
    """A list of events, each a :class:`Payload` or a :class:`ThrusterLoss` (a table with its ``kind``)."""

    @override
    def describe(self, plural: bool = False) -> str:
        kinds = ", ".join(f"{k} ({t.__name__})" for k, t in EVENT_KINDS.items())
        return f"a list of event tables, each with a kind: {kinds}"

    @override
    def check(self, value: Any) -> tuple[Event, ...] | None:
        from uvms.fields import from_dict

        if isinstance(value, str | bytes | Mapping) or not isinstance(value, Sequence | np.ndarray):
            raise fail(value, "must be " + self.describe())
        kinds = "one of " + ", ".join(map(repr, EVENT_KINDS))
        out: list[Any] = []
        found: list[Problem] = []
        for i, item in enumerate(value):
            if isinstance(item, Payload | ThrusterLoss):
                out.append(item)
            elif not isinstance(item, Mapping):
                found.append(Problem((i,), show(item), f"must be an event table with a kind ({kinds})"))
            elif "kind" not in item:
                found.append(Problem((i, "kind"), "", kinds, kind="missing"))
            elif item["kind"] not in EVENT_KINDS:
                found.append(Problem((i, "kind"), show(item["kind"]), "must be " + kinds))
            else:
                try:
                    out.append(from_dict(EVENT_KINDS[item["kind"]], dict(item)))
                except Invalid as exc:
                    found.extend(p.at((i,)) for p in exc.problems)
        if found:
            raise Invalid(found)
        return tuple(out) or None
