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
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from uvms import fields
from uvms.atomic import verify_beside
from uvms.controllers import REGISTRY, GainWarning
from uvms.observers import DOGains, observer_gains_type
from uvms.simulation.closed_loop import parse_label
from uvms.tune.machine import PLANAR_MACHINE
from uvms.tune.result import check_machine

__all__ = ["OBSERVER_PREFIX", "TUNE_FILE", "Tuned", "read_tuned"]

TUNE_FILE = "tune.json"
"""The file a tuning result's directory holds."""
OBSERVER_PREFIX = "observer."
"""How a tuning study names an observer gain (``observer.Gamma``)."""


@dataclass(frozen=True)
class Tuned:
    """A label's tuned gains: the controller's, and the observer's (None without one)."""

    gains: Any
    """A gains dataclass (planar), or a mapping of gain names to values (general: m per axis)."""
    observer_gains: Any | None
    """The observer's: a gains dataclass (planar), by name (general: ``{"Gamma": m values, "form": ...}``
    for ``do``, ``{"omega": m values}`` for ``eso``)."""


def read_tuned(
    directory: str | Path, machine: dict[str, Any] | None = None, observer_gain: str | None = None
) -> dict[str, Tuned]:
    """The tuned gains of every label in ``directory/tune.json``, checked.

    ``machine`` is the benchmark's (:func:`uvms.tune.machine.machine_of`; default the paper's planar
    system) and ``observer_gain`` a general benchmark's observer form: a result tuned elsewhere,
    or with another form, is refused.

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
    labels = data.get("labels") if isinstance(data, dict) else None
    if not isinstance(labels, dict):
        raise ValueError(f"{path}: labels = {labels!r}: must map each label to its result")
    machine = dict(PLANAR_MACHINE) if machine is None else machine
    remedy = (
        "tune on it: `uvms tune --scenario spatial` or a general scenario file"
        if machine["kind"] != "planar"
        else "tune on it: `uvms tune` without --scenario, or a planar scenario file"
    )
    check_machine(f"--tuned {directory}", data, machine, remedy)
    general = machine["kind"] != "planar"
    return {label: _entry(path, label, entry, general, observer_gain) for label, entry in labels.items()}


def _entry(path: Path, label: str, entry: Any, general: bool, observer_gain: str | None) -> Tuned:
    """One label's tuned gains, their names checked, and their values (a planar result's).

    A general result's values are checked by the benchmark's sweep
    (:func:`uvms.simulation.spatial.resolve_spatial`) before any run; here its names, and its
    observer's form against ``observer_gain``.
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
    if general and obs_type is DOGains:  # a general do's gains: Γ per axis and the form it is read in
        theirs = {"Gamma", "form"}
    else:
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
    if general and obs_type is DOGains:
        return _general(where, mine, obs, observer_gain)
    if general:  # another observer's settings by name, checked by the benchmark's sweep
        return Tuned(mine, obs if obs_type is not None else None)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", GainWarning)
            tuned = fields.from_dict(gains_type, mine, f"{where}.gains")
            tuned_obs = None if obs_type is None else fields.from_dict(obs_type, obs, f"{where}.gains")
    except ValueError as exc:
        raise ValueError(str(exc).replace("\n", "; ")) from None
    return Tuned(tuned, tuned_obs)


def _general(where: str, mine: dict[str, Any], obs: dict[str, Any], observer_gain: str | None) -> Tuned:
    """A general result's label with the disturbance observer: its Γ present, read in the benchmark's form."""
    if "Gamma" not in obs:
        raise ValueError(f"{where}.gains: no observer.Gamma for a label with the observer")
    form = obs.get("form")
    if observer_gain is not None and form != observer_gain:
        raise ValueError(
            f"{where}.gains.observer.form = {form!r}: the benchmark's observer form is {observer_gain!r}, "
            "and Γ means another thing in another form; tune with the benchmark's form"
        )
    return Tuned(mine, {"Gamma": obs["Gamma"], "form": form})
