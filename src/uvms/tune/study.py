"""The search: one Optuna study per label, the same sampler and the same number of trials for each.

Each label's study minimises the mean tracking RMS over the training seeds
(:class:`~uvms.tune.measure.Measures`) with Optuna's TPE sampler (its defaults: 10 random start-up
trials, then the tree-structured Parzen estimator), under constraints (``Trial.set_constraint``; a
trial is feasible when every value is ≤ 0):

- for each budget metric, ``mean / limit − 1`` (:func:`~uvms.tune.budget.excess`);
- ``diverged``: the number of training runs that diverged.

Trial 0 of every study is the label's base gains, so the tuned gains are never worse on the
training seeds than today's unless today's break the budget. Trials advance in step: trial ``n`` of
every label is asked, the lot runs as one batch on every core, then each is told its result. The
sampler of each trial is seeded from the study's seed, the label and the trial number
(:meth:`~uvms.tune.spec.TuneSpec.sampler_seed`), and TPE reads everything else from the stored
trials, so an interrupted study, resumed, asks the very gains it would have asked without the
interruption. A trial that was asked but not told when the study stopped is run again with its
gains (those stored, and any the interrupt left unrecorded drawn as its ask drew them,
:func:`_asked`); a finished trial is never run again.
"""

from __future__ import annotations

import math
import signal
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import optuna
from optuna.distributions import FloatDistribution
from optuna.storages import BaseStorage
from optuna.trial import FrozenTrial, TrialState

from uvms.tune.budget import excess
from uvms.tune.measure import Measures, Trial, evaluate
from uvms.tune.spec import TuneSpec

__all__ = ["Progress", "best_trial", "feasible", "run_studies", "violation"]

Progress = Callable[[int, int], None]
"""``progress(done, total)``: trials finished (over every label, resumed ones included) of all."""

DIVERGED = "diverged"
"""The constraint that counts diverged training runs."""

WORST = 1e3
"""The objective [m] of a trial whose RMS is not finite (every run diverged early)."""


def _study(spec: TuneSpec, storage: BaseStorage | str, label: str) -> optuna.Study:
    study = optuna.create_study(storage=storage, study_name=label, direction="minimize", load_if_exists=True)
    if not study.get_trials(deepcopy=False):
        study.enqueue_trial(spec.spaces[label].base_params())
    return study


def _distributions(spec: TuneSpec, label: str) -> dict[str, Any]:
    return {r.param: FloatDistribution(r.low, r.high, log=True) for r in spec.spaces[label].ranges}


def run_studies(
    spec: TuneSpec,
    storage: BaseStorage | str,
    limits: dict[str, float],
    progress: Progress | None = None,
    checkpoint: Callable[[], None] | None = None,
    client: Any = None,
) -> dict[str, list[FrozenTrial]]:
    """Run each label's study up to ``spec.trials`` trials; every label's finished trials, in order.

    ``checkpoint()`` is called after each round of trials is told (the store records its journal).
    ``client``: a Dask client that runs each round's batch (:func:`~uvms.tune.measure.evaluate`).
    """
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    studies = {label: _study(spec, storage, label) for label in spec.labels}
    seeds = spec.train_seed_list()
    total = spec.trials * len(spec.labels)

    def finished() -> int:
        return sum(
            sum(t.state.is_finished() and t.number < spec.trials for t in s.get_trials(deepcopy=False))
            for s in studies.values()
        )

    if progress is not None:
        progress(finished(), total)
    for number in range(spec.trials):
        asked: list[tuple[str, optuna.Trial]] = []
        for label, study in studies.items():
            stored = study.get_trials(deepcopy=False)
            if number < len(stored) and stored[number].state.is_finished():
                continue
            with _ctrl_c_held():  # the journal gets the trial and its gains whole
                if number < len(stored) and stored[number].state == TrialState.RUNNING:
                    trial = _asked(study, stored[number], spec, label, number)  # asked before an interrupt
                else:  # a new trial, or the waiting first one (the base gains)
                    study.sampler = optuna.samplers.TPESampler(seed=spec.sampler_seed(label, number))
                    trial = study.ask(_distributions(spec, label))
            asked.append((label, trial))
        if not asked:
            continue
        trials = [Trial(label, *spec.spaces[label].gains_at(t.params)) for label, t in asked]
        measured = evaluate(spec.scenario, trials, seeds, client)
        for (label, trial), m in zip(asked, measured, strict=True):
            with _ctrl_c_held():
                _tell(studies[label], trial, m, limits)
        if checkpoint is not None:
            checkpoint()
        if progress is not None:
            progress(finished(), total)
    return {
        label: [t for t in study.get_trials(deepcopy=True) if t.number < spec.trials]
        for label, study in studies.items()
    }


@contextmanager
def _ctrl_c_held() -> Iterator[None]:
    """Hold a Ctrl-C back while Optuna writes the journal, and raise it once the write is whole.

    Raised inside, ``KeyboardInterrupt`` cut Optuna's records short: a trial without its gains, or
    its journal's rename-based file lock half taken (``error: study.journal.lock….rename: No such
    file or directory``, the fault suite's tune case). Outside the main thread (where no signal
    arrives), or with SIGINT ignored, it holds nothing.
    """
    previous = signal.getsignal(signal.SIGINT)
    if threading.current_thread() is not threading.main_thread() or previous in (None, signal.SIG_IGN):
        yield  # no Ctrl-C reaches this thread, or none is taken at all
        return
    caught: list[int] = []
    signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        if caught:
            raise KeyboardInterrupt


def _asked(study: optuna.Study, stored: FrozenTrial, spec: TuneSpec, label: str, number: int) -> optuna.Trial:
    """Trial ``number`` of ``label``, asked before an interrupt and not told, with all its gains.

    A Ctrl-C can land between Optuna's record of the new trial and the records of its parameters:
    the journal then holds the trial RUNNING with some of its parameters or none (``KeyError`` on
    resume, before). The missing ones are drawn as its ask drew them: the sampler seeded as for
    that ask, the parameters in the same order, and for each one stored its draw made again and
    set aside, so the resumed study asks the very gains of the uninterrupted one.
    """
    distributions = _distributions(spec, label)
    if set(stored.params) >= set(distributions):
        return optuna.Trial(study, stored._trial_id)
    study.sampler = optuna.samplers.TPESampler(seed=spec.sampler_seed(label, number))
    trial = optuna.Trial(study, stored._trial_id)
    for name, distribution in distributions.items():
        if name in stored.params:  # drawn before the interrupt: draw it again to keep the order
            study.sampler.sample_independent(study, stored, name, distribution)
        trial.suggest_float(name, distribution.low, distribution.high, log=distribution.log)
    return trial


def _tell(study: optuna.Study, trial: optuna.Trial, m: Measures, limits: dict[str, float]) -> None:
    for name, value in m.to_dict().items():
        trial.set_user_attr(name, value if not isinstance(value, float) or math.isfinite(value) else None)
    for metric, value in excess(m.effort(), limits).items():
        trial.set_constraint(metric, value)
    trial.set_constraint(DIVERGED, float(m.diverged))
    study.tell(trial, m.rms if math.isfinite(m.rms) else WORST)


def violation(trial: FrozenTrial) -> float:
    """The sum of a trial's constraint values above 0 (0: feasible)."""
    return math.fsum(max(0.0, v) for v in trial.constraints.values())


def feasible(trial: FrozenTrial) -> bool:
    """Whether a finished trial met every constraint."""
    return trial.state == TrialState.COMPLETE and all(v <= 0.0 for v in trial.constraints.values())


def best_trial(trials: list[FrozenTrial]) -> FrozenTrial:
    """The feasible trial of least objective (the first of equals); with none, the least violation."""
    done = [t for t in trials if t.state == TrialState.COMPLETE]
    if not done:
        raise ValueError("no trial finished")
    ok = [t for t in done if feasible(t)]
    if ok:
        return min(ok, key=lambda t: (t.value, t.number))
    return min(done, key=lambda t: (violation(t), t.value, t.number))
