"""Tuned gains for the benchmark: read from a tuning result's ``tune.json`` (``uvms tune --out DIR``).

The file's schema is ``{"labels": {label: {"gains": {...}, "test_rms": ..., "control_energy": ...,
"within_budget": bool}}, ...}``; of it the benchmark reads each label's ``gains``: the controller's
gain field names as in scenario and sweep files (``K``, ``Phi``, ``lam``, ...; a number sets both
axes of a per-axis gain) and, for a label with an observer, its settings (``Gamma``, or
``observer.Gamma`` as the tuning study names it; ``observer.omega`` of ``eso``). Everything is
checked when the file is read: an unknown label, a gain its controller or observer does not have,
a value the gains refuse (a general result's values: by the benchmark's sweep, before any run).

A result records the machine it was tuned on (``plant``: :func:`uvms.tune.machine.machine_of`; a file
without it was tuned on the paper's planar system): gains tuned on another machine or task than the
benchmark's are refused in one line (:func:`uvms.tune.result.check_machine`). A general result's
gains are one value per task axis, and its observer's ``observer.Gamma`` is read in its
``observer.form``, which must be the benchmark's.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from uvms.atomic import verify_beside
from uvms.controllers import REGISTRY
from uvms.observers import DOGains, observer_gains_type
from uvms.simulation.closed_loop import parse_label
from uvms.tune.machine import PAPER_MACHINE
from uvms.tune.result import check_machine
from uvms.tune.space import OBSERVER_PREFIX

__all__ = ["OBSERVER_PREFIX", "TUNE_FILE", "Tuned", "read_tuned", "tuned_of"]

TUNE_FILE = "tune.json"
"""The file a tuning result's directory holds."""


@dataclass(frozen=True)
class Tuned:
    """A label's tuned gains: the controller's, and the observer's (None without one)."""

    gains: Any
    """A mapping of gain names to values (one, or one per task axis)."""
    observer_gains: Any | None
    """The observer's settings by name: ``{"Gamma": per axis, "form": ..., "coupling": ...}`` for
    ``do`` (``coupling`` where the result has it), ``{"omega": per axis}`` for ``eso``."""


def read_tuned(
    directory: str | Path, machine: dict[str, Any] | None = None, observer_gain: str | None = None
) -> dict[str, Tuned]:
    """The tuned gains of every label in ``directory/tune.json``, checked.

    ``machine`` is the benchmark's (:func:`uvms.tune.machine.machine_of`; default the paper's,
    :data:`~uvms.tune.machine.PAPER_MACHINE`) and ``observer_gain`` the benchmark's observer form:
    a result tuned elsewhere, or with another form, is refused.

    Raises
    ------
    ValueError
        One line naming the file, the label or gain and the value, for a missing or unreadable
        file, a file without ``labels``, an unknown label, an unknown or invalid gain.
    """
    path = Path(directory) / TUNE_FILE
    if not path.is_file():
        raise ValueError(f"--tuned {directory}: no {TUNE_FILE} there (write one with `uvms tune --out`)")
    verify_beside(
        path,
        path.with_name("study.json"),
        f"`uvms tune ... --out {directory} --resume` writes it again from its journal",
    )
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: cannot be read as JSON: {exc}") from None
    machine = dict(PAPER_MACHINE) if machine is None else machine
    remedy = (
        "tune on it: `uvms tune` with the benchmark's --scenario, a scenario file or --model (any machine)"
    )
    check_machine(f"--tuned {directory}", data, machine, remedy)
    return tuned_of(str(path), data, observer_gain)


def tuned_of(where: str, data: Any, observer_gain: str | None = None) -> dict[str, Tuned]:
    """The tuned gains of every label of a tuning outcome ``data`` (``tune.json``'s content), checked.

    ``where`` names it in an error (a file, or ``benchmark.json: tuning.studies.KEY``); its machine
    is the caller's to check (:func:`~uvms.tune.result.check_machine`).
    """
    labels = data.get("labels") if isinstance(data, dict) else None
    if not isinstance(labels, dict):
        raise ValueError(f"{where}: labels = {labels!r}: must map each label to its result")
    return {label: _entry(where, label, entry, observer_gain) for label, entry in labels.items()}


def _entry(path: str, label: str, entry: Any, observer_gain: str | None) -> Tuned:
    """One label's tuned gains by name, their names checked (their values by the benchmark's sweep).

    The values are checked by the benchmark's sweep (:func:`uvms.simulation.general.resolve_general`)
    before any run; here the names, and the disturbance observer's form against ``observer_gain``.
    """
    where = f"{path}: labels.{label}"
    try:
        controller, observer = parse_label(label)
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None
    gains = entry.get("gains") if isinstance(entry, dict) else None
    if not isinstance(gains, dict):
        raise ValueError(f"{where}.gains = {gains!r}: must map gain names to values")
    gains_type = REGISTRY[controller].gains
    obs_type = observer_gains_type(observer)
    own = {f.name for f in dataclasses.fields(gains_type)}
    theirs = set() if obs_type is None else {f.name for f in dataclasses.fields(obs_type)}
    mine: dict[str, Any] = {}
    obs: dict[str, Any] = {}
    for key, value in gains.items():
        name = key.removeprefix(OBSERVER_PREFIX)
        if key in own:
            mine[key] = value
        elif name in theirs:
            obs[name] = value
        else:
            known = ", ".join([*sorted(own), *(OBSERVER_PREFIX + n for n in sorted(theirs))])
            raise ValueError(f"{where}.gains.{key} = {value!r}: {label} has no such gain; known: {known}")
    if obs_type is DOGains:
        return _with_do(where, mine, obs, observer_gain)
    return Tuned(mine, obs if obs_type is not None else None)


def _with_do(where: str, mine: dict[str, Any], obs: dict[str, Any], observer_gain: str | None) -> Tuned:
    """A label with the disturbance observer: its Γ present, read in the benchmark's form.

    A result without ``observer.form`` (the paper's, before its study was the general one) has
    the paper's diagonal Γ.
    """
    if "Gamma" not in obs:
        raise ValueError(f"{where}.gains: no observer.Gamma for a label with the observer")
    form = obs.setdefault("form", "diagonal")
    if observer_gain is not None and form != observer_gain:
        raise ValueError(
            f"{where}.gains.observer.form = {form!r}: the benchmark's observer form is {observer_gain!r}, "
            "and Γ means another thing in another form; tune with the benchmark's form"
        )
    return Tuned(mine, obs)
