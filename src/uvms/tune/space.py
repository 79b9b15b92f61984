"""What a tuning study searches: each label's tunable gains and their log-uniform ranges.

A label's gains are its controller's gains (:mod:`uvms.controllers`) and, with an observer, the
observer's: on the paper's planar scenario the gains dataclass and :class:`uvms.observers.DOGains`;
on a general scenario (:class:`uvms.scenario.SpatialScenario`, any machine) the controller's gains
as a mapping with one value per task axis (:func:`general_bases`: the file's, else
:func:`uvms.simulation.spatial.default_gains`) and the observer's gain per task axis
(``observer.Gamma``: Γ [kg/s] in the diagonal form, γ [1/s] in the scheduled and rate forms, as
the scenario file's ``[observer.do] Gamma``). Each tuned gain is **one number**, searched
log-uniformly in a range; it sets every task axis. On the planar scenario every axis takes the
number (x and y alike, as before). On a general scenario, where the base gain is the same on every
axis (the controllers' defaults) every axis takes the number too; where it differs between axes
(the observer's default Γ = (1, 15, 25) kg/s, sized to a task inertia Λ̂ 30 times larger on z than
on x; a pose task's position and orientation rows) the number is the geometric mean of the axes
and the base's ratios between axes are kept (:func:`axis_values_at`,
:attr:`LabelSpace.keep_ratios`), so that one number tunes gains of different scales:

- by default every per-axis gain (K, Φ, λ, α, β, Γ: the ones described with
  :class:`uvms.fields.PerAxis`), in ``[g / FACTOR, g × FACTOR]`` around the base gain ``g`` (the
  geometric mean of its axes), :data:`FACTOR` = 10: a decade either side;
- any other real-valued gain (NFTSMC's exponent γ) only when the user gives its range;
- integer exponents (p, q) and switches (the observer's ``coupling``) are never tuned.

A range given by the user replaces the default: ``K=0.5:20`` for every label that has a gain K,
``csmc.lam=0.5:5`` for one label. Every range is checked before any trial runs: a gain that no
label (or the named label) has, a non-tunable gain, a bound that is not a finite number > 0, a
lower bound above the upper one, a bound the gains dataclass refuses (γ ≤ 1).
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

from uvms import fields
from uvms.controllers import REGISTRY, GainWarning
from uvms.controllers.base import axis_values, per_axis_fields
from uvms.fields import Number, PerAxis
from uvms.observers import DOGains
from uvms.simulation.closed_loop import parse_label
from uvms.simulation.spatial import default_gains, default_observer_gamma

__all__ = [
    "FACTOR",
    "OBSERVER_PREFIX",
    "Bases",
    "GainRange",
    "LabelSpace",
    "axis_values_at",
    "general_bases",
    "label_spaces",
    "parse_range",
    "planar_bases",
    "spaces",
]

Bases = Mapping[str, tuple[Any, Any]]
"""Each label's base gains: ``(controller gains, observer gains or None)`` (see the module's docstring)."""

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
    """Whether the field holds a value per axis (then the tuned value sets every axis:
    :func:`axis_values_at`)."""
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
    """The base gains of the controller: a gains dataclass (planar), or a mapping of every gain
    field to its value, a tuple of one per task axis for a per-axis gain (general)."""
    observer_gains: Any
    """The observer's base gains: :class:`DOGains` (planar), ``{"Gamma": one per axis}`` (general),
    or None without an observer."""
    ranges: tuple[GainRange, ...]
    keep_ratios: bool = False
    """Whether a per-axis gain keeps its base's ratios between axes (general scenarios), or takes
    the tuned number on every axis (planar)."""

    def gains_at(self, params: Mapping[str, float]) -> tuple[Any, Any]:
        """The controller and observer gains with the study's parameter values ``params``."""
        own: dict[str, Any] = {}
        obs: dict[str, Any] = {}
        for r in self.ranges:
            value = float(params[r.param])
            base = _value(self.observer_gains if r.observer else self.gains, r.name)
            if r.per_axis:
                values = axis_values_at(base, value) if self.keep_ratios else (value,) * len(base)
                (obs if r.observer else own)[r.name] = values
            else:
                (obs if r.observer else own)[r.name] = value
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", GainWarning)
            gains = _with(self.gains, own)
            observer = None if self.observer_gains is None else _with(self.observer_gains, obs)
        return gains, observer

    def base_params(self) -> dict[str, float]:
        """The parameters of the base gains (each clipped into its range)."""
        return {r.param: r.base for r in self.ranges}


def _value(gains: Any, name: str) -> Any:
    """A gain's value in a gains dataclass or a mapping of gains."""
    return gains[name] if isinstance(gains, Mapping) else getattr(gains, name)


def _with(gains: Any, changes: Mapping[str, Any]) -> Any:
    """``gains`` (a gains dataclass or a mapping) with ``changes``."""
    if isinstance(gains, Mapping):
        return {**gains, **changes}
    return replace(gains, **changes)


def centre(values: Sequence[float]) -> float:
    """The one number of a per-axis gain: its value if every axis has it, else the geometric mean."""
    if all(v == values[0] for v in values):
        return float(values[0])
    if len(values) == 2:
        return math.sqrt(values[0] * values[1])
    return math.exp(math.fsum(math.log(v) for v in values) / len(values))


def axis_values_at(base: Sequence[float], value: float) -> tuple[float, ...]:
    """A per-axis gain tuned to the one number ``value``, from its base values per axis.

    Every axis ``value`` where the base is the same on every axis; else the base scaled by
    ``value / centre(base)``, keeping its ratios between axes (so ``centre`` of the result is
    ``value``).
    """
    if all(b == base[0] for b in base):
        return (value,) * len(base)
    scale = value / centre(base)
    return tuple(float(b) * scale for b in base)


def planar_bases(labels: Sequence[str], base_gains: Mapping[str, Any], base_observer: DOGains) -> Bases:
    """Each label's base gains on the planar scenario.

    The controller's: ``base_gains`` (by controller key), else the dataclass defaults; the
    observer's: ``base_observer``, for a label with the observer.
    """
    out = {}
    for label in labels:
        controller, observer = parse_label(label)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", GainWarning)
            gains = base_gains.get(controller) or REGISTRY[controller].gains()
        out[label] = (gains, base_observer if observer == "do" else None)
    return out


def general_bases(
    labels: Sequence[str],
    m: int,
    base_gains: Mapping[str, Mapping[str, Any]],
    observer_gamma: Sequence[float] | None,
    observer_gain: str,
) -> Bases:
    """Each label's base gains on a general scenario of an ``m``-axis task, every field filled in.

    The controller's: ``base_gains[controller]`` (a scenario file's, one number or m per name),
    else :func:`~uvms.simulation.spatial.default_gains`, else the gains type's own default; each
    per-axis gain as m values. The observer's, for a label with the observer: ``{"Gamma":
    observer_gamma, else the form's default (:func:`~uvms.simulation.spatial.default_observer_gamma`),
    "form": observer_gain}`` (the form is kept, never tuned: it decides Γ's unit).
    """
    gamma = default_observer_gamma(observer_gain, m) if not observer_gamma else tuple(observer_gamma)
    out = {}
    for label in labels:
        controller, observer = parse_label(label)
        cls = REGISTRY[controller].gains
        axes = per_axis_fields(cls)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", GainWarning)
            own = {f.name: getattr(cls(), f.name) for f in dataclasses.fields(cls)}
        # the type's own per-axis defaults are (x, y) pairs of one value: that value on every axis
        own = {name: v[0] if name in axes and isinstance(v, tuple) else v for name, v in own.items()}
        own.update(default_gains(controller, m))
        own.update(base_gains.get(controller, {}))
        values = {
            name: tuple(float(x) for x in axis_values(v, m, f"gains.{controller}.{name}"))
            if name in axes
            else v
            for name, v in own.items()
        }
        obs = {
            "Gamma": tuple(float(g) for g in axis_values(gamma, m, "observer_gamma")),
            "form": observer_gain,
        }
        out[label] = (values, obs if observer == "do" else None)
    return out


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


def _gain_names(label: str, observer: Any) -> list[tuple[str, type, bool]]:
    """``(field, its dataclass, is an observer gain)`` of every gain of a label.

    A general observer (a mapping) has the gains it holds (Γ); a planar one every field of
    :class:`DOGains`.
    """
    owners: list[tuple[type, bool]] = [(REGISTRY[parse_label(label)[0]].gains, False)]
    if observer is not None:
        owners.append((DOGains, True))
    return [
        (s.name, cls, is_observer)
        for cls, is_observer in owners
        for s in fields.settings(cls)
        if not (is_observer and isinstance(observer, Mapping) and s.name not in observer)
    ]


def spaces(
    labels: Sequence[str],
    base_gains: Mapping[str, Any],
    base_observer: DOGains,
    ranges: Mapping[str, tuple[float, float]],
) -> dict[str, LabelSpace]:
    """Every label's search space on the planar scenario, checked (:func:`label_spaces`).

    ``base_gains`` maps each controller key to its base gains (missing keys: the dataclass defaults).
    """
    return label_spaces(labels, planar_bases(labels, base_gains, base_observer), ranges)


def label_spaces(
    labels: Sequence[str],
    bases: Bases,
    ranges: Mapping[str, tuple[float, float]],
    check: Callable[[str, Any, Any], None] | None = None,
    keep_ratios: bool = False,
) -> dict[str, LabelSpace]:
    """Every label's search space, checked: ``ranges`` as :func:`parse_range` gives them.

    ``bases`` holds each label's base gains (:func:`planar_bases`, :func:`general_bases`);
    ``check(label, gains, observer_gains)`` raises a ``ValueError`` for gains the run would refuse
    (the planar gains dataclasses check themselves); ``keep_ratios``: :attr:`LabelSpace.keep_ratios`.
    """
    names: dict[str, list[tuple[str, type, bool]]] = {}
    for label in labels:
        names[label] = _gain_names(label, bases[label][1])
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
            value = _value(obs if is_observer else gains, name)
            mid = centre(value) if per_axis else float(value)
            low, high = given[label].get(name, (mid / FACTOR, mid * FACTOR))
            found.append(GainRange(name, low, high, min(max(mid, low), high), per_axis, is_observer))
        space = LabelSpace(label, gains, obs, tuple(found), keep_ratios)
        for r in found:  # the gains must accept both ends of every range
            for end in (r.low, r.high):
                try:
                    at = space.gains_at({**space.base_params(), r.param: end})
                    if check is not None:
                        check(label, *at)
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
