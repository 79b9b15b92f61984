"""Sweeps' and studies' runs on the general loop's batch: every core, one compiled call.

A sweep's chunk (:func:`uvms.sweeps.execute.run_chunk_status`) resolves each of its runs
(:func:`~uvms.simulation.general.resolve_general`) and runs them in one call of the general loop's
batch (:mod:`uvms.simulation.batch`, ``prange`` over the runs, locally and on each Dask worker):
one path for every machine (:data:`SWEEP_LOOP`). A sweep of the paper's scenario starts from its
general form (:func:`uvms.sweeps.base.paper_base`: ``paper-planar``, the planar file's gains by
name), so its runs are this path's too, each the planar face's run bit for bit.

Every run logs at the trace's period (which changes what is logged and nothing that is simulated
or measured), its trace is the ``‖e‖`` of its log rows, and its row the measures of the very
result ``simulate`` gives (:func:`result_row`, the one :class:`uvms.metrics.Metrics`: every
metric the machine has, on every machine).

A run's gains are the base's (a scenario file's) with the grid point's gain fields
(:func:`uvms.sweeps.fields.gain_changes`), and its observer's settings the base's with the point's
observer fields (:func:`uvms.sweeps.fields.observer_changes`: ``Gamma`` on ``+do``, ``omega`` on
``+eso``, every task axis).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from uvms.controllers import gain_messages, quiet_gains
from uvms.metrics import FREE_BASE_MEASURES as FREE_BASE_MEASURES  # re-exported: the names stay here too
from uvms.metrics import THRUSTER_MEASURES as THRUSTER_MEASURES
from uvms.metrics import absent_measures as absent_measures
from uvms.scenario import GeneralScenario
from uvms.simulation.batch import simulate_batch
from uvms.simulation.closed_loop import parse_label
from uvms.simulation.general import GeneralRun, resolve_general
from uvms.simulation.result import Result
from uvms.sweeps.fields import gain_changes, observer_changes

__all__ = [
    "SWEEP_LOOP",
    "SweepLoop",
    "absent_measures",
    "gain_warnings_of",
    "loop_of",
    "observer_gain_form",
    "point_gains",
    "point_gamma",
    "point_observer_settings",
    "result_row",
    "run_resolved",
    "run_spatial_runs",
    "spatial_gains",
    "spatial_row",
]

Measures = list[dict[str, Any]]
"""Each run's measures, the columns of its row after the run's own (empty for a run not finished)."""


@dataclass(frozen=True)
class SweepLoop:
    """How a sweep's runs resolve, log and run in the general loop's batch."""

    logging: Callable[[Any, int], Any]
    """A grid point's scenario as its runs take it: a trace point every ``every`` control periods."""
    resolve: Callable[[Any, Mapping[str, float], str, int, Any], Any]
    """``(scenario, point, label, seed, gains)`` → the resolved run (``gains``: :attr:`Base.gains`)."""
    run: Callable[[Sequence[Any], int, int, npt.NDArray[np.int64]], tuple[Measures, np.ndarray, Any]]
    """``(runs, every, threads, flag)`` → each run's measures, traces (n × points) and status."""


# --- a grid point's gains and observer settings ---------------------------------------------------


def point_gains(
    point: Mapping[str, float], label: str, config: Mapping[str, Any] | None = None
) -> dict[str, Any]:
    """The gains of ``label``'s controller at a grid point: ``config``'s (a file's), then the point's.

    The gains neither names are the controller's general defaults
    (:func:`~uvms.simulation.general.resolve_general`).
    """
    controller, _ = parse_label(label)
    gains = dict((config or {}).get("gains", {}).get(controller, {}))
    gains.update(gain_changes(point, label))
    return gains


def point_gamma(
    label: str, config: Mapping[str, Any] | None = None, point: Mapping[str, float] | None = None
) -> Any:
    """Γ of ``label``'s observer: the point's (every axis), else ``config``'s (a file's), or None.

    None: the default, or no observer.
    """
    _, observer = parse_label(label)
    if observer != "do":
        return None
    if point is not None and "Gamma" in point:
        return point["Gamma"]
    return (config or {}).get("observer_gamma")


def point_observer_settings(
    label: str, config: Mapping[str, Any] | None = None, point: Mapping[str, float] | None = None
) -> Any:
    """The settings by name of ``label``'s observer from ``config`` and ``point``, or None: its defaults.

    ``config``'s ``observer_gains`` (a scenario file's ``[observer.KEY]`` tables: observer key →
    {name: value}) holds every observer's but, in a general file, ``do``'s, which are
    ``observer_gamma`` and ``observer_gain`` (:func:`point_gamma`); a paper file's ``do`` table
    is there by name (:func:`uvms.sweeps.base.general_of_file`). The point's observer fields
    (:func:`~uvms.sweeps.fields.observer_changes`, ``do``'s ``Gamma`` too) go over them.
    """
    _, observer = parse_label(label)
    own = ((config or {}).get("observer_gains") or {}).get(observer)
    settings = {**(own or {}), **observer_changes(point or {}, label)}
    return settings or None


def observer_gain_form(config: Mapping[str, Any] | None = None) -> Any:
    """The form of the observer's gain from ``config`` (a scenario file's), or None: the task's default."""
    return (config or {}).get("observer_gain")


def _logging(scenario: Any, every: int) -> Any:
    return scenario.replace(log_period=every * scenario.control_period)


def _resolve_run(
    scenario: GeneralScenario, point: Mapping[str, float], label: str, seed: int, config: Any
) -> GeneralRun:
    with quiet_gains():
        return _resolve_warning(scenario, point, label, seed, config)


def _resolve_warning(
    scenario: GeneralScenario, point: Mapping[str, float], label: str, seed: int, config: Any
) -> GeneralRun:
    """:func:`_resolve_run` with its gains' warnings left to the caller (:func:`gain_warnings_of`)."""
    settings = point_observer_settings(label, config, point) or {}
    return resolve_general(
        scenario,
        label,
        seed=seed,
        gains=point_gains(point, label, config),
        # the point's Γ goes by name with the other settings: the file's Γ where it has none
        observer_gamma=None if "Gamma" in settings else point_gamma(label, config),
        observer_gain=observer_gain_form(config),
        observer_gains=settings or None,
    )


def gain_warnings_of(spec: Any) -> list[str]:
    """What the gains of a general sweep's labels warn of (NFTSMC's γ ≤ p/q), each message once.

    Every run resolves its gains with their warnings silenced (in a worker process one would be
    said once per run, or lost); a command says these instead, once, before the runs: one run of
    each label at the sweep's first grid point resolved with its warnings kept (the gains of a
    label are the same at every point the grid leaves them, and on every seed).
    """
    point = spec.points()[0]
    scenario = spec.scenario_at(point)
    with gain_messages() as found:  # each message once, over every label
        for label in spec.labels:
            _resolve_warning(scenario, point, label, spec.run_seed(0), spec.base_gains)
    return found


def result_row(result: Result) -> dict[str, Any]:
    """The measures of a run as columns of a sweep's table (``rms``, ``rms_x``, ``rms_y``, ...).

    :meth:`~uvms.simulation.general.Result.measures` (those the machine has,
    :func:`uvms.metrics.absent_measures`) but the per-coordinate chattering (a list, not a column),
    then ``status`` and ``t_end``.
    """
    row = result.measures()
    row.pop("chattering_axes")
    row["status"] = result.status
    row["t_end"] = result.t_end
    return row


def _run_one(
    runs: Sequence[GeneralRun], every: int, threads: int, flag: npt.NDArray[np.int64]
) -> tuple[Measures, np.ndarray, npt.NDArray[np.int64]]:
    batch = simulate_batch(runs, keep_logs=False, trace=True, threads=threads, stop=flag)
    measures = [result_row(result) if result is not None else {} for result in batch.results]
    return measures, batch.traces, batch.status


SWEEP_LOOP = SweepLoop(_logging, _resolve_run, _run_one)
"""How every sweep's runs resolve, log and run: the one loop, for every machine."""


def loop_of(scenario: Any) -> SweepLoop:
    """The :class:`SweepLoop` of a sweep's base ``scenario`` (a general one): :data:`SWEEP_LOOP`."""
    if not isinstance(scenario, GeneralScenario):
        raise ValueError(f"a sweep's base is a general scenario, not a {type(scenario).__name__}")
    return SWEEP_LOOP


# --- studies: resolved runs in one batch ----------------------------------------------------------


def run_resolved(runs: Sequence[GeneralRun]) -> list[Result]:
    """Resolved general runs in one batch on every core (:func:`~uvms.simulation.batch.simulate_batch`).

    For studies that pick their own gains per run (``uvms tune``), the general loop's counterpart
    of a sweep's chunk. No log is kept (the metrics, status and end state
    are all in a result), so a result holds the very metrics ``simulate_general`` gives; a diverged
    run gives its partial result (``completed`` False). Ctrl-C raises ``KeyboardInterrupt``.
    """
    batch = simulate_batch(runs, keep_logs=False)
    if any(result is None or result.status == "interrupted" for result in batch.results):
        raise KeyboardInterrupt
    return [result for result in batch.results if result is not None]


# --- the old names, kept so that users' scripts keep working (thin aliases of the one path) ------

spatial_gains = point_gains
"""The old name of :func:`point_gains`."""
spatial_gamma = point_gamma
"""The old name of :func:`point_gamma`."""
spatial_observer_settings = point_observer_settings
"""The old name of :func:`point_observer_settings`."""
spatial_observer_gain = observer_gain_form
"""The old name of :func:`observer_gain_form`."""
spatial_row = result_row
"""The old name of :func:`result_row`."""
run_spatial_runs = run_resolved
"""The old name of :func:`run_resolved`."""
