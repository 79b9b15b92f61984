"""What a set of gains achieves over a set of seeds: the means a study optimises and reports.

Every trial runs on the one closed loop, whatever the machine: :func:`general_run` makes each
trial a run of the general loop (:class:`~uvms.simulation.general.GeneralRun`; the paper's study
is one of its general scenario, ``paper-planar``, :class:`~uvms.tune.spec.TuneSpec`),
:func:`outcomes` runs them all in one batch on every core
(:func:`uvms.simulation.batch.run_records`) and reads each through the one reader of a run's
records (:func:`~uvms.simulation.general.run_result`), and :func:`Outcome.of` measures each by
one rule, from the run's own :meth:`~uvms.simulation.general.Result.measures`:

- ``rms`` [m], the RMS of the norm of the true task position error,
  ``sqrt(rms_x² + rms_y² (+ rms_z²))`` over the task's position axes (a pose task's orientation
  rows are left out), so that no axis can be traded away unseen; ``rms_z`` where the task has a
  third position axis;
- ``control_energy`` ∫‖τ‖² dt [N² s] and ``hf_share`` [-] (:mod:`uvms.metrics`), measured by
  every run;
- ``chattering`` [N/s; N m/s], the total variation of the commanded τ per second of run,
  ``Σ_i TV(τ_i) / T``, the run's own (:attr:`uvms.metrics.Metrics.chattering`);
- ``thrust_energy`` ∫ Σ T_i² dt [N² s] and ``saturation_share`` [-] where the machine has
  thrusters (None elsewhere).

Over several seeds each measure is the **mean** over the runs that completed; diverged runs are
counted (``diverged``), and their partial measures left out (all of them are used only if every
run diverged).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

from uvms.controllers import quiet_gains
from uvms.scenario import GeneralScenario
from uvms.simulation import kernel as SK
from uvms.simulation.batch import run_records
from uvms.simulation.general import GeneralRun, resolve_general, run_result
from uvms.simulation.result import Result
from uvms.tune.budget import BUDGET_METRICS

__all__ = [
    "MEANS",
    "OPTIONAL_MEANS",
    "Batch",
    "Measures",
    "Outcome",
    "Trial",
    "batch_chunk",
    "evaluate",
    "general_run",
    "outcomes",
]

MEANS = ("rms", "rms_x", "rms_y", "control_energy", "hf_share", "chattering")
"""The measures every run has, averaged over seeds (``hf_share`` is NaN for a run without τ)."""
OPTIONAL_MEANS = ("rms_z", "thrust_energy", "saturation_share")
"""The measures of a task with a third position axis (``rms_z``) and of a machine with thrusters."""


@dataclass(frozen=True)
class Outcome:
    """What one run of a study gave: its measures (:data:`MEANS`, :data:`OPTIONAL_MEANS`) and status."""

    measures: dict[str, float]
    completed: bool
    """False if the run diverged (its measures then cover the part it ran, up to ``t_end``)."""
    t_end: float
    """Time the run reached [s]."""

    @classmethod
    def of(cls, result: Result) -> Outcome:
        """The measures of one run, from its own :meth:`~uvms.simulation.general.Result.measures`."""
        measures = result.measures()
        sc = result.run.scenario  # the one the loop ran (a paper run's, converted)
        axes = [measures[f"rms_{a}"] for a in ("x", "y", "z")[: min(sc.task_dim, 3)]]
        row = {
            "rms": math.hypot(*axes),
            "rms_x": axes[0],
            "rms_y": axes[1],
            "control_energy": measures["control_energy"],
            "hf_share": measures["hf_share"],
            "chattering": measures["chattering"],
        }
        if len(axes) > 2:
            row["rms_z"] = axes[2]
        if sc.actuation == "thrusters":
            row["thrust_energy"] = measures["thrust_energy"]
            row["saturation_share"] = measures["saturation_share"]
        return cls(row, result.completed, result.t_end)


def outcomes(runs: Sequence[GeneralRun], threads: int = 0) -> list[Outcome]:
    """General runs in one batch on every core (:func:`~uvms.simulation.batch.run_records`); their outcomes.

    No log is kept (one row a run): a run's measures are its accumulators', the very ones
    :func:`~uvms.simulation.general.simulate_general` gives it alone. Ctrl-C stops the batch within
    about a second and raises ``KeyboardInterrupt``; nothing of an interrupted batch is returned.
    """
    if not runs:
        return []
    every = [run.scenario.control_samples() for run in runs]
    rec = run_records(runs, keep_logs=False, log_every=every, threads=threads)
    if rec.inputs is None or (rec.status == SK.STATUS["interrupted"]).any():
        raise KeyboardInterrupt
    config = rec.inputs.config
    return [
        Outcome.of(run_result(run, config[i : i + 1], rec.logs[i], rec.out[i : i + 1]))
        for i, run in enumerate(runs)
    ]


@dataclass(frozen=True)
class Measures:
    """Means over seeds of one set of gains (units: m, N² s, -, N/s; N and N m on a general machine)."""

    rms: float
    rms_x: float
    rms_y: float
    control_energy: float
    hf_share: float
    chattering: float
    runs: int
    diverged: int
    rms_z: float | None = None
    thrust_energy: float | None = None
    saturation_share: float | None = None

    @classmethod
    def of(cls, runs: Sequence[Outcome]) -> Measures:
        """The means of the outcomes ``runs`` (see the module's docstring)."""
        kept = [o for o in runs if o.completed] or list(runs)
        rows = [o.measures for o in kept]
        names = [n for n in (*MEANS, *OPTIONAL_MEANS) if n in rows[0]]
        means = {name: math.fsum(r[name] for r in rows) / len(rows) for name in names}
        return cls(**means, runs=len(runs), diverged=sum(not o.completed for o in runs))

    def effort(self, metrics: Sequence[str] = BUDGET_METRICS) -> dict[str, float]:
        """The budget's metrics (:func:`~uvms.tune.budget.budget_metrics` of the scenario)."""
        return {m: getattr(self, m) for m in metrics}

    def to_dict(self) -> dict[str, Any]:
        """Plain form (the optional measures only where they exist)."""
        return {k: v for k, v in asdict(self).items() if not (v is None and k in OPTIONAL_MEANS)}


@dataclass(frozen=True)
class Trial:
    """One set of gains of one label to run over ``seeds``.

    A mapping of gain names to values (one per task axis for a per-axis gain) and the observer's
    settings by name (``{"Gamma": one per axis, "form": the gain's form}``, ``{"omega": one per
    axis}``; or None).
    """

    label: str
    gains: Any
    observer_gains: Any


def general_run(scenario: GeneralScenario, trial: Trial, seed: int) -> GeneralRun:
    """``trial`` on ``seed`` as a run of the one loop (:func:`~uvms.simulation.general.resolve_general`)."""
    obs = trial.observer_gains
    return resolve_general(scenario, trial.label, seed=seed, gains=trial.gains, observer_gains=obs)


def evaluate(
    scenario: GeneralScenario,
    trials: Sequence[Trial],
    seeds: Sequence[int],
    client: Any = None,
) -> list[Measures]:
    """Run every trial on every seed in one batch; the measures of each trial.

    The one place a study runs anything, on any machine (the module's docstring). The gains a
    search tries may warn (a switching gain below the disturbance): those warnings are the
    search's business and are not shown. ``client``: a Dask client
    (:func:`uvms.sweeps.runner.dask_client`): the batch runs there instead, in chunks of runs
    (:func:`batch_chunk`, watched as a sweep's are, :func:`uvms.sweeps.cluster.run_on_dask`), each
    run the very one it is here (its own seed), so the measures are the same bit for bit.
    """
    payload = (scenario, tuple(trials), tuple(seeds))
    n_runs = len(trials) * len(seeds)
    done = batch_chunk(payload, 0, n_runs, 0) if client is None else _on_dask(client, payload, n_runs)
    n = len(seeds)
    return [Measures.of(done[i * n : (i + 1) * n]) for i in range(len(trials))]


Batch = tuple[GeneralScenario, tuple[Trial, ...], tuple[int, ...]]
"""A study's batch as a chunk's task takes it: the scenario, the trials, the seeds (run ``i`` is trial
``i // len(seeds)`` on seed ``i % len(seeds)``)."""


def batch_chunk(payload: Batch, start: int, stop: int, threads: int = 0) -> list[Outcome]:
    """Runs ``start`` to ``stop − 1`` of a batch (:data:`Batch`): their outcomes, in one batch.

    What :func:`evaluate` runs here and a Dask worker runs for a chunk (a module-level function,
    sent by name; ``threads`` > 0 sets the batch kernel's threads, as a sweep's chunk does).
    """
    scenario, trials, seeds = payload
    n = len(seeds)
    with quiet_gains():
        runs = [general_run(scenario, trials[i // n], seeds[i % n]) for i in range(start, stop)]
        return outcomes(runs, threads)


def _on_dask(client: Any, payload: Batch, n_runs: int) -> list[Outcome]:
    """The outcomes of a batch's runs, computed on ``client``'s cluster in chunks, in run order."""
    from uvms.sweeps.cluster import run_on_dask
    from uvms.sweeps.runner import WORKER_TIMEOUT, SweepNotice, dask_chunk_size

    if not n_runs:
        return []
    size = dask_chunk_size(client, n_runs, n_runs)
    pending = [(a, min(a + size, n_runs)) for a in range(0, n_runs, size)]
    found: dict[int, list[Outcome]] = {}

    def finished(start: int, _stop: int, got: list[Outcome]) -> None:
        found[start] = got

    def notice(message: str) -> None:
        warnings.warn(message, SweepNotice, stacklevel=2)

    run_on_dask(client, payload, pending, finished, WORKER_TIMEOUT, notice, task=batch_chunk)
    return [outcome for start in sorted(found) for outcome in found[start]]
