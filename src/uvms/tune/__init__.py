"""Tuning on equal terms: every label's gains searched the same way, under the same effort budget.

    import uvms
    result = uvms.tune(["csmc", "nftsmc+do"], trials=30, train_seeds=3, test_seeds=3, out="tune-out")
    result["labels"]["csmc"]["gains"], result["labels"]["csmc"]["test_rms"]

For each label, the same optimizer (Optuna's TPE, seeded) runs the same number of trials
(:mod:`uvms.tune.study`); each trial runs the label with its gains on the training seeds
(:func:`uvms.tune.measure.evaluate`: the one loop's batch on every core, for the paper's scenario
or a general one of any machine, ``scenario=uvms.scenario.spatial()``) and is scored by its mean
RMS tracking error, subject to the effort budget (:mod:`uvms.tune.budget`). The best feasible
trial's gains are then run on held-out test seeds the search never saw (:mod:`uvms.tune.spec`),
beside the base (rule-based, default) gains on the same seeds: the "fair Table 1". The study is
stored in ``out`` (:mod:`uvms.tune.store`), resumes without repeating a finished trial, and gives
the same gains for the same seed and number of trials. The search space is
:mod:`uvms.tune.space`; the outcome, ``tune.json``, is :mod:`uvms.tune.result`.
"""

from __future__ import annotations

import sys
import time
import types
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from optuna.storages import InMemoryStorage, JournalStorage
from optuna.storages.journal import JournalFileBackend

from uvms.observers import DOGains
from uvms.scenario import GeneralScenario, Scenario, paper
from uvms.tune.budget import BUDGET_METRICS, DEFAULT_REFERENCE, Budget
from uvms.tune.machine import general_scenario
from uvms.tune.measure import Measures, Trial, evaluate
from uvms.tune.result import check_machine, label_result, load_tune, objective
from uvms.tune.space import FACTOR, parse_range
from uvms.tune.spec import TuneSpec, machine_of
from uvms.tune.store import TUNE_FILE, TuneError, TuneStore
from uvms.tune.study import Progress, best_trial, feasible, run_studies
from uvms.versions import versions

__all__ = [
    "BUDGET_METRICS",
    "DEFAULT_REFERENCE",
    "FACTOR",
    "TUNE_FILE",
    "Budget",
    "BudgetUnmet",
    "TuneError",
    "TuneSpec",
    "check_machine",
    "load_tune",
    "machine_of",
    "parse_range",
    "run_tune",
    "tune",
]


class BudgetUnmet(TuneError):
    """No label found gains within the budget; :attr:`result` holds the outcome (the best achieved)."""

    def __init__(self, message: str, result: dict[str, Any]) -> None:
        super().__init__(message)
        self.result = result


def tune(
    labels: Sequence[str],
    *,
    trials: int,
    train_seeds: int = 3,
    test_seeds: int = 3,
    seed: int = 0,
    duration: float = 50.0,
    scenario: Scenario | GeneralScenario | None = None,
    gains: Mapping[str, Any] | None = None,
    observer: DOGains | Sequence[float] | None = None,
    observer_gain: str | None = None,
    observer_settings: Mapping[str, Mapping[str, Any]] | None = None,
    ranges: Mapping[str, tuple[float, float]] | None = None,
    max_control_energy: float | None = None,
    max_hf_share: float | None = None,
    max_thrust_energy: float | None = None,
    budget_from: str | None = DEFAULT_REFERENCE,
    out: str | Path | None = None,
    resume: bool = False,
    progress: Progress | None = None,
) -> dict[str, Any]:
    """Tune every label's gains on equal terms; the outcome (the content of ``tune.json``).

    ``scenario`` (default :func:`uvms.scenario.paper` with zero-mean noise; or a general one, e.g.
    :func:`uvms.scenario.spatial`, any machine) runs for ``duration`` seconds; ``gains`` (by
    controller key) and ``observer`` are the base gains (default: the dataclasses' defaults, the
    rule-based gains of today; on a general scenario its defaults, :class:`TuneSpec` says the
    forms), ``observer_gain`` a general observer's form, ``observer_settings`` the other observers'
    base settings by key and name (``{"eso": {"omega": 15.0}}``). The budget limits are
    ``max_control_energy``, ``max_hf_share`` and ``max_thrust_energy`` (a machine with thrusters),
    and for those not given the mean effort of
    ``budget_from`` at its base gains on the training seeds (``None``: no limit).
    See :func:`run_tune`.
    """
    base = general_scenario(paper() if scenario is None else scenario)
    spec = TuneSpec(
        labels=tuple(labels),
        trials=trials,
        train_seeds=train_seeds,
        test_seeds=test_seeds,
        seed=seed,
        scenario=base.replace(duration=duration),
        gains=dict(gains or {}),
        observer=observer,
        observer_gain=observer_gain,
        observer_settings=dict(observer_settings or {}),
        ranges=dict(ranges or {}),
        budget=Budget(max_control_energy, max_hf_share, budget_from, max_thrust_energy),
    )
    return run_tune(spec, out, resume=resume, progress=progress)


def run_tune(
    spec: TuneSpec,
    out: str | Path | None = None,
    *,
    resume: bool = False,
    progress: Progress | None = None,
    locked: bool = False,
    notice: Callable[[str], None] | None = None,
    client: Any = None,
) -> dict[str, Any]:
    """Run the study ``spec`` (in ``out``, locked, if given) and return its outcome.

    ``client``: a Dask client (:func:`uvms.sweeps.runner.dask_client`) that runs every batch of
    trials (:func:`uvms.tune.measure.evaluate`); the outcome is the same bit for bit as here.

    ``locked``: the caller holds ``out``'s lock already (``uvms tune --force`` writes a new study
    beside the old one under the old folder's lock), so the study does not take it again.

    Everything is checked before the first trial: the specification (on construction) and the
    folder (:meth:`TuneStore.check`). After the search, a budget that no label met raises
    :class:`BudgetUnmet` (naming each limit and the best each label achieved); ``tune.json`` is
    written first. Ctrl-C stops within about a second (``KeyboardInterrupt``); the finished trials
    are kept and ``resume`` goes on. ``notice(message)`` hears what the store did on its own (a
    damaged journal moved aside: :class:`~uvms.tune.store.TuneNotice` warnings without it).
    """
    t0 = time.perf_counter()
    store = None if out is None else TuneStore(out, notice)
    lock = None if store is None or locked else store.lock()
    try:
        if store is not None:
            store.check(spec, resume)
            store.begin(spec)
        storage = (
            InMemoryStorage() if store is None else JournalStorage(JournalFileBackend(str(store.journal)))
        )
        limits = _limits(spec, client)
        checkpoint = None if store is None else (lambda: store.checkpoint(spec))
        try:
            studies = run_studies(spec, storage, limits, progress, checkpoint, client)
        finally:
            if store is not None:
                store.checkpoint(spec)  # interrupted too: the trials finished up to then
        result = _outcome(spec, studies, limits, client)
        result["wall_s"] = time.perf_counter() - t0
        if store is not None:
            store.write_result(result, spec)
    finally:
        if lock is not None:
            lock.release()
    _check_met(result)
    return result


def _limits(spec: TuneSpec, client: Any = None) -> dict[str, float]:
    """The budget's limits: the user's, and the reference label's mean effort at its base gains."""
    budget = spec.budget
    metrics = spec.budget_metrics()
    reference = None
    if budget.needs_reference(metrics):
        assert budget.reference is not None
        ref = budget.reference
        space = spec.spaces.get(ref)
        if space is None:  # a reference that is not tuned: its base gains from the same defaults
            space = TuneSpec(
                labels=(ref,),
                trials=1,
                scenario=spec.scenario,
                gains=spec.gains,
                observer=spec.observer,
                observer_gain=spec.observer_gain,
                observer_settings=spec.observer_settings,
            ).spaces[ref]
        (m,) = evaluate(
            spec.scenario, [Trial(ref, space.gains, space.observer_gains)], spec.train_seed_list(), client
        )
        reference = m.effort(metrics)
    return budget.limits(reference, metrics)


def _outcome(
    spec: TuneSpec, studies: dict[str, Any], limits: dict[str, float], client: Any = None
) -> dict[str, Any]:
    """Pick each label's best trial, run it and the base gains on the test seeds: ``tune.json``."""
    best = {label: best_trial(trials) for label, trials in studies.items()}
    runs = []
    for label in spec.labels:
        space = spec.spaces[label]
        runs.append(Trial(label, *space.gains_at(best[label].params)))
        runs.append(Trial(label, space.gains, space.observer_gains))
    measured: list[Measures] = evaluate(spec.scenario, runs, spec.test_seed_list(), client)
    labels = {
        label: label_result(
            spec.spaces[label],
            studies[label],
            best[label],
            measured[2 * i],
            measured[2 * i + 1],
            limits,
            feasible,
        )
        for i, label in enumerate(spec.labels)
    }
    given = spec.budget.given(spec.budget_metrics())
    machine = spec.machine()
    return {
        "plant": machine,
        **({"observer_gain": spec.observer_gain} if spec.observer_gain is not None else {}),
        "labels": labels,
        "budget": {
            "limits": limits,
            "reference": spec.budget.reference
            if spec.budget.needs_reference(spec.budget_metrics())
            else None,
            "from_reference": [m for m in limits if m not in given],
            "met_by": [label for label in spec.labels if feasible(best[label])],
        },
        "objective": objective(machine["task_dim"]),
        "seed": spec.seed,
        "trials": spec.trials,
        "train_seeds": spec.train_seed_list(),
        "test_seeds": spec.test_seed_list(),
        "duration": spec.scenario.duration,
        "ranges": {label: {r.param: [r.low, r.high] for r in s.ranges} for label, s in spec.spaces.items()},
        "versions": versions(),
    }


def _text(value: Any) -> str:
    return "not finite" if value is None else f"{value:.6g}"


def _check_met(result: dict[str, Any]) -> None:
    """Raise :class:`BudgetUnmet` if no label found a feasible trial."""
    budget = result["budget"]
    if budget["met_by"] or not budget["limits"]:
        return
    limits = ", ".join(f"{m} <= {v:.6g}" for m, v in budget["limits"].items())
    chosen = {label: r["trials"][r["trial"]] for label, r in result["labels"].items()}
    best = "; ".join(
        f"{label}: "
        + ", ".join(f"{m} {_text(t[m])}" for m in budget["limits"])
        + (f" ({t['diverged']} training runs diverged)" if t["diverged"] else "")
        for label, t in chosen.items()
    )
    raise BudgetUnmet(
        f"budget ({limits}): no label met it on the training seeds at any gain tried; best achieved: {best}",
        result,
    )


class _CallableModule(types.ModuleType):
    """``uvms.tune`` is this package and, called, the function :func:`tune`.

    Importing ``uvms.tune`` makes the package an attribute of ``uvms`` under the name of the function
    the package's face exports; a callable module keeps ``uvms.tune(...)`` working either way.
    """

    def __call__(self, *args: Any, **kwargs: Any) -> dict[str, Any]:
        return tune(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
