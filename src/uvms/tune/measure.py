"""What a set of gains achieves over a set of seeds: the means a study optimises and reports.

The tracking error of a run is the RMS of the true error norm,
``rms = sqrt((1/T) ∫ ‖e‖² dt) = sqrt(rms_x² + rms_y²)`` [m] (x and y combined as the norm of the
task error, so that neither axis can be traded away unseen). Over several seeds each measure is the
**mean** over the runs that completed; diverged runs are counted (``diverged``), and their partial
measures left out (all of them are used only if every run diverged).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

from uvms.observers import DOGains
from uvms.scenario import Scenario
from uvms.simulation.closed_loop import resolve
from uvms.sweeps.resolved import Outcome, run_resolved
from uvms.tune.budget import BUDGET_METRICS

__all__ = ["Measures", "Trial", "evaluate"]

MEANS = ("rms", "rms_x", "rms_y", "control_energy", "hf_share", "chattering")
"""The measures averaged over seeds (``hf_share`` is NaN where the metric does not exist)."""


@dataclass(frozen=True)
class Measures:
    """Means over seeds of one set of gains (units: m, N² s, -, N/s)."""

    rms: float
    rms_x: float
    rms_y: float
    control_energy: float
    hf_share: float
    chattering: float
    runs: int
    diverged: int

    @classmethod
    def of(cls, outcomes: Sequence[Outcome]) -> Measures:
        """The means of ``outcomes`` (see the module's docstring)."""
        kept = [o for o in outcomes if o.completed] or list(outcomes)
        rows = []
        for o in kept:
            m = o.metrics.to_dict()
            rows.append(
                {
                    "rms": math.hypot(m["rms_x"], m["rms_y"]),
                    "rms_x": m["rms_x"],
                    "rms_y": m["rms_y"],
                    "control_energy": m["control_energy"],
                    "hf_share": m.get("hf_share", math.nan),
                    "chattering": m["chattering"],
                }
            )
        means = {name: math.fsum(r[name] for r in rows) / len(rows) for name in MEANS}
        return cls(**means, runs=len(outcomes), diverged=sum(not o.completed for o in outcomes))

    def effort(self) -> dict[str, float]:
        """The budget's metrics (:data:`~uvms.tune.budget.BUDGET_METRICS`)."""
        return {m: getattr(self, m) for m in BUDGET_METRICS}

    def to_dict(self) -> dict[str, Any]:
        """Plain form."""
        return asdict(self)


@dataclass(frozen=True)
class Trial:
    """One set of gains of one label to run over ``seeds``."""

    label: str
    gains: Any
    observer_gains: DOGains | None


def evaluate(scenario: Scenario, trials: Sequence[Trial], seeds: Sequence[int]) -> list[Measures]:
    """Run every trial on every seed, all in one batch on every core; the measures of each trial."""
    runs = [
        resolve(scenario, t.label, seed=s, gains=t.gains, observer_gains=t.observer_gains)
        for t in trials
        for s in seeds
    ]
    outcomes = run_resolved(runs) if runs else []
    n = len(seeds)
    return [Measures.of(outcomes[i * n : (i + 1) * n]) for i in range(len(trials))]
