"""What a sweep is: a grid over scenario and gain fields × controller labels × seeds.

Runs are numbered ``run = (point × n_labels + label) × n_seeds + seed_index`` over the grid points
in the order of :meth:`SweepSpec.points`. Run ``i``'s seed depends only on the sweep's base seed
and its seed index (``SeedSequence(base_seed, spawn_key=(seed_index,))``): every label and every
grid point sees the same model errors and noise for a given seed index (common random numbers, so
differences along a swept field are not buried in sampling noise), and a run is the same whatever
backend, chunking or number of workers computes it. ``simulate(spec.scenario_at(point), label,
seed=spec.run_seed(seed_index))`` repeats any run on its own.

By default each grid point starts from :func:`uvms.scenario.paper` and the default gains; a sweep
made with a scenario file (``config``, the plain form of ``uvms.config.to_dict``) starts from
that file's scenario and gains instead, and the file is part of the sweep's identity
(:meth:`SweepSpec.to_dict`), so ``--resume`` with another file is refused.
"""

from __future__ import annotations

import itertools
import math
import re
import warnings
from dataclasses import dataclass, field, replace
from dataclasses import fields as fields_of
from decimal import Decimal, InvalidOperation
from typing import Any

import numpy as np

from uvms import fields
from uvms.controllers import REGISTRY, CSMCGains, GainWarning
from uvms.observers import OBSERVERS, DOGains
from uvms.scenario import NOISE_PRESETS, Noise, Scenario, paper
from uvms.simulation.closed_loop import PAPER_LABELS, parse_label
from uvms.sweeps.fields import SweepField, sweep_field
from uvms.sweeps.spatial import (
    SPATIAL_FIELDS,
    check_point,
    spatial_base,
    spatial_plain_config,
    spatial_scenario_at,
)

_PAPER = paper()
_CURRENT_DIRECTION = np.array(_PAPER.current) / np.hypot(*_PAPER.current)
_PSI_STD_PER_M = math.radians(0.2) / 0.01  # the paper's yaw noise per metre of position noise


FIELDS: dict[str, SweepField] = {
    f.name: f
    for f in (
        sweep_field("uncertainty", Scenario, "uncertainty", "parameter change", unit="%", scale=100.0),
        sweep_field(
            "current_speed", Scenario, "current", "current speed", " along the base scenario's current"
        ),
        sweep_field(
            "disturbance_scale",
            Scenario,
            "disturbance",
            "disturbance scale",
            ": a factor on the base scenario's disturbance",
            unit="× the paper's",
            value_unit="-",
        ),
        sweep_field(
            "noise_std",
            Noise,
            "std",
            "position noise std",
            " on x and y; the yaw's scales with it (0.2°/0.01 m)",
        ),
        sweep_field("K", CSMCGains, "K", "switching gain K", " of every controller"),
        sweep_field(
            "Phi",
            CSMCGains,
            "Phi",
            "boundary layer Φ",
            " of every controller",
            unit="unit of s",
            value_unit="unit of s",
        ),
        sweep_field("Gamma", DOGains, "Gamma", "observer gain Γ", " of the disturbance observer"),
        sweep_field("lam", CSMCGains, "lam", "CSMC slope λ", " of the linear surface", shortcut=False),
    )
}
"""The one list of the fields a sweep of the planar scenario can vary (name → :class:`SweepField`)."""

SCENARIOS = ("paper", "spatial")
"""The scenario kinds a sweep runs: the paper's planar system, the spatial scenario (docs/spatial.md)."""


def fields_for(scenario: str) -> dict[str, SweepField]:
    """The fields a sweep of ``scenario`` (a kind of :data:`SCENARIOS`) can vary."""
    return SPATIAL_FIELDS if scenario == "spatial" else FIELDS


def unknown_field(name: str, values: Any, scenario: str = "paper") -> str:
    """Why a sweep of ``scenario`` cannot vary ``name``: the field, its values, the valid fields."""
    if scenario == "paper":
        return f"unknown sweep field {name!r}; valid fields: {', '.join(FIELDS)}"
    return (
        f"unknown sweep field {name!r} (given {values!r}); valid fields of the {scenario} scenario: "
        f"{', '.join(fields_for(scenario))}"
    )


RANGE = re.compile(r"^\s*([^:]+):([^:]+):([^:]+)\s*$")


def parse_values(name: str, text: str) -> tuple[float, ...]:
    """``"A:B:N"`` → N evenly spaced values from A to B; ``"a,b,c"`` → those; ``"a"`` → one.

    The values of a range are computed in decimal and then rounded once to the nearest float, so
    that they are the numbers the user wrote: ``0.2:0.8:7`` gives 0.3, not 0.30000000000000004,
    and ``table.uncertainty == 0.3`` selects its runs.
    """
    match = RANGE.match(text)
    try:
        if match:
            da, db = Decimal(match.group(1).strip()), Decimal(match.group(2).strip())
            a, b = float(da), float(db)
            n_text = match.group(3).strip()
            if not n_text.isdigit() or int(n_text) < 1:
                raise ValueError
            n = int(n_text)
            if not (math.isfinite(a) and math.isfinite(b)) or (n == 1 and a != b):
                raise ValueError
            if n == 1:
                return (a,)
            return tuple(float(da + (db - da) * i / (n - 1)) for i in range(n))
        values = tuple(float(v) for v in text.split(","))
    except (ValueError, InvalidOperation):
        raise ValueError(
            f"{name} = {text!r}: give A:B:N (N >= 1 evenly spaced values from A to B, N = 1 only if A = B), "
            "or numbers separated by commas"
        ) from None
    if not values or not all(math.isfinite(v) for v in values):
        raise ValueError(f"{name} = {text!r}: every value must be a finite number")
    return values


@dataclass(frozen=True)
class SweepSpec:
    """A sweep: ``grid`` (field → values) × ``labels`` × ``seeds`` Monte Carlo samples each."""

    grid: dict[str, tuple[float, ...]] = field(default_factory=lambda: {"uncertainty": (0.2,)})
    labels: tuple[str, ...] = PAPER_LABELS
    seeds: int = 10
    base_seed: int = 0
    duration: float = 200.0
    noise: str | None = "zero-mean"
    """Sensor-noise preset; ``None`` (only with ``config``) keeps the scenario file's noise."""
    trace_period: float = 1.0
    """Period of the stored error-norm trace [s] (Fig. 5)."""
    config: dict[str, Any] | None = None
    """A scenario file's configuration (``uvms.config.to_dict`` form): the base scenario and
    gains of every grid point instead of :func:`uvms.scenario.paper` and the default gains;
    ``duration`` (and ``noise`` unless ``None``) still apply to it. For the spatial scenario:
    ``{"scenario": SpatialScenario.to_dict()}``, the base instead of :func:`uvms.scenario.spatial`."""
    scenario: str = "paper"
    """The scenario kind (:data:`SCENARIOS`): ``paper`` (planar, :data:`FIELDS`) or ``spatial``
    (:data:`~uvms.sweeps.spatial.SPATIAL_FIELDS`). Part of the sweep's identity, so a store of one
    kind is never resumed as the other."""

    def __post_init__(self) -> None:
        if self.scenario not in SCENARIOS:
            raise ValueError(f"scenario = {self.scenario!r}: must be one of {', '.join(SCENARIOS)}")
        if not isinstance(self.grid, dict) or not self.grid:
            raise ValueError("grid: give at least one field and its values")
        grid = {}
        known = fields_for(self.scenario)
        for name, values in self.grid.items():
            if name not in known:
                raise ValueError(unknown_field(name, values, self.scenario))
            vals = tuple(float(v) for v in values)
            if not vals or not all(math.isfinite(v) for v in vals):
                raise ValueError(f"grid.{name} = {values!r}: give one or more finite numbers")
            grid[name] = vals
        object.__setattr__(self, "grid", grid)
        labels = tuple(self.labels)
        if not labels or len(set(labels)) != len(labels):
            raise ValueError(f"labels = {self.labels!r}: give one or more distinct labels")
        for label in labels:
            parse_label(label)
        object.__setattr__(self, "labels", labels)
        for name in ("seeds", "base_seed"):
            value = getattr(self, name)
            low = 1 if name == "seeds" else 0
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ValueError(f"{name} = {value!r}: must be an integer >= {low}")
        object.__setattr__(self, "_base", None)
        for name in ("duration", "trace_period"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) or not (0 < value < math.inf):
                raise ValueError(f"{name} = {value!r}: must be a finite number > 0")
        if self.scenario == "spatial":
            self._check_spatial()
            return
        if self.config is not None:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", GainWarning)
                base = _Base.from_dict(self.config)
            object.__setattr__(self, "_base", base)
            object.__setattr__(self, "config", base.to_dict())
        if "Gamma" in grid and all(parse_label(label)[1] == "none" for label in labels):
            raise ValueError(
                f"grid.Gamma = {fields.show(list(grid['Gamma']))}: the observer gain Γ is swept, but no "
                f"label has an observer (labels {', '.join(labels)}), so every value would give the "
                "same runs; add a label with +do, or sweep another field"
            )
        if self.noise is None and self.config is None:
            raise ValueError("noise = None: give a noise preset, or a config whose noise to keep")
        if self.noise is not None and self.noise not in NOISE_PRESETS:
            raise ValueError(f"noise = {self.noise!r}: known presets are {', '.join(NOISE_PRESETS)}")
        # Every grid point must make a valid scenario and valid gains: check before any work.
        for point in self.points():
            self.scenario_at(point)
            for label in labels:
                self.gains_at(point, label)

    def _check_spatial(self) -> None:
        """The spatial base, every grid point's scenario and every label's gains, before any work."""
        if self.noise is None and self.config is None:
            raise ValueError("noise = None: give a noise preset, or a config whose noise to keep")
        base = spatial_base(self.config, self.duration, self.noise)
        object.__setattr__(self, "_base", base)
        if self.config is not None:
            object.__setattr__(self, "config", spatial_plain_config(self.config, base))
        for point in self.points():
            scenario = self.scenario_at(point)
            for label in self.labels:
                check_point(scenario, point, label, self.config)

    # --- the grid --------------------------------------------------------------------------
    def points(self) -> list[dict[str, float]]:
        """The grid points, the last field varying fastest."""
        names = list(self.grid)
        return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*self.grid.values())]

    @property
    def n_runs(self) -> int:
        """Total number of runs."""
        return len(self.points()) * len(self.labels) * self.seeds

    def run_index(self, point: int, label: int, seed_index: int) -> int:
        """The number of a run."""
        return (point * len(self.labels) + label) * self.seeds + seed_index

    def locate(self, run: int) -> tuple[int, int, int]:
        """``(point, label, seed_index)`` of run number ``run``."""
        rest, seed_index = divmod(run, self.seeds)
        point, label = divmod(rest, len(self.labels))
        return point, label, seed_index

    def run_columns(self, run: int) -> dict[str, Any]:
        """The columns of run ``run``'s row that say which run it is (the table's first columns).

        ``run``, ``point``, the point's values, ``label``, ``controller``, ``observer``,
        ``seed_index`` and ``seed``.
        """
        p, lab, j = self.locate(run)
        label = self.labels[lab]
        controller, observer = parse_label(label)
        return {
            "run": run,
            "point": p,
            **self.points()[p],
            "label": label,
            "controller": controller,
            "observer": observer,
            "seed_index": j,
            "seed": self.run_seed(j),
        }

    def run_seed(self, seed_index: int) -> int:
        """The seed of seed index ``seed_index`` (a 63-bit integer, the same for every label and point)."""
        words = np.random.SeedSequence(self.base_seed, spawn_key=(seed_index,)).generate_state(1, np.uint64)
        return int(words[0] >> np.uint64(1))

    def scenario_at(self, point: dict[str, float]) -> Any:
        """The scenario of a grid point (a :class:`Scenario`, or a ``SpatialScenario`` for ``spatial``)."""
        if self.scenario == "spatial":
            return spatial_scenario_at(self._base, point)  # type: ignore[attr-defined]
        base = self._base_scenario()
        changes: dict[str, Any] = {}
        if "uncertainty" in point:
            changes["uncertainty"] = point["uncertainty"]
        if "current_speed" in point:
            speed = np.hypot(*base.current)
            direction = np.array(base.current) / speed if speed > 0 else _CURRENT_DIRECTION
            changes["current"] = tuple(float(v) for v in point["current_speed"] * direction)
        if "disturbance_scale" in point:
            changes["disturbance"] = tuple(point["disturbance_scale"] * v for v in base.disturbance)
        if "noise_std" in point:
            std = point["noise_std"]
            changes["noise"] = replace(base.noise, std=(std, std, std * _PSI_STD_PER_M, 0.0, 0.0))
        try:
            return base.replace(**changes)
        except ValueError as exc:
            raise ValueError(f"grid point {point}: {exc}") from None

    def _base_scenario(self) -> Scenario:
        """The scenario every grid point starts from: the file's or the paper's, for ``duration``."""
        base = getattr(self, "_base", None)
        if base is None:
            assert self.noise is not None  # checked on construction
            return paper(noise=self.noise, duration=self.duration)
        changes: dict[str, Any] = {"duration": self.duration}
        if self.noise is not None:
            changes["noise"] = Noise.preset(self.noise)
        return base.scenario.replace(**changes)  # type: ignore[no-any-return]

    def gains_at(self, point: dict[str, float], label: str) -> tuple[Any, DOGains | None]:
        """The controller gains and observer gains of ``label`` at a grid point."""
        controller, observer = parse_label(label)
        spec = REGISTRY[controller]
        has = {f.name for f in fields_of(spec.gains)}
        missing = [name for name in ("K", "Phi") if name in point and name not in has]
        if missing:
            raise ValueError(
                f"sweep field {missing[0]!r}: label {label!r} has no gain {missing[0]} "
                f"(its gains: {', '.join(sorted(has))}); sweep it with other labels"
            )
        changes: dict[str, float] = {name: point[name] for name in ("K", "Phi") if name in point}
        if "lam" in point and controller == "csmc":
            changes["lam"] = point["lam"]
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", GainWarning)
                base = getattr(self, "_base", None)
                gains = spec.gains(**changes) if base is None else replace(base.gains[controller], **changes)
                obs = None
                if observer == "do":
                    obs = DOGains() if base is None else base.observer
                    gamma = point.get("Gamma")
                    if gamma is not None:
                        obs = replace(obs, Gamma=(gamma, gamma))
        except ValueError as exc:
            raise ValueError(f"grid point {point}, label {label}: {exc}") from None
        return gains, obs

    # --- persistence -----------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """Plain-typed form (what ``sweep.json`` holds)."""
        return {
            "grid": {k: list(v) for k, v in self.grid.items()},
            "labels": list(self.labels),
            "seeds": self.seeds,
            "base_seed": self.base_seed,
            "duration": self.duration,
            "noise": self.noise,
            "trace_period": self.trace_period,
            "config": self.config,
            # only a spatial sweep names its kind: a planar store's identity stays what it was
            **({"scenario": self.scenario} if self.scenario != "paper" else {}),
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> SweepSpec:
        """Inverse of :meth:`to_dict`."""
        return cls(
            grid={k: tuple(v) for k, v in d["grid"].items()},
            labels=tuple(d["labels"]),
            seeds=int(d["seeds"]),
            base_seed=int(d["base_seed"]),
            duration=float(d["duration"]),
            noise=None if d["noise"] is None else str(d["noise"]),
            trace_period=float(d["trace_period"]),
            config=d.get("config"),
            scenario=str(d.get("scenario", "paper")),
        )

    def differences(self, other: SweepSpec) -> list[str]:
        """What differs between two specifications, one line per field, each value at most 80 characters.

        A sweep of the other kind of scenario is that one line alone: its every other field
        differs too, and listing them (the whole base scenario) would bury it.
        """
        a, b = self.to_dict(), other.to_dict()
        a.setdefault("scenario", "paper")
        b.setdefault("scenario", "paper")
        if a["scenario"] != b["scenario"]:
            return [
                f"scenario: requested a sweep of the {b['scenario']} scenario, the stored sweep is of the "
                f"{a['scenario']} scenario (a store is resumed only by a sweep of its own kind)"
            ]
        show = fields.show
        out: list[str] = []
        for key in sorted(a, key=lambda k: k != "scenario"):  # another kind of scenario first
            if a[key] == b[key]:
                continue
            if key == "config" and isinstance(a[key], dict) and isinstance(b[key], dict):
                out.extend(
                    f"config {path}: requested {show(new)}, the stored sweep has {show(old)}"
                    for path, old, new in _leaf_differences(a[key], b[key])
                )
            else:
                out.append(f"{key}: requested {show(b[key])}, the stored sweep has {show(a[key])}")
        return out


@dataclass(frozen=True)
class _Base:
    """A scenario file's scenario and gains, from its plain form.

    The layout is ``uvms.config.to_dict``'s: ``scenario`` without ``params``, ``params``,
    ``gains.KEY``, ``observer.KEY``; each part is built by the dataclasses' own
    :func:`~uvms.fields.from_dict` (the file itself was validated when it was loaded).
    """

    scenario: Scenario
    gains: dict[str, Any]
    observer: DOGains

    @classmethod
    def from_dict(cls, d: Any) -> _Base:
        if not isinstance(d, dict) or set(d) != {"scenario", "params", "gains", "observer"}:
            raise ValueError("config: give the plain form of a scenario file (uvms.config.to_dict)")
        scenario = fields.from_dict(Scenario, {**d["scenario"], "params": d["params"]}, "config.scenario")
        gains = {
            k: fields.from_dict(s.gains, d["gains"][k], f"config.gains.{k}") for k, s in REGISTRY.items()
        }
        (key,) = (k for k, kind in OBSERVERS.items() if kind is DOGains)
        return cls(scenario, gains, fields.from_dict(DOGains, d["observer"][key], f"config.observer.{key}"))

    def to_dict(self) -> dict[str, Any]:
        scenario = fields.to_dict(self.scenario, omit_none=True)
        return {
            "scenario": scenario,
            "params": scenario.pop("params"),
            "gains": {key: fields.to_dict(g) for key, g in self.gains.items()},
            "observer": {
                key: fields.to_dict(self.observer) for key, kind in OBSERVERS.items() if kind is DOGains
            },
        }


def config_of(scenario: Scenario, gains: dict[str, Any], observer: DOGains) -> dict[str, Any]:
    """The plain form of a scenario and its gains (``uvms.config.to_dict``'s, :attr:`SweepSpec.config`).

    ``gains`` maps every registered controller key to its gains; ``observer`` is the disturbance
    observer's gains.
    """
    return _Base(scenario, gains, observer).to_dict()


def _leaf_differences(a: Any, b: Any, path: str = "") -> list[tuple[str, Any, Any]]:
    """``(path, a's value, b's value)`` wherever two nested dicts differ."""
    if isinstance(a, dict) and isinstance(b, dict):
        out: list[tuple[str, Any, Any]] = []
        for key in [*a, *(k for k in b if k not in a)]:
            out.extend(_leaf_differences(a.get(key), b.get(key), f"{path}.{key}" if path else key))
        return out
    if (
        isinstance(a, list)
        and isinstance(b, list)
        and len(a) == len(b)
        and any(isinstance(v, dict) for v in a)
    ):
        return [
            d
            for i, (x, y) in enumerate(zip(a, b, strict=True))
            for d in _leaf_differences(x, y, f"{path}[{i}]")
        ]
    return [] if a == b else [(path, a, b)]
