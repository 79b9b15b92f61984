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

Suite ``"2"`` (issue 23): the field's machines, each entry on its own (:attr:`SuiteScenario.base`):
``bluerov2-heavy-alpha`` on the helix in a 0.3 m/s current drawn per seed (``helix-current``), on
the pose task (``pose``), picking up a 0.5 kg payload of wet weight 3 N at the end-effector at
t = 20 s (``payload``), losing horizontal thruster T1 at t = 20 s with the allocation told and not
(``thruster-loss-told``, ``thruster-loss-untold``); ``rexrov`` with its Oberon 7 arm on the helix
scaled to its reach (``rexrov-oberon``); the fixed ``alpha5-fixed`` in the current. Its protocol:
:data:`SUITE2_FULL` (10 seeds of 60 s) and :data:`SUITE2_QUICK` (3 seeds of 30 s): the events at
:data:`EVENT_TIME` lie inside both.

Every suite is one type of entry, :class:`SuiteScenario`: a name, a description, changes to a base
scenario (its own :attr:`~SuiteScenario.base`, else its suite's, :data:`BASES`; suite 1's is
:func:`uvms.scenario.paper`'s general scenario, ``paper-planar``) and the fields it draws per seed
(:data:`DRAWS`), run by one plan on the one loop (:func:`uvms.benchmark.run.plan`). A later suite is
a new entry of :data:`SUITES`, :data:`BASES` and :data:`PROTOCOLS`; the old ones stay.

The protocol: every scenario × label × seed, seeds derived from the fixed :data:`BASE_SEED` as a
sweep derives them (:meth:`uvms.sweeps.SweepSpec.run_seed`, so every label sees the same model
errors and noise); :data:`FULL` runs 10 seeds of the paper's 200 s, :data:`QUICK` 3 seeds of 20 s.
``spatial-1`` has its own (:data:`GENERAL_FULL`: 10 seeds of the scenario's 60 s;
:data:`GENERAL_QUICK`: 3 seeds of 10 s): a step of the vehicle with its arm costs about four of
the paper's.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from uvms.models import PRESETS
from uvms.scenario import GeneralScenario, Payload, ThrusterLoss, paper, spatial

__all__ = [
    "BASES",
    "BASE_SEED",
    "BLUEROV_WATER",
    "DRAWS",
    "EVENT_TIME",
    "FULL",
    "GENERAL_FULL",
    "GENERAL_QUICK",
    "GENERAL_VERSION",
    "OWN_MACHINES",
    "PAYLOAD_MASS",
    "PAYLOAD_WEIGHT",
    "PROTOCOLS",
    "QUICK",
    "REXROV_DT",
    "REXROV_SCALE",
    "SUITE2_FULL",
    "SUITE2_QUICK",
    "SUITES",
    "VERSION",
    "Protocol",
    "SuiteScenario",
    "base_scenario",
    "built_in_base",
    "current_direction",
    "is_general",
    "protocol",
    "suite",
    "wet_volume",
]

BASE_SEED = 2017
"""The base seed of every benchmark (the paper's year): seed index j runs seed ``run_seed(j)``."""


def current_direction(seed: int) -> float:
    """The current's azimuth [deg] of a run of seed ``seed``: uniform on [0, 360).

    ``360 u``, ``u`` the first draw of ``numpy.random.default_rng(SeedSequence(seed, spawn_key=(1,)))``:
    a stream of its own (the run's model error and noise draw from ``seed`` itself), so the same
    seed gives the same direction bit for bit, and every label sees it.
    """
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(1,)))
    return float(360.0 * rng.random())


DRAWS: dict[str, tuple[Callable[[int], float], str]] = {
    "current_direction": (
        current_direction,
        "uniform on [0, 360) deg: 360 u, u = default_rng(SeedSequence(seed, spawn_key=(1,))).random(), "
        "seed the run's",
    ),
}
"""The scenario fields a suite entry may draw per seed (:attr:`SuiteScenario.drawn`): the rule,
then its text (what ``benchmark.json`` records)."""


@dataclass(frozen=True)
class SuiteScenario:
    """One scenario of a suite: its name, what it is, its base, and its changes to that base.

    The base is :attr:`base` if given (a built-in base or a preset, :func:`built_in_base`), else the
    suite's (:data:`BASES`: :func:`uvms.scenario.paper`'s general scenario for suite 1,
    :func:`uvms.scenario.spatial` for ``spatial-1`` and ``2``, or a scenario file's of any machine
    for a suite whose entries name none); ``changes`` are fields of the general scenario
    (``uncertainty``, ``initial_offset``, ``current_speed``, ``events``, ...); :attr:`drawn` the
    fields each seed draws (:data:`DRAWS`).
    """

    name: str
    description: str
    changes: Mapping[str, Any] = field(default_factory=dict)
    base: str | None = None
    """The entry's own base: ``paper``, ``spatial`` or a preset's name (:func:`built_in_base`);
    None: the suite's."""
    drawn: tuple[str, ...] = ()
    """Fields drawn per seed from the run's seed (:data:`DRAWS`), over the changes: the entry runs
    one scenario per seed."""

    def __post_init__(self) -> None:
        if self.base is not None and self.base not in ("paper", "spatial") and self.base not in PRESETS:
            raise ValueError(
                f"{self.name}: base = {self.base!r}: must be paper, spatial or a preset "
                f"({', '.join(PRESETS)})"
            )
        for name in self.drawn:
            if name not in DRAWS:
                raise ValueError(
                    f"{self.name}: drawn = {name!r}: not a drawn field; known: {', '.join(DRAWS)}"
                )

    def scenario(self, duration: float, base: GeneralScenario, seed: int | None = None) -> GeneralScenario:
        """The scenario on ``base``, ``duration`` seconds long; with ``seed``, its drawn fields' values.

        An entry with :attr:`drawn` fields needs the run's ``seed`` (a ``ValueError`` without it).
        """
        return base.replace(**self.changes, **self.draws(seed), duration=duration)

    def draws(self, seed: int | None) -> dict[str, float]:
        """The values of the drawn fields for the run seed ``seed`` (none without drawn fields)."""
        if not self.drawn:
            return {}
        if seed is None:
            raise ValueError(f"{self.name}: draws {', '.join(self.drawn)} per seed; give the run's seed")
        return {name: DRAWS[name][0](seed) for name in self.drawn}

    def to_dict(self) -> dict[str, object]:
        """Plain form (what ``benchmark.json`` lists under ``suite``): the changes, and each at the top.

        Each change at the top too, where suite 1's documents have had them (``uncertainty``,
        ``uncertainty_model``, ``initial_offset``); the base and the drawn fields' rules where the
        entry has them.
        """
        changes = {k: _plain(v) for k, v in self.changes.items()}
        own: dict[str, object] = {} if self.base is None else {"base": self.base}
        if self.drawn:
            own["drawn"] = {name: DRAWS[name][1] for name in self.drawn}
        return {"name": self.name, "description": self.description, **changes, "changes": changes, **own}


def _plain(value: Any) -> Any:
    """A change in plain form: tuples as lists, events as their tables (as a scenario file has them)."""
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    return value


def wet_volume(mass: float, weight: float, density: float, gravity: float) -> float:
    """The displaced volume V [m³] of a payload of mass ``mass`` [kg] weighing ``weight`` [N] in water.

    ``(m g − W) / (ρ g)``: the wet weight ``W = (m − ρ V) g`` solved for V, in water of density
    ``ρ`` [kg/m³] under gravity ``g`` [m/s²].
    """
    return (mass * gravity - weight) / (density * gravity)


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
SUITE2_FULL = Protocol(seeds=10, duration=60.0)
"""Suite 2's full protocol: 10 seeds of 60 s (two laps of the helix; the events at 20 s)."""
SUITE2_QUICK = Protocol(seeds=3, duration=30.0)
"""Suite 2's ``--quick``: 3 seeds of 30 s, the same scenarios and events (at 20 s: 10 s after them)."""

EVENT_TIME = 20.0
"""When suite 2's payload is picked up and its thruster fails [s], in both protocols."""
BLUEROV_WATER = (1000.0, 9.82)
"""The water of ``bluerov2-heavy-alpha`` (ρ [kg/m³], g [m/s²]; its preset's, checked by the tests)."""
PAYLOAD_MASS, PAYLOAD_WEIGHT = 0.5, 3.0
"""Suite 2's payload: 0.5 kg weighing 3 N in water."""
REXROV_SCALE = 1.5833 / 0.4245
"""The Oberon 7's reach over the Alpha 5's [-] (:func:`uvms.scenario.general.arm_geometry`
at the presets' postures: 1.5833 m and 0.4245 m); RexROV's helix is the default's times it."""
REXROV_DT = 2e-4
"""RexROV's RK4 step [s]: its forearm roll's friction decays at 7e3 1/s, which RK4 follows below
4e-4 s (docs/spatial.md, "The step"; 2e-4 s is the step its runs there were shown at)."""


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
    "2": (
        SuiteScenario(
            "helix-current",
            "bluerov2-heavy-alpha tracking the helix in a 0.3 m/s current, its direction drawn per seed",
            {"current_speed": 0.3},
            drawn=("current_direction",),
        ),
        SuiteScenario(
            "pose",
            "The same machine on the pose task (m = 6: the end-effector's position and orientation), "
            "without the joints' constant disturbance (docs/spatial.md, the pose task)",
            {"task_dim": 6, "joint_disturbance": 0.0},
        ),
        SuiteScenario(
            "payload",
            f"The same machine picking up {PAYLOAD_MASS} kg (wet weight {PAYLOAD_WEIGHT:g} N) at the "
            f"end-effector at t = {EVENT_TIME:g} s, unknown to the controller's model",
            {
                "events": (
                    Payload(
                        time=EVENT_TIME,
                        mass=PAYLOAD_MASS,
                        volume=wet_volume(PAYLOAD_MASS, PAYLOAD_WEIGHT, *BLUEROV_WATER),
                        frame="end_effector",
                    ),
                )
            },
        ),
        SuiteScenario(
            "thruster-loss-told",
            f"The same machine losing horizontal thruster T1 at t = {EVENT_TIME:g} s, the allocation told",
            {"events": (ThrusterLoss(time=EVENT_TIME, thruster="T1", told=True),)},
        ),
        SuiteScenario(
            "thruster-loss-untold",
            f"The same machine losing horizontal thruster T1 at t = {EVENT_TIME:g} s, the allocation "
            "not told (it keeps commanding it)",
            {"events": (ThrusterLoss(time=EVENT_TIME, thruster="T1", told=False),)},
        ),
        SuiteScenario(
            "rexrov-oberon",
            "rexrov (a work-class ROV) with its Oberon 7 arm tracking the helix scaled to the arm's "
            f"reach ({REXROV_SCALE:.3g}x: radius and rise), in the 0.3 m/s current",
            {"path_params": {"r": 0.1 * REXROV_SCALE, "rise": 0.05 * REXROV_SCALE}, "dt": REXROV_DT},
            base="rexrov",
        ),
        SuiteScenario(
            "alpha5-fixed",
            "The Reach Alpha 5 on a fixed base tracking the helix scaled to its reach, in the 0.3 m/s "
            "current",
            {},
            base="alpha5-fixed",
        ),
    ),
}
"""Every suite version this uvms knows, and its scenarios."""

VERSION = "1"
"""The current suite version of the paper's planar system (the default)."""
GENERAL_VERSION = "spatial-1"
"""The current suite version of a general scenario (``uvms benchmark --scenario spatial``)."""


BASES: dict[str, str] = {"1": "paper", "spatial-1": "spatial", "2": "spatial"}
"""The built-in scenario each suite's changes apply to: suite 1 the paper's (fixed), a general
suite :func:`uvms.scenario.spatial` unless a scenario file (any machine) gives another (not to
suite 2, whose entries have their own machines: :data:`OWN_MACHINES`)."""

OWN_MACHINES = frozenset({"2"})
"""The suites whose entries name their machines (:attr:`SuiteScenario.base`): a scenario file's base
is refused for them (each entry is on its own machine)."""

PROTOCOLS: dict[str, tuple[Protocol, Protocol]] = {
    "1": (QUICK, FULL),
    "spatial-1": (GENERAL_QUICK, GENERAL_FULL),
    "2": (SUITE2_QUICK, SUITE2_FULL),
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


def built_in_base(name: str) -> GeneralScenario:
    """A built-in base scenario by name.

    ``paper`` (:func:`uvms.scenario.paper`'s general scenario), ``spatial``
    (:func:`uvms.scenario.spatial`) or a preset's name (``spatial(model=name)``: the machine's defaults).
    """
    if name == "paper":
        return paper()
    return spatial() if name == "spatial" else spatial(model=name)


def base_scenario(version: str) -> GeneralScenario:
    """The built-in base scenario of suite ``version`` (:data:`BASES`), as a general scenario."""
    suite(version)
    return built_in_base(BASES[version])


def protocol(version: str, quick: bool) -> Protocol:
    """The protocol of suite ``version``: full or ``quick``."""
    suite(version)
    quick_one, full = PROTOCOLS[version]
    return quick_one if quick else full
