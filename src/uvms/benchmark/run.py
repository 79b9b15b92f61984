"""Running the benchmark: every scenario of the suite × label × gains × seed, through the sweeps.

Each scenario is one sweep (:func:`uvms.sweeps.runner.run_sweep`, the batch kernel on every core)
of all the labels at their default gains, and one more per label with tuned gains; the runs' seeds
derive from :data:`~uvms.benchmark.suite.BASE_SEED` as a sweep's do, so every label and every
scenario sees the same model errors and noise for a seed index. Each row of the result is one
scenario × label × gains: the median over the completed seeds of every metric of
:data:`ROW_METRICS` and its 5-95 % band (:func:`uvms.sweeps.summary.summarise`: diverged runs left
out and counted).
"""

from __future__ import annotations

import math
import os
import platform
import time
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numba
import numpy as np
import pandas as pd

from uvms import fields
from uvms._jit import _source_digest
from uvms.benchmark.suite import BASE_SEED, FULL, VERSION, SuiteScenario, suite
from uvms.benchmark.tuned import OBSERVER_PREFIX, Tuned
from uvms.controllers import REGISTRY, GainWarning
from uvms.observers import OBSERVERS, DOGains
from uvms.simulation.closed_loop import make_label, parse_label
from uvms.sweeps.runner import run_sweep
from uvms.sweeps.spec import SweepSpec, config_of
from uvms.sweeps.summary import BAND, summarise
from uvms.versions import versions

__all__ = ["ROW_METRICS", "SCHEMA", "Benchmark", "BenchmarkSpec", "registered_labels", "run_benchmark"]

SCHEMA = 1
"""The version of ``benchmark.json``'s layout (docs/benchmark.md)."""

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
"""The metrics of a row, each with its band. ``rms = sqrt(rms_x² + rms_y²)``, the RMS of the true
error's norm ‖e‖ [m]; the others are :class:`uvms.metrics.Metrics`'."""

Progress = Callable[[int, int], None]
"""``progress(done, total)`` over all the benchmark's runs."""


def registered_labels() -> tuple[str, ...]:
    """Every label of the registered controllers and observers (``csmc``, ``csmc+do``, ...)."""
    return tuple(make_label(c, o) for c in REGISTRY for o in OBSERVERS)


@dataclass(frozen=True)
class BenchmarkSpec:
    """What to run: the suite version, the labels, the seeds and duration, the tuned gains if any."""

    suite_version: str = VERSION
    labels: tuple[str, ...] = field(default_factory=registered_labels)
    seeds: int = FULL.seeds
    duration: float = FULL.duration
    quick: bool = False
    tuned: Mapping[str, Tuned] = field(default_factory=dict)
    """Tuned gains by label; a label without an entry runs at its default gains only."""
    tuned_from: str | None = None
    """Where the tuned gains came from (the ``--tuned`` directory)."""

    def __post_init__(self) -> None:
        suite(self.suite_version)
        labels = tuple(self.labels)
        if not labels or len(set(labels)) != len(labels):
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

    def tuned_labels(self) -> tuple[str, ...]:
        """The labels that also run at tuned gains, in label order."""
        return tuple(label for label in self.labels if label in self.tuned)


@dataclass(frozen=True)
class _Part:
    """One sweep of the benchmark: a scenario, at default or tuned gains."""

    scenario: SuiteScenario
    tuned: bool
    sweep: SweepSpec
    gains: dict[str, dict[str, Any]]
    """The plain gains of each of its labels (controller fields, then ``observer.``-prefixed ones)."""


def _defaults() -> tuple[dict[str, Any], DOGains]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)  # the paper's own gamma, documented
        return {key: spec.gains() for key, spec in REGISTRY.items()}, DOGains()


def _plain_gains(gains: Any, observer_gains: Any | None) -> dict[str, Any]:
    out = dict(fields.to_dict(gains))
    if observer_gains is not None:
        out.update({OBSERVER_PREFIX + k: v for k, v in fields.to_dict(observer_gains).items()})
    return out


def plan(spec: BenchmarkSpec) -> list[_Part]:
    """Every sweep the benchmark runs, built (and so checked) before any of them runs."""
    gains, observer = _defaults()
    parts = []
    for entry in spec.scenarios:
        scenario = entry.scenario(spec.duration)

        def sweep(labels: tuple[str, ...], config: dict[str, Any], f: float = entry.uncertainty) -> SweepSpec:
            return SweepSpec(
                grid={"uncertainty": (f,)},
                labels=labels,
                seeds=spec.seeds,
                base_seed=BASE_SEED,
                duration=spec.duration,
                noise=None,
                trace_period=spec.duration,
                config=config,
            )

        plain = {
            label: _plain_gains(gains[c], observer if o == "do" else None)
            for label in spec.labels
            for c, o in [parse_label(label)]
        }
        parts.append(_Part(entry, False, sweep(spec.labels, config_of(scenario, gains, observer)), plain))
        for label in spec.tuned_labels():
            controller, _ = parse_label(label)
            tuned = spec.tuned[label]
            config = config_of(scenario, {**gains, controller: tuned.gains}, tuned.observer_gains or observer)
            plain_tuned = {label: _plain_gains(tuned.gains, tuned.observer_gains)}
            parts.append(_Part(entry, True, sweep((label,), config), plain_tuned))
    return parts


def size(spec: BenchmarkSpec) -> tuple[int, int]:
    """``(runs, steps)``: the runs the benchmark makes and their integration steps in all (for an ETA)."""
    runs = steps = 0
    for part in plan(spec):
        scenario = part.sweep.scenario_at(part.sweep.points()[0])
        runs += part.sweep.n_runs
        steps += part.sweep.n_runs * scenario.control_samples() * scenario.steps_per_control()
    return runs, steps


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


def run_benchmark(spec: BenchmarkSpec, progress: Progress | None = None) -> Benchmark:
    """Run every scenario × label × gains × seed of ``spec``; the rows and the runs' table.

    Every sweep is built first (a bad gain or setting is refused before any run). Ctrl-C stops
    the running sweep within about a second (``KeyboardInterrupt``); nothing is kept.
    """
    parts = plan(spec)
    total = sum(part.sweep.n_runs for part in parts)
    start = time.perf_counter()
    rows: list[dict[str, Any]] = []
    tables = []
    done = 0
    for part in parts:

        def report(finished: int, _total: int, before: int = done) -> None:
            if progress is not None:
                progress(before + finished, total)

        result = run_sweep(part.sweep, None, progress=report)
        table = result.table.copy()
        table["rms"] = np.hypot(table["rms_x"], table["rms_y"])
        table.insert(0, "tuned", part.tuned)
        table.insert(0, "scenario", part.scenario.name)
        tables.append(table)
        for summary in summarise(table, [], ROW_METRICS):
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
            for name in ROW_METRICS:
                row[name] = _number(summary[f"{name}_median"])
                row[f"{name}_band"] = [_number(summary[f"{name}_p05"]), _number(summary[f"{name}_p95"])]
            rows.append(row)
        done += part.sweep.n_runs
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
            "duration": float(spec.duration),
            "noise": "zero-mean",
            "statistic": "median",
            "band": list(BAND),
        },
        "suite": [entry.to_dict() for entry in spec.scenarios],
        "labels": list(spec.labels),
        "tuned_from": spec.tuned_from,
        "rows": rows,
    }
    return Benchmark(document, pd.concat(tables, ignore_index=True))


def _number(value: Any) -> float | None:
    number = float(value)
    return None if math.isnan(number) else number
