"""What every grid point of a sweep starts from: a built-in scenario, or a scenario file's, and its gains.

A sweep names its built-in scenario (:data:`SCENARIOS`): ``paper`` (:func:`uvms.scenario.paper`)
or ``spatial`` (:func:`uvms.scenario.spatial`). Its ``config``, if given, is a scenario file's
plain form instead, and :data:`BASES` reads it:

- for ``paper``: ``uvms.config.to_dict``'s form (:class:`PlanarFile`: the scenario, every
  controller's gains and the observer's);
- for ``spatial``: ``{"scenario": GeneralScenario.to_dict()}``, and optionally the file's
  ``gains`` (controller → {gain: value}), ``observer_gamma`` (Γ per axis), ``observer_gain``
  (Γ's form) and ``observer_gains`` (another observer → {setting: value}: its ``[observer.KEY]``
  table), kept as given (:func:`general_plain_config`).

Either way ``duration`` (and ``noise`` unless None) apply to the base.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from uvms import fields
from uvms.controllers import REGISTRY, quiet_gains
from uvms.observers import REGISTRY as OBSERVERS
from uvms.observers import DOGains
from uvms.scenario import NOISE_PRESETS, GeneralScenario, Noise, Scenario, paper, spatial
from uvms.simulation.general import default_observer_gain

__all__ = [
    "BASES",
    "CONFIG_KEYS",
    "SCENARIOS",
    "SPATIAL_NOISE",
    "Base",
    "PlanarFile",
    "built_in_duration",
    "config_of",
    "general_base_scenario",
    "general_plain_config",
    "paper_base",
    "spatial_base",
    "spatial_plain_config",
]

SCENARIOS = ("paper", "spatial")
"""The built-in scenarios of a sweep: the paper's planar system, the spatial one (docs/spatial.md)"""

SPATIAL_NOISE = ("zero-mean", "off")
"""The sensor-noise presets on a free or fixed base: the sensors' documented levels, or none (a planar
base takes the paper's three, :meth:`uvms.scenario.SensorNoise.preset`)."""

CONFIG_KEYS = frozenset({"scenario", "gains", "observer_gamma", "observer_gain", "observer_gains"})
"""The keys of a spatial sweep's ``config``: the scenario, and a scenario file's gains, Γ and Γ's form."""


@dataclass(frozen=True)
class Base:
    """A sweep's start: the base scenario, the ``config`` as ``sweep.json`` keeps it, and its gains.

    ``gains`` is what the runs' gains start from: a :class:`PlanarFile` (or None: the defaults)
    for the paper's scenario, the plain ``config`` (or None) for the spatial one.
    """

    scenario: Any
    config: dict[str, Any] | None
    gains: Any


@dataclass(frozen=True)
class PlanarFile:
    """A planar scenario file's scenario and gains, from its plain form.

    The layout is ``uvms.config.to_dict``'s: ``scenario`` without ``params``, ``params``,
    ``gains.KEY``, ``observer.KEY``; each part is built by the dataclasses' own
    :func:`~uvms.fields.from_dict` (the file itself was validated when it was loaded). A scenario
    file has the disturbance observer's table; another observer's (``observer.eso``) is kept in
    :attr:`others` where the plain form has one (a benchmark's tuned ``+eso`` label).
    """

    scenario: Scenario
    gains: dict[str, Any]
    observer: DOGains
    others: Mapping[str, Any] = field(default_factory=dict)
    """The other observers' gains, by observer key (each its gains type), where given."""

    def observer_gains(self, key: str) -> Any:
        """The gains of the observer ``key`` this file gives, or None: its defaults."""
        return self.observer if OBSERVERS[key].gains is DOGains else self.others.get(key)

    @classmethod
    def from_dict(cls, d: Any) -> PlanarFile:
        """The file's parts from its plain form (``uvms.config.to_dict``'s)."""
        if not isinstance(d, dict) or set(d) != {"scenario", "params", "gains", "observer"}:
            raise ValueError("config: give the plain form of a scenario file (uvms.config.to_dict)")
        scenario = fields.from_dict(Scenario, {**d["scenario"], "params": d["params"]}, "config.scenario")
        gains = {
            k: fields.from_dict(s.gains, d["gains"][k], f"config.gains.{k}") for k, s in REGISTRY.items()
        }
        (key,) = (k for k, o in OBSERVERS.items() if o.gains is DOGains)
        others = {}
        for other, table in d["observer"].items():
            if other == key:
                continue
            spec = OBSERVERS.get(other)
            if spec is None or spec.gains is None:
                raise ValueError(
                    f"config.observer.{other}: not an observer with settings ({', '.join(OBSERVERS)})"
                )
            others[other] = fields.from_dict(spec.gains, table, f"config.observer.{other}")
        observer = fields.from_dict(DOGains, d["observer"][key], f"config.observer.{key}")
        return cls(scenario, gains, observer, others)

    def to_dict(self) -> dict[str, Any]:
        """The plain form, laid out as the file is (:meth:`from_dict`'s inverse)."""
        scenario = fields.to_dict(self.scenario, omit_none=True)
        return {
            "scenario": scenario,
            "params": scenario.pop("params"),
            "gains": {key: fields.to_dict(g) for key, g in self.gains.items()},
            "observer": {
                **{key: fields.to_dict(self.observer) for key, o in OBSERVERS.items() if o.gains is DOGains},
                **{key: fields.to_dict(g) for key, g in self.others.items()},
            },
        }


def config_of(
    scenario: Scenario, gains: dict[str, Any], observer: DOGains, others: Mapping[str, Any] | None = None
) -> dict[str, Any]:
    """The plain form of a scenario and its gains (``uvms.config.to_dict``'s, a sweep's ``config``).

    ``gains`` maps every registered controller key to its gains; ``observer`` is the disturbance
    observer's gains, ``others`` another observer's by key (:attr:`PlanarFile.others`).
    """
    return PlanarFile(scenario, gains, observer, dict(others or {})).to_dict()


def paper_base(config: Mapping[str, Any] | None, duration: float, noise: str | None) -> Base:
    """The start of a sweep of the paper's scenario: ``config``'s file (or :func:`paper`), for ``duration``.

    ``noise`` (a preset of :data:`uvms.scenario.NOISE_PRESETS`) replaces the base's noise unless None.
    The planar file's form is the sweep's ``config`` (its identity, as ``sweep.json`` keeps it);
    the runs start from its general form (:func:`general_of_file`): the scenario by
    :meth:`~uvms.scenario.Scenario.to_general`, the gains by name, so that every sweep runs one loop.
    """
    if noise is not None and noise not in NOISE_PRESETS:
        raise ValueError(f"noise = {noise!r}: known presets are {', '.join(NOISE_PRESETS)}")
    if config is None:
        assert noise is not None  # checked by the sweep
        return Base(paper(noise=noise, duration=duration), None, None)
    with quiet_gains():
        file = PlanarFile.from_dict(config)
    changes: dict[str, Any] = {"duration": duration}
    if noise is not None:
        changes["noise"] = Noise.preset(noise)
    scenario = file.scenario.replace(**changes).to_general()
    return Base(scenario, file.to_dict(), general_of_file(file, scenario))


def general_of_file(file: PlanarFile, scenario: GeneralScenario) -> dict[str, Any]:
    """A planar file's gains in the general sweep's ``config`` form (:func:`general_plain_config`).

    Every controller's gains by name (a per-axis gain as its x, y pair, the task's two axes) and
    every observer's settings by name under ``observer_gains`` (the disturbance observer's Γ,
    coupling and form among them), as :func:`uvms.simulation.one_loop.general_arguments` gives them
    to a single run: a sweep's run is that run.
    """
    from uvms.controllers.base import by_name

    observers = {key: file.observer_gains(key) for key, o in OBSERVERS.items() if o.gains is not None}
    config = {
        "scenario": scenario.to_dict(),
        "gains": {key: by_name(g) for key, g in file.gains.items()},
        "observer_gains": {key: by_name(g) for key, g in observers.items() if g is not None},
    }
    return general_plain_config(config, scenario)


def general_base_scenario(
    config: Mapping[str, Any] | None, duration: float, noise: str | None
) -> GeneralScenario:
    """The scenario every grid point starts from: ``config``'s (or :func:`spatial`), for ``duration``.

    ``noise`` (a preset of the machine's, :meth:`~uvms.scenario.GeneralScenario.noise_preset`:
    :data:`SPATIAL_NOISE` on a free or fixed base) replaces the base's sensor noise unless None.
    """
    if config is None:
        base = spatial()
    else:
        if not isinstance(config, Mapping) or "scenario" not in config or not set(config) <= CONFIG_KEYS:
            raise ValueError(
                "config: give {'scenario': the plain form of a GeneralScenario (GeneralScenario.to_dict())}, "
                "and optionally 'gains' (controller → {gain: value}), 'observer_gamma' (Γ per axis), "
                "'observer_gain' (Γ's form) and 'observer_gains' (another observer → {setting: value})"
            )
        base = fields.from_dict(GeneralScenario, config["scenario"], "config.scenario")
    changes: dict[str, Any] = {"duration": duration}
    if noise is not None:
        changes["noise"] = base.noise_preset(noise)  # the machine's presets (a ValueError names it)
    return base.replace(**changes)


def _general_base(config: Mapping[str, Any] | None, duration: float, noise: str | None) -> Base:
    """A sweep's start on a general scenario (:func:`general_base_scenario`, :func:`general_plain_config`)."""
    scenario = general_base_scenario(config, duration, noise)
    plain = None if config is None else general_plain_config(config, scenario)
    return Base(scenario, plain, plain)


def general_plain_config(config: Mapping[str, Any], base: GeneralScenario) -> dict[str, Any]:
    """A general sweep's ``config`` in its plain form, as ``sweep.json`` keeps it (a resume sees no change).

    ``base`` is the scenario :func:`general_base_scenario` built from it; a scenario file's gains (a number
    or a list per gain), Γ and Γ's form are kept as given. A config with Γ but no form (a store
    made before the form was a file's setting) records the form that Γ ran with then: the task's
    default (:func:`~uvms.simulation.general.default_observer_gain`), except on a pose task, where
    Γ needs its form named and the run's resolution refuses it.
    """
    plain: dict[str, Any] = {"scenario": base.to_dict()}
    if config.get("gains"):
        plain["gains"] = {key: _plain_gains(gains) for key, gains in config["gains"].items()}
    if config.get("observer_gamma") is not None:
        plain["observer_gamma"] = [float(x) for x in config["observer_gamma"]]
    form = config.get("observer_gain")
    if form is None and "observer_gamma" in plain and base.task_dim != 6:
        form = default_observer_gain(base.task_dim)
    if form is not None:
        plain["observer_gain"] = form
    if config.get("observer_gains"):
        plain["observer_gains"] = {key: _plain_gains(s) for key, s in config["observer_gains"].items() if s}
    return plain


def _plain_gains(gains: Any) -> dict[str, Any]:
    """A controller's gains as JSON keeps them: a number, or a list of numbers (one per axis)."""
    if not isinstance(gains, Mapping):
        raise ValueError(f"config.gains: {gains!r} must be a mapping of gain names to values")
    return {name: list(value) if isinstance(value, list | tuple) else value for name, value in gains.items()}


BASES: dict[str, Callable[[Mapping[str, Any] | None, float, str | None], Base]] = {
    "paper": paper_base,
    "spatial": _general_base,
}
"""How each built-in scenario of :data:`SCENARIOS` (or a file of its form) becomes a sweep's :class:`Base`."""


def built_in_duration(scenario: str) -> float:
    """A run's default duration [s]: the built-in scenario's own (the paper's 200 s, the spatial 60 s)."""
    built_in: dict[str, Callable[[], Any]] = {"paper": paper, "spatial": spatial}
    return float(built_in[scenario]().duration)


# --- the old names, kept so that users' scripts keep working (thin aliases of the one path) ------

spatial_base = general_base_scenario
"""The old name of :func:`general_base_scenario`."""
spatial_plain_config = general_plain_config
"""The old name of :func:`general_plain_config`."""
