"""The outcome of a tuning study, as ``tune.json`` holds it, and its reader.

``tune.json``::

    {"labels": {LABEL: {
        "gains": {FIELD: value, ...,           # every field of the controller's gains, tuned or not,
                  "observer.FIELD": value},    # keyed as in a scenario file's [gains.KEY], then the
                                               # observer's ([observer.do]) prefixed, if it has one
        "tuned": {PARAM: value},               # the searched values (one per gain, both axes)
        "trial": n, "feasible_trials": n, "train_rms": m,
        "test_rms": m, "test_rms_x": m, "test_rms_y": m,       # held-out seeds, means [m]
        "control_energy": N² s, "hf_share": - | null, "chattering": N/s, "diverged": n,
        "within_budget": bool, "budget_miss": {METRIC: fraction over its limit},
        "default": {the same measures of the base (rule-based) gains on the same test seeds},
        "trials": [{"number", "rms", "control_energy", "hf_share", "feasible"}, ...]}},
     "budget": {"limits": {METRIC: limit}, "reference": LABEL | null, "from_reference": [METRIC],
                "met_by": [LABEL, ...]},
     "objective": "...", "seed": s, "trials": n, "train_seeds": [...], "test_seeds": [...],
     "duration": s, "versions": {...}}

``within_budget`` and ``budget_miss`` judge the test means against the limits; ``budget.met_by``
lists the labels whose search found a feasible trial.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from optuna.trial import FrozenTrial

from uvms import fields
from uvms.atomic import verify_beside
from uvms.tune.budget import excess
from uvms.tune.measure import Measures
from uvms.tune.space import OBSERVER_PREFIX, LabelSpace

__all__ = ["OBJECTIVE", "label_result", "load_tune", "measures_dict", "split_gains"]

OBJECTIVE = (
    "minimise the mean over the training seeds of the run's RMS tracking error "
    "sqrt(rms_x^2 + rms_y^2) [m], with every budget metric's mean at or under its limit and no run diverged"
)


def measures_dict(m: Measures, limits: dict[str, float], prefix: str = "test_") -> dict[str, Any]:
    """The measures of a set of gains on the test seeds, judged against the limits."""
    over = {k: v for k, v in excess(m.effort(), limits).items() if v > 0}
    return {
        f"{prefix}rms": m.rms,
        f"{prefix}rms_x": m.rms_x,
        f"{prefix}rms_y": m.rms_y,
        "control_energy": m.control_energy,
        "hf_share": m.hf_share,
        "chattering": m.chattering,
        "diverged": m.diverged,
        "within_budget": not over,
        "budget_miss": over,
    }


def _gains(gains: Any, observer: Any) -> dict[str, Any]:
    own = fields.to_dict(gains)
    theirs = {} if observer is None else fields.to_dict(observer)
    return {"gains": {**own, **{OBSERVER_PREFIX + k: v for k, v in theirs.items()}}}


def split_gains(gains: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any] | None]:
    """A ``gains`` entry of ``tune.json`` as the controller's and the observer's (None if none)."""
    own = {k: v for k, v in gains.items() if not k.startswith(OBSERVER_PREFIX)}
    theirs = {k.removeprefix(OBSERVER_PREFIX): v for k, v in gains.items() if k.startswith(OBSERVER_PREFIX)}
    return own, theirs or None


def label_result(
    space: LabelSpace,
    trials: list[FrozenTrial],
    best: FrozenTrial,
    tuned: Measures,
    default: Measures,
    limits: dict[str, float],
    is_feasible: Any,
) -> dict[str, Any]:
    """One label's entry of ``tune.json``."""
    gains, observer = space.gains_at(best.params)
    return {
        **_gains(gains, observer),
        "tuned": dict(best.params),
        "trial": best.number,
        "feasible_trials": sum(bool(is_feasible(t)) for t in trials),
        "train_rms": best.value,
        **measures_dict(tuned, limits),
        "default": {**_gains(space.gains, space.observer_gains), **measures_dict(default, limits)},
        "trials": [
            {
                "number": t.number,
                "params": dict(t.params),
                "rms": t.user_attrs.get("rms"),
                "control_energy": t.user_attrs.get("control_energy"),
                "hf_share": t.user_attrs.get("hf_share"),
                "diverged": t.user_attrs.get("diverged"),
                "feasible": bool(is_feasible(t)),
            }
            for t in trials
        ],
    }


def load_tune(folder: str | Path) -> dict[str, Any]:
    """The ``tune.json`` of a study folder (or the file itself), verified and checked for its keys.

    Raises ``ValueError`` naming the file: a failing or missing checksum
    (:class:`uvms.atomic.StoredFileError`), unreadable JSON, missing top-level keys.
    """
    path = Path(folder)
    path = path / "tune.json" if path.is_dir() else path
    verify_beside(
        path,
        path.with_name("study.json"),
        f"`uvms tune ... --out {path.parent} --resume` writes it again from the journal",
    )
    try:
        data: Any = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: cannot read a tuning result: {exc}") from None
    missing = [
        k for k in ("labels", "budget", "seed", "versions") if not isinstance(data, dict) or k not in data
    ]
    if missing:
        raise ValueError(f"{path}: not a tuning result (no {', '.join(missing)})")
    return dict(data)
