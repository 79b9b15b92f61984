"""What a tuning study searches: each label's tunable gains and their log-uniform ranges.

A label's gains are its controller's gains (:mod:`uvms.controllers`) and, with an observer, the
observer's settings (its gains type, :data:`uvms.observers.REGISTRY`, by the same route for every
observer), on every machine in one form (:func:`general_bases`; the paper's study is one of its
general scenario, ``paper-planar``): the controller's gains as a mapping with one value per task
axis (the file's, else the machine's, :func:`uvms.simulation.general.default_gains`: the paper's
on ``paper-planar``) and the observer's settings by name per task axis (``observer.Gamma``: Γ
[kg/s] in the diagonal form, γ [1/s] in the scheduled and rate forms, as the scenario file's
``[observer.do] Gamma``; ``observer.omega``: ``eso``'s bandwidth ω_o [rad/s]). Each tuned gain is
**one number**, searched log-uniformly in a range; it sets every task axis. Where the base gain is
the same on every axis (the controllers' defaults, the paper's Γ) every axis takes the number;
where it differs between axes (the spatial observer's default Γ = (1, 15, 25) kg/s, sized to a
task inertia Λ̂ 30 times larger on z than on x; a pose task's position and orientation rows) the
number is the geometric mean of the axes and the base's ratios between axes are kept
(:func:`axis_values_at`), so that one number tunes gains of
different scales:

- by default every per-axis gain (K, Φ, λ, α, β, Γ, ω_o: the ones described with
  :class:`uvms.fields.PerAxis`), in ``[g / FACTOR, g × FACTOR]`` around the base gain ``g`` (the
  geometric mean of its axes), :data:`FACTOR` = 10: a decade either side; an observer's module
  may give its own settings' default ranges at the study's control period (its hook
  ``tune_ranges(m, control_period)``): ``eso``'s ω_o from 2 rad/s to half the Nyquist frequency,
  ``π / (2 T_c)`` (:func:`uvms.observers.eso.tune_ranges` says why), bounds that hold on every
  axis (where the axes keep their ratios, the tuned number's range is narrowed so that none leaves them);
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
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from uvms import fields
from uvms.controllers import REGISTRY, quiet_gains
from uvms.controllers.base import axis_values, per_axis_fields
from uvms.observers import observer_spec
from uvms.simulation.closed_loop import parse_label
from uvms.simulation.defaults import machine_defaults
from uvms.simulation.general import default_gains, default_observer_gamma, resolve_observer

__all__ = [
    "FACTOR",
    "OBSERVER_PREFIX",
    "Bases",
    "GainRange",
    "LabelSpace",
    "axis_values_at",
    "flat_gains",
    "general_bases",
    "label_spaces",
    "parse_range",
    "plain",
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
    """The base gains of the controller: a mapping of every gain field to its value, a tuple of
    one per task axis for a per-axis gain."""
    observer_gains: Any
    """The observer's base settings by name (``{"Gamma": one per axis, "form": ...}`` for ``do``,
    ``{"omega": one per axis}`` for ``eso``), or None without an observer (or one without settings)."""
    ranges: tuple[GainRange, ...]

    def gains_at(self, params: Mapping[str, float]) -> tuple[Any, Any]:
        """The controller and observer gains with the study's parameter values ``params``."""
        own: dict[str, Any] = {}
        obs: dict[str, Any] = {}
        for r in self.ranges:
            value = float(params[r.param])
            base = (self.observer_gains if r.observer else self.gains)[r.name]
            (obs if r.observer else own)[r.name] = axis_values_at(base, value) if r.per_axis else value
        observer = None if self.observer_gains is None else {**self.observer_gains, **obs}
        return {**self.gains, **own}, observer

    def base_params(self) -> dict[str, float]:
        """The parameters of the base gains (each clipped into its range)."""
        return {r.param: r.base for r in self.ranges}


def plain(gains: Mapping[str, Any] | None) -> Any:
    """A label's gains (or observer settings) by name as JSON keeps them: a per-axis tuple as a list.

    None (no observer) stays None.
    """
    if gains is None:
        return None
    return {k: list(v) if isinstance(v, tuple | list) else v for k, v in gains.items()}


def flat_gains(gains: Mapping[str, Any], observer: Mapping[str, Any] | None) -> dict[str, Any]:
    """A label's gains as ``tune.json`` and ``benchmark.json`` name them, in their :func:`plain` form.

    The controller's by field name, then the observer's settings as ``observer.NAME``
    (:data:`OBSERVER_PREFIX`).
    """
    return {**plain(gains), **{OBSERVER_PREFIX + k: v for k, v in (plain(observer) or {}).items()}}


def centre(values: Sequence[float]) -> float:
    """The one number of a per-axis gain: its value if every axis has it, else the geometric mean.

    The geometric mean of the axes above 0: an axis at 0 (a pose task's integral gain on the
    orientation rows) stays 0 when the gain is scaled (:func:`axis_values_at`); 0 if none is.
    """
    if all(v == values[0] for v in values):
        return float(values[0])
    positive = [float(v) for v in values if v > 0]
    if not positive:
        return 0.0
    if len(positive) == 2:
        return math.sqrt(positive[0] * positive[1])
    return math.exp(math.fsum(math.log(v) for v in positive) / len(positive))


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


def general_bases(
    labels: Sequence[str],
    m: int,
    base_gains: Mapping[str, Mapping[str, Any]],
    observer_gamma: Sequence[float] | None,
    observer_gain: str,
    observer_settings: Mapping[str, Mapping[str, Any]] | None = None,
    *,
    control_period: float,
    machine: str = "",
) -> Bases:
    """Each label's base gains on the ``machine`` (its name) with an ``m``-axis task, every field filled in.

    The controller's: ``base_gains[controller]`` (a scenario file's, one number or m per name),
    else :func:`~uvms.simulation.general.default_gains`, else the gains type's own default; each
    per-axis gain as m values. The disturbance observer's, for a label with it: ``{"Gamma":
    observer_gamma, else the form's default (:func:`~uvms.simulation.general.default_observer_gamma`),
    "form": observer_gain}`` (the form is kept, never tuned: it decides Γ's unit). Another
    observer's: its settings by name as a run resolves them
    (:func:`~uvms.simulation.general.resolve_observer`, at ``control_period`` [s]) from
    ``observer_settings[key]`` (a scenario file's ``[observer.KEY]``), each per-axis one m values.
    Every default is the machine's (:func:`uvms.simulation.defaults.machine_defaults`: on
    ``paper-planar`` the paper's), as a run's.
    """
    defaults = machine_defaults(machine)
    gamma = (
        default_observer_gamma(observer_gain, m, defaults) if not observer_gamma else tuple(observer_gamma)
    )
    out = {}
    for label in labels:
        controller, observer = parse_label(label)
        cls = REGISTRY[controller].gains
        axes = per_axis_fields(cls)
        with quiet_gains():
            own = {f.name: getattr(cls(), f.name) for f in dataclasses.fields(cls)}
        # the type's own per-axis defaults are (x, y) pairs of one value: that value on every axis
        own = {name: v[0] if name in axes and isinstance(v, tuple) else v for name, v in own.items()}
        own.update(default_gains(controller, m, defaults))
        own.update(base_gains.get(controller, {}))
        values = {
            name: tuple(float(x) for x in axis_values(v, m, f"gains.{controller}.{name}"))
            if name in axes
            else v
            for name, v in own.items()
        }
        obs: Any = None
        if observer == "do":  # Γ and its form, and any other setting given (the paper's coupling)
            given = {k: v for k, v in ((observer_settings or {}).get("do") or {}).items() if k != "form"}
            obs = {
                **given,
                "Gamma": tuple(float(g) for g in axis_values(gamma, m, "observer_gamma")),
                "form": observer_gain,
            }
        elif observer_spec(observer).gains is not None:
            given = dict((observer_settings or {}).get(observer) or {})
            _, obs = resolve_observer(observer, given, m, defaults, control_period)
        out[label] = (values, obs)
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
    real = fields.real_settings(cls)
    if name in real:
        return real[name], real[name]
    shape = fields.setting(cls, name).shape
    return f"{cls.__name__}.{name} is {shape.describe() if shape else 'a table'}; only real gains are tuned"


def _gain_names(label: str, observer: Any) -> list[tuple[str, type, bool]]:
    """``(field, its dataclass, is an observer gain)`` of every gain of a label.

    A general observer (a mapping) has the gains it holds (Γ, ω_o); a planar one every field of its
    gains type.
    """
    controller, key = parse_label(label)
    owners: list[tuple[type, bool]] = [(REGISTRY[controller].gains, False)]
    obs_type = observer_spec(key).gains
    if observer is not None and obs_type is not None:
        owners.append((obs_type, True))
    return [
        (s.name, cls, is_observer)
        for cls, is_observer in owners
        for s in fields.settings(cls)
        if not (is_observer and isinstance(observer, Mapping) and s.name not in observer)
    ]


def _observer_ranges(label: str, m: int, control_period: float | None) -> dict[str, tuple[float, float]]:
    """The default ranges the label's observer module gives its settings (``tune_ranges``), or none."""
    module = observer_spec(parse_label(label)[1]).module
    if control_period is None or not hasattr(module, "tune_ranges"):
        return {}
    return dict(module.tune_ranges(m, control_period))


def label_spaces(
    labels: Sequence[str],
    bases: Bases,
    ranges: Mapping[str, tuple[float, float]],
    check: Callable[[str, Any, Any], None] | None = None,
    *,
    task_dim: int = 2,
    control_period: float | None = None,
) -> dict[str, LabelSpace]:
    """Every label's search space, checked: ``ranges`` as :func:`parse_range` gives them.

    ``bases`` holds each label's base gains (:func:`general_bases`);
    ``check(label, gains, observer_gains)`` raises a ``ValueError`` for gains the run would refuse
    (None: the ranges' ends are not run).
    ``control_period`` [s] (None: not known) and ``task_dim`` are the study's, for the default
    ranges an observer's module gives (``tune_ranges``, the module's docstring).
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
        own_ranges = _observer_ranges(label, task_dim, control_period)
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
            value = (obs if is_observer else gains)[name]
            mid = centre(value) if per_axis else float(value)
            if not mid > 0 and name not in given[label]:
                continue  # a gain off on every axis (0) has no log-uniform range around it
            around = (mid / FACTOR, mid * FACTOR)
            if is_observer and name in own_ranges:  # the module's bounds hold on every axis
                low, high = own_ranges[name]
                # a per-axis tuned number is the centre of the axes', which keep their ratios
                axes = [v for v in value if v > 0] if per_axis else []
                around = (low * mid / min(axes), high * mid / max(axes)) if per_axis else (low, high)
            low, high = given[label].get(name, around)
            found.append(GainRange(name, low, high, min(max(mid, low), high), per_axis, is_observer))
        space = LabelSpace(label, gains, obs, tuple(found))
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
