"""What a tuning study searches: each label's tunable gains and their log-uniform ranges.

A label's gains are its controller's gains dataclass (:mod:`uvms.controllers`) and, with an
observer, the observer's (:class:`uvms.observers.DOGains`). Each tuned gain is **one number for both
task axes** (x and y), searched log-uniformly in a range:

- by default every per-axis gain (K, Φ, λ, α, β, Γ: the ones described with
  :class:`uvms.fields.PerAxis`), in ``[g / FACTOR, g × FACTOR]`` around the base gain ``g`` (the
  geometric mean of its two axes), :data:`FACTOR` = 10: a decade either side;
- any other real-valued gain (NFTSMC's exponent γ) only when the user gives its range;
- integer exponents (p, q) and switches (the observer's ``coupling``) are never tuned.

A range given by the user replaces the default: ``K=0.5:20`` for every label that has a gain K,
``csmc.lam=0.5:5`` for one label. Every range is checked before any trial runs: a gain that no
label (or the named label) has, a non-tunable gain, a bound that is not a finite number > 0, a
lower bound above the upper one, a bound the gains dataclass refuses (γ ≤ 1).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

from uvms import fields
from uvms.controllers import REGISTRY, GainWarning
from uvms.fields import Number, PerAxis
from uvms.observers import DOGains
from uvms.simulation.closed_loop import parse_label

__all__ = ["FACTOR", "OBSERVER_PREFIX", "GainRange", "LabelSpace", "parse_range", "spaces"]

FACTOR = 10.0
"""Default range of a tuned gain: from its base value / FACTOR to its base value × FACTOR."""

OBSERVER_PREFIX = "observer."
"""The study's parameter names: a controller gain by its field name, an observer gain prefixed."""


@dataclass(frozen=True)
class GainRange:
    """The log-uniform range of one tuned gain, and its base (default) value."""

    name: str
    """The gain's field name (``K``, ``Gamma``)."""
    low: float
    high: float
    base: float
    """The base gain (clipped into the range): the first trial of every study."""
    per_axis: bool
    """Whether the field holds a value per axis (then the tuned value is used on both)."""
    observer: bool
    """Whether it is an observer gain rather than a controller gain."""

    @property
    def param(self) -> str:
        """The parameter's name in the study."""
        return OBSERVER_PREFIX + self.name if self.observer else self.name


@dataclass(frozen=True)
class LabelSpace:
    """One label's search: its base gains and the range of each tuned gain."""

    label: str
    gains: Any
    """The base gains of the controller (a gains dataclass)."""
    observer_gains: DOGains | None
    ranges: tuple[GainRange, ...]

    def gains_at(self, params: Mapping[str, float]) -> tuple[Any, DOGains | None]:
        """The controller and observer gains with the study's parameter values ``params``."""
        own: dict[str, Any] = {}
        obs: dict[str, Any] = {}
        for r in self.ranges:
            value = float(params[r.param])
            (obs if r.observer else own)[r.name] = (value, value) if r.per_axis else value
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", GainWarning)
            gains = replace(self.gains, **own)
            observer = None if self.observer_gains is None else replace(self.observer_gains, **obs)
        return gains, observer

    def base_params(self) -> dict[str, float]:
        """The parameters of the base gains (each clipped into its range)."""
        return {r.param: r.base for r in self.ranges}


def parse_range(text: str) -> tuple[str, tuple[float, float]]:
    """``"K=0.5:20"`` → ``("K", (0.5, 20.0))``; ``"csmc.lam=0.5:5"`` keeps its label."""
    name, sep, bounds = text.partition("=")
    low, colon, high = bounds.partition(":")
    try:
        if not sep or not colon or not name.strip():
            raise ValueError
        return name.strip(), (float(low), float(high))
    except ValueError:
        raise ValueError(
            f"--range {text!r}: give GAIN=LOW:HIGH or LABEL.GAIN=LOW:HIGH, e.g. K=0.5:20 or csmc.lam=0.5:5"
        ) from None


def _tunable(cls: type, name: str) -> tuple[bool, bool] | str:
    """``(per_axis, tuned by default)`` of a gain, or why it cannot be tuned."""
    shape = fields.setting(cls, name).shape
    if isinstance(shape, PerAxis):
        return True, True
    if isinstance(shape, Number) and not shape.integer:
        return False, False
    return f"{cls.__name__}.{name} is {shape.describe() if shape else 'a table'}; only real gains are tuned"


def _gain_names(gains: Any, observer: DOGains | None) -> list[tuple[str, type, bool]]:
    """``(field, its dataclass, is an observer gain)`` of every gain of a label."""
    owners: list[tuple[type, bool]] = [(type(gains), False)]
    if observer is not None:
        owners.append((DOGains, True))
    return [(s.name, cls, is_observer) for cls, is_observer in owners for s in fields.settings(cls)]


def spaces(
    labels: Sequence[str],
    base_gains: Mapping[str, Any],
    base_observer: DOGains,
    ranges: Mapping[str, tuple[float, float]],
) -> dict[str, LabelSpace]:
    """Every label's search space, checked: ``ranges`` as :func:`parse_range` gives them.

    ``base_gains`` maps each controller key to its base gains (missing keys: the dataclass defaults).
    """
    names: dict[str, list[tuple[str, type, bool]]] = {}
    bases: dict[str, tuple[Any, DOGains | None]] = {}
    for label in labels:
        controller, observer = parse_label(label)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", GainWarning)
            gains = base_gains.get(controller) or REGISTRY[controller].gains()
        obs = base_observer if observer == "do" else None
        bases[label] = (gains, obs)
        names[label] = _gain_names(gains, obs)
    given: dict[str, dict[str, tuple[float, float]]] = {label: {} for label in labels}
    for key, bounds in ranges.items():
        target, dot, name = key.rpartition(".")
        if dot and target not in given:
            raise ValueError(f"--range {key}: {target!r} is not one of the labels ({', '.join(labels)})")
        chosen = [target] if dot else list(labels)
        having = [label for label in chosen if any(n == name for n, _, _ in names[label])]
        if not having:
            who = chosen[0] if dot else ", ".join(labels)
            known = sorted({n for label in chosen for n, _, _ in names[label]})
            raise ValueError(f"--range {key}: {who} has no gain {name!r}; its gains: {', '.join(known)}")
        _check_bounds(key, bounds)
        for label in having:
            given[label][name] = bounds
    out = {}
    for label in labels:
        gains, obs = bases[label]
        found = []
        for name, cls, is_observer in names[label]:
            kind = _tunable(cls, name)
            if isinstance(kind, str):
                if name in given[label]:
                    raise ValueError(f"--range {name}: {kind}")
                continue
            per_axis, default = kind
            if not default and name not in given[label]:
                continue
            value = getattr(obs if is_observer else gains, name)
            centre = math.sqrt(value[0] * value[1]) if per_axis else float(value)
            low, high = given[label].get(name, (centre / FACTOR, centre * FACTOR))
            found.append(GainRange(name, low, high, min(max(centre, low), high), per_axis, is_observer))
        space = LabelSpace(label, gains, obs, tuple(found))
        for r in found:  # the gains must accept both ends of every range
            for end in (r.low, r.high):
                try:
                    space.gains_at({**space.base_params(), r.param: end})
                except ValueError as exc:
                    raise ValueError(f"--range {r.name}={r.low:g}:{r.high:g} ({label}): {exc}") from None
        out[label] = space
    return out


def _check_bounds(key: str, bounds: tuple[float, float]) -> None:
    low, high = bounds
    for which, value in (("lower", low), ("upper", high)):
        if isinstance(value, bool) or not isinstance(value, int | float) or not (0 < value < math.inf):
            raise ValueError(
                f"--range {key}: the {which} bound {value!r} must be a finite number > 0 "
                "(ranges are log-uniform)"
            )
    if low > high:
        raise ValueError(
            f"--range {key}={low:g}:{high:g}: the lower bound {low:g} is above the upper bound {high:g}"
        )
