"""The effort budget every label is tuned under: limits on the effort metrics the machine's runs measure.

One rule for every machine (:func:`budget_metrics`): every run of the one loop measures
``control_energy`` (∫‖τ‖² dt [N² s] of the generalized force the plant got, N and N m alike) and
``hf_share`` (the share of the commanded τ's power above the scenario's ``hf_cutoff``, 5 Hz, through a
2nd-order Butterworth high-pass; see :mod:`uvms.metrics`), and a machine that drives its base
through thrusters measures ``thrust_energy`` (∫ Σ T_i² dt [N² s]) too. The budget limits each of
those; a limit on a metric the machine lacks (``thrust_energy`` under direct actuation) is refused
in one line before any trial (:meth:`Budget.check`).

A trial is within the budget when the **mean over the training seeds** of each metric is at or
under its limit; the tuned gains are judged again on the held-out test seeds, against the same limits.

A limit is the user's (``max_control_energy``, ``max_hf_share``, ``max_thrust_energy``), else that
of a reference label at its default gains, the mean over the same training seeds
(:attr:`Budget.reference`, by default ``nftsmc+do``, the paper's proposed controller at the gains
of today): so "at equal effort" means "using no more effort than the reference uses today".
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from uvms.scenario import GeneralScenario, Scenario
from uvms.simulation.closed_loop import parse_label
from uvms.tune.machine import has_thrusters

__all__ = ["BUDGET_METRICS", "DEFAULT_REFERENCE", "LIMITS", "Budget", "budget_metrics", "excess"]

LIMITS = {
    "control_energy": ("max_control_energy", math.inf),
    "hf_share": ("max_hf_share", 1.0),
    "thrust_energy": ("max_thrust_energy", math.inf),
}
"""Each effort metric a budget can limit → its :class:`Budget` field and the limit's largest value."""
BUDGET_METRICS: tuple[str, ...] = tuple(LIMITS)
"""The effort metrics a budget can limit; a machine's runs measure those :func:`budget_metrics` names."""


def budget_metrics(scenario: Scenario | GeneralScenario) -> tuple[str, ...]:
    """The effort metrics the runs of ``scenario``'s machine measure (the module's docstring)."""
    return tuple(m for m in BUDGET_METRICS if m != "thrust_energy" or has_thrusters(scenario))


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
    max_thrust_energy: float | None = None
    """Largest mean thrust energy ∫ Σ T_i² dt over the training seeds [N² s] (a machine with thrusters)."""

    def __post_init__(self) -> None:
        for name, top in LIMITS.values():
            value = getattr(self, name)
            if value is None:
                continue
            if isinstance(value, bool) or not isinstance(value, int | float) or not (0 < value <= top):
                allowed = "a finite number > 0" if top == math.inf else f"a number in (0, {top:g}]"
                raise ValueError(f"{name} = {value!r}: must be {allowed}")
        if self.reference is not None:
            parse_label(self.reference)

    def check(self, metrics: tuple[str, ...] = BUDGET_METRICS) -> None:
        """Refuse a limit on a metric the study's runs lack (``metrics``), naming it and the machine's."""
        for metric, (name, _) in LIMITS.items():
            value = getattr(self, name)
            if value is not None and metric not in metrics:
                raise ValueError(
                    f"{name} = {value!r}: the runs of this machine have no metric {metric!r} "
                    f"(its budget metrics: {', '.join(metrics)})"
                )

    def given(self, metrics: tuple[str, ...] = BUDGET_METRICS) -> dict[str, float]:
        """The limits the user gave, by metric."""
        values = {metric: getattr(self, name) for metric, (name, _) in LIMITS.items()}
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
        """Plain form (``max_thrust_energy`` only when given: a study's identity from before it stays)."""
        plain = dataclasses.asdict(self)
        if plain["max_thrust_energy"] is None:
            del plain["max_thrust_energy"]
        return plain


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
