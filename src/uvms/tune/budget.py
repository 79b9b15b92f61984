"""The effort budget every label is tuned under: limits on control energy and on chattering.

The budget's metrics are those of :data:`BUDGET_METRICS` that this version's
:class:`~uvms.metrics.Metrics` has: ``control_energy`` (∫‖τ‖² dt [N² s] over the run) and
``hf_share`` (the share of τ's power above the scenario's ``hf_cutoff``, 5 Hz, through a
2nd-order Butterworth high-pass; see :mod:`uvms.metrics`). A trial is within the budget when
the **mean over the training seeds** of each metric is at or under its limit; the tuned gains are
judged again on the held-out test seeds, against the same limits.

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
from uvms.simulation.closed_loop import parse_label

__all__ = ["BUDGET_METRICS", "DEFAULT_REFERENCE", "Budget", "excess"]

_KNOWN = {f.name for f in dataclasses.fields(Metrics)}
BUDGET_METRICS: tuple[str, ...] = tuple(m for m in ("control_energy", "hf_share") if m in _KNOWN)
"""The effort metrics a budget limits (those that :class:`~uvms.metrics.Metrics` has)."""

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

    def given(self) -> dict[str, float]:
        """The limits the user gave, by metric."""
        values = {"control_energy": self.max_control_energy, "hf_share": self.max_hf_share}
        return {m: float(v) for m, v in values.items() if v is not None and m in BUDGET_METRICS}

    def needs_reference(self) -> bool:
        """Whether some metric's limit comes from the reference label."""
        return self.reference is not None and set(self.given()) != set(BUDGET_METRICS)

    def limits(self, reference: Mapping[str, float] | None) -> dict[str, float]:
        """The limit of each budget metric: the user's, else the ``reference`` label's mean effort."""
        out = dict(reference or {}) if self.needs_reference() else {}
        out = {m: float(v) for m, v in out.items() if m in BUDGET_METRICS}
        out.update(self.given())
        return {m: out[m] for m in BUDGET_METRICS if m in out}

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
