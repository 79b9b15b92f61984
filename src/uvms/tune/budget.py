"""The effort budget every label is tuned under: limits on control energy and on chattering.

The budget's metrics are those of :data:`BUDGET_METRICS` that this version's
:class:`~uvms.metrics.Metrics` has: ``control_energy`` (∫‖τ‖² dt [N² s] over the run) and
``hf_share`` (the share of τ's power above the scenario's ``hf_cutoff``, 5 Hz, through a
2nd-order Butterworth high-pass; see :mod:`uvms.metrics`). A general run (any machine,
:class:`~uvms.scenario.SpatialScenario`) has :data:`GENERAL_BUDGET_METRICS`: ``control_energy``,
the same ∫‖τ_cmd‖² dt over the commanded generalized force [N² s, mixing N and N m as the planar
one does], read from the run's ``tau_rms`` as ``tau_rms² × t_end`` (:mod:`uvms.tune.measure`);
it has no ``hf_share`` yet, and a limit on it is refused there (:meth:`Budget.check`).

A trial is within the budget when the **mean over the training seeds** of each metric is at or
under its limit; the tuned gains are judged again on the held-out test seeds, against the same limits.

A limit is the user's (``max_control_energy``, ``max_hf_share``), else that of a reference label
at its default gains, the mean over the same training seeds (:attr:`Budget.reference`, by default
``nftsmc+do``, the paper's proposed controller at the gains of today): so "at equal effort" means
"using no more effort than the reference uses today".
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from uvms.metrics import Metrics
from uvms.scenario import SpatialScenario
from uvms.simulation.closed_loop import parse_label

__all__ = [
    "BUDGET_METRICS",
    "DEFAULT_REFERENCE",
    "GENERAL_BUDGET_METRICS",
    "Budget",
    "budget_metrics",
    "excess",
]

_KNOWN = {f.name for f in dataclasses.fields(Metrics)}
BUDGET_METRICS: tuple[str, ...] = tuple(m for m in ("control_energy", "hf_share") if m in _KNOWN)
"""The effort metrics a budget limits on the planar scenario (those :class:`~uvms.metrics.Metrics` has)."""

GENERAL_BUDGET_METRICS: tuple[str, ...] = ("control_energy",)
"""The effort metrics a budget limits on a general scenario (what a general run measures today)."""


def budget_metrics(scenario: Any) -> tuple[str, ...]:
    """The budget's metrics on ``scenario``: :data:`GENERAL_BUDGET_METRICS` on a general one.

    Else (the paper's planar scenario) :data:`BUDGET_METRICS`.
    """
    return GENERAL_BUDGET_METRICS if isinstance(scenario, SpatialScenario) else BUDGET_METRICS


DEFAULT_REFERENCE = "nftsmc+do"
"""The label whose effort at its default gains sets the limits that the user does not give."""


@dataclass(frozen=True)
class Budget:
    """The limits asked for: given ones, and the reference label for the others (``None``: no limit)."""

    max_control_energy: float | None = None
    """Largest mean control energy ∫‖τ‖² dt over the training seeds [N² s]."""
    max_hf_share: float | None = None
    """Largest mean share of τ's power above the metric's frequency [-], in (0, 1]."""
    reference: str | None = DEFAULT_REFERENCE
    """The label whose effort at its default gains gives the limits not given; ``None``: none."""

    def __post_init__(self) -> None:
        for name, metric, top in (
            ("max_control_energy", "control_energy", math.inf),
            ("max_hf_share", "hf_share", 1.0),
        ):
            value = getattr(self, name)
            if value is None:
                continue
            if metric not in BUDGET_METRICS:
                raise ValueError(f"{name} = {value!r}: this version of uvms has no metric {metric!r}")
            if isinstance(value, bool) or not isinstance(value, int | float) or not (0 < value <= top):
                allowed = "a finite number > 0" if top == math.inf else f"a number in (0, {top:g}]"
                raise ValueError(f"{name} = {value!r}: must be {allowed}")
        if self.reference is not None:
            parse_label(self.reference)

    def check(self, metrics: tuple[str, ...] = BUDGET_METRICS) -> None:
        """Refuse a limit on a metric the study's runs lack (``metrics``), naming it and the scenario's."""
        for name, metric in (("max_control_energy", "control_energy"), ("max_hf_share", "hf_share")):
            value = getattr(self, name)
            if value is not None and metric not in metrics:
                raise ValueError(
                    f"{name} = {value!r}: the runs of this scenario have no metric {metric!r} "
                    f"(its budget metrics: {', '.join(metrics)})"
                )

    def given(self, metrics: tuple[str, ...] = BUDGET_METRICS) -> dict[str, float]:
        """The limits the user gave, by metric."""
        values = {"control_energy": self.max_control_energy, "hf_share": self.max_hf_share}
        return {m: float(v) for m, v in values.items() if v is not None and m in metrics}

    def needs_reference(self, metrics: tuple[str, ...] = BUDGET_METRICS) -> bool:
        """Whether some metric's limit comes from the reference label."""
        return self.reference is not None and set(self.given(metrics)) != set(metrics)

    def limits(
        self, reference: Mapping[str, float] | None, metrics: tuple[str, ...] = BUDGET_METRICS
    ) -> dict[str, float]:
        """The limit of each budget metric: the user's, else the ``reference`` label's mean effort."""
        out = dict(reference or {}) if self.needs_reference(metrics) else {}
        out = {m: float(v) for m, v in out.items() if m in metrics}
        out.update(self.given(metrics))
        return {m: out[m] for m in metrics if m in out}

    def to_dict(self) -> dict[str, Any]:
        """Plain form."""
        return dataclasses.asdict(self)


def excess(values: Mapping[str, float], limits: Mapping[str, float]) -> dict[str, float]:
    """By how much each metric is over its limit, relative to the limit (``0.05`` = 5 % over; ≤ 0 within).

    A limit of 0 gives the plain difference. A metric that is not finite counts as far over (1e9).
    """
    out = {}
    for metric, limit in limits.items():
        value = values[metric]
        if not math.isfinite(value):
            out[metric] = 1e9
        else:
            out[metric] = (value - limit) / limit if limit > 0 else value - limit
    return out
