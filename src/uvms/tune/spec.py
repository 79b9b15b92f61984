"""What a tuning study is: labels, trials, training and test seeds, the scenario, ranges, budget.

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
from uvms.observers import DOGains
from uvms.scenario import Scenario, paper
from uvms.simulation.closed_loop import parse_label
from uvms.tune.budget import Budget
from uvms.tune.space import LabelSpace, spaces

__all__ = ["TuneSpec", "run_seed"]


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
    scenario: Scenario = field(default_factory=lambda: paper(duration=50.0))
    """The scenario every trial runs (its duration, noise and uncertainty included)."""
    gains: Mapping[str, Any] = field(default_factory=dict)
    """The base (default) gains by controller key; a key left out has the dataclass defaults."""
    observer: DOGains = field(default_factory=DOGains)
    """The base gains of the disturbance observer."""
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
        if not isinstance(self.scenario, Scenario):
            raise ValueError(
                f"scenario = a {type(self.scenario).__name__}: must be a Scenario (tuning runs the "
                "planar scenario)"
            )
        if not isinstance(self.budget, Budget):
            raise ValueError(f"budget = {self.budget!r}: must be a Budget")
        ranges = {str(k): (float(v[0]), float(v[1])) for k, v in self.ranges.items()}
        object.__setattr__(self, "ranges", ranges)
        object.__setattr__(self, "_spaces", spaces(labels, self.gains, self.observer, ranges))
        train, test = set(self.train_seed_list()), set(self.test_seed_list())
        if len(train) != self.train_seeds or len(test) != self.test_seeds or train & test:
            raise ValueError(f"seed = {self.seed}: its training and test seeds collide; choose another seed")
        for name in ("duration",):
            value = getattr(self.scenario, name)
            if not (0 < value < math.inf):
                raise ValueError(f"scenario.{name} = {value!r}: must be a finite number > 0")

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
                label: {
                    "gains": fields.to_dict(s.gains),
                    "observer_gains": None if s.observer_gains is None else fields.to_dict(s.observer_gains),
                }
                for label, s in spaces_.items()
            },
            "ranges": {label: {r.param: [r.low, r.high] for r in s.ranges} for label, s in spaces_.items()},
            "budget": self.budget.to_dict(),
        }
        plain: dict[str, Any] = json.loads(json.dumps(data))
        return plain
