"""Tuned baselines per scenario for a suite whose entries run on machines of their own (suite 2).

``uvms benchmark --suite 2`` (by default, or ``--tune``) tunes every label on equal terms before it runs:
one :mod:`uvms.tune` study per distinct machine and task of the suite (:func:`groups`: suite 2's
seven entries are four, ``bluerov2-heavy-alpha`` on the helix, the same on the pose task, ``rexrov``
and ``alpha5-fixed``), each with :mod:`uvms.tune`'s protocol: every label the same trials of the
same sampler on the same training seeds, under the same effort budget (the reference
``nftsmc+do``'s effort at its default gains, :mod:`uvms.tune.budget`). A study runs on its group's
first entry (the one without events: the payload and the thruster loss stay unknown to the
tuning as to the controller's model), its drawn fields at the first training seed's values.
Every entry of a group then runs at its group's tuned gains beside its default ones.

**Seeds.** A study's seed is :data:`TUNE_SEED`; its training seed ``j`` is
:func:`uvms.tune.spec.run_seed` ``(TUNE_SEED, 0, j)``, the first word of
``SeedSequence(TUNE_SEED, spawn_key=(0, j))``, and the benchmark's test seed ``j`` is
:func:`uvms.sweeps.spec.seed_of` ``(BASE_SEED, j)``, of ``SeedSequence(BASE_SEED, spawn_key=(j,))``:
other entropy, and the two sets are compared before any trial runs (:func:`check_disjoint`: a
shared seed is refused), so no run the search saw is one the table scores.

**Storage.** The studies' outcomes (each ``tune.json``'s content, :mod:`uvms.tune.result`) are
stored in ``benchmark.json`` under ``tuning`` (:func:`tune_suite`'s record); ``uvms benchmark
--suite 2 --tuned DIR`` reads them from ``DIR/benchmark.json`` and runs at those gains without
tuning again (:func:`read_tuning`, :func:`apply_tuning`); a result of another suite version is
refused in one line.

The protocol: :data:`QUICK_TUNING` (``--quick``: 3 trials, 1 training seed of 10 s) and
:data:`FULL_TUNING` (30 trials, 2 training seeds of 20 s).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from uvms.atomic import json_safe
from uvms.benchmark.run import BenchmarkSpec
from uvms.benchmark.schema import load
from uvms.benchmark.suite import BASE_SEED, OWN_MACHINES, SuiteScenario
from uvms.benchmark.tuned import Tuned, tuned_of
from uvms.sweeps.spec import seed_of
from uvms.tune import BudgetUnmet, TuneSpec, run_tune
from uvms.tune.result import check_machine, machine_text
from uvms.tune.spec import run_seed

__all__ = [
    "FULL_TUNING",
    "QUICK_TUNING",
    "TEST_SEEDS",
    "TUNE_SEED",
    "TuningProtocol",
    "apply_tuning",
    "check_disjoint",
    "group_key",
    "groups",
    "read_tuning",
    "study_draws",
    "study_seed",
    "study_spec",
    "test_seeds",
    "tune_suite",
    "tuning_protocol",
]

TUNE_SEED = BASE_SEED + 1
"""The seed of every tuning study of the benchmark (its training seeds' root, :func:`check_disjoint`)."""
TEST_SEEDS = 1
"""A study's own held-out seeds (its ``tune.json``'s ``test_rms``); the benchmark's table is the test."""


@dataclass(frozen=True)
class TuningProtocol:
    """How hard each study searches: the same for every label and every group."""

    trials: int
    """Trials per label (the first is the default gains, :mod:`uvms.tune.study`)."""
    train_seeds: int
    """Training seeds every trial runs."""
    duration: float
    """Simulated time of a training run [s]."""

    def to_dict(self) -> dict[str, Any]:
        """Plain form, as ``benchmark.json``'s ``tuning.protocol`` has it (with the seeds' root)."""
        return {**dataclasses.asdict(self), "test_seeds": TEST_SEEDS, "seed": TUNE_SEED}


QUICK_TUNING = TuningProtocol(trials=3, train_seeds=1, duration=10.0)
"""``--quick --tune``: a first look at tuned gains."""
FULL_TUNING = TuningProtocol(trials=30, train_seeds=2, duration=20.0)
"""``--tune`` under the full protocol.

30 trials: TPE's 10 seeded start-up trials (the first the default gains) and 20 guided ones. Two
training seeds of 20 s (past the start's transient) keep the four studies of 18 labels at 29
minutes on 2 cores (measured: 1,762 s, 1,226 s of it the RexROV at its 0.2 ms step); three seeds
of 30 s would be 2.25× that (docs/benchmark.md, "The full suite-2 leaderboard with tuned
baselines", and what this protocol's short runs in one current cost)."""


def tuning_protocol(quick: bool) -> TuningProtocol:
    """:data:`QUICK_TUNING` or :data:`FULL_TUNING`."""
    return QUICK_TUNING if quick else FULL_TUNING


def group_key(machine: dict[str, Any]) -> str:
    """A group's name: ``bluerov2-heavy-alpha-m3`` (the model and the task's dimension)."""
    return f"{machine['model']}-m{machine['task_dim']}"


def groups(spec: BenchmarkSpec) -> dict[str, tuple[SuiteScenario, ...]]:
    """The suite's entries by machine and task (:func:`group_key`), in the suite's order."""
    found: dict[str, list[SuiteScenario]] = {}
    for entry in spec.scenarios:
        found.setdefault(group_key(spec.machine(entry)), []).append(entry)
    return {key: tuple(entries) for key, entries in found.items()}


def test_seeds(spec: BenchmarkSpec) -> list[int]:
    """The benchmark's run seeds: :func:`~uvms.sweeps.spec.seed_of` ``(BASE_SEED, j)``, j < seeds."""
    assert spec.seeds is not None
    return [seed_of(BASE_SEED, j) for j in range(spec.seeds)]


def check_disjoint(study: TuneSpec, spec: BenchmarkSpec) -> None:
    """Refuse a study whose training or own test seeds include one of the benchmark's seeds."""
    shared = (set(study.train_seed_list()) | set(study.test_seed_list())) & set(test_seeds(spec))
    if shared:
        raise ValueError(
            f"tuning: seed = {study.seed}: its seeds {sorted(shared)} are among the benchmark's test "
            "seeds; the training seeds must be disjoint from them"
        )


def study_seed(entries: tuple[SuiteScenario, ...]) -> int | None:
    """The seed a group's study draws its first entry's drawn fields from: the first training seed's."""
    return run_seed(TUNE_SEED, 0, 0) if entries[0].drawn else None


def study_draws(entries: tuple[SuiteScenario, ...]) -> dict[str, float]:
    """The drawn fields' values a group's study runs at (``tuning.drawn``; none without drawn fields)."""
    seed = study_seed(entries)
    return {} if seed is None else entries[0].draws(seed)


def study_spec(spec: BenchmarkSpec, entries: tuple[SuiteScenario, ...], protocol: TuningProtocol) -> TuneSpec:
    """The study of one group: every label of ``spec`` on the group's first entry, checked.

    The entry's drawn fields at the values of the first training seed (never a test seed's;
    :func:`study_draws`, stored as ``tuning.drawn``).
    """
    first = entries[0]
    seed = study_seed(entries)
    scenario = first.scenario(protocol.duration, spec.entry_base(first), seed)
    study = TuneSpec(
        labels=spec.labels,
        trials=protocol.trials,
        train_seeds=protocol.train_seeds,
        test_seeds=TEST_SEEDS,
        seed=TUNE_SEED,
        scenario=scenario,
        observer_gain=spec.observer_gain(first),
    )
    check_disjoint(study, spec)
    return study


def tune_suite(
    spec: BenchmarkSpec,
    protocol: TuningProtocol,
    progress: Callable[[int, int], None] | None = None,
    client: Any = None,
) -> dict[str, Any]:
    """Run every group's study (:func:`groups`); the record ``benchmark.json`` stores as ``tuning``.

    ``client``: a Dask client (:func:`uvms.sweeps.runner.dask_client`) that runs every batch of
    trials (the same trial values, bit for bit, as without).

    ``{"suite_version", "protocol": TuningProtocol.to_dict(), "labels", "scenarios": {entry: group},
    "drawn": {group: {field: value}}, "studies": {group: tune.json's content}, "wall_s": s, "from":
    null}`` (``drawn``: the drawn fields' values each study ran at, :func:`study_draws`; ``from``:
    the ``--tuned`` directory a later run reused it from). Every study is built (and checked:
    the seeds disjoint, the gains valid) before the first trial. A study whose labels all missed
    the budget keeps each one's best achieved (its ``budget.met_by`` is empty).
    """
    if spec.suite_version not in OWN_MACHINES:
        raise ValueError(
            f"tune: suite {spec.suite_version} runs on one machine; tune it with `uvms tune` and give "
            "--tuned (suite 2 tunes each of its machines itself)"
        )
    start = time.perf_counter()
    found = groups(spec)
    studies = {key: study_spec(spec, entries, protocol) for key, entries in found.items()}
    total = sum(s.trials * len(s.labels) for s in studies.values())
    results: dict[str, Any] = {}
    done = 0
    for key, study in studies.items():

        def report(finished: int, _total: int, before: int = done) -> None:
            if progress is not None:
                progress(before + finished, total)

        try:
            results[key] = run_tune(study, None, progress=report, client=client)
        except BudgetUnmet as exc:
            results[key] = exc.result
        done += study.trials * len(study.labels)
    return {
        "suite_version": spec.suite_version,
        "protocol": protocol.to_dict(),
        "labels": list(spec.labels),
        "scenarios": {entry.name: key for key, entries in found.items() for entry in entries},
        "drawn": {key: study_draws(entries) for key, entries in found.items()},
        "studies": json_safe(results),  # benchmark.json is strict JSON
        "wall_s": time.perf_counter() - start,
        "from": None,
    }


def read_tuning(directory: str | Path, suite_version: str) -> dict[str, Any]:
    """The tuning record of the benchmark result in ``directory`` (its ``benchmark.json``), checked.

    Raises
    ------
    ValueError
        One line naming ``--tuned``: no result there, a result of another suite version, a result
        without tuned gains.
    """
    where = f"--tuned {directory}"
    path = Path(directory) / "benchmark.json"
    if not path.is_file() and (Path(directory) / "tune.json").is_file():
        raise ValueError(
            f"{where}: a `uvms tune` result, of one machine's gains; suite {suite_version}'s scenarios run "
            f"on machines and tasks of their own: give an earlier `uvms benchmark --suite {suite_version} "
            "--tune` result's directory"
        )
    if not path.is_file():
        raise ValueError(
            f"{where}: no benchmark.json there; suite {suite_version} reuses the tuned gains of an earlier "
            f"`uvms benchmark --suite {suite_version} --tune --out DIR`"
        )
    try:
        doc = load(path)
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None
    theirs = doc.get("suite_version")
    if theirs != suite_version:
        raise ValueError(
            f"{where}: suite_version = {theirs!r}: this run is suite {suite_version!r}, and gains tuned on "
            f"one suite's scenarios are not another's; tune with `--suite {suite_version} --tune`"
        )
    record = doc.get("tuning")
    if not isinstance(record, dict) or not isinstance(record.get("studies"), dict):
        raise ValueError(
            f"{where}: {path} holds no tuned gains (tuning = {record!r}); run it with --tune to store them"
        )
    return record


def apply_tuning(spec: BenchmarkSpec, record: dict[str, Any], where: str | None = None) -> BenchmarkSpec:
    """``spec`` with each entry's tuned gains from ``record`` (:func:`tune_suite`'s), every one checked.

    ``where`` names the record's source (``--tuned DIR``; None: tuned in this run). Each entry's
    group must have been tuned on the entry's machine and task (:func:`~uvms.tune.result.check_machine`)
    and the benchmark's observer form; the labels of ``spec`` the record lacks run at default gains.
    """
    name = where or "tuning"
    scenarios = record.get("scenarios")
    studies = record.get("studies")
    if not isinstance(scenarios, dict) or not isinstance(studies, dict):
        raise ValueError(f"{name}: tuning = {record!r}: must have scenarios and studies")
    by_entry: dict[str, dict[str, Tuned]] = {}
    for entry in spec.scenarios:
        key = scenarios.get(entry.name)
        study = studies.get(key) if isinstance(key, str) else None
        if not isinstance(study, dict):
            raise ValueError(
                f"{name}: tuning.scenarios.{entry.name} = {key!r}: no tuned study of that scenario"
            )
        machine = spec.machine(entry)
        check_machine(
            f"{name}: tuning.studies.{key}",
            study,
            machine,
            f"{entry.name} runs {machine_text(machine)}; tune with --tune",
        )
        found = tuned_of(f"{name}: tuning.studies.{key}", study, spec.observer_gain(entry))
        by_entry[entry.name] = {label: t for label, t in found.items() if label in spec.labels}
    if not any(by_entry.values()):
        raise ValueError(
            f"{name}: holds tuned gains of {', '.join(record.get('labels') or []) or 'no label'}, none of "
            f"the labels to run ({', '.join(spec.labels)}); give --labels among them, or tune with --tune"
        )
    return dataclasses.replace(
        spec,
        tuned_by_scenario=by_entry,
        tuning={**record, "from": where},
        tuned_from=where or "--tune",
    )
