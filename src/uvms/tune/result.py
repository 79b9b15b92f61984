"""The outcome of a tuning study, as ``tune.json`` holds it, and its reader.

``tune.json``::

    {"plant": {"kind": "planar" | "general", "model": NAME, "task_dim": m},
     "observer_gain": FORM,                    # a general observer's gain form only
     "labels": {LABEL: {
        "gains": {FIELD: value, ...,           # every field of the controller's gains, tuned or not,
                  "observer.FIELD": value},    # keyed as in a scenario file's [gains.KEY], then the
                                               # observer's ([observer.KEY]: observer.Gamma of do,
                                               # observer.omega of eso) prefixed, if it has one;
                                               # a general one's per-axis gains: m values each
        "tuned": {PARAM: value},               # the searched values (one per gain, both axes)
        "trial": n, "feasible_trials": n, "train_rms": m,
        "test_rms": m, "test_rms_x": m, "test_rms_y": m,       # held-out seeds, means [m]
        "test_rms_z": m,                                       # a third position axis only
        "thrust_energy": N² s, "saturation_share": -,           # a machine with thrusters only
        "control_energy": N² s, "hf_share": - | null, "chattering": N/s, "diverged": n,
        "within_budget": bool, "budget_miss": {METRIC: fraction over its limit},
        "default": {the same measures of the base (rule-based) gains on the same test seeds},
        "trials": [{"number", "params", "rms", "control_energy", "hf_share", "thrust_energy"
                    (with thrusters), "diverged", "feasible"}, ...]}},
     "budget": {"limits": {METRIC: limit}, "reference": LABEL | null, "from_reference": [METRIC],
                "met_by": [LABEL, ...]},
     "objective": "...", "seed": s, "trials": n, "train_seeds": [...], "test_seeds": [...],
     "duration": s, "versions": {...}}

``within_budget`` and ``budget_miss`` judge the test means against the limits; ``budget.met_by``
lists the labels whose search found a feasible trial. ``plant`` is the machine the gains were tuned on
(:func:`uvms.tune.machine.machine_of`); a file without it (written before general scenarios were
tuned) was tuned on the paper's planar system. :func:`check_machine` refuses gains tuned on
another machine or task.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from optuna.trial import FrozenTrial

from uvms.atomic import verify_beside
from uvms.tune.budget import excess
from uvms.tune.machine import PAPER_MACHINE, PLANAR_MACHINE
from uvms.tune.measure import OPTIONAL_MEANS, Measures
from uvms.tune.space import OBSERVER_PREFIX, LabelSpace, flat_gains

__all__ = [
    "check_machine",
    "label_result",
    "load_tune",
    "machine_text",
    "measures_dict",
    "objective",
    "split_gains",
    "tuned_machine",
]


def objective(task_dim: int) -> str:
    """The objective a study records, on a task of dimension ``task_dim`` (its position axes, at most 3)."""
    axes = " + ".join(f"rms_{a}^2" for a in ("x", "y", "z")[: min(task_dim, 3)])
    where = " of the task's position" if task_dim > 2 else ""
    return (
        f"minimise the mean over the training seeds of the run's RMS tracking error sqrt({axes}) [m]{where}, "
        "with every budget metric's mean at or under its limit and no run diverged"
    )


def measures_dict(m: Measures, limits: dict[str, float], prefix: str = "test_") -> dict[str, Any]:
    """The measures of a set of gains on the test seeds, judged against the limits."""
    over = {k: v for k, v in excess(m.effort(tuple(limits)), limits).items() if v > 0}
    general = {
        (f"{prefix}{k}" if k == "rms_z" else k): getattr(m, k)
        for k in OPTIONAL_MEANS
        if getattr(m, k) is not None
    }
    return {
        f"{prefix}rms": m.rms,
        f"{prefix}rms_x": m.rms_x,
        f"{prefix}rms_y": m.rms_y,
        **({f"{prefix}rms_z": general.pop(f"{prefix}rms_z")} if f"{prefix}rms_z" in general else {}),
        "control_energy": m.control_energy,
        "hf_share": m.hf_share,
        "chattering": m.chattering,
        **general,
        "diverged": m.diverged,
        "within_budget": not over,
        "budget_miss": over,
    }


def _gains(gains: Any, observer: Any) -> dict[str, Any]:
    return {"gains": flat_gains(gains, observer)}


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
                # every budget metric: thrust_energy too on a machine with thrusters (the report
                # of a budget no label met names each one of the best trial)
                **{m: t.user_attrs.get(m) for m in ("control_energy", "hf_share", *limits)},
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


def tuned_machine(data: dict[str, Any]) -> dict[str, Any]:
    """The machine a ``tune.json`` was tuned on (a file without one: the paper's planar system).

    An older file's ``planar`` kind (:data:`~uvms.tune.machine.PLANAR_MACHINE`) is the paper's
    study, whose gains by name per axis (x, y) are the general form's on ``paper-planar``: it is
    read as :data:`~uvms.tune.machine.PAPER_MACHINE`.
    """
    machine = data.get("plant")
    found = dict(machine) if isinstance(machine, dict) else dict(PLANAR_MACHINE)
    return dict(PAPER_MACHINE) if found == PLANAR_MACHINE else found


def machine_text(machine: dict[str, Any]) -> str:
    """``bluerov2-heavy-alpha (general, task_dim 3)``."""
    return f"{machine.get('model')} ({machine.get('kind')}, task_dim {machine.get('task_dim')})"


def check_machine(where: str, data: dict[str, Any], machine: dict[str, Any], remedy: str) -> None:
    """Refuse in one line a tuning result tuned on another machine or task than ``machine``.

    ``where`` names the result (``--tuned DIR``); ``remedy`` says what to do instead.
    """
    tuned = tuned_machine(data)
    keys = ("kind", "model", "task_dim")
    if any(tuned.get(k) != machine.get(k) for k in keys):
        raise ValueError(
            f"{where}: tuned on {machine_text(tuned)}, but this run is on {machine_text(machine)}; "
            f"gains tuned on one machine or task are not another's ({remedy})"
        )
