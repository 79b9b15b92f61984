"""General scenario files (any machine): a :class:`~uvms.scenario.GeneralScenario`, its gains and Γ.

Their old names (``SpatialConfig``, ``load_spatial``, ...) are :mod:`uvms.config.spatial`'s aliases.
A scenario file is **general** (the docs' "spatial" file) when its ``[scenario]`` table has a
``model`` key (the true plant: a preset name of ``uvms model list`` or a model file); a planar file
has none (its plant is the top-level ``[params]``). :func:`scenario_kind` tells them apart,
:func:`load_general` loads one::

    [scenario]             uvms.scenario.GeneralScenario (model, path, current, noise, ...)
    [scenario.thrusters]   uvms.scenario.ThrusterSettings (allocation, lag, limits' share, warning)
    [gains.csmc]           one table per controller of uvms.controllers.REGISTRY ([gains.ntsmc], ...),
                           each per-axis gain one number (every task axis) or task_dim numbers
    [observer.do]          form: the observer gain's form (diagonal, scheduled or rate), Gamma: its
                           gain per task axis (Γ [kg/s] in the diagonal form, γ [1/s] in the others)
    [observer.eso]         one table per other observer of uvms.observers.REGISTRY with settings
                           ([observer.KEY], generated from its gains type: omega...), each per-axis
                           setting one number or task_dim numbers; left out: the run's defaults

A pose task (``task_dim = 6``) runs from a file as from Python
(:func:`~uvms.simulation.general.simulate_general` of ``spatial(task_dim=6)``): the gains a file
leaves out take :func:`~uvms.simulation.general.default_gains` of the task (the orientation rows
:data:`~uvms.scenario.general.SPATIAL_ORIENTATION_GAINS`), a left-out ``form`` is
``"scheduled"`` there (``"diagonal"`` on the other tasks) and a left-out ``Gamma`` the form's
default; a pose file that gives ``Gamma`` must name its ``form``, which decides Γ's unit.

A relative model file path is read from the scenario file's folder, and stored resolved (so that
``uvms scenario show`` prints a file that loads from anywhere); a name of a preset is the preset.
The file is validated like a planar one (:mod:`uvms.config.loader`): pydantic over the dataclasses,
every key required but the optional ones, unknown keys refused, every problem reported at once in a
:class:`~uvms.config.ConfigError`, one line each naming the file, the field, the value and the rule.
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cache
from numbers import Real
from pathlib import Path
from typing import Annotated, Any

from typing_extensions import override

from uvms import fields
from uvms.config.files import FORMS, ConfigError, in_file, parse, read_text, table_form
from uvms.controllers import REGISTRY
from uvms.controllers.base import per_axis_fields
from uvms.fields import Doc, FrozenMap, Invalid, Number, Problem
from uvms.fields.describe import settings
from uvms.fields.messages import fail
from uvms.fields.shapes import Shape
from uvms.models import PRESETS, ModelError
from uvms.models import load_file as load_model
from uvms.observers import REGISTRY as OBSERVERS
from uvms.observers.base import OBS_GAIN_SLOTS
from uvms.observers.do import GAIN_MODES
from uvms.plugins import on_change
from uvms.scenario import GeneralScenario, spatial
from uvms.scenario.general import PER_JOINT, SPATIAL_GAINS, TASK_DIMENSIONS
from uvms.simulation.defaults import MachineDefaults, machine_defaults
from uvms.simulation.general import default_gains, default_observer_gain, default_observer_gamma

__all__ = [
    "ROOT_KEYS",
    "GeneralConfig",
    "build_general",
    "default_general_config",
    "general_file_type",
    "general_from_dict",
    "general_to_dict",
    "load_general",
    "loads_general",
]


ROOT_KEYS = FORMS["general"].root_keys
"""The top-level tables of a spatial file, in the order :func:`general_to_dict` writes them."""

MAX_AXES = 6
"""The most task axes a per-axis gain may list (a pose task)."""

_PAPER = machine_defaults("paper-planar")
"""The paper's machine family's defaults, which the fields' texts name beside the general machines'."""


@dataclass(frozen=True)
class Axes(Shape):
    """A per-axis gain of a spatial task: one number (every axis), or a list of 1-6 numbers.

    Whether a list has ``task_dim`` numbers is checked once the scenario is known
    (:func:`general_from_dict`), as the task dimension is the scenario's.
    """

    element: Number

    @override
    def describe(self, plural: bool = False) -> str:
        each = self.element.describe(plural=False)
        return f"{each}, or a list of one per task axis (task_dim of them)"

    @override
    def check(self, value: Any) -> float | tuple[float, ...]:
        if not isinstance(value, bool) and isinstance(value, Real):
            return float(self.element.check(value))
        if isinstance(value, list | tuple) and 1 <= len(value) <= MAX_AXES:
            found: list[Problem] = []
            out = []
            for i, item in enumerate(value):
                try:
                    out.append(float(self.element.check(item)))
                except Invalid as exc:
                    found.extend(p.at((i,)) for p in exc.problems)
            if found:
                raise Invalid(found)
            return tuple(out)
        raise fail(value, "must be " + self.describe())


def _collapsed(value: Any) -> Any:
    """A gain's value as a file writes it: one number if every axis has the same."""
    if isinstance(value, tuple) and len(set(value)) == 1:  # the planar pair (x, y), or 6 alike rows
        value = value[0]
    return float(value) if isinstance(value, float) else value


def _general_default(cls: type, name: str) -> Any:
    """The spatial default of a controller's gain: :data:`SPATIAL_GAINS`, else the gains type's own."""
    key = next(k for k, s in REGISTRY.items() if s.gains is cls)
    if name in SPATIAL_GAINS.get(key, {}):
        value = SPATIAL_GAINS[key][name]
    else:
        value = fields.setting(cls, name).default
    return _collapsed(value)


def machine_of(scenario: GeneralScenario) -> MachineDefaults:
    """The defaults of ``scenario``'s machine family (:func:`uvms.simulation.defaults.machine_defaults`).

    What a file that leaves a gain, Γ or the observer's form out runs, as a run from Python does
    (:func:`~uvms.simulation.general.resolve_general`): the paper's on ``paper-planar``, the general
    machines' (:data:`SPATIAL_GAINS`) on every other.
    """
    return machine_defaults(scenario.spec().name)


def _task_default(key: str, name: str, m: int, machine: MachineDefaults | None = None) -> Any:
    """The default of controller ``key``'s per-axis gain ``name`` on an ``m``-axis task of ``machine``.

    What the run takes when the gains leave it out (:func:`~uvms.simulation.general.default_gains`):
    the machine's (None: the general machines', :data:`SPATIAL_GAINS`), else the gains type's own,
    and on a pose task (m = 6) the orientation rows
    :data:`~uvms.scenario.general.SPATIAL_ORIENTATION_GAINS`; one number if every axis has the same.
    """
    value = _run_defaults(key, m, machine).get(name)
    return _collapsed(fields.setting(REGISTRY[key].gains, name).default if value is None else value)


def _run_defaults(key: str, m: int, machine: MachineDefaults | None = None) -> dict[str, Any]:
    """:func:`~uvms.simulation.general.default_gains` without the gains type's warnings (its defaults').

    The paper's γ = 1.4 <= p/q warns when a gains type is built with its defaults; the run warns
    of the gains it packs, so this look-up does not.
    """
    from uvms.controllers import quiet_gains

    with quiet_gains():
        return default_gains(key, m, machine)


def _default_note(key: str, name: str) -> str:
    """The sentence of a per-axis gain's text that says what a file that leaves it out runs."""
    p, o = _task_default(key, name, 3), _run_defaults(key, 6).get(name)
    o = p if o is None else o[3]
    paper = _task_default(key, name, 2, _PAPER)
    return (
        f"left out: the machine's (uvms.simulation.defaults), {fields.format_value(p)} on the general "
        f"machines (on a pose task's orientation rows {fields.format_value(o)}), "
        f"{fields.format_value(paper)} on paper-planar"
    )


@cache
def _gains_table(cls: type) -> type:
    """The file's table of a controller's gains: its fields, per-axis ones of any length.

    The per-axis fields keep their element rule and text, and may be left out: they are then the
    task's defaults (:func:`_task_default`, filled in by :func:`_filled` once the task is known), so
    that a pose task's orientation rows keep theirs. The others (exponents) keep their shape and
    default. The rules that join fields (1 < p/q < 2) are the gains type's own, checked per axis
    afterwards (:func:`_check_axes`).
    """
    axes = per_axis_fields(cls)
    key = next(k for k, spec in REGISTRY.items() if spec.gains is cls)
    columns: list[Any] = []
    for s in settings(cls):
        if s.name in axes:
            assert isinstance(s.shape, fields.PerAxis)
            assert s.doc is not None
            note = _default_note(key, s.name)
            doc = dataclasses.replace(
                s.doc,
                source=f"{s.doc.source}; {note}" if s.doc.source else note,
                example=_general_default(cls, s.name),
            )
            rule = fields.Optional(Axes(s.shape.element))
            columns.append((s.name, Annotated[Any, rule, doc], field(default=None)))
        else:
            columns.append(
                (s.name, Annotated[Any, s.shape, s.doc], field(default=_general_default(cls, s.name)))
            )
    table = dataclasses.make_dataclass(f"spatial_{cls.__name__}", columns, frozen=True)
    table.__doc__ = (
        f"Gains of uvms.controllers.{key} on the spatial task, per task axis (one number = every axis)."
    )
    return table


@cache
def _observer_table(key: str) -> type:
    """The file's table of observer ``key``'s settings: its gains type's fields, each optional.

    A per-axis setting is one number or a list (of task_dim numbers, checked once the task is
    known); a setting left out takes the run's default (the observer's ``defaults``, then its
    gains type's, :func:`~uvms.simulation.general.resolve_observer`).
    """
    gains = OBSERVERS[key].gains
    assert gains is not None
    axes = per_axis_fields(gains)
    own = gains()
    columns: list[Any] = []
    for s in settings(gains):
        assert s.doc is not None
        assert s.shape is not None
        shape, example = s.shape, getattr(own, s.name)
        if s.name in axes and isinstance(s.shape, fields.PerAxis):
            shape, example = Axes(s.shape.element), _collapsed(example)
        doc = dataclasses.replace(s.doc, example=example)
        columns.append((s.name, Annotated[Any, fields.Optional(shape), doc], field(default=None)))
    table = dataclasses.make_dataclass(f"spatial_{gains.__name__}", columns, frozen=True)
    table.__doc__ = (
        f"Settings of the observer uvms.observers.{key} on the spatial task, per task axis (one number "
        "= every axis); left out: the run's defaults."
    )
    return table


def _other_observers() -> tuple[str, ...]:
    """The observers with settings but ``do`` (whose table, :class:`ObserverGains`, is its own)."""
    return tuple(key for key, spec in OBSERVERS.items() if spec.gains is not None and key != "do")


@dataclass(frozen=True)
class ObserverGains:
    """Gains of the disturbance observer (eq. 17-20) on a spatial task."""

    form: Annotated[
        str | None,
        fields.Optional(fields.OneOf(tuple(GAIN_MODES))),
        Doc(
            "Form of the observer's gain (uvms.observers.do): diagonal (a constant Γ = diag(Gamma), "
            "the paper's), scheduled (Γ = diag(γ_a / (Λ̂⁻¹)_aa) at each sample) or rate (Γ = diag(γ) Λ̂); "
            "it decides Gamma's unit (change Gamma with it). Left out: scheduled on a pose task "
            "(task_dim = 6), diagonal otherwise; a pose task that gives Gamma must name it",
            example="diagonal",
        ),
    ] = None
    Gamma: Annotated[
        Any,
        fields.Optional(Axes(fields.POSITIVE)),
        Doc(
            "The observer's gain per task axis: Γ in the diagonal form [kg/s; kg m²/s on a pose task's "
            "orientation rows], γ in the scheduled and rate forms [1/s]",
            None,
            "about 4-5 rad/s of bandwidth Γ/Λ̂ on each axis of the default task (docs/spatial.md). Left "
            "out: the form's default on the machine (uvms.simulation.general.default_observer_gamma), "
            f"{fields.format_value(list(default_observer_gamma('diagonal', GeneralScenario.task_dim)))} "
            f"on this position task, {fields.format_value(list(default_observer_gamma('scheduled', 6)))} "
            "on a pose task (scheduled), the paper's "
            f"{fields.format_value(list(default_observer_gamma('diagonal', 2, _PAPER)))} on paper-planar",
            example=list(default_observer_gamma("diagonal", GeneralScenario.task_dim)),
        ),
    ] = None

    def __post_init__(self) -> None:
        fields.check(self)


@cache
def general_file_type() -> type:
    """The dataclass of a whole spatial file (``[scenario]``, ``[gains.KEY]``, ``[observer.do]``)."""
    gains = dataclasses.make_dataclass(
        "gains",
        [
            (key, _gains_table(spec.gains), field(default_factory=_gains_table(spec.gains)))
            for key, spec in REGISTRY.items()
        ],
        frozen=True,
    )
    observer = dataclasses.make_dataclass(
        "observer",
        [
            ("do", ObserverGains, field(default_factory=ObserverGains)),
            *(
                (key, _observer_table(key), field(default_factory=_observer_table(key)))
                for key in _other_observers()
            ),
        ],
        frozen=True,
    )
    scenario_doc = Doc(
        "The spatial working condition (uvms.scenario.GeneralScenario); a file is spatial because this "
        "table has a model key. The defaults are uvms.scenario.spatial(): the BlueROV2 Heavy with the "
        "Alpha-like arm tracking a helix at depth in a 0.3 m/s current (docs/spatial.md)"
    )
    gains_doc = Doc(
        "Gains of each controller of uvms.controllers.REGISTRY on the spatial task: each per-axis gain "
        "is one number (every task axis) or a list of task_dim numbers; the defaults are the machine's "
        "(uvms.simulation.defaults: the paper's gains on paper-planar; uvms.scenario.SPATIAL_GAINS on "
        "the others), then the controller's own, and on a pose task (task_dim = 6) "
        "uvms.scenario.SPATIAL_ORIENTATION_GAINS on the orientation rows (3-5). A per-axis gain left out "
        "is the task's default on the machine, as a run from Python takes it (so a pose task keeps its "
        "orientation rows' own); one given as one number is that number on every axis"
    )
    observer_doc = Doc(
        "Settings of each observer of uvms.observers.REGISTRY, used by the labels ending in +KEY (do: the "
        "disturbance observer; eso: the extended-state observer)"
    )
    return dataclasses.make_dataclass(
        "spatial_file",
        [
            ("scenario", Annotated[GeneralScenario, scenario_doc]),
            ("gains", Annotated[gains, gains_doc]),
            ("observer", Annotated[observer, observer_doc]),
        ],
        frozen=True,
    )


on_change(general_file_type.cache_clear)  # a controller registered later has its [gains.KEY] table
on_change(_observer_table.cache_clear)  # an observer registered later has its [observer.KEY] table


@dataclass(frozen=True)
class GeneralConfig:
    """What a spatial scenario file holds: the scenario, every controller's gains, the observer's.

    ``gains[key]`` maps the gain names of controller ``key`` to one number or ``task_dim``
    numbers, the form :func:`uvms.comparison.compare_spatial` (``gains=``) and
    :func:`uvms.simulation.general.resolve_general` (``gains=config.gains[key]``) take; left
    empty, the task's defaults (:func:`default_gains`: on a pose task the orientation rows take
    :data:`~uvms.scenario.general.SPATIAL_ORIENTATION_GAINS`).
    ``observer_gain`` is the form of the observer's gain (``observer_gain=``, one of
    :data:`uvms.observers.do.GAIN_MODES`); left None, ``"scheduled"`` on a pose task and
    ``"diagonal"`` otherwise (:func:`~uvms.simulation.general.default_observer_gain`), but a pose
    task given ``observer_gamma`` must name it. ``observer_gamma`` is the gain per task axis
    (``observer_gamma=``): Γ [kg/s] in the diagonal form, γ [1/s] in the others; left empty, the
    form's default (:func:`~uvms.simulation.general.default_observer_gamma`). ``observer_gains``
    maps every other observer with settings (``eso``...) to the settings the file gives by name
    (``observer_gains=config.observer_gains.get(key)`` of
    :func:`~uvms.simulation.general.resolve_general`); a setting left out is the run's default.
    """

    scenario: GeneralScenario = field(default_factory=spatial)
    gains: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    observer_gamma: tuple[float, ...] = ()
    observer_gain: str | None = None
    observer_gains: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.scenario, GeneralScenario):
            raise ValueError(
                f"GeneralConfig.scenario = a {type(self.scenario).__name__}: must be a GeneralScenario "
                "(a planar Scenario goes in a Config)"
            )
        m = self.scenario.task_dim
        machine = machine_of(self.scenario)
        if not self.gains:
            object.__setattr__(self, "gains", _default_gains(m, machine))
        gamma: Any = self.observer_gamma
        if not isinstance(gamma, bool) and isinstance(gamma, Real):  # one number: every axis
            object.__setattr__(self, "observer_gamma", (gamma,) * m)
        form, found = _observer_form(
            m, self.observer_gain, self.observer_gamma, ("observer_gain",), "observer_gamma", machine
        )
        object.__setattr__(self, "observer_gain", form)
        if not self.observer_gamma:
            object.__setattr__(self, "observer_gamma", default_observer_gamma(form, m, machine))
        found += _check_axes(m, dict(self.gains), self.observer_gamma)
        try:
            Axes(fields.POSITIVE).check(list(self.observer_gamma))
        except Invalid as exc:
            found += [p.at(("observer_gamma",)) for p in exc.problems]
        if set(self.gains) != set(REGISTRY):
            found.append(
                Problem(
                    ("gains",),
                    fields.show(sorted(self.gains)),
                    f"give every controller: {', '.join(REGISTRY)}",
                )
            )
        found += _observer_problems(m, self.observer_gains)
        if found:
            raise Invalid(found, "GeneralConfig")
        object.__setattr__(
            self,
            "observer_gains",
            FrozenMap({key: _frozen(values) for key, values in self.observer_gains.items()}),
        )
        object.__setattr__(self, "gains", FrozenMap({key: _frozen(self.gains[key]) for key in REGISTRY}))
        object.__setattr__(self, "observer_gamma", tuple(float(g) for g in self.observer_gamma))

    def summary(self) -> str:
        """What the configuration holds, in a few words (``uvms scenario check``)."""
        sc = self.scenario
        speed = math.hypot(*sc.current())  # current_velocity's, where it replaces the speed
        return (
            f"a general scenario: model {sc.model}, task_dim {sc.task_dim}, {sc.path}, "
            f"current {speed:.3g} m/s, {sc.duration:g} s"
        )

    def replace(self, **changes: Any) -> GeneralConfig:
        """A copy with ``changes`` (validated again)."""
        return dataclasses.replace(self, **changes)


def _default_gains(m: int, machine: MachineDefaults | None = None) -> dict[str, dict[str, Any]]:
    """Every controller's gains on an ``m``-axis task of ``machine`` (None: the general machines')."""
    return {
        key: _filled(key, m, fields.to_dict(_gains_table(spec.gains)()), machine)
        for key, spec in REGISTRY.items()
    }


def _filled(
    key: str, m: int, values: dict[str, Any], machine: MachineDefaults | None = None
) -> dict[str, Any]:
    """A file's gains of controller ``key``, ``values``, with the task's defaults where left out (None).

    A one-number default for every axis would set a pose task's (m = 6) orientation rows to the
    position rows' defaults: a gain left out takes the run's own default on ``machine`` instead
    (:func:`_task_default`), as :func:`~uvms.simulation.general.resolve_general` fills it.
    """
    return {
        name: _task_default(key, name, m, machine) if value is None else value
        for name, value in values.items()
    }


def _observer_form(
    m: int,
    form: Any,
    gamma: Any,
    where: tuple[str, ...],
    gamma_name: str,
    machine: MachineDefaults | None = None,
) -> tuple[str, list[Problem]]:
    """The observer gain's form (``form``, or the ``machine``'s default on the task) and its problem, if any.

    A form that is not one of :data:`~uvms.observers.do.GAIN_MODES` is refused, and so is a
    pose task (m = 6) given its gain ``gamma`` (named ``gamma_name``; ``None`` or empty: not
    given) without a form: the forms read the gain in different units (kg/s or 1/s), as
    :func:`~uvms.simulation.general.resolve_general` refuses ``observer_gamma`` without
    ``observer_gain``. ``where`` is the form's path.
    """
    allowed = ", ".join(map(repr, GAIN_MODES))
    if form is None:
        given = gamma is not None and not (isinstance(gamma, tuple | list) and not gamma)
        if m == 6 and given:
            shown = fields.show(list(gamma) if isinstance(gamma, tuple | list) else gamma)
            rule = (
                f"one of {allowed}, as {gamma_name} = {shown} is given on a pose task (task_dim = 6): "
                f"'scheduled' and 'rate' read {gamma_name} as γ [1/s] per axis, 'diagonal' as Γ [kg/s; "
                f"kg m²/s on the orientation rows]; or leave {gamma_name} out for the default"
            )
            return default_observer_gain(m, machine), [Problem(where, "", rule, kind="missing")]
        return default_observer_gain(m, machine), []
    if not isinstance(form, str) or form not in GAIN_MODES:
        return default_observer_gain(m, machine), [
            Problem(where, fields.show(form), f"must be one of {allowed}")
        ]
    return form, []


def _frozen(values: Mapping[str, Any]) -> FrozenMap[Any]:
    """One table's settings by name, frozen: a list (per axis) as a tuple."""
    return FrozenMap({n: tuple(v) if isinstance(v, list | tuple) else v for n, v in values.items()})


def _observer_problems(m: int, given: Mapping[str, Any]) -> list[Problem]:
    """The problems of the other observers' settings (``observer.KEY``): the key, the names, the lengths.

    Each observer's settings are packed per axis by its gains type (its rules, as a run packs them).
    """
    from uvms.controllers.base import pack_axes

    found: list[Problem] = []
    for key, values in given.items():
        if key not in _other_observers() or not isinstance(values, Mapping):
            known = ", ".join(_other_observers())
            found.append(
                Problem(("observer", key), fields.show(values), f"not an observer's table ({known})")
            )
            continue
        gains = OBSERVERS[key].gains
        assert gains is not None  # an observer with settings (_other_observers)
        named = {n: v for n, v in values.items() if v is not None}
        rule = f"must be one number or {m} numbers (task_dim = {m}: one per task axis)"
        short = False
        for name in per_axis_fields(gains):
            value = named.get(name)
            if isinstance(value, tuple | list) and len(value) != m:
                found.append(Problem(("observer", key, name), fields.show(list(value)), rule))
                short = True
        if short:
            continue
        try:
            pack_axes(gains, named, m, f"observer.{key}", slots=OBS_GAIN_SLOTS)
        except Invalid as exc:
            found.extend(p.at(("observer", key)) for p in exc.problems)
        except ValueError as exc:
            found.append(Problem(("observer", key), fields.show(dict(named)), str(exc)))
    return found


def default_general_config() -> GeneralConfig:
    """The built-in spatial configuration: :func:`uvms.scenario.spatial` and the spatial gains."""
    return GeneralConfig()


def _length_problems(m: int, gains: Any, gamma: Any) -> list[Problem]:
    """Every per-axis gain given as a list that does not have ``m`` (the task dimension) numbers."""
    found: list[Problem] = []
    rule = f"must be one number or {m} numbers (task_dim = {m}: one per task axis)"
    if isinstance(gains, Mapping):
        for key, values in gains.items():
            if key not in REGISTRY or not isinstance(values, Mapping):
                continue
            for name in per_axis_fields(REGISTRY[key].gains):
                value = values.get(name)
                if isinstance(value, tuple | list) and len(value) != m:
                    found.append(Problem(("gains", key, name), fields.show(list(value)), rule))
    if isinstance(gamma, tuple | list) and len(gamma) != m:
        found.append(Problem(("observer", "do", "Gamma"), fields.show(list(gamma)), rule))
    return found


def _check_axes(m: int, gains: Mapping[str, Any], gamma: Any) -> list[Problem]:
    """The lengths (:func:`_length_problems`), then each controller's own rules on every axis.

    The gains types' warnings (the paper's γ <= p/q) are left to the run, which packs them again.
    """
    from uvms.controllers import quiet_gains
    from uvms.controllers.base import pack_axes

    found = _length_problems(m, gains, gamma)
    short = {p.path[1] for p in found if p.path[0] == "gains"}
    for key, values in gains.items():
        if key not in REGISTRY or key in short:
            continue
        try:
            with quiet_gains():
                pack_axes(REGISTRY[key].gains, dict(values), m, f"gains.{key}")
        except Invalid as exc:  # a rule joining fields (1 < p/q < 2), in the gains type's words
            found.extend(p.at(("gains", key)) for p in exc.problems)
        except ValueError as exc:
            found.append(Problem(("gains", key), fields.show(dict(values)), str(exc)))
    return found


# --- plain dicts -------------------------------------------------------------------------------


def general_to_dict(config: GeneralConfig) -> dict[str, Any]:
    """The plain-typed form of ``config``, laid out as the file is (``None`` left out).

    A per-axis gain at the task's default (:func:`_task_default`), Γ at its form's default and the
    form at the task's are left out, as a file that leaves them out reads the same (so the
    template, with ``task_dim = 6``, is a pose task at its defaults); a pose task's file that
    gives ``Gamma`` gives its ``form`` too.
    """
    m = config.scenario.task_dim
    machine = machine_of(config.scenario)
    gains = {}
    for key, values in config.gains.items():
        axes = per_axis_fields(REGISTRY[key].gains)
        gains[key] = fields.to_plain(
            {n: v for n, v in values.items() if n not in axes or v != _task_default(key, n, m, machine)}
        )
    do: dict[str, Any] = {}
    gamma = config.observer_gamma != default_observer_gamma(config.observer_gain or "diagonal", m, machine)
    if config.observer_gain != default_observer_gain(m, machine) or (gamma and m == 6):
        do["form"] = config.observer_gain
    if gamma:
        do["Gamma"] = list(config.observer_gamma)
    others = {key: fields.to_plain(dict(config.observer_gains.get(key, {}))) for key in _other_observers()}
    return {
        "scenario": fields.to_dict(config.scenario, omit_none=True),
        "gains": gains,
        "observer": {"do": do, **others},
    }


def _resolve_model(data: Any, folder: Path | None) -> tuple[Any, list[Problem]]:
    """``[scenario].model`` read from ``folder`` and loaded: the data to validate and the problems.

    A model that does not load is reported here (naming ``scenario.model``) and replaced by the
    default preset for the rest of the checks, whose model-dependent ones are then dropped.
    """
    scenario = data.get("scenario") if isinstance(data, Mapping) else None
    if not isinstance(scenario, Mapping) or not isinstance(scenario.get("model"), str):
        return data, []
    model = scenario["model"]
    if not model or model in PRESETS:
        return data, []
    path = Path(model)
    if folder is not None and not path.is_absolute():
        path = folder / path
    path = path.absolute()
    problem = None
    if not path.is_file():
        where = f" ({path} does not exist)"
        problem = Problem(
            ("scenario", "model"),
            fields.show(model),
            f"must be a preset ({', '.join(PRESETS)}) or a model file{where}",
        )
    else:
        try:
            load_model(path)
        except ModelError as exc:
            problem = Problem(
                ("scenario", "model"),
                fields.show(model),
                "the model file does not load: " + "; ".join(exc.messages),
            )
    data = dict(data)
    data["scenario"] = dict(scenario, model=GeneralScenario.model if problem else str(path))
    return data, [problem] if problem else []


def general_from_dict(data: Any, source: str = "<config>", folder: Path | None = None) -> GeneralConfig:
    """Validate ``data`` (the form of :func:`general_to_dict`) and build the :class:`GeneralConfig`.

    The general form is wanted (:func:`uvms.config.files.form_of`): a paper-planar file is
    refused in one line. ``folder``: where a relative model file path is read from (the scenario file's
    folder; the working folder if ``None``).

    Raises
    ------
    ConfigError
        With every problem, one line each, prefixed by ``source``.
    """
    table_form(data, source, "general")
    return build_general(data, source, folder)


def build_general(data: Mapping[str, Any], source: str, folder: Path | None) -> GeneralConfig:
    """The :class:`GeneralConfig` of the general form's plain data (its form told by ``files.form_of``)."""
    data, found = _resolve_model(data, folder)
    built = None
    try:
        built = fields.file_validator(general_file_type()).validate_python({"value": data}).value
    except ValueError as exc:  # pydantic's ValidationError is a ValueError
        problems = fields.problems(exc, general_file_type())
        if found:  # the model did not load: drop what was checked against the stand-in
            stand_in = {("scenario", n) for n in ("end_effector", "model", *PER_JOINT)}
            problems = [p for p in problems if p.path[:2] not in stand_in]
        found.extend(q for p in problems for q in _path_problems(p))
    if built is not None and not found:
        m = built.scenario.task_dim
        machine = machine_of(built.scenario)
        gains = {key: _filled(key, m, fields.to_dict(getattr(built.gains, key)), machine) for key in REGISTRY}
        do = built.observer.do
        form, problems = _observer_form(
            m, do.form, do.Gamma, ("observer", "do", "form"), "observer.do.Gamma", machine
        )
        found.extend(problems)
        found.extend(_check_axes(m, gains, do.Gamma))
        others = {
            key: fields.to_dict(getattr(built.observer, key), omit_none=True) for key in _other_observers()
        }
        found.extend(_observer_problems(m, others))
    elif built is None:  # the lengths against the file's task dimension, if that much is right
        m = data.get("scenario", {}).get("task_dim") if isinstance(data.get("scenario"), Mapping) else None
        if isinstance(m, int) and not isinstance(m, bool) and m in TASK_DIMENSIONS:
            observer = data.get("observer")
            do = observer.get("do") if isinstance(observer, Mapping) else None
            named = {q.path[:3] for q in found}  # a list its rule refused already (too long for any task)
            lengths = _length_problems(
                m, data.get("gains"), do.get("Gamma") if isinstance(do, Mapping) else None
            )
            found.extend(q for q in lengths if q.path not in named)
    if found or built is None:
        raise ConfigError(list(dict.fromkeys(f"{source}: {in_file(p, ROOT_KEYS).text()}" for p in found)))
    gamma = built.observer.do.Gamma
    return GeneralConfig(
        scenario=built.scenario,
        gains=gains,
        observer_gamma=() if gamma is None else (gamma,) * m if isinstance(gamma, float) else gamma,
        observer_gain=form,
        observer_gains={key: values for key, values in others.items() if values},
    )


def _path_problems(problem: Problem) -> list[Problem]:
    """A path parameter's problems (:class:`~uvms.scenario.paths.GeneralPath`'s words) at their keys."""
    if problem.path != ("scenario", "path_params"):
        return [problem]
    out = []
    for line in problem.rule.splitlines():
        match = re.fullmatch(r"path\.params\.(\w+)(?: = (.*?))?: (.*)", line)
        if match is None:
            out.append(dataclasses.replace(problem, rule=line))
            continue
        name, shown, rule = match.groups()
        where = (*problem.path, name)
        if shown is None:  # not a parameter of the kind
            out.append(Problem(where, "", f" ({rule})", kind="unknown"))
        else:
            out.append(Problem(where, shown, rule))
    return out


# --- files -------------------------------------------------------------------------------------


def loads_general(text: str, source: str = "<string>", folder: Path | None = None) -> GeneralConfig:
    """Validate and build the general scenario file held in ``text``; ``source`` names it in messages."""
    return general_from_dict(parse(text, source), source, folder)


def load_general(path: str | Path) -> GeneralConfig:
    """Read, validate and build the general scenario file ``path`` (as ``load_file`` a planar one).

    A relative model file path is read from ``path``'s folder. Raises :class:`ConfigError` with
    every problem, one line each, naming the file and the field.
    """
    path = Path(path)
    return loads_general(read_text(path), str(path), path.parent)
