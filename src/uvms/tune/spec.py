"""What a tuning study is: labels, trials, training and test seeds, the scenario, ranges, budget.

**The scenario** is the paper's planar one (a :class:`~uvms.scenario.Scenario`) or a general one
(a :class:`~uvms.scenario.GeneralScenario`: any machine, free, planar or fixed base, thrusters or
direct actuation), and the study records which (:meth:`TuneSpec.machine`): gains tuned on one are
refused by the readers of another (:func:`uvms.tune.result.check_machine`).

**Seeds.** Training seed ``j`` is ``SeedSequence(seed, spawn_key=(0, j))`` and test seed ``j`` is
``SeedSequence(seed, spawn_key=(1, j))``, each turned into a 63-bit run seed: the two sets are
children of different branches of the study's seed, so the test seeds are never the training ones
(and :class:`TuneSpec` checks that they differ). Every label sees the same training seeds and the
same test seeds (common random numbers: the same model errors and the same noise).

**The sampler's seed.** The sampler of trial ``n`` of label ``L`` is seeded with
``SeedSequence([seed, crc32(L), n])``: a trial's gains depend only on the study's seed, its label,
its number and the trials before it. A study resumed after an interruption therefore asks the
same gains as one that ran without stopping, and two studies with the same seed give the same gains.
"""

from __future__ import annotations

import json
import math
import zlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from uvms import fields
from uvms.controllers import quiet_gains
from uvms.observers import DOGains
from uvms.observers.do import GAIN_MODES
from uvms.scenario import GeneralScenario, Scenario, paper
from uvms.simulation.closed_loop import parse_label
from uvms.simulation.general import default_observer_gain, resolve_general
from uvms.tune.budget import Budget, budget_metrics
from uvms.tune.machine import PLANAR_MACHINE, machine_of
from uvms.tune.space import LabelSpace, general_bases, label_spaces, plain

__all__ = ["PLANAR_MACHINE", "TuneSpec", "machine_of", "run_seed"]


def run_seed(seed: int, branch: int, index: int) -> int:
    """The 63-bit run seed of index ``index`` of branch ``branch`` (0 training, 1 test) of ``seed``."""
    words = np.random.SeedSequence(seed, spawn_key=(branch, index)).generate_state(1, np.uint64)
    return int(words[0] >> np.uint64(1))


@dataclass(frozen=True)
class TuneSpec:
    """A tuning study, checked on construction (before any trial runs)."""

    labels: tuple[str, ...]
    trials: int
    train_seeds: int = 3
    test_seeds: int = 3
    seed: int = 0
    scenario: GeneralScenario = field(default_factory=lambda: paper(duration=50.0))
    """The scenario every trial runs (its duration, noise and uncertainty included), any machine's;
    the paper's planar settings (a :class:`~uvms.scenario.Scenario`) are taken as their general
    scenario (:meth:`~uvms.scenario.Scenario.to_general`), on construction."""
    gains: Mapping[str, Any] = field(default_factory=dict)
    """The base (default) gains by controller key; a key left out has the defaults: a mapping of
    gain names to one number or m, a scenario file's ``[gains.KEY]``, over
    :func:`~uvms.simulation.general.default_gains` (or a gains dataclass, taken by name)."""
    observer: Any = None
    """The base Γ of the disturbance observer per task axis (a scenario file's ``[observer.do]
    Gamma``; None: the form's default), or a :class:`DOGains` (its Γ, form and coupling)."""
    observer_gain: str | None = None
    """The form of the observer's gain (:data:`uvms.observers.do.GAIN_MODES`); None: the task's
    default (:func:`~uvms.simulation.general.default_observer_gain`)."""
    observer_settings: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    """The base settings of the other observers (``eso``...), by observer key and setting name (a
    scenario file's ``[observer.KEY]`` tables); a setting left out has its defaults."""
    ranges: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    """Ranges given by the user (see :mod:`uvms.tune.space`); the others are the defaults."""
    budget: Budget = field(default_factory=Budget)

    def __post_init__(self) -> None:
        labels = tuple(self.labels)
        if not labels or len(set(labels)) != len(labels):
            raise ValueError(f"labels = {self.labels!r}: give one or more distinct labels")
        for label in labels:
            parse_label(label)
        object.__setattr__(self, "labels", labels)
        for name, low in (("trials", 1), ("train_seeds", 1), ("test_seeds", 1), ("seed", 0)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ValueError(f"{name} = {value!r}: must be an integer >= {low}")
        given: Any = self.scenario
        if isinstance(given, Scenario):  # the paper's settings: their general scenario, once
            object.__setattr__(self, "scenario", given.to_general())
        self._by_name()
        if not isinstance(self.scenario, GeneralScenario):
            raise ValueError(
                f"scenario = a {type(self.scenario).__name__}: must be a scenario (uvms.scenario.paper(), "
                "uvms.scenario.spatial(), any machine's)"
            )
        if not isinstance(self.budget, Budget):
            raise ValueError(f"budget = {self.budget!r}: must be a Budget")
        self.budget.check(self.budget_metrics())
        ranges = {str(k): (float(v[0]), float(v[1])) for k, v in self.ranges.items()}
        object.__setattr__(self, "ranges", ranges)
        object.__setattr__(self, "_spaces", self._make_spaces(labels, ranges))
        train, test = set(self.train_seed_list()), set(self.test_seed_list())
        if len(train) != self.train_seeds or len(test) != self.test_seeds or train & test:
            raise ValueError(f"seed = {self.seed}: its training and test seeds collide; choose another seed")
        for name in ("duration",):
            value = getattr(self.scenario, name)
            if not (0 < value < math.inf):
                raise ValueError(f"scenario.{name} = {value!r}: must be a finite number > 0")

    def _by_name(self) -> None:
        """Gains given as objects, by name: one form of gains for every study.

        A gains dataclass (``CSMCGains``...) by its fields, a per-axis gain as its tuple (the
        paper's (x, y) pair); a :class:`~uvms.observers.DOGains` as Γ, its form and, under
        ``observer_settings["do"]``, its other settings (``coupling``): every trial is then the
        run the paper's face makes of those objects, bit for bit.
        """
        from uvms.controllers.base import by_name

        def named(gains: Any) -> Any:
            return gains if gains is None or isinstance(gains, Mapping) else by_name(gains)

        settings = {key: named(value) for key, value in self.observer_settings.items()}
        observer = self.observer
        if isinstance(observer, DOGains):
            if self.observer_gain is not None and self.observer_gain != observer.form:
                raise ValueError(
                    f"observer_gain = {self.observer_gain!r}: the observer given (a DOGains) has the "
                    f"form {observer.form!r}; give one of them"
                )
            settings["do"] = {**settings.get("do", {}), "coupling": observer.coupling}
            object.__setattr__(self, "observer_gain", observer.form)
            observer = observer.Gamma
        object.__setattr__(self, "gains", {key: named(g) for key, g in self.gains.items()})
        object.__setattr__(self, "observer", observer)
        object.__setattr__(self, "observer_settings", settings)

    def _make_spaces(
        self, labels: tuple[str, ...], ranges: dict[str, tuple[float, float]]
    ) -> dict[str, LabelSpace]:
        """Each label's search space on this study's scenario: gains by name, per task axis."""
        scenario = self.scenario
        form = self.observer_gain
        if form is None:
            form = default_observer_gain(scenario.task_dim)
        elif form not in GAIN_MODES:
            raise ValueError(f"observer_gain = {form!r}: must be one of {', '.join(map(repr, GAIN_MODES))}")
        object.__setattr__(self, "observer_gain", form)
        m, period = scenario.task_dim, scenario.control_period
        bases = general_bases(
            labels,
            m,
            self.gains,
            self.observer,
            form,
            self.observer_settings,
            control_period=period,
            machine=scenario.spec().name,
        )

        def check(label: str, gains: Any, observer: Any) -> None:
            with quiet_gains():
                resolve_general(scenario, label, gains=gains, observer_gains=observer)

        for label, (gains, observer) in bases.items():  # the base gains must be valid themselves
            check(label, gains, observer)
        return label_spaces(labels, bases, ranges, check, task_dim=m, control_period=period)

    def machine(self) -> dict[str, Any]:
        """The machine this study tunes on (:func:`machine_of`)."""
        return machine_of(self.scenario)

    def budget_metrics(self) -> tuple[str, ...]:
        """The effort metrics this study's runs have (:func:`~uvms.tune.budget.budget_metrics`)."""
        return budget_metrics(self.scenario)

    @property
    def n_runs(self) -> int:
        """The runs the study makes, each of :attr:`scenario`: what an ETA counts.

        Every label's trials on the training seeds, then its tuned and base gains on the test seeds
        (:func:`uvms.tune.run_tune`), and the budget's reference at its base gains on the training
        seeds where a limit comes from it.
        """
        per_label = self.trials * self.train_seeds + 2 * self.test_seeds
        reference = self.train_seeds if self.budget.needs_reference(self.budget_metrics()) else 0
        return len(self.labels) * per_label + reference

    @property
    def spaces(self) -> dict[str, LabelSpace]:
        """Each label's search space."""
        found: dict[str, LabelSpace] = object.__getattribute__(self, "_spaces")
        return found

    def train_seed_list(self) -> list[int]:
        """The training seeds (the search sees only these)."""
        return [run_seed(self.seed, 0, j) for j in range(self.train_seeds)]

    def test_seed_list(self) -> list[int]:
        """The held-out test seeds (never seen by the search)."""
        return [run_seed(self.seed, 1, j) for j in range(self.test_seeds)]

    def sampler_seed(self, label: str, number: int) -> int:
        """The seed of the sampler that asks trial ``number`` of ``label``."""
        entropy = [self.seed, zlib.crc32(label.encode()), number]
        return int(np.random.SeedSequence(entropy).generate_state(1, np.uint32)[0])

    def identity(self) -> dict[str, Any]:
        """Plain form of everything but the number of trials: what a resumed study must match."""
        spaces_ = self.spaces
        data = {
            "labels": list(self.labels),
            "train_seeds": self.train_seeds,
            "test_seeds": self.test_seeds,
            "seed": self.seed,
            "scenario": fields.to_dict(self.scenario, omit_none=True),
            "base_gains": {
                label: {"gains": plain(s.gains), "observer_gains": plain(s.observer_gains)}
                for label, s in spaces_.items()
            },
            "ranges": {label: {r.param: [r.low, r.high] for r in s.ranges} for label, s in spaces_.items()},
            "budget": self.budget.to_dict(),
        }
        data["plant"] = self.machine()
        data["budget_metrics"] = list(self.budget_metrics())
        if self.observer_gain is not None:
            data["observer_gain"] = self.observer_gain
        out: dict[str, Any] = json.loads(json.dumps(data))
        return out
