"""What a set of gains achieves over a set of seeds: the means a study optimises and reports.

The tracking error of a run is the RMS of the norm of the true task (position) error,
``rms = sqrt((1/T) ∫ ‖e‖² dt)`` [m]: on the planar scenario ``sqrt(rms_x² + rms_y²)``, on a
general one the run's ``rms`` over the position rows (x, y, z; a pose task's orientation rows are
left out of it, as :class:`~uvms.simulation.spatial.SpatialMetrics` does), so that no axis can be
traded away unseen. Over several seeds each measure is the **mean** over the runs that completed;
diverged runs are counted (``diverged``), and their partial measures left out (all of them are
used only if every run diverged).

:func:`evaluate` is the one place a study's runs are made, for either kind of scenario: the
general loop's batch on every core, for the planar scenario's resolved runs
(:func:`uvms.sweeps.spatial_runs.run_planar_runs`, the planar records) or a general scenario's
(:func:`uvms.sweeps.spatial_runs.run_spatial_runs`). A general run's ``control_energy`` is
``tau_rms² × t_end`` = ∫‖τ_cmd‖² dt [N² s] (the run measures ``tau_rms`` = sqrt(∫‖τ_cmd‖² dt / T));
it has no ``hf_share`` (NaN) and adds ``rms_z``, ``thrust_energy`` [N² s] and ``saturation_share``
[-] (0 on a machine without thrusters).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

from uvms.controllers import GainWarning
from uvms.metrics import Metrics
from uvms.observers import DOGains
from uvms.scenario import Scenario, SpatialScenario
from uvms.simulation.closed_loop import resolve
from uvms.simulation.outcome import STATUS_INTERRUPTED, STATUS_OK, metrics_of
from uvms.simulation.spatial import SpatialResult, resolve_spatial
from uvms.sweeps.spatial_runs import run_planar_runs, run_spatial_runs
from uvms.tune.budget import BUDGET_METRICS

__all__ = ["GENERAL_MEANS", "MEANS", "Measures", "Outcome", "Trial", "evaluate", "planar_outcomes"]

MEANS = ("rms", "rms_x", "rms_y", "control_energy", "hf_share", "chattering")
"""The measures averaged over seeds (``hf_share`` is NaN where the metric does not exist)."""
GENERAL_MEANS = ("rms_z", "thrust_energy", "saturation_share")
"""The measures only a general run has (None in a planar study's)."""


@dataclass(frozen=True)
class Outcome:
    """What one planar run of a study gave: its measures and whether it completed."""

    metrics: Metrics
    completed: bool
    """False if the run diverged (its measures then cover the part it ran, up to ``t_end``)."""
    t_end: float
    """Time the run reached [s]."""


def planar_outcomes(runs: Sequence[Any]) -> list[Outcome]:
    """Resolved planar runs (:class:`~uvms.simulation.closed_loop.RunSpec`) in one batch on every core.

    The general loop's batch (:func:`~uvms.sweeps.spatial_runs.run_planar_runs`): each outcome is
    the one :func:`~uvms.simulation.closed_loop.simulate` gives for the same run. Ctrl-C stops
    the batch within about a second and raises ``KeyboardInterrupt``; nothing of an interrupted
    batch is returned.
    """
    batch = run_planar_runs(runs)
    if (batch.status == STATUS_INTERRUPTED).any():
        raise KeyboardInterrupt
    return [
        Outcome(
            metrics=metrics_of(batch.out[i], run.observer_gains is not None),
            completed=bool(batch.status[i] == STATUS_OK),
            t_end=float(batch.out[i]["errors"]["t_end"]),
        )
        for i, run in enumerate(runs)
    ]


@dataclass(frozen=True)
class Measures:
    """Means over seeds of one set of gains (units: m, N² s, -, N/s; N and N m for a general run's TV)."""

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
    def of(cls, outcomes: Sequence[Outcome | SpatialResult]) -> Measures:
        """The means of ``outcomes`` (planar or general runs; see the module's docstring)."""
        kept = [o for o in outcomes if o.completed] or list(outcomes)
        rows = [_row(o) for o in kept]
        names = [n for n in (*MEANS, *GENERAL_MEANS) if n in rows[0]]
        means = {name: math.fsum(r[name] for r in rows) / len(rows) for name in names}
        return cls(**means, runs=len(outcomes), diverged=sum(not o.completed for o in outcomes))

    def effort(self, metrics: Sequence[str] = BUDGET_METRICS) -> dict[str, float]:
        """The budget's metrics (:func:`~uvms.tune.budget.budget_metrics` of the scenario)."""
        return {m: getattr(self, m) for m in metrics}

    def to_dict(self) -> dict[str, Any]:
        """Plain form (a general run's own measures only where they exist)."""
        return {k: v for k, v in asdict(self).items() if not (v is None and k in GENERAL_MEANS)}


def _row(outcome: Outcome | SpatialResult) -> dict[str, float]:
    """The measures of one run."""
    if isinstance(outcome, SpatialResult):
        m = outcome.metrics
        axes = (*m.rms_axes, math.nan, math.nan)[:3]
        return {
            "rms": m.rms,
            "rms_x": axes[0],
            "rms_y": axes[1],
            "rms_z": axes[2],
            "control_energy": m.tau_rms**2 * outcome.t_end,
            "hf_share": math.nan,
            "chattering": m.chattering,
            "thrust_energy": m.thrust_energy,
            "saturation_share": m.saturation_share,
        }
    d = outcome.metrics.to_dict()
    return {
        "rms": math.hypot(d["rms_x"], d["rms_y"]),
        "rms_x": d["rms_x"],
        "rms_y": d["rms_y"],
        "control_energy": d["control_energy"],
        "hf_share": d.get("hf_share", math.nan),
        "chattering": d["chattering"],
    }


@dataclass(frozen=True)
class Trial:
    """One set of gains of one label to run over ``seeds``.

    Planar: a gains dataclass and :class:`DOGains` (or None). General: a mapping of gain names to
    values (one per task axis for a per-axis gain) and ``{"Gamma": one per axis, "form": the
    gain's form}`` (or None).
    """

    label: str
    gains: Any
    observer_gains: DOGains | Any | None


def _observer(observer_gains: Any) -> dict[str, Any]:
    """A general observer's ``observer_gamma`` and ``observer_gain`` (None, None without one)."""
    if observer_gains is None:
        return {"observer_gamma": None, "observer_gain": None}
    return {"observer_gamma": observer_gains["Gamma"], "observer_gain": observer_gains["form"]}


def evaluate(
    scenario: Scenario | SpatialScenario, trials: Sequence[Trial], seeds: Sequence[int]
) -> list[Measures]:
    """Run every trial on every seed; the measures of each trial.

    The one place a study runs anything, for either kind of scenario (the module's docstring).
    The gains a search tries may warn (a switching gain below the disturbance): those warnings
    are the search's business and are not shown.
    """
    if isinstance(scenario, SpatialScenario):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", GainWarning)
            general = [
                resolve_spatial(scenario, t.label, seed=s, gains=t.gains, **_observer(t.observer_gains))
                for t in trials
                for s in seeds
            ]
            outcomes: Sequence[Outcome | SpatialResult] = run_spatial_runs(general) if general else []
    else:
        runs = [
            resolve(scenario, t.label, seed=s, gains=t.gains, observer_gains=t.observer_gains)
            for t in trials
            for s in seeds
        ]
        outcomes = planar_outcomes(runs) if runs else []
    n = len(seeds)
    return [Measures.of(outcomes[i * n : (i + 1) * n]) for i in range(len(trials))]
