"""Spatial scenario files: a :class:`~uvms.scenario.SpatialScenario`, its gains and the observer's.

A scenario file is **spatial** when its ``[scenario]`` table has a ``model`` key (the true plant: a
preset name of ``uvms model list`` or a model file); a planar file has none (its plant is the
top-level ``[params]``). :func:`scenario_kind` tells them apart, :func:`load_spatial` loads one::

    [scenario]             uvms.scenario.SpatialScenario (model, path, current, noise, ...)
    [scenario.thrusters]   uvms.scenario.ThrusterSettings (allocation, lag, limits' share, warning)
    [gains.csmc]           one table per controller of uvms.controllers.REGISTRY ([gains.ntsmc], ...),
                           each per-axis gain one number (every task axis) or task_dim numbers
    [observer.do]          Gamma: the disturbance observer's gain per task axis [kg/s]

A relative model file path is read from the scenario file's folder, and stored resolved (so that
``uvms scenario show`` prints a file that loads from anywhere); a name of a preset is the preset.
The file is validated like a planar one (:mod:`uvms.config.loader`): pydantic over the dataclasses,
every key required but the optional ones, unknown keys refused, every problem reported at once in a
:class:`~uvms.config.ConfigError`, one line each naming the file, the field, the value and the rule.
"""

from __future__ import annotations

import dataclasses
import re
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cache
from numbers import Real
from pathlib import Path
from typing import Annotated, Any

from typing_extensions import override

from uvms import fields
from uvms.config.loader import ConfigError, kind_of, parse, read_text
from uvms.controllers import REGISTRY
from uvms.controllers.base import per_axis_fields
from uvms.fields import Doc, FrozenMap, Invalid, Number, Problem
from uvms.fields.describe import settings
from uvms.fields.messages import fail
from uvms.fields.shapes import Shape
from uvms.models import PRESETS, ModelError
from uvms.models import load_file as load_model
from uvms.scenario import SpatialScenario, spatial
from uvms.scenario.spatial_scenario import SPATIAL_GAINS, SPATIAL_OBSERVER_GAMMA, TASK_DIMENSIONS

__all__ = [
    "ROOT_KEYS",
    "SpatialConfig",
    "default_spatial_config",
    "load_spatial",
    "loads_spatial",
    "scenario_kind",
    "spatial_file_type",
    "spatial_from_dict",
    "spatial_to_dict",
]

ROOT_KEYS = ("scenario", "gains", "observer")
"""The top-level tables of a spatial file, in the order :func:`spatial_to_dict` writes them."""

MAX_AXES = 6
"""The most task axes a per-axis gain may list (a pose task)."""


@dataclass(frozen=True)
class Axes(Shape):
    """A per-axis gain of a spatial task: one number (every axis), or a list of 1-6 numbers.

    Whether a list has ``task_dim`` numbers is checked once the scenario is known
    (:func:`spatial_from_dict`), as the task dimension is the scenario's.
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


def _spatial_default(cls: type, name: str) -> Any:
    """The spatial default of a controller's gain: :data:`SPATIAL_GAINS`, else the gains type's own."""
    key = next(k for k, s in REGISTRY.items() if s.gains is cls)
    if name in SPATIAL_GAINS.get(key, {}):
        value = SPATIAL_GAINS[key][name]
    else:
        value = fields.setting(cls, name).default
    if isinstance(value, tuple) and len(set(value)) == 1:  # the planar pair (x, y) of one number
        value = value[0]
    return float(value) if isinstance(value, float) else value


@cache
def _gains_table(cls: type) -> type:
    """The file's table of a controller's gains: its fields, per-axis ones of any length.

    The per-axis fields keep their element rule and text; the others (exponents) keep their
    shape. The rules that join fields (1 < p/q < 2) are the gains type's own, checked per axis
    afterwards (:func:`_check_axes`).
    """
    axes = per_axis_fields(cls)
    columns = []
    for s in settings(cls):
        shape = s.shape
        if s.name in axes:
            assert isinstance(s.shape, fields.PerAxis)
            shape = Axes(s.shape.element)
        columns.append((s.name, Annotated[Any, shape, s.doc], field(default=_spatial_default(cls, s.name))))
    key = next(k for k, spec in REGISTRY.items() if spec.gains is cls)
    table = dataclasses.make_dataclass(f"spatial_{cls.__name__}", columns, frozen=True)
    table.__doc__ = (
        f"Gains of uvms.controllers.{key} on the spatial task, per task axis (one number = every axis)."
    )
    return table


@dataclass(frozen=True)
class ObserverGains:
    """Gains of the disturbance observer (eq. 17-20) on a spatial task."""

    Gamma: Annotated[
        Any,
        Axes(fields.POSITIVE),
        Doc(
            "Γ per task axis",
            "kg/s",
            "about 4-5 rad/s of bandwidth Γ/Λ̂ on each axis of the default task (docs/spatial.md)",
        ),
    ] = SPATIAL_OBSERVER_GAMMA[: SpatialScenario.task_dim]

    def __post_init__(self) -> None:
        fields.check(self)


@cache
def spatial_file_type() -> type:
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
        "observer", [("do", ObserverGains, field(default_factory=ObserverGains))], frozen=True
    )
    scenario_doc = Doc(
        "The spatial working condition (uvms.scenario.SpatialScenario); a file is spatial because this "
        "table has a model key. The defaults are uvms.scenario.spatial(): the BlueROV2 Heavy with the "
        "Alpha-like arm tracking a helix at depth in a 0.3 m/s current (docs/spatial.md)"
    )
    gains_doc = Doc(
        "Gains of each controller of uvms.controllers.REGISTRY on the spatial task: each per-axis gain "
        "is one number (every task axis) or a list of task_dim numbers; the defaults are "
        "uvms.scenario.SPATIAL_GAINS, then the controller's own"
    )
    observer_doc = Doc("Gains of the observer used by the labels ending in +do (the disturbance observer)")
    return dataclasses.make_dataclass(
        "spatial_file",
        [
            ("scenario", Annotated[SpatialScenario, scenario_doc]),
            ("gains", Annotated[gains, gains_doc]),
            ("observer", Annotated[observer, observer_doc]),
        ],
        frozen=True,
    )


@dataclass(frozen=True)
class SpatialConfig:
    """What a spatial scenario file holds: the scenario, every controller's gains, the observer's Γ.

    ``gains[key]`` maps the gain names of controller ``key`` to one number or ``task_dim``
    numbers, the form :func:`uvms.comparison.compare_spatial` (``gains=``) and
    :func:`uvms.simulation.spatial.resolve_spatial` (``gains=config.gains[key]``) take;
    ``observer_gamma`` is Γ per task axis [kg/s] (``observer_gamma=``); left empty, the first
    ``task_dim`` of :data:`~uvms.scenario.spatial_scenario.SPATIAL_OBSERVER_GAMMA`.
    """

    scenario: SpatialScenario = field(default_factory=spatial)
    gains: Mapping[str, Mapping[str, Any]] = field(default_factory=lambda: _default_gains())
    observer_gamma: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.scenario, SpatialScenario):
            raise ValueError(f"SpatialConfig.scenario = {self.scenario!r}: must be a SpatialScenario")
        m = self.scenario.task_dim
        gamma: Any = self.observer_gamma
        if not isinstance(gamma, bool) and isinstance(gamma, Real):  # one number: every axis
            object.__setattr__(self, "observer_gamma", (gamma,) * m)
        elif not gamma:
            object.__setattr__(self, "observer_gamma", SPATIAL_OBSERVER_GAMMA[:m])
        found = _check_axes(m, dict(self.gains), self.observer_gamma)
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
        if found:
            raise Invalid(found, "SpatialConfig")
        frozen = {
            key: FrozenMap(
                {n: tuple(v) if isinstance(v, list | tuple) else v for n, v in self.gains[key].items()}
            )
            for key in REGISTRY
        }
        object.__setattr__(self, "gains", FrozenMap(frozen))
        object.__setattr__(self, "observer_gamma", tuple(float(g) for g in self.observer_gamma))

    def replace(self, **changes: Any) -> SpatialConfig:
        """A copy with ``changes`` (validated again)."""
        return dataclasses.replace(self, **changes)


def _default_gains() -> dict[str, dict[str, Any]]:
    return {key: fields.to_dict(_gains_table(spec.gains)()) for key, spec in REGISTRY.items()}


def default_spatial_config() -> SpatialConfig:
    """The built-in spatial configuration: :func:`uvms.scenario.spatial` and the spatial gains."""
    return SpatialConfig()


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
    if m == 6:  # the pose task's observer gain form (observer_gain) is not a setting of the files yet
        rule = (
            "must be 2 or 3 in a scenario file: the pose task (6) runs from Python for now, "
            "uvms.simulation.spatial.simulate_spatial(spatial(task_dim=6), label) (docs/spatial.md)"
        )
        return [Problem(("scenario", "task_dim"), "6", rule)]
    from uvms.controllers import GainWarning
    from uvms.controllers.base import pack_axes

    found = _length_problems(m, gains, gamma)
    short = {p.path[1] for p in found if p.path[0] == "gains"}
    for key, values in gains.items():
        if key not in REGISTRY or key in short:
            continue
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", GainWarning)
                pack_axes(REGISTRY[key].gains, dict(values), m, f"gains.{key}")
        except Invalid as exc:  # a rule joining fields (1 < p/q < 2), in the gains type's words
            found.extend(p.at(("gains", key)) for p in exc.problems)
        except ValueError as exc:
            found.append(Problem(("gains", key), fields.show(dict(values)), str(exc)))
    return found


# --- plain dicts -------------------------------------------------------------------------------


def spatial_to_dict(config: SpatialConfig) -> dict[str, Any]:
    """The plain-typed form of ``config``, laid out as the file is (``None`` left out)."""
    return {
        "scenario": fields.to_dict(config.scenario, omit_none=True),
        "gains": {key: fields.to_plain(dict(values)) for key, values in config.gains.items()},
        "observer": {"do": {"Gamma": list(config.observer_gamma)}},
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
    data["scenario"] = dict(scenario, model=SpatialScenario.model if problem else str(path))
    return data, [problem] if problem else []


def spatial_from_dict(data: Any, source: str = "<config>", folder: Path | None = None) -> SpatialConfig:
    """Validate ``data`` (the form of :func:`spatial_to_dict`) and build the :class:`SpatialConfig`.

    ``folder``: where a relative model file path is read from (the scenario file's folder; the
    working folder if ``None``).

    Raises
    ------
    ConfigError
        With every problem, one line each, prefixed by ``source``.
    """
    if not isinstance(data, Mapping):
        raise ConfigError([f"{source}: must be a table of {', '.join(ROOT_KEYS)}; got {fields.show(data)}"])
    data, found = _resolve_model(data, folder)
    built = None
    try:
        built = fields.file_validator(spatial_file_type()).validate_python({"value": data}).value
    except ValueError as exc:  # pydantic's ValidationError is a ValueError
        problems = fields.problems(exc, spatial_file_type())
        if found:  # the model did not load: drop what was checked against the stand-in
            problems = [
                p
                for p in problems
                if p.path[:2]
                not in {("scenario", "end_effector"), ("scenario", "posture"), ("scenario", "model")}
            ]
        found.extend(q for p in problems for q in _path_problems(p))
    if built is not None and not found:
        gains = {key: fields.to_dict(getattr(built.gains, key)) for key in REGISTRY}
        found.extend(_check_axes(built.scenario.task_dim, gains, built.observer.do.Gamma))
    elif built is None:  # the lengths against the file's task dimension, if that much is right
        m = data.get("scenario", {}).get("task_dim") if isinstance(data.get("scenario"), Mapping) else None
        if isinstance(m, int) and not isinstance(m, bool) and m in TASK_DIMENSIONS:
            observer = data.get("observer")
            do = observer.get("do") if isinstance(observer, Mapping) else None
            found.extend(
                _length_problems(m, data.get("gains"), do.get("Gamma") if isinstance(do, Mapping) else None)
            )
    if found or built is None:
        raise ConfigError(list(dict.fromkeys(f"{source}: {_in_file(p).text()}" for p in found)))
    gamma = built.observer.do.Gamma
    m = built.scenario.task_dim
    return SpatialConfig(
        scenario=built.scenario,
        gains=gains,
        observer_gamma=(gamma,) * m if isinstance(gamma, float) else gamma,
    )


def _path_problems(problem: Problem) -> list[Problem]:
    """A path parameter's problems (:class:`~uvms.scenario.paths.SpatialPath`'s words) at their keys."""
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


def _in_file(problem: Problem) -> Problem:
    if problem.kind == "unknown" and len(problem.path) == 1:
        return fields.unknown(problem.path, ROOT_KEYS)
    return problem


# --- files -------------------------------------------------------------------------------------


def loads_spatial(text: str, source: str = "<string>", folder: Path | None = None) -> SpatialConfig:
    """Validate and build the spatial scenario file held in ``text``; ``source`` names it in messages."""
    return spatial_from_dict(parse(text, source), source, folder)


def load_spatial(path: str | Path) -> SpatialConfig:
    """Read, validate and build the spatial scenario file ``path`` (as ``load_file`` a planar one).

    A relative model file path is read from ``path``'s folder. Raises :class:`ConfigError` with
    every problem, one line each, naming the file and the field.
    """
    path = Path(path)
    return loads_spatial(read_text(path), str(path), path.parent)


def scenario_kind(path: str | Path) -> str:
    """``"spatial"`` if the scenario file's ``[scenario]`` has a ``model`` key, else ``"planar"``.

    Raises
    ------
    ConfigError
        If the file cannot be read or is not valid TOML.
    """
    path = Path(path)
    return kind_of(parse(read_text(path), str(path)))
