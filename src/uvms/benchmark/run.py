"""Running the benchmark: every scenario of the suite × label × gains × seed, through the sweeps.

Each scenario is one sweep (:func:`uvms.sweeps.runner.run_sweep`, the one loop's batch on every
core) of all the labels at their default gains on the suite's base (the paper's general scenario
for suite 1, :func:`uvms.scenario.spatial` or a scenario file's for a general suite), and one more
per label with tuned gains: one plan for every suite (:func:`plan`). The runs' seeds derive from
:data:`~uvms.benchmark.suite.BASE_SEED` as a sweep's do, so every label and every scenario sees
the same model errors and noise for a seed index. Each row of the result is one scenario × label
× gains: the median over the completed seeds of every metric the machine has
(:func:`machine_metrics`, of :data:`METRICS`; ``benchmark.json`` lists them under ``metrics``) and
its 5-95 % band (:func:`uvms.sweeps.summary.summarise`: diverged runs left out and counted).
"""

from __future__ import annotations

import math
import os
import platform
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numba
import pandas as pd

from uvms import fields
from uvms._jit import _source_digest
from uvms.benchmark.suite import (
    BASE_SEED,
    OWN_MACHINES,
    VERSION,
    SuiteScenario,
    base_scenario,
    built_in_base,
    is_general,
    protocol,
    suite,
)
from uvms.benchmark.tuned import Tuned
from uvms.controllers import REGISTRY
from uvms.controllers.base import axis_values
from uvms.metrics import absent_measures
from uvms.observers import REGISTRY as OBSERVERS
from uvms.observers.do import machine_form
from uvms.scenario import GeneralScenario
from uvms.simulation.closed_loop import make_label, parse_label
from uvms.simulation.defaults import machine_defaults
from uvms.sweeps.runner import dask_chunk_size, run_sweep
from uvms.sweeps.spec import SweepSpec, seed_of
from uvms.sweeps.summary import BAND, summarise
from uvms.tune.machine import machine_of
from uvms.tune.space import flat_gains, general_bases
from uvms.versions import versions

__all__ = [
    "GENERAL_ROW_METRICS",
    "ROW_METRICS",
    "SCHEMA",
    "Benchmark",
    "BenchmarkSpec",
    "default_labels",
    "quick_labels",
    "registered_labels",
    "row_metrics",
    "run_benchmark",
]

SCHEMA = 2
"""The version of ``benchmark.json``'s layout (docs/benchmark.md). 2: every run's metrics are the one
:class:`uvms.metrics.Metrics`': a general suite's ``control_energy`` is the measured ∫‖τ‖² dt (was
``tau_rms² · t_end``) and its ``chattering`` is per second (was the total), a planar suite's ``rms``
is ``sqrt(∫ ‖e‖² dt / T)`` (was ``hypot(rms_x, rms_y)``, equal to rounding); a document of schema 1 is
refused in one line (its numbers are not these)."""

ROW_METRICS = (
    "rms",
    "rms_x",
    "rms_y",
    "iae_x",
    "iae_y",
    "control_energy",
    "peak_tau",
    "hf_share",
    "chattering",
)
"""The metrics of a row, each with its band, all :class:`uvms.metrics.Metrics`': ``rms``, the RMS of
the true error's norm ‖e‖ [m], ``chattering`` per second [N/s]."""

GENERAL_ROW_METRICS = (
    "rms",
    "rms_x",
    "rms_y",
    "rms_z",
    "control_energy",
    "thrust_energy",
    "saturation_share",
    "max_roll_pitch_deg",
    "chattering",
)
"""The metrics of a general suite's row (:class:`uvms.metrics.Metrics`'): ``rms`` of the position
error's norm [m] and per axis, ``control_energy`` ∫‖τ_applied‖² dt [N² s] (measured at every RK4
step, as a planar run's and a study's), ``thrust_energy`` ∫ Σ T_i² dt [N² s], ``saturation_share``
(time with a thruster at its limit) [-], ``max_roll_pitch_deg`` [deg] and ``chattering`` (total
variation of τ_cmd per second [N/s, N m/s]).
On a machine without thrusters or a free base the thrust and tilt metrics are the run's (0)."""


METRICS = (
    "rms",
    "rms_x",
    "rms_y",
    "rms_z",
    "e_max",
    "iae_x",
    "iae_y",
    "control_energy",
    "peak_tau",
    "hf_share",
    "thrust_energy",
    "saturation_share",
    "max_roll_pitch_deg",
    "max_posture_deviation_deg",
    "chattering",
)
"""Every metric a row may have, in the order of its columns (:data:`ROW_METRICS` and
:data:`GENERAL_ROW_METRICS`, the rows of older documents, are its parts)."""

OWN_ROW_METRICS = ("e_max", "max_posture_deviation_deg")
"""The metrics of :data:`METRICS` only the rows of a suite whose entries run on machines of their own
(suite 2) have: ``e_max``, the peak of the position error's norm ‖e_p‖ [m], and
``max_posture_deviation_deg``, the largest ``|q_j − posture_j|`` over the joints [deg]
(:class:`uvms.metrics.Metrics`). Suite 1's and ``spatial-1``'s rows stay as they were."""


def machine_metrics(scenario: GeneralScenario, own: bool = False) -> tuple[str, ...]:
    """The metrics of :data:`METRICS` that ``scenario``'s machine and task have.

    ``rms_z`` on a task with a z axis (not a planar one, m = 2), and the machine's measures as a
    sweep's row has them (:func:`uvms.metrics.absent_measures`: the thrust ones with
    thrusters, the tilt on a free base): suite 1's rows (the paper's machine) are :data:`ROW_METRICS`.
    :data:`OWN_ROW_METRICS` with ``own`` only (suite 2's rows).
    """
    drop = {
        *absent_measures(scenario),
        *(("rms_z",) if scenario.task_dim == 2 else ()),
        *(() if own else OWN_ROW_METRICS),
    }
    return tuple(m for m in METRICS if m not in drop)


def row_metrics(doc: Mapping[str, Any]) -> tuple[str, ...]:
    """The metrics of a document's rows: its ``metrics``, else (a planar suite's) :data:`ROW_METRICS`."""
    found = doc.get("metrics")
    return tuple(found) if isinstance(found, list) else ROW_METRICS


Progress = Callable[[int, int], None]
"""``progress(done, total)`` over all the benchmark's runs."""


def registered_labels() -> tuple[str, ...]:
    """Every label of the registered controllers and observers (``csmc``, ``csmc+do``, ...).

    The full benchmark's default (:func:`default_labels`): each registered controller
    (:data:`uvms.controllers.REGISTRY`, the shipped ones then the plug-ins) with each registered
    observer (:data:`uvms.observers.REGISTRY`, ``none`` first), C × O labels: 6 × 3 = 18 today.
    """
    return tuple(make_label(c, o) for c in REGISTRY for o in OBSERVERS)


QUICK_CONTROLLER = "nftsmc"
"""The controller every observer is shown on in ``--quick`` (the paper's: ``nftsmc+do`` is its proposal)."""


def quick_labels() -> tuple[str, ...]:
    """``--quick``'s default: every registered controller alone, and every registered observer on NFTSMC.

    Each controller and each observer runs at least once, C + O − 1 labels instead of C × O
    (8 instead of 18 today: ``csmc``, ``ntsmc``, ``nftsmc``, ``nftsmc+do``, ``nftsmc+eso``,
    ``ctc``, ``stsmc``, ``pid``), so a first look grows by one label per plug-in, not by one per
    observer. In the registry's order, the observers after :data:`QUICK_CONTROLLER`.
    """
    labels: list[str] = []
    for c in REGISTRY:
        observers = OBSERVERS if c == QUICK_CONTROLLER else ("none",)
        labels.extend(make_label(c, o) for o in observers)
    return tuple(labels)


def default_labels(quick: bool) -> tuple[str, ...]:
    """The labels a benchmark runs when given none: :func:`quick_labels` or :func:`registered_labels`.

    Read from the registries when asked, so a controller registered (or installed by its entry
    point) before is in both.
    """
    return quick_labels() if quick else registered_labels()


@dataclass(frozen=True)
class BenchmarkSpec:
    """What to run: the suite version, the labels, the seeds and duration, the tuned gains if any."""

    suite_version: str = VERSION
    labels: tuple[str, ...] = ()
    """The labels to run; empty (the default): :func:`default_labels` of :attr:`quick`."""
    seeds: int | None = None
    """Seeds per scenario and label; None: the suite's protocol's (:func:`~uvms.benchmark.suite.protocol`)."""
    duration: float | None = None
    """Simulated time of every run [s]; None: the suite's protocol's."""
    quick: bool = False
    tuned: Mapping[str, Tuned] = field(default_factory=dict)
    """Tuned gains by label; a label without an entry runs at its default gains only."""
    tuned_from: str | None = None
    """Where the tuned gains came from (the ``--tuned`` directory)."""
    tuned_by_scenario: Mapping[str, Mapping[str, Tuned]] = field(default_factory=dict)
    """Tuned gains per suite entry (by its name), then by label: a suite whose entries run on machines
    of their own (suite 2), tuned by :mod:`uvms.benchmark.tuning`; an entry without them, none."""
    tuning: Mapping[str, Any] | None = None
    """The tuning record the gains of :attr:`tuned_by_scenario` came from (``benchmark.json``'s
    ``tuning``, :func:`uvms.benchmark.tuning.tune_suite`), stored with the result."""
    base: Mapping[str, Any] | None = None
    """A general suite's base: a general sweep's ``config`` (``{"scenario": GeneralScenario.to_dict(),
    "gains": ..., "observer_gamma": ..., "observer_gain": ...}``, a scenario file's, any machine);
    None: the suite's own (:func:`~uvms.benchmark.suite.base_scenario`) and the machine's default
    gains. Refused for suite 1, the paper's condition."""

    def __post_init__(self) -> None:
        suite(self.suite_version)
        chosen = protocol(self.suite_version, self.quick)
        if self.seeds is None:
            object.__setattr__(self, "seeds", chosen.seeds)
        if self.duration is None:
            object.__setattr__(self, "duration", chosen.duration)
        if self.base is not None:
            if self.suite_version in OWN_MACHINES:
                raise ValueError(
                    f"base: suite {self.suite_version}'s scenarios run on their own machines (each names "
                    "its base); a base scenario is given to a general suite whose entries name none "
                    "(spatial-1)"
                )
            if not is_general(self.suite_version):
                raise ValueError(
                    f"base: suite {self.suite_version} is the paper's condition on its own scenario; a "
                    "base scenario is given to a general suite only"
                )
            if not isinstance(self.base, Mapping) or "scenario" not in self.base:
                raise ValueError(
                    "base: give a general sweep's config, {'scenario': GeneralScenario.to_dict(), ...}"
                )
        if self.tuned and self.suite_version in OWN_MACHINES:
            raise ValueError(
                f"tuned: suite {self.suite_version}'s scenarios run on machines and tasks of their own, and "
                "gains tuned on one machine or task are not another's; give them per scenario "
                "(tuned_by_scenario, uvms.benchmark.tuning)"
            )
        names = {entry.name for entry in self.scenarios}
        for name in self.tuned_by_scenario:
            if name not in names:
                raise ValueError(
                    f"tuned_by_scenario: {name!r}: not a scenario of suite {self.suite_version}; "
                    f"known: {', '.join(sorted(names))}"
                )
        labels = tuple(self.labels) or default_labels(self.quick)
        if len(set(labels)) != len(labels):
            raise ValueError(f"labels = {','.join(labels)!r}: give one or more distinct labels")
        for label in labels:
            try:
                parse_label(label)
            except ValueError as exc:
                raise ValueError(f"labels: {label!r}: {exc}") from None
        object.__setattr__(self, "labels", labels)
        if isinstance(self.seeds, bool) or not isinstance(self.seeds, int) or self.seeds < 1:
            raise ValueError(f"seeds = {self.seeds!r}: must be an integer >= 1")
        d = self.duration
        if isinstance(d, bool) or not isinstance(d, int | float) or not (0 < d < math.inf):
            raise ValueError(f"duration = {d!r}: must be a finite number of seconds > 0")

    @property
    def scenarios(self) -> tuple[SuiteScenario, ...]:
        """The suite's scenarios."""
        return suite(self.suite_version)

    @property
    def general(self) -> bool:
        """Whether the suite takes a base scenario (any machine): not suite 1, the paper's condition."""
        return is_general(self.suite_version)

    def base_scenario(self) -> GeneralScenario:
        """The base scenario: :attr:`base`'s, else the suite's own (:func:`.suite.base_scenario`)."""
        if self.base is None:
            return base_scenario(self.suite_version)
        scenario: GeneralScenario = fields.from_dict(GeneralScenario, self.base["scenario"], "base.scenario")
        return scenario

    def entry_base(self, entry: SuiteScenario) -> GeneralScenario:
        """The base of a suite entry: its own (:attr:`SuiteScenario.base`), else :meth:`base_scenario`."""
        return self.base_scenario() if entry.base is None else built_in_base(entry.base)

    def machine(self, entry: SuiteScenario | None = None) -> dict[str, Any]:
        """The machine the benchmark (or ``entry``) runs (:func:`uvms.tune.machine.machine_of`).

        The benchmark's is its base's; an entry's its own scenario's (suite 2's: their own).
        """
        return machine_of(self.base_scenario() if entry is None else self.entry_scenario(entry))

    def observer_gain(self, entry: SuiteScenario | None = None) -> str:
        """The observer form: the base's, else the machine's (the paper's diagonal Γ), else the task's.

        Of ``entry``'s scenario where given (a pose entry's task takes the scheduled form).
        """
        form = (self.base or {}).get("observer_gain")
        if form is not None:
            return str(form)
        scenario = self.base_scenario() if entry is None else self.entry_scenario(entry)
        return machine_form(machine_defaults(scenario.spec().name), scenario.task_dim)

    def entry_scenario(self, entry: SuiteScenario) -> GeneralScenario:
        """``entry``'s scenario on its base, the protocol's duration long.

        A drawn field at its value for seed index 0 (:func:`~uvms.sweeps.spec.seed_of` the base
        seed and 0), where it has one.
        """
        seed = seed_of(BASE_SEED, 0) if entry.drawn else None
        return entry.scenario(self.duration or 1.0, self.entry_base(entry), seed)

    def entry_metrics(self, entry: SuiteScenario) -> tuple[str, ...]:
        """The metrics ``entry``'s machine and task have (:func:`machine_metrics`).

        Suite 2's with :data:`OWN_ROW_METRICS`.
        """
        return machine_metrics(self.entry_scenario(entry), self.suite_version in OWN_MACHINES)

    def metrics(self) -> tuple[str, ...]:
        """The metrics of the rows: those any entry's machine and task have (:func:`machine_metrics`).

        Suite 1's and ``spatial-1``'s entries share their base's; suite 2's differ (``alpha5-fixed``
        has no thrusters or free base): a row has every one, ``null`` where its machine has not.
        """
        found = {m for entry in self.scenarios for m in self.entry_metrics(entry)}
        return tuple(m for m in METRICS if m in found)

    def tuned_for(self, entry: SuiteScenario | None = None) -> Mapping[str, Tuned]:
        """The tuned gains by label of ``entry``: its own (:attr:`tuned_by_scenario`), else :attr:`tuned`."""
        if entry is not None and self.tuned_by_scenario:
            return self.tuned_by_scenario.get(entry.name, {})
        return self.tuned

    def tuned_labels(self, entry: SuiteScenario | None = None) -> tuple[str, ...]:
        """The labels that also run at tuned gains (on ``entry``, :meth:`tuned_for`), in label order."""
        tuned = self.tuned_for(entry)
        return tuple(label for label in self.labels if label in tuned)


@dataclass(frozen=True)
class _Part:
    """One part of the benchmark: a scenario at default or tuned gains, its sweeps and their rows.

    One sweep of every seed, or (an entry that draws fields per seed) one sweep per seed index,
    its first seed that index (:attr:`uvms.sweeps.SweepSpec.first_seed`); the rows summarise them all.
    """

    scenario: SuiteScenario
    tuned: bool
    sweeps: tuple[SweepSpec, ...]
    gains: dict[str, dict[str, Any]]
    """The plain gains of each of its labels (controller fields, then ``observer.``-prefixed ones)."""
    draws: dict[str, list[float]] = field(default_factory=dict)
    """The drawn fields' values, per seed index (none without drawn fields)."""

    @property
    def sweep(self) -> SweepSpec:
        """The first sweep (the one of an entry without drawn fields)."""
        return self.sweeps[0]

    @property
    def n_runs(self) -> int:
        """The part's runs."""
        return sum(sweep.n_runs for sweep in self.sweeps)


def _used(base: tuple[Any, Any], tuned: Tuned, m: int) -> tuple[dict[str, Any], Any]:
    """Every gain a tuned label's runs use: its base's (:func:`general_bases`), the tuned ones over them.

    A tuned per-axis value given as one number is that number on every one of the ``m`` task
    axes, as the run takes it (:func:`uvms.controllers.base.axis_values`).
    """

    def over(values: Any, changes: Any) -> Any:
        if values is None or changes is None:
            return values
        out = dict(values)
        for name, value in changes.items():
            per_axis = isinstance(out.get(name), tuple)
            out[name] = axis_values(value, m, name) if per_axis else value
        return out

    return over(base[0], tuned.gains), over(base[1], tuned.observer_gains)


def plan(spec: BenchmarkSpec) -> list[_Part]:
    """Every sweep the benchmark runs, built (and so checked) before any of them runs.

    Each scenario on its base (its own, or the suite's), at default gains and at each tuned label's;
    a tuned observer's settings by name (``observer_gains``, the disturbance observer's Γ and coupling
    among them; its form is the benchmark's, :meth:`BenchmarkSpec.observer_gain`). An entry that
    draws fields per seed (:attr:`~uvms.benchmark.suite.SuiteScenario.drawn`) is one sweep per
    seed index ``j``, on the scenario drawn from that index's seed (the seed every other entry's
    seed index ``j`` runs, :func:`uvms.sweeps.spec.seed_of`).
    """
    seeds, duration = spec.seeds, spec.duration
    assert seeds is not None  # filled in on construction
    assert duration is not None
    config = dict(spec.base or {})
    gamma = config.get("observer_gamma")
    parts = []
    for entry in spec.scenarios:
        base = spec.entry_base(entry)
        form = spec.observer_gain(entry)
        task_dim = spec.entry_scenario(entry).task_dim
        bases = general_bases(
            spec.labels,
            task_dim,
            config.get("gains") or {},
            gamma,
            form,
            config.get("observer_gains"),
            control_period=base.control_period,
            machine=base.spec().name,
        )
        if entry.drawn:
            run_seeds = [seed_of(BASE_SEED, j) for j in range(seeds)]
            scenarios = [entry.scenario(duration, base, seed) for seed in run_seeds]
            draws = {name: [entry.draws(seed)[name] for seed in run_seeds] for name in entry.drawn}
            firsts = list(range(seeds))
        else:
            scenarios, draws, firsts = [entry.scenario(duration, base)], {}, [0]

        def sweeps(
            labels: tuple[str, ...],
            extra: dict[str, Any],
            form: str = form,
            per_seed: bool = bool(entry.drawn),
            scenarios: list[GeneralScenario] = scenarios,
            firsts: list[int] = firsts,
        ) -> tuple[SweepSpec, ...]:
            return tuple(
                SweepSpec(
                    grid={"uncertainty": (sc.uncertainty,)},
                    labels=labels,
                    seeds=1 if per_seed else seeds,
                    base_seed=BASE_SEED,
                    duration=sc.duration,
                    noise=None,
                    trace_period=sc.duration,
                    config={**config, "scenario": sc.to_dict(), "observer_gain": form, **extra},
                    scenario="spatial",
                    first_seed=first,
                )
                for sc, first in zip(scenarios, firsts, strict=True)
            )

        plain = {label: flat_gains(*bases[label]) for label in spec.labels}
        parts.append(_Part(entry, False, sweeps(spec.labels, {}), plain, draws))
        for label in spec.tuned_labels(entry):
            controller, observer = parse_label(label)
            tuned = spec.tuned_for(entry)[label]
            extra: dict[str, Any] = {"gains": {**(config.get("gains") or {}), controller: dict(tuned.gains)}}
            if tuned.observer_gains is not None:  # the observer's settings by name (do's form aside)
                theirs = {
                    k: list(v) if isinstance(v, tuple | list) else v
                    for k, v in tuned.observer_gains.items()
                    if not (observer == "do" and k == "form")
                }
                extra["observer_gains"] = {**(config.get("observer_gains") or {}), observer: theirs}
            used = _used(bases[label], tuned, task_dim)
            parts.append(_Part(entry, True, sweeps((label,), extra), {label: flat_gains(*used)}, draws))
    return parts


def work(parts: list[_Part]) -> list[tuple[GeneralScenario, int]]:
    """``(scenario, runs)`` of each sweep :func:`plan` built: what an ETA costs, machine by machine."""
    return [(sweep.scenario_at(sweep.points()[0]), sweep.n_runs) for part in parts for sweep in part.sweeps]


@dataclass(frozen=True)
class Benchmark:
    """A finished benchmark: its document (``benchmark.json``) and the table of all its runs."""

    document: dict[str, Any]
    table: pd.DataFrame


def code_version() -> str:
    """The version of uvms and a hash of its source files: ``0.1.0+3f2a...``."""
    return f"{versions()['uvms']}+{_source_digest()}"


def machine() -> dict[str, Any]:
    """Where the benchmark ran: the system, the processor, the cores and Numba's threads."""
    return {
        "system": platform.system(),
        "release": platform.release(),
        "machine": platform.machine(),
        "processor": platform.processor() or platform.machine(),
        "cpus": os.cpu_count(),
        "threads": numba.get_num_threads(),
        "python": platform.python_version(),
    }


def run_benchmark(spec: BenchmarkSpec, progress: Progress | None = None, client: Any = None) -> Benchmark:
    """Run every scenario × label × gains × seed of ``spec``; the rows and the runs' table.

    Every sweep is built first (a bad gain or setting is refused before any run). Ctrl-C stops
    the running sweep within about a second (``KeyboardInterrupt``); nothing is kept. ``client``:
    a Dask client (:func:`uvms.sweeps.runner.dask_client`, connected once) that runs every sweep,
    each in chunks spread over its workers (:func:`~uvms.sweeps.runner.dask_chunk_size`); the rows
    are the same bit for bit as on the local backend (each run is seeded by its own seed).
    """
    parts = plan(spec)
    metrics = spec.metrics()
    total = sum(part.n_runs for part in parts)
    start = time.perf_counter()
    rows: list[dict[str, Any]] = []
    tables = []
    done = 0
    for part in parts:
        own = spec.entry_metrics(part.scenario)
        runs = []
        for sweep in part.sweeps:

            def report(finished: int, _total: int, before: int = done) -> None:
                if progress is not None:
                    progress(before + finished, total)

            on_dask: dict[str, Any] = (
                {}
                if client is None
                else {
                    "backend": "dask",
                    "client": client,
                    "chunk_size": dask_chunk_size(client, sweep.n_runs, 32),
                }
            )
            table = run_sweep(sweep, None, progress=report, **on_dask).table.copy()
            table["seed_index"] += sweep.first_seed
            for name, values in part.draws.items():
                table[name] = values[sweep.first_seed]
            runs.append(table)
            done += sweep.n_runs
        table = runs[0] if len(runs) == 1 else pd.concat(runs, ignore_index=True)
        table.insert(0, "tuned", part.tuned)
        table.insert(0, "scenario", part.scenario.name)
        tables.append(table)
        for summary in summarise(table, [], own):
            label = str(summary["label"])
            row: dict[str, Any] = {
                "scenario": part.scenario.name,
                "label": label,
                "tuned": part.tuned,
                "gains": part.gains[label],
                "seeds": int(summary["runs"]),
                "completed": int(summary["completed"]),
                "diverged": int(summary["diverged"]),
            }
            for name in metrics:
                if name not in own:  # a metric of another entry's machine
                    row[name], row[f"{name}_band"] = None, [None, None]
                    continue
                row[name] = _number(summary[f"{name}_median"])
                row[f"{name}_band"] = [_number(summary[f"{name}_p05"]), _number(summary[f"{name}_p95"])]
            if part.draws:
                row["drawn"] = {name: list(values) for name, values in part.draws.items()}
            rows.append(row)
    document = {
        "schema": SCHEMA,
        "suite_version": spec.suite_version,
        "code_version": code_version(),
        "machine": machine(),
        "versions": versions(),
        "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "wall_s": time.perf_counter() - start,
        "protocol": {
            "quick": spec.quick,
            "seeds": spec.seeds,
            "base_seed": BASE_SEED,
            "duration": float(spec.duration or 0.0),
            "noise": _noise(spec.base_scenario()),
            "statistic": "median",
            "band": list(BAND),
        },
        **_general_keys(spec, metrics),
        "suite": [_entry_dict(spec, entry) for entry in spec.scenarios],
        "labels": list(spec.labels),
        "tuned_from": spec.tuned_from,
        **({} if spec.tuning is None else {"tuning": dict(spec.tuning)}),
        "rows": rows,
    }
    return Benchmark(document, pd.concat(tables, ignore_index=True))


def _entry_dict(spec: BenchmarkSpec, entry: SuiteScenario) -> dict[str, Any]:
    """A suite entry as ``benchmark.json`` lists it: :meth:`SuiteScenario.to_dict`, and more.

    Where the suite's entries have their own machines (suite 2), each one's machine, metrics and
    scenario (its drawn fields at seed index 0's values; the rows list every seed's).
    """
    out: dict[str, Any] = dict(entry.to_dict())
    if spec.suite_version in OWN_MACHINES:
        out["plant"] = spec.machine(entry)
        out["metrics"] = list(spec.entry_metrics(entry))
        out["scenario"] = spec.entry_scenario(entry).to_dict()
    return out


def _noise(scenario: GeneralScenario) -> str:
    """A general scenario's sensor noise as a word: ``zero-mean`` (its sensors' levels) or ``off``."""
    return "zero-mean" if scenario.noise.on else "off"


def _general_keys(spec: BenchmarkSpec, metrics: tuple[str, ...]) -> dict[str, Any]:
    """The document's keys of its machine: the machine, the base scenario and the rows' metrics."""
    return {
        "plant": spec.machine(),
        "base": {**(spec.base or {}), "scenario": spec.base_scenario().to_dict()},
        "metrics": list(metrics),
    }


def _number(value: Any) -> float | None:
    number = float(value)
    return None if math.isnan(number) else number
