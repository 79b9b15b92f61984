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
from dataclasses import dataclass, field
from decimal import Decimal, InvalidOperation
from typing import Any

import numpy as np

from uvms import fields
from uvms.scenario import paper, spatial
from uvms.simulation.closed_loop import PAPER_LABELS, parse_label
from uvms.sweeps.base import BASES, SCENARIOS, config_of
from uvms.sweeps.fields import (
    SWEEP_FIELDS,
    SweepField,
    applicable,
    label_refusal,
    refusal_line,
    setting_refusal,
)
from uvms.sweeps.loops import SweepLoop, loop_of

__all__ = [
    "FIELDS",
    "SCENARIOS",
    "SPATIAL_FIELDS",
    "SweepSpec",
    "config_of",
    "fields_for",
    "parse_values",
    "seed_of",
    "unknown_field",
]

FIELDS: dict[str, SweepField] = applicable(paper())
"""The fields that apply to the paper's scenario (:func:`uvms.scenario.paper`): a view of the one
table :data:`~uvms.sweeps.fields.SWEEP_FIELDS`."""

SPATIAL_FIELDS: dict[str, SweepField] = applicable(spatial())
"""The fields that apply to the spatial scenario (:func:`uvms.scenario.spatial`): a view of the one
table :data:`~uvms.sweeps.fields.SWEEP_FIELDS`."""

_VIEWS = {"paper": FIELDS, "spatial": SPATIAL_FIELDS}


def seed_of(base_seed: int, seed_index: int) -> int:
    """The seed of seed index ``seed_index`` of a sweep from ``base_seed``: a 63-bit integer.

    ``SeedSequence(base_seed, spawn_key=(seed_index,))``'s first word shifted right by one.
    """
    words = np.random.SeedSequence(base_seed, spawn_key=(seed_index,)).generate_state(1, np.uint64)
    return int(words[0] >> np.uint64(1))


def fields_for(scenario: str) -> dict[str, SweepField]:
    """The fields that apply to the built-in scenario ``scenario`` (of :data:`SCENARIOS`).

    Whether a field applies to a sweep is a fact of its base scenario (a file's may differ from
    the built-in one: a circle path has a radius): :meth:`SweepSpec` asks the table.
    """
    return _VIEWS[scenario]


def unknown_field(name: str, values: Any = None, scenario: str | None = None) -> str:
    """Why no sweep can vary ``name``: the field, and the fields of the table (or of ``scenario``)."""
    known = SWEEP_FIELDS if scenario is None else fields_for(scenario)
    return f"unknown sweep field {name!r}; valid fields: {', '.join(known)}"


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
    ``{"scenario": GeneralScenario.to_dict()}``, the base instead of :func:`uvms.scenario.spatial`."""
    scenario: str = "paper"
    """The scenario kind (:data:`SCENARIOS`): ``paper`` (planar, :data:`FIELDS`) or ``spatial``
    (:data:`~uvms.sweeps.spatial.SPATIAL_FIELDS`). Part of the sweep's identity, so a store of one
    kind is never resumed as the other."""
    first_seed: int = 0
    """The seed index of the sweep's first seed: seed index ``j`` runs the seed of ``first_seed + j``
    (:meth:`run_seed`), so a sweep of one seed can run seed index ``k`` of a larger one (a benchmark
    scenario that changes with the seed runs one sweep per seed, :mod:`uvms.benchmark.run`)."""

    def __post_init__(self) -> None:
        if self.scenario not in SCENARIOS:
            raise ValueError(f"scenario = {self.scenario!r}: must be one of {', '.join(SCENARIOS)}")
        if not isinstance(self.grid, dict) or not self.grid:
            raise ValueError("grid: give at least one field and its values")
        grid = {}
        for name, values in self.grid.items():
            if name not in SWEEP_FIELDS:
                raise ValueError(unknown_field(name, values))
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
        for name in ("seeds", "base_seed", "first_seed"):
            value = getattr(self, name)
            low = 1 if name == "seeds" else 0
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ValueError(f"{name} = {value!r}: must be an integer >= {low}")
        for name in ("duration", "trace_period"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) or not (0 < value < math.inf):
                raise ValueError(f"{name} = {value!r}: must be a finite number > 0")
        if self.noise is None and self.config is None:
            raise ValueError("noise = None: give a noise preset, or a config whose noise to keep")
        base = BASES[self.scenario](self.config, self.duration, self.noise)
        object.__setattr__(self, "_base", base)
        object.__setattr__(self, "_at", {})
        object.__setattr__(self, "config", base.config)
        # Every field must apply to this scenario and these labels, every grid point must make a
        # valid scenario and every label valid gains there: check before any work.
        for name, values in grid.items():
            why = (
                refusal_line(name, values, base.scenario, base.config)
                or label_refusal(name, values, labels)
                or setting_refusal(name, values, labels, base.scenario)
            )
            if why is not None:
                raise ValueError(why)
        loop = self.loop
        for point in self.points():
            scenario = self.scenario_at(point)
            for label in labels:
                try:
                    loop.resolve(scenario, point, label, 0, base.gains)
                except ValueError as exc:
                    raise ValueError(f"grid point {point}, label {label}: {exc}") from None

    @property
    def loop(self) -> SweepLoop:
        """How the sweep's runs resolve and run (:func:`uvms.sweeps.loops.loop_of` its base scenario)."""
        return loop_of(self._base.scenario)  # type: ignore[attr-defined]

    @property
    def base_gains(self) -> Any:
        """What the runs' gains start from (:attr:`uvms.sweeps.base.Base.gains`: a file's, or None)."""
        return self._base.gains  # type: ignore[attr-defined]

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
        """The seed of seed index ``seed_index`` (a 63-bit integer, the same for every label and point).

        :func:`seed_of` the base seed and ``first_seed + seed_index``.
        """
        return seed_of(self.base_seed, self.first_seed + seed_index)

    def scenario_at(self, point: dict[str, float]) -> Any:
        """The scenario of a grid point: the base with the point's values, field by field (the table's).

        A :class:`~uvms.scenario.Scenario`, or a ``GeneralScenario`` for ``spatial`` (or its file).
        """
        key = tuple(point.items())
        known = self._at.get(key)  # type: ignore[attr-defined]
        if known is not None:
            return known
        scenario = self._base.scenario  # type: ignore[attr-defined]
        try:
            for name, value in point.items():
                apply = SWEEP_FIELDS[name].apply
                if apply is not None:
                    scenario = scenario.replace(**apply(scenario, value))
        except ValueError as exc:
            raise ValueError(f"grid point {dict(point)}: {exc}") from None
        self._at[key] = scenario  # type: ignore[attr-defined]
        return scenario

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
            **({"first_seed": self.first_seed} if self.first_seed else {}),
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
            first_seed=int(d.get("first_seed", 0)),
        )

    def differences(self, other: SweepSpec) -> list[str]:
        """What differs between two specifications, one line per field, each value at most 80 characters.

        A sweep of the other kind of scenario is that one line alone: its every other field
        differs too, and listing them (the whole base scenario) would bury it.
        """
        a, b = self.to_dict(), other.to_dict()
        a.setdefault("scenario", "paper")
        b.setdefault("scenario", "paper")
        for d in (a, b):
            d.setdefault("first_seed", 0)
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
