"""``benchmark.json``: its layout checked (:func:`problems`), read (:func:`load`) and compared.

The layout (schema 1, docs/benchmark.md) is::

    {"schema": 1, "suite_version": "1", "code_version": "0.1.0+<source hash>",
     "machine": {...}, "versions": {...}, "created": "...Z", "wall_s": 12.3,
     "protocol": {"quick", "seeds", "base_seed", "duration", "noise", "statistic", "band"},
     "suite": [{"name", "description", "uncertainty", "uncertainty_model", "initial_offset"}],
     "labels": [...], "tuned_from": null,
     "rows": [{"scenario", "label", "tuned", "gains", "seeds", "completed", "diverged",
               "rms", "rms_band", ..., "chattering", "chattering_band"}]}

A general suite's document (``"suite_version": "spatial-1"``) also has ``"plant": {"kind",
"model", "task_dim"}`` (the machine simulated; ``machine`` is the computer it ran on),
``"base"`` (the base scenario and gains its suite's changes apply to) and
``"metrics"`` (its rows' metrics, :data:`~uvms.benchmark.run.GENERAL_ROW_METRICS`); a document
without ``metrics`` has :data:`~uvms.benchmark.run.ROW_METRICS`, and each suite entry of a general
suite is ``{"name", "description", "changes"}``. A suite whose entries have machines of their own
(suite 2) lists each entry's ``base``, ``plant``, ``metrics`` and ``scenario`` too (``drawn``: the
rule of each field drawn per seed), a row of an entry that draws fields their values per seed index
(``"drawn": {"current_direction": [...]}``), and a metric the row's machine has not is ``null``;
its rows also have :data:`~uvms.benchmark.run.OWN_ROW_METRICS` (``e_max``,
``max_posture_deviation_deg``), and a run with ``--tune`` (or ``--tuned DIR``) stores its tuned gains
under ``tuning`` (:mod:`uvms.benchmark.tuning`: ``{"suite_version", "protocol", "labels",
"scenarios": {entry: group}, "drawn": {group: {field: value}}, "studies": {group: tune.json's
content}, "wall_s", "from"}``).

A metric is the median over the completed seeds and its band ``[p05, p95]``; ``null`` where no
run completed. :func:`changes` says what differs between two documents: the suite, the protocol,
rows that appear or disappear, and every metric whose median moved by more than a tolerance.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from uvms.atomic import SIDECAR, verify
from uvms.benchmark.run import GENERAL_ROW_METRICS, OWN_ROW_METRICS, ROW_METRICS, SCHEMA, row_metrics
from uvms.benchmark.suite import OWN_MACHINES, SUITES

__all__ = ["TOLERANCE", "Change", "changes", "load", "problems", "row_key"]

TOLERANCE = 1e-9
"""Relative change of a median below which :func:`changes` counts it as unchanged."""

_TOP = {
    "schema": int,
    "suite_version": str,
    "code_version": str,
    "machine": dict,
    "versions": dict,
    "created": str,
    "wall_s": float,
    "protocol": dict,
    "suite": list,
    "labels": list,
    "rows": list,
}
_PROTOCOL = {"quick": bool, "seeds": int, "base_seed": int, "duration": float, "band": list}
_ROW = {
    "scenario": str,
    "label": str,
    "tuned": bool,
    "gains": dict,
    "seeds": int,
    "completed": int,
    "diverged": int,
}


def _is(value: Any, kind: type) -> bool:
    if kind is float:
        return isinstance(value, int | float) and not isinstance(value, bool)
    if kind is int:
        return isinstance(value, int) and not isinstance(value, bool)
    return isinstance(value, kind)


def _number_or_null(value: Any) -> bool:
    return value is None or (_is(value, float) and math.isfinite(value))


def problems(doc: Any) -> list[str]:
    """Every way ``doc`` departs from the layout, one line each (none for a valid document)."""
    if not isinstance(doc, dict):
        return [f"the document is {type(doc).__name__}, not an object"]
    out = []
    for key, kind in _TOP.items():
        if key not in doc:
            out.append(f"{key}: missing")
        elif not _is(doc[key], kind):
            out.append(f"{key} = {doc[key]!r}: must be {kind.__name__}")
    if "tuned_from" not in doc or not (doc["tuned_from"] is None or isinstance(doc["tuned_from"], str)):
        out.append(f"tuned_from = {doc.get('tuned_from')!r}: must be a directory name or null")
    if out:
        return out
    if doc["schema"] != SCHEMA:
        out.append(f"schema = {doc['schema']!r}: this uvms reads schema {SCHEMA}")
    if doc["suite_version"] not in SUITES:
        out.append(f"suite_version = {doc['suite_version']!r}: unknown; known: {', '.join(SUITES)}")
    for key, kind in _PROTOCOL.items():
        if not _is(doc["protocol"].get(key), kind):
            out.append(f"protocol.{key} = {doc['protocol'].get(key)!r}: must be {kind.__name__}")
    known = (*ROW_METRICS, *(m for m in GENERAL_ROW_METRICS if m not in ROW_METRICS))
    if doc["suite_version"] in OWN_MACHINES:  # suite 2's rows: the peak error and posture too
        known = (*known, *OWN_ROW_METRICS)
    tuning = doc.get("tuning")
    if tuning is not None and not (
        isinstance(tuning, dict)
        and isinstance(tuning.get("studies"), dict)
        and isinstance(tuning.get("scenarios"), dict)
    ):
        out.append("tuning: must be an object with studies and scenarios (uvms.benchmark.tuning)")
    listed = doc.get("metrics", list(ROW_METRICS))
    if not (isinstance(listed, list) and listed and all(m in known for m in listed)):
        out.append(f"metrics = {listed!r}: must list metrics among {', '.join(known)}")
        return out
    if "plant" in doc and not (
        isinstance(doc["plant"], dict) and {"kind", "model", "task_dim"} <= set(doc["plant"])
    ):
        out.append(f"plant = {doc['plant']!r}: must be {{'kind', 'model', 'task_dim'}}")
    metrics = row_metrics(doc)
    names = [s.get("name") for s in doc["suite"] if isinstance(s, dict)]
    if len(names) != len(doc["suite"]) or not all(isinstance(n, str) for n in names):
        out.append("suite: every entry must be an object with a name")
    for i, entry in enumerate(doc["suite"]):
        if not (isinstance(entry, dict) and "plant" in entry):
            continue
        if not (isinstance(entry["plant"], dict) and {"kind", "model", "task_dim"} <= set(entry["plant"])):
            out.append(f"suite[{i}].plant = {entry['plant']!r}: must be {{'kind', 'model', 'task_dim'}}")
    seen = set()
    for i, row in enumerate(doc["rows"]):
        where = f"rows[{i}]"
        if not isinstance(row, dict):
            out.append(f"{where}: must be an object")
            continue
        bad = [
            f"{where}.{k} = {row.get(k)!r}: must be {t.__name__}"
            for k, t in _ROW.items()
            if not _is(row.get(k), t)
        ]
        out.extend(bad)
        if bad:
            continue
        if row["scenario"] not in names:
            out.append(
                f"{where}.scenario = {row['scenario']!r}: not in the suite ({', '.join(map(str, names))})"
            )
        if row["label"] not in doc["labels"]:
            out.append(f"{where}.label = {row['label']!r}: not in labels")
        if row["completed"] + row["diverged"] != row["seeds"]:
            out.append(
                f"{where}: completed + diverged = {row['completed'] + row['diverged']}, "
                f"not seeds = {row['seeds']}"
            )
        drawn = row.get("drawn", {})
        if not (
            isinstance(drawn, dict)
            and all(
                isinstance(v, list) and len(v) == row["seeds"] and all(_is(x, float) for x in v)
                for v in drawn.values()
            )
        ):
            out.append(f"{where}.drawn = {drawn!r}: must map each drawn field to its value per seed")
        key = row_key(row)
        if key in seen:
            out.append(f"{where}: a second row for {key}")
        seen.add(key)
        for name in metrics:
            value, band = row.get(name, "missing"), row.get(f"{name}_band", "missing")
            if not _number_or_null(value):
                out.append(f"{where}.{name} = {value!r}: must be a finite number or null")
            if not (isinstance(band, list) and len(band) == 2 and all(_number_or_null(v) for v in band)):
                out.append(f"{where}.{name}_band = {band!r}: must be [p05, p95]")
            elif value is not None and None not in band and not band[0] <= value <= band[1]:
                out.append(f"{where}.{name} = {value!r}: outside its band {band!r}")
    return out


def load(path: str | Path) -> dict[str, Any]:
    """Read and check a ``benchmark.json``; a one-line ``ValueError`` naming the file if it is not one.

    The file is verified against its checksum record (``benchmark.json.sha256`` beside it) first.
    """
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{path}: is a directory; give its benchmark.json")
    if not path.exists():
        raise ValueError(f"{path}: no such file")
    verify(
        path,
        None,
        f"copy {path.name}{SIDECAR} along with it, or run `uvms benchmark --out DIR` again to write both",
    )
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: cannot be read as JSON: {exc}") from None
    found = problems(doc)
    if found:
        more = f" (and {len(found) - 1} more)" if len(found) > 1 else ""
        raise ValueError(f"{path}: not a benchmark result: {found[0]}{more}")
    result: dict[str, Any] = doc
    return result


def row_key(row: dict[str, Any]) -> str:
    """A row's identity: ``scenario / label (default gains)`` or ``(tuned gains)``."""
    return f"{row['scenario']} / {row['label']} ({'tuned' if row['tuned'] else 'default'} gains)"


@dataclass(frozen=True)
class Change:
    """One difference between two results: what (``row``, or a top-level key) and how."""

    row: str
    """The row's key (:func:`row_key`), or ``""`` for the document as a whole."""
    what: str
    """``added``, ``removed``, a metric's name, or a top-level key (``suite_version``, ...)."""
    old: Any
    new: Any

    def text(self) -> str:
        """One line: ``paper-under-80 / csmc (default gains): rms 0.0108 → 0.0121 (+12 %)``."""
        if self.what in ("added", "removed"):
            return f"{self.row}: {self.what}"
        where = f"{self.row}: " if self.row else ""
        rel = ""
        if isinstance(self.old, int | float) and isinstance(self.new, int | float) and self.old:
            rel = f" ({(self.new - self.old) / abs(self.old):+.3g} relative)"
        return f"{where}{self.what} {_show(self.old)} → {_show(self.new)}{rel}"


def _show(value: Any) -> str:
    return f"{value:.6g}" if isinstance(value, float) else json.dumps(value)


def changes(old: dict[str, Any], new: dict[str, Any], tolerance: float = TOLERANCE) -> list[Change]:
    """What changed from ``old`` to ``new``: the suite, the protocol, the code, each row.

    A row is matched by scenario, label and gains kind; a metric changed when its median or a
    bound of its band moved by more than ``tolerance`` relatively, or became (or stopped being)
    null; a row's gains or diverged count changed are changes too.
    """
    out = [
        Change("", key, old.get(key), new.get(key))
        for key in ("suite_version", "code_version", "protocol", "plant", "base")
        if old.get(key) != new.get(key)
    ]
    before = {row_key(r): r for r in old["rows"]}
    after = {row_key(r): r for r in new["rows"]}
    out += [Change(key, "removed", None, None) for key in before if key not in after]
    for key, row in after.items():
        if key not in before:
            out.append(Change(key, "added", None, None))
            continue
        was = before[key]
        for name in ("gains", "diverged"):
            if was.get(name) != row.get(name):
                out.append(Change(key, name, was.get(name), row.get(name)))
        for name in row_metrics(new):
            a, b = was.get(name), row.get(name)
            bands = zip(was.get(f"{name}_band") or [], row.get(f"{name}_band") or [], strict=False)
            if _moved(a, b, tolerance) or any(_moved(x, y, tolerance) for x, y in bands):
                out.append(Change(key, name, a, b))
    return out


def _moved(a: Any, b: Any, tolerance: float) -> bool:
    if a is None or b is None:
        return (a is None) != (b is None)
    return bool(abs(b - a) > tolerance * max(abs(a), abs(b)))
