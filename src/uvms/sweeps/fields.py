"""What a sweep can vary: the one table of sweep fields, :data:`SWEEP_FIELDS`.

Each field is there once, for every machine and scenario: its meaning, axis label, unit and
display factor; how it sets a value on the scenario it is applied to (:attr:`SweepField.apply`)
or which gain of a label it sets (:attr:`SweepField.gain`); and where it applies
(:meth:`SweepField.refusal`, a fact of the base scenario, and :func:`label_refusal`, a fact of the
labels). A field that does not apply to a sweep's scenario is refused in one line before any work
(:func:`refusal_line`). The choices, field by field:

- ``uncertainty``, ``current_speed``, ``disturbance_scale``, ``duration``, ``path_period``: every
  scenario. ``current_speed`` keeps the current's direction (the paper's (0.1, 0.2) m/s direction
  when the base has no current); ``disturbance_scale`` scales the base's disturbance, and on a
  machine with joint disturbances those too; ``path_period`` is one lap, 2π/ω of the paper's,
  a circle's or a figure-8's ω.
- ``current_direction``: every scenario whose current lies in a horizontal plane or in space: the
  azimuth from x (north) towards y (east), keeping the speed. The paper's vehicle moves in the
  horizontal plane (docs/model.md): its current is the horizontal ``current_velocity``
  (V_c,x, V_c,y, 0), whose speed and azimuth these two fields set in that plane.
- ``current_elevation``: a current given by its speed, direction and elevation (not the paper's).
  Neither of the three ``current_*`` where the current is a ``current_velocity`` with a vertical
  component.
- ``path_radius``: a path with a radius: a helix or a circle (a planar scenario's circle runs as a
  helix without rise).
- ``noise_std``: a sensor noise given as one std per measured coordinate of a planar base
  (``noise.coordinate_std``, the paper's: x and y, the yaw's scaled as the paper's 0.2°/0.01 m).
  The other machines' sensors each have their own level in their own unit (``SensorNoise``), so
  one std has no single meaning there.
- ``K``, ``Phi``: every label's controller must have the gain; ``lam`` sets it where a label's
  controller has it (the CSMC slope) and needs one such label.
- The observers' settings (:data:`uvms.observers.REGISTRY`): one field per real-valued setting of
  a registered observer's gains type, named as the setting (``Gamma`` of ``do``, ``omega`` of
  ``eso``; :func:`observer_fields`), whose text and unit are the setting's own description. It
  sets every task axis of the setting on the labels whose observer has it, and needs one such
  label (:func:`label_refusal`); each value must pass the observer's ``check_settings`` at the
  scenario's control period (``eso``: below the Nyquist frequency π/T_c), refused naming
  ``grid.NAME`` before any work (:func:`setting_refusal`). ``Gamma`` is written out by hand: it
  applies only to an observer whose gain is the diagonal Γ in kg/s (the paper's, and the general
  scenario's default form on a task of up to 3 axes; not a pose task's scheduled γ). A setting
  whose name another field has is not a field; an observer registered by
  :func:`uvms.observers.register` after this module is imported has no field.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from dataclasses import fields as dataclass_fields
from typing import Any

import numpy as np

from uvms import fields
from uvms.controllers import REGISTRY, CSMCGains
from uvms.observers import REGISTRY as OBSERVERS
from uvms.observers import DOGains, observer_spec
from uvms.scenario import GeneralScenario, Noise, Scenario
from uvms.simulation.closed_loop import parse_label

__all__ = [
    "SWEEP_FIELDS",
    "SweepField",
    "applicable",
    "label_refusal",
    "observer_changes",
    "observer_fields",
    "observer_form",
    "refusal_line",
    "setting_refusal",
    "sweep_field",
]

_PAPER_DIRECTION = np.array((0.1, 0.2)) / np.hypot(0.1, 0.2)
"""The paper's current's direction, (0.1, 0.2) m/s: a planar ``current_speed``'s without a base current."""
_PSI_STD_PER_M = math.radians(0.2) / 0.01
"""The paper's yaw noise per metre of position noise [rad/m]."""
_RADIUS = {"helix": "r", "circle": "r"}
"""The path parameter that ``path_radius`` sets, per path kind with a radius."""

Changes = dict[str, Any]
Rule = Callable[[Any, Mapping[str, Any] | None], str | None]


def _always(scenario: Any, config: Mapping[str, Any] | None) -> str | None:
    return None


@dataclass(frozen=True)
class SweepField:
    """A field a sweep can vary: what it means, its axis label, unit and display factor, and what it sets."""

    name: str
    help: str
    """What the field means (for ``--help`` and error messages)."""
    label: str
    """Axis label without the unit, e.g. ``switching gain K``."""
    unit: str
    """Unit of the displayed value (after ``scale``)."""
    scale: float = 1.0
    """Display factor: the uncertainty fraction is shown in % (the paper's Fig. 5)."""
    shortcut: bool = True
    """Whether the command line has an option of its own for it (``--K``); all fields work with ``--grid``."""
    apply: Callable[[Any, float], Changes] | None = None
    """The changes of a scenario that give the field ``value`` (``scenario.replace(**changes)``);
    None for a gain."""
    gain: str | None = None
    """The gain of a label it sets (``K``, ``Phi``, ``lam``; the observer's ``Gamma``, ``omega``), or None."""
    observer: bool = False
    """Whether :attr:`gain` is a setting of the label's observer rather than of its controller."""
    rule: Rule = _always
    """Why the field does not apply to a base scenario (with the sweep's ``config``), or None."""

    @property
    def axis(self) -> str:
        """The axis label with its unit: ``switching gain K [m/s²]``."""
        return f"{self.label} [{self.unit}]"

    def refusal(self, scenario: Any, config: Mapping[str, Any] | None = None) -> str | None:
        """Why the field does not apply to a sweep from ``scenario`` (and ``config``), or None."""
        return self.rule(scenario, config)


def sweep_field(name: str, cls: type, setting: str, label: str, note: str = "", **kw: Any) -> SweepField:
    """A sweep field that sets (or scales) ``cls.setting``: its unit and text from the description.

    The help is the setting's own sentence, or ``label`` + ``note`` with the setting's unit.
    """
    own = fields.unit(cls, setting).split(",")[0]
    unit = kw.pop("unit", own)
    value_unit = kw.pop("value_unit", own)
    text = f"{label[0].upper()}{label[1:]}{note} [{value_unit}]" if note else fields.doc_text(cls, setting)
    return SweepField(name, text.rstrip("."), label, unit, **kw)


# --- the scenario's facts -------------------------------------------------------------------------


def _path(scenario: Any) -> tuple[str, Mapping[str, float]]:
    """The scenario's path kind and parameters."""
    return scenario.path, scenario.path_spec().params


def _with_path(scenario: Any, name: str, value: float) -> Changes:
    """The changes that set the path parameter ``name`` to ``value``."""
    return {"path_params": {**scenario.path_params, name: value}}


def _horizontal(scenario: Any) -> tuple[float, float] | None:
    """The (x, y) current of a scenario that gives it as a horizontal ``current_velocity``; else None."""
    v = scenario.current_velocity
    return None if v is None or v[2] != 0.0 else (float(v[0]), float(v[1]))


def observer_form(scenario: Any, config: Mapping[str, Any] | None) -> str:
    """The form of the observer's gain: the config's (a general scenario file's), else the task's default.

    The paper's observer (a task of 2 axes, no form setting) is the diagonal Γ.
    """
    from uvms.simulation.general import default_observer_gain

    form = (config or {}).get("observer_gain")
    return str(form) if form is not None else default_observer_gain(getattr(scenario, "task_dim", 2))


# --- the setters ----------------------------------------------------------------------------------


def _set(setting: str) -> Callable[[Any, float], Changes]:
    def apply(scenario: Any, value: float) -> Changes:
        return {setting: value}

    return apply


def _current_speed(scenario: Any, value: float) -> Changes:
    plane = _horizontal(scenario)
    if plane is None:
        return {"current_speed": value}
    speed = np.hypot(*plane)
    direction = np.array(plane) / speed if speed > 0 else _PAPER_DIRECTION
    x, y = (float(v) for v in value * direction)
    return {"current_velocity": (x, y, 0.0)}


def _current_direction(scenario: Any, value: float) -> Changes:
    plane = _horizontal(scenario)
    if plane is None:
        return {"current_direction": value}
    speed = float(np.hypot(*plane))
    azimuth = math.radians(value)
    return {"current_velocity": (speed * math.cos(azimuth), speed * math.sin(azimuth), 0.0)}


def _disturbance_scale(scenario: Any, k: float) -> Changes:
    d = scenario.joint_disturbance
    return {
        "disturbance": tuple(k * v for v in scenario.disturbance),
        "joint_disturbance": tuple(k * v for v in d) if isinstance(d, tuple) else k * d,
    }


def _noise_std(scenario: Any, std: float) -> Changes:
    rest = (0.0,) * len(scenario.joint_posture())  # a planar base: x, y, ψ, then its (exact) joints
    return {"noise": replace(scenario.noise, coordinate_std=(std, std, std * _PSI_STD_PER_M, *rest))}


def _path_period(scenario: Any, period: float) -> Changes:
    _, params = _path(scenario)
    if "omega" in params:  # a planar path's rate [rad/s]
        return _with_path(scenario, "omega", 2 * math.pi / period)
    return _with_path(scenario, "period", period)


def _path_radius(scenario: Any, radius: float) -> Changes:
    kind, _ = _path(scenario)
    return _with_path(scenario, _RADIUS[kind], radius)


# --- the rules ------------------------------------------------------------------------------------


def _speed_set(scenario: Any, config: Mapping[str, Any] | None) -> str | None:
    if scenario.current_velocity is not None and _horizontal(scenario) is None:
        return (
            "applies where the current is given by its speed, direction and elevation, or as a "
            "horizontal current_velocity (the paper's (x, y) current); this scenario gives it as "
            f"current_velocity = {fields.show(list(scenario.current_velocity))}"
        )
    return None


def _three_d_current(scenario: Any, config: Mapping[str, Any] | None) -> str | None:
    if scenario.current_velocity is not None:
        return (
            "applies only to a current given by its speed, direction and elevation (a vertical "
            f"component); this scenario gives it as current_velocity = "
            f"{fields.show(list(scenario.current_velocity))}"
        )
    return None


def _per_coordinate_noise(scenario: Any, config: Mapping[str, Any] | None) -> str | None:
    if scenario.noise.coordinate_std is None or scenario.base != "planar":
        return (
            "applies only to a sensor noise of one std per measured coordinate of a planar base (x, y, ψ: "
            "the paper's, noise.coordinate_std); this scenario's sensors each have their own level "
            "(noise.position, noise.yaw, ...)"
        )
    return None


def _has_radius(scenario: Any, config: Mapping[str, Any] | None) -> str | None:
    kind, _ = _path(scenario)
    if kind not in _RADIUS:
        return (
            f"applies only to a path with a radius ({', '.join(_RADIUS)}; a planar scenario's circle is a "
            f"helix without rise); this scenario's path is {kind!r}"
        )
    return None


def _diagonal_observer(scenario: Any, config: Mapping[str, Any] | None) -> str | None:
    form = observer_form(scenario, config)
    if form != "diagonal" or getattr(scenario, "task_dim", 2) == 6:
        return (
            "applies only to an observer whose gain is the diagonal Γ [kg/s] on a position task; this "
            f"scenario's observer gain is {form!r} on a task of {getattr(scenario, 'task_dim', 2)} axes"
        )
    return None


SWEEP_FIELDS: dict[str, SweepField] = {
    f.name: f
    for f in (
        sweep_field(
            "uncertainty",
            Scenario,
            "uncertainty",
            "parameter change",
            unit="%",
            scale=100.0,
            apply=_set("uncertainty"),
        ),
        sweep_field(
            "current_speed",
            Scenario,
            "current",
            "current speed",
            " along the base scenario's current",
            apply=_current_speed,
            rule=_speed_set,
        ),
        SweepField(
            "current_direction",
            "Current direction: the azimuth it flows towards, from x (north) towards y (east), at the "
            "base scenario's current speed [deg]",
            "current direction",
            "deg",
            shortcut=False,
            apply=_current_direction,
            rule=_speed_set,
        ),
        sweep_field(
            "current_elevation",
            GeneralScenario,
            "current_elevation",
            "current elevation",
            shortcut=False,
            apply=_set("current_elevation"),
            rule=_three_d_current,
        ),
        sweep_field(
            "disturbance_scale",
            Scenario,
            "disturbance",
            "disturbance scale",
            ": a factor on the base scenario's disturbance (and on its joints')",
            unit="× the scenario's",
            value_unit="-",
            apply=_disturbance_scale,
        ),
        sweep_field(
            "noise_std",
            Noise,
            "std",
            "position noise std",
            " on x and y; the yaw's scales with it (0.2°/0.01 m)",
            apply=_noise_std,
            rule=_per_coordinate_noise,
        ),
        SweepField(
            "path_period",
            "Period of the path: one lap (2π/ω of the paper's path, a circle or a figure-8) [s]",
            "path period",
            "s",
            shortcut=False,
            apply=_path_period,
        ),
        SweepField(
            "path_radius",
            "Radius r of the path: a helix's or a circle's [m]",
            "path radius",
            "cm",
            scale=100.0,
            shortcut=False,
            apply=_path_radius,
            rule=_has_radius,
        ),
        sweep_field("duration", Scenario, "duration", "duration", shortcut=False, apply=_set("duration")),
        sweep_field("K", CSMCGains, "K", "switching gain K", " of every controller", gain="K"),
        sweep_field(
            "Phi",
            CSMCGains,
            "Phi",
            "boundary layer Φ",
            " of every controller",
            unit="unit of s",
            value_unit="unit of s",
            gain="Phi",
        ),
        sweep_field(
            "Gamma",
            DOGains,
            "Gamma",
            "observer gain Γ",
            " of the disturbance observer",
            gain="Gamma",
            observer=True,
            rule=_diagonal_observer,
        ),
        sweep_field(
            "lam", CSMCGains, "lam", "CSMC slope λ", " of the linear surface", shortcut=False, gain="lam"
        ),
    )
}
"""The one table of the fields a sweep can vary (name → :class:`SweepField`), for every scenario:
these, then the observers' settings (:func:`observer_fields`, added at the end of this module)."""


def observer_fields(taken: Mapping[str, SweepField]) -> dict[str, SweepField]:
    """A field for each real-valued setting of the registered observers that no field of ``taken`` has.

    Named as the setting; its axis label is the setting's text up to its first colon or semicolon
    (``bandwidth ω_o``), its help that label, the observers that have it and the setting's unit,
    from the first observer (in registry order) with the setting; not a command-line option of its
    own (``--grid omega=...``: the options do not change with the plug-ins).
    """
    out: dict[str, SweepField] = {}
    for spec in OBSERVERS.values():
        if spec.gains is None:
            continue
        for name in fields.real_settings(spec.gains):
            if name in taken or name in out:
                continue
            text = fields.setting(spec.gains, name).doc
            head = (text.text if text else name).split(":")[0].split(";")[0].strip()
            having = [k for k in OBSERVERS if _key_has(k, name)]
            note = f" of the observer ({', '.join('+' + k for k in having)})"
            label = head[0].lower() + head[1:]
            out[name] = sweep_field(
                name, spec.gains, name, label, note, shortcut=False, gain=name, observer=True
            )
    return out


EVERY_LABEL = frozenset({"K", "Phi"})
"""The gain fields every label's controller must have (the others set the labels that have them)."""


def applicable(scenario: Any, config: Mapping[str, Any] | None = None) -> dict[str, SweepField]:
    """The fields that apply to a sweep from ``scenario`` (and ``config``), in the table's order."""
    return {name: f for name, f in SWEEP_FIELDS.items() if f.refusal(scenario, config) is None}


def refusal_line(
    name: str, values: Sequence[float], scenario: Any, config: Mapping[str, Any] | None = None
) -> str | None:
    """The one line that refuses sweeping ``name`` over ``values`` from ``scenario``, or None.

    It names the field, its values and the rule, and lists the fields of this scenario.
    """
    field = SWEEP_FIELDS.get(name)
    why = (
        f"not a sweep field ({', '.join(SWEEP_FIELDS)})" if field is None else field.refusal(scenario, config)
    )
    if why is None:
        return None
    return (
        f"sweep field {name} = {fields.show(list(values))}: {why}. "
        f"Fields of this scenario: {', '.join(applicable(scenario, config))}"
    )


def label_refusal(name: str, values: Sequence[float], labels: Sequence[str]) -> str | None:
    """The one line that refuses a gain field none of ``labels`` has (every value: the same runs), or None."""
    field = SWEEP_FIELDS.get(name)
    if field is not None and field.observer and not any(_observer_has(label, name) for label in labels):
        having = [k for k in OBSERVERS if _key_has(k, name)]
        return (
            f"grid.{name} = {fields.show(list(values))}: the {field.label} is swept, but no "
            f"label has an observer with it (labels {', '.join(labels)}), so every value would give the "
            f"same runs; add a label with {' or '.join('+' + k for k in having)}, or sweep another field"
        )
    if name == "lam" and not any(_has_gain(label, "lam") for label in labels):
        return (
            f"grid.lam = {fields.show(list(values))}: the slope λ is swept, but no label's controller has "
            f"it (labels {', '.join(labels)}), so every value would give the same runs; add a csmc label, "
            "or sweep another field"
        )
    return None


def _key_has(key: str, setting: str) -> bool:
    """Whether the observer ``key`` has the setting ``setting`` (a field of its gains type)."""
    gains = observer_spec(key).gains
    return gains is not None and setting in {f.name for f in dataclass_fields(gains)}


def _observer_has(label: str, setting: str) -> bool:
    """Whether ``label``'s observer has the setting ``setting``."""
    return _key_has(parse_label(label)[1], setting)


def setting_refusal(name: str, values: Sequence[float], labels: Sequence[str], scenario: Any) -> str | None:
    """The line that refuses a value of the observer setting ``name`` the control period rules out, or None.

    Each value (one number: every axis) through the gains type of each observer of ``labels`` that
    has the setting (its rule: ω_o > 0), then its module's ``check_settings`` (``eso``: ω_o below
    π/T_c), given that setting alone, at ``scenario``'s control period and task dimension: the
    line names ``grid.NAME``, its values, the value refused and the label's observer.
    """
    field = SWEEP_FIELDS.get(name)
    if field is None or not field.observer:
        return None
    m = getattr(scenario, "task_dim", 2)
    for key in dict.fromkeys(parse_label(label)[1] for label in labels):
        spec = observer_spec(key)
        if spec.gains is None or not _key_has(key, name):
            continue
        for value in values:
            try:
                spec.gains(**{name: value})  # the gains type's rule (ω_o > 0)
                if hasattr(spec.module, "check_settings"):
                    spec.module.check_settings({name: value}, m, scenario.control_period, "grid")
            except ValueError as exc:  # "NAME = value: the rule": the rule, after the value it refuses
                rule = str(exc).splitlines()[0].partition(": ")[2]
                return f"grid.{name} = {fields.show(list(values))}: {value:g} on +{key}: {rule}"
    return None


def observer_changes(point: Mapping[str, float], label: str) -> dict[str, float]:
    """The settings of ``label``'s observer a grid point sets (``Gamma``, ``omega``): one number each.

    Only the settings its observer has; the others' fields leave it as it is.
    """
    return {
        name: point[name]
        for name, f in SWEEP_FIELDS.items()
        if name in point and f.observer and _observer_has(label, name)
    }


def _has_gain(label: str, gain: str) -> bool:
    controller, _ = parse_label(label)
    return gain in {f.name for f in dataclass_fields(REGISTRY[controller].gains)}


def gain_changes(point: Mapping[str, float], label: str) -> dict[str, float]:
    """The controller gains a grid point sets on ``label``'s controller (``K``, ``Phi``, ``lam``).

    ``K`` and ``Phi`` must be the controller's (a ``ValueError`` names the label), ``lam`` is set
    where it has one.
    """
    controller, _ = parse_label(label)
    has = {f.name for f in dataclass_fields(REGISTRY[controller].gains)}
    for name in point:
        if name in EVERY_LABEL and name not in has:
            raise ValueError(
                f"sweep field {name!r}: label {label!r} has no gain {name} "
                f"(its gains: {', '.join(sorted(has))}); sweep it with other labels"
            )
    return {
        name: point[name]
        for name, f in SWEEP_FIELDS.items()
        if name in point and f.gain is not None and not f.observer and f.gain in has
    }


SWEEP_FIELDS.update(observer_fields(SWEEP_FIELDS))
