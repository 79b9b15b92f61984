"""Tuned gains for the benchmark: read from a tuning result's ``tune.json`` (``uvms tune --out DIR``).

The file's schema is ``{"labels": {label: {"gains": {...}, "test_rms": ..., "control_energy": ...,
"within_budget": bool}}, ...}``; of it the benchmark reads each label's ``gains``: the controller's
gain field names as in scenario and sweep files (``K``, ``Phi``, ``lam``, ...; a number sets both
axes of a per-axis gain) and, for a label with the disturbance observer, its gains (``Gamma``, or
``observer.Gamma`` as the tuning study names it). Everything is checked when the file is read: an
unknown label, a gain its controller or observer does not have, a value the gains refuse.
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
from uvms.observers import observer_gains_type
from uvms.simulation.closed_loop import parse_label

__all__ = ["OBSERVER_PREFIX", "TUNE_FILE", "Tuned", "read_tuned"]

TUNE_FILE = "tune.json"
"""The file a tuning result's directory holds."""
OBSERVER_PREFIX = "observer."
"""How a tuning study names an observer gain (``observer.Gamma``)."""


@dataclass(frozen=True)
class Tuned:
    """A label's tuned gains: the controller's, and the observer's (None without one)."""

    gains: Any
    observer_gains: Any | None


def read_tuned(directory: str | Path) -> dict[str, Tuned]:
    """The tuned gains of every label in ``directory/tune.json``, checked.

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
    return {label: _entry(path, label, entry) for label, entry in labels.items()}


def _entry(path: Path, label: str, entry: Any) -> Tuned:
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
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", GainWarning)
            tuned = fields.from_dict(gains_type, mine, f"{where}.gains")
            tuned_obs = None if obs_type is None else fields.from_dict(obs_type, obs, f"{where}.gains")
    except ValueError as exc:
        raise ValueError(str(exc).replace("\n", "; ")) from None
    return Tuned(tuned, tuned_obs)
