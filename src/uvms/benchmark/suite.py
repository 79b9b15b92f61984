"""The benchmark's suite: a fixed, versioned set of scenarios, and the protocol that runs them.

A suite version names a set of scenarios that never changes: a result of suite ``"1"`` is
comparable with every other result of suite ``"1"`` (on the same protocol), whatever uvms computed
it. A new scenario (the spatial vehicles, once they land) makes a new version; the old versions stay.

Suite ``"1"``: the paper's planar uncertain working condition (:func:`uvms.scenario.paper`:
current, disturbance, zero-mean sensor noise) with the controller's model off by 20 % and by 80 %,
read two ways (``uniform``: each parameter independently within ±f; ``under``: every parameter at
(1 − f)×, docs/sweeps.md), and a reaching start 5 cm off the path (3 cm on x, 4 cm on y, at 20 %
``uniform``).

The protocol: every scenario × label × seed, seeds derived from the fixed :data:`BASE_SEED` as a
sweep derives them (:meth:`uvms.sweeps.SweepSpec.run_seed`, so every label sees the same model
errors and noise); :data:`FULL` runs 10 seeds of the paper's 200 s, :data:`QUICK` 3 seeds of 20 s.
"""

from __future__ import annotations

from dataclasses import dataclass

from uvms.scenario import Scenario, paper

__all__ = ["BASE_SEED", "FULL", "QUICK", "SUITES", "VERSION", "Protocol", "SuiteScenario", "suite"]

BASE_SEED = 2017
"""The base seed of every benchmark (the paper's year): seed index j runs seed ``run_seed(j)``."""


@dataclass(frozen=True)
class SuiteScenario:
    """One scenario of a suite: its name, what it is, and how it departs from the paper's condition."""

    name: str
    description: str
    uncertainty: float
    uncertainty_model: str
    initial_offset: tuple[float, float] = (0.0, 0.0)

    def scenario(self, duration: float) -> Scenario:
        """The scenario, ``duration`` seconds long."""
        return paper(
            uncertainty=self.uncertainty,
            uncertainty_model=self.uncertainty_model,
            initial_offset=self.initial_offset,
            duration=duration,
        )

    def to_dict(self) -> dict[str, object]:
        """Plain form (what ``benchmark.json`` lists under ``suite``)."""
        return {
            "name": self.name,
            "description": self.description,
            "uncertainty": self.uncertainty,
            "uncertainty_model": self.uncertainty_model,
            "initial_offset": list(self.initial_offset),
        }


@dataclass(frozen=True)
class Protocol:
    """How many seeds of how long each scenario × label runs."""

    seeds: int
    duration: float
    """Simulated time of each run [s]."""


FULL = Protocol(seeds=10, duration=200.0)
"""The full protocol: 10 seeds of the paper's 200 s."""
QUICK = Protocol(seeds=3, duration=20.0)
"""``--quick``: 3 seeds of 20 s (the same scenarios; a first look, not a result to publish)."""


def _paper(f: float, model: str) -> SuiteScenario:
    how = "each parameter independently within ±" if model == "uniform" else "every parameter at 1 − "
    return SuiteScenario(
        f"paper-{model}-{round(f * 100)}",
        f"The paper's condition, the controller's model off by {f:.0%} ({model}: {how}f)",
        f,
        model,
    )


SUITES: dict[str, tuple[SuiteScenario, ...]] = {
    "1": (
        _paper(0.2, "uniform"),
        _paper(0.8, "uniform"),
        _paper(0.2, "under"),
        _paper(0.8, "under"),
        SuiteScenario(
            "reaching-5cm",
            "The paper's condition (20 %, uniform) starting 5 cm off the path (3 cm on x, 4 cm on y)",
            0.2,
            "uniform",
            (0.03, 0.04),
        ),
    ),
}
"""Every suite version this uvms knows, and its scenarios."""

VERSION = "1"
"""The current suite version (the default)."""


def suite(version: str) -> tuple[SuiteScenario, ...]:
    """The scenarios of suite ``version``; a ``ValueError`` naming it if this uvms does not know it."""
    if version not in SUITES:
        raise ValueError(f"suite_version = {version!r}: unknown benchmark suite; known: {', '.join(SUITES)}")
    return SUITES[version]
