"""The benchmark's suite: a fixed, versioned set of scenarios, and the protocol that runs them.

A suite version names a set of scenarios that never changes: a result of suite ``"1"`` is
comparable with every other result of suite ``"1"`` (on the same protocol), whatever uvms computed
it. A new scenario (the spatial vehicles, once they land) makes a new version; the old versions stay.

Suite ``"1"``: the paper's planar uncertain working condition (:func:`uvms.scenario.paper`:
current, disturbance, zero-mean sensor noise) with the controller's model off by 20 % and by 80 %,
read two ways (``uniform``: each parameter independently within ±f; ``under``: every parameter at
(1 − f)×, docs/sweeps.md), and a reaching start 5 cm off the path (3 cm on x, 4 cm on y, at 20 %
``uniform``).

Suite ``"spatial-1"``: the general scenario (:func:`uvms.scenario.spatial`: the BlueROV2 Heavy with
its arm tracking a helix in a 0.3 m/s current, sensor noise, thrusters) with the controller's model
off by 20 % (``uniform``, the scenario's own) and by 50 % (``under``), unless a scenario file of any
machine gives another base (``uvms benchmark --scenario FILE``; the result then names its machine
and base, and compares only with results of the same).

Every suite is one type of entry, :class:`SuiteScenario`: a name, a description and changes to its
suite's base scenario (:data:`BASES`; suite 1's is :func:`uvms.scenario.paper`'s general scenario,
``paper-planar``), run by one plan on the one loop (:func:`uvms.benchmark.run.plan`). A later suite
(issue 23: helix-current, pose, payload, thruster loss, rexrov, alpha5-fixed) is a new entry of
:data:`SUITES`, :data:`BASES` and :data:`PROTOCOLS`.

The protocol: every scenario × label × seed, seeds derived from the fixed :data:`BASE_SEED` as a
sweep derives them (:meth:`uvms.sweeps.SweepSpec.run_seed`, so every label sees the same model
errors and noise); :data:`FULL` runs 10 seeds of the paper's 200 s, :data:`QUICK` 3 seeds of 20 s.
``spatial-1`` has its own (:data:`GENERAL_FULL`: 10 seeds of the scenario's 60 s;
:data:`GENERAL_QUICK`: 3 seeds of 10 s): a step of the vehicle with its arm costs about four of
the paper's.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from uvms.scenario import SpatialScenario, paper, spatial

__all__ = [
    "BASES",
    "BASE_SEED",
    "FULL",
    "GENERAL_FULL",
    "GENERAL_QUICK",
    "GENERAL_VERSION",
    "PROTOCOLS",
    "QUICK",
    "SUITES",
    "VERSION",
    "GeneralScenario",
    "Protocol",
    "SuiteScenario",
    "base_scenario",
    "is_general",
    "protocol",
    "suite",
]

BASE_SEED = 2017
"""The base seed of every benchmark (the paper's year): seed index j runs seed ``run_seed(j)``."""


@dataclass(frozen=True)
class SuiteScenario:
    """One scenario of a suite: its name, what it is, and its changes to the suite's base scenario.

    The base is the suite's (:data:`BASES`: :func:`uvms.scenario.paper`'s general scenario for
    suite 1, :func:`uvms.scenario.spatial` for ``spatial-1``, or a scenario file's of any machine);
    ``changes`` are fields of the general scenario (``uncertainty``, ``initial_offset``,
    ``current_speed``, ...).
    """

    name: str
    description: str
    changes: Mapping[str, Any] = field(default_factory=dict)

    def scenario(self, duration: float, base: SpatialScenario) -> SpatialScenario:
        """The scenario on ``base``, ``duration`` seconds long."""
        return base.replace(**self.changes, duration=duration)

    def to_dict(self) -> dict[str, object]:
        """Plain form (what ``benchmark.json`` lists under ``suite``): the changes, and each at the top.

        Each change at the top too, where suite 1's documents have had them (``uncertainty``,
        ``uncertainty_model``, ``initial_offset``).
        """
        changes = {k: list(v) if isinstance(v, tuple) else v for k, v in self.changes.items()}
        return {"name": self.name, "description": self.description, **changes, "changes": changes}


GeneralScenario = SuiteScenario
"""A suite scenario under the name a general suite's had (one type now)."""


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
GENERAL_FULL = Protocol(seeds=10, duration=60.0)
"""A general suite's full protocol: 10 seeds of the spatial scenario's 60 s (two laps of the helix)."""
GENERAL_QUICK = Protocol(seeds=3, duration=10.0)
"""A general suite's ``--quick``: 3 seeds of 10 s (a first look, in a few minutes on 2 cores)."""


def _paper(f: float, model: str) -> SuiteScenario:
    how = "each parameter independently within ±" if model == "uniform" else "every parameter at 1 − "
    return SuiteScenario(
        f"paper-{model}-{round(f * 100)}",
        f"The paper's condition, the controller's model off by {f:.0%} ({model}: {how}f)",
        {"uncertainty": f, "uncertainty_model": model, "initial_offset": (0.0, 0.0, 0.0)},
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
            {"uncertainty": 0.2, "uncertainty_model": "uniform", "initial_offset": (0.03, 0.04, 0.0)},
        ),
    ),
    "spatial-1": (
        SuiteScenario(
            "helix-uniform-20",
            "The general scenario (a helix in a 0.3 m/s current), the controller's model off by 20 % "
            "(uniform: each parameter independently within ±f)",
            {"uncertainty": 0.2, "uncertainty_model": "uniform"},
        ),
        SuiteScenario(
            "helix-under-50",
            "The general scenario, the controller's model off by 50 % (under: every parameter at 1 − f)",
            {"uncertainty": 0.5, "uncertainty_model": "under"},
        ),
    ),
}
"""Every suite version this uvms knows, and its scenarios."""

VERSION = "1"
"""The current suite version of the paper's planar system (the default)."""
GENERAL_VERSION = "spatial-1"
"""The current suite version of a general scenario (``uvms benchmark --scenario spatial``)."""


BASES: dict[str, str] = {"1": "paper", "spatial-1": "spatial"}
"""The built-in scenario each suite's changes apply to: suite 1 the paper's (fixed), a general
suite :func:`uvms.scenario.spatial` unless a scenario file (any machine) gives another."""

PROTOCOLS: dict[str, tuple[Protocol, Protocol]] = {
    "1": (QUICK, FULL),
    "spatial-1": (GENERAL_QUICK, GENERAL_FULL),
}
"""Each suite's protocols: ``--quick``'s, then the full one."""


def suite(version: str) -> tuple[SuiteScenario, ...]:
    """The scenarios of suite ``version``; a ``ValueError`` naming it if this uvms does not know it."""
    if version not in SUITES:
        raise ValueError(f"suite_version = {version!r}: unknown benchmark suite; known: {', '.join(SUITES)}")
    return SUITES[version]


def is_general(version: str) -> bool:
    """Whether suite ``version`` runs on a base that a scenario file may give (any machine).

    Suite 1 is the paper's condition and runs on the paper's scenario only.
    """
    suite(version)
    return BASES[version] != "paper"


def base_scenario(version: str) -> SpatialScenario:
    """The built-in base scenario of suite ``version`` (:data:`BASES`), as a general scenario."""
    suite(version)
    return paper() if BASES[version] == "paper" else spatial()


def protocol(version: str, quick: bool) -> Protocol:
    """The protocol of suite ``version``: full or ``quick``."""
    suite(version)
    quick_one, full = PROTOCOLS[version]
    return quick_one if quick else full
