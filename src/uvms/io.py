"""The one reader and writer of results: run folders, comparisons and sweep stores.

Everything above the sweeps layer reads and writes results here, as typed records
(:class:`RunRecord`, :class:`ComparisonRecord`, :class:`SweepData`), never by parsing the files
itself.

A run directory holds

- ``run.parquet``: the decimated log, one column per logged number by the one log schema (its
  names and units, :data:`uvms.simulation.log.SCHEMA`; :func:`uvms.simulation.log.general_frame`),
  sized to the machine; ``pandas.read_parquet("run.parquet")`` opens it. The JSON below is
  also stored in the file's metadata under the key ``uvms``, so the table describes itself;
- ``run.json``: the run's description (:meth:`uvms.simulation.result.Result.description`: kind,
  label, controller, observer, seed, machine, gains, the scenario, the current, the metrics, the
  status, the end state) and the package versions. One shape for every machine: a paper run's
  folder is a general run's whose scenario is the paper's planar one. A planar run folder of an
  older uvms (no ``kind``) is refused in one line (:data:`OLDER_RUN`); run it again.

A comparison directory (``uvms compare --out``) holds ``table1.json`` (Table 1's rows and the
paper's numbers), ``fig3``/``fig4`` and one run directory per label, named by :func:`run_folder`.
A general comparison's (``uvms compare --scenario spatial --out``) holds ``spatial.json`` (its rows
and scenario), ``spatial.png`` and one run directory per label, whose ``view.html`` is the run's
interactive 3-D view.

A sweep directory's format is described once, in :mod:`uvms.sweeps.store` (the runner writes it as
it goes, and the layers point down only); :class:`SweepStore`, :func:`load_sweep` and
:class:`SweepData` are exported here for everything above.

Files are written atomically (:func:`uvms.atomic.atomic_write`: to a temporary name in the same
folder, then renamed), so a reader never sees half a file and an interrupted write leaves the
previous file intact. Each stored file has its checksum record beside it (``run.json.sha256``,
:func:`uvms.atomic.write_checked`), and every reader here verifies it first: a damaged file, one of
an older uvms, or a ``run.parquet`` of another run (the records of a run's two files name the
SHA-256 of its ``run.json``) is refused in one line naming the file. A comparison's table
(``table1.json``, ``spatial.json``) is tied the same way to the runs beside it
(:func:`comparison_group`): one copied in from another comparison folder is refused.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from uvms.atomic import atomic_write, json_safe, verify, write_checked, write_json, write_json_checked
from uvms.comparison import Comparison
from uvms.paper import TABLE1
from uvms.params import UVMSParams
from uvms.simulation.log import TASK_AXES, upgrade
from uvms.sweeps.store import SweepData, SweepStore, is_finished, is_spatial_sweep, load_sweep
from uvms.versions import versions

if TYPE_CHECKING:
    from uvms.simulation.result import Result

RUN_LOG = "run.parquet"
RUN_INFO = "run.json"
TABLE1_FILE = "table1.json"
SPATIAL_FILE = "spatial.json"

OLDER_RUN = (
    "a run folder of an older uvms (its run.json has the planar loop's keys, without 'kind'); this "
    "uvms reads the one run folder of every machine (docs/results.md)"
)
"""What a planar run folder of before the one :class:`~uvms.simulation.result.Result` is told."""


def log_frame(result: Result) -> pd.DataFrame:
    """The decimated log of a run, one column per logged number by the one schema, sized to its model."""
    return result.log_frame()


def run_folder(label: str) -> str:
    """The folder name of a label's run inside a comparison's output: ``nftsmc+do`` → ``nftsmc_do``.

    A Python controller's (``python:PythonCSMC+do``) → ``python-PythonCSMC_do``: no ``:`` in a
    folder name, and no compiled label's folder has a ``-`` (:data:`uvms.plugins.KEY_RULE`).
    """
    return label.replace("+", "_").replace(":", "-")


def describe(result: Result) -> dict[str, Any]:
    """Everything about a run but its log, in plain types: its ``run.json``.

    The result's own description (:meth:`~uvms.simulation.result.Result.description`) and the
    package versions it was computed with.
    """
    info: dict[str, Any] = json_safe({**result.description(), "versions": versions()})
    return info


def save_run(result: Result, directory: str | os.PathLike[str]) -> Path:
    """Write ``run.parquet`` (the log by the one schema) and ``run.json`` of ``result`` into ``directory``.

    Any run's result (:class:`~uvms.simulation.result.Result`); returns the folder.
    """
    folder = Path(directory)
    info = describe(result)
    table = pa.Table.from_pandas(result.log_frame(), preserve_index=False)
    table = table.replace_schema_metadata(
        {**(table.schema.metadata or {}), b"uvms": json.dumps(info).encode()}
    )
    write_run_files(folder, table, info)
    return folder


def write_run_files(folder: Path, table: pa.Table, info: dict[str, Any]) -> None:
    """Write a run's ``run.parquet`` and ``run.json``, each with its checksum record.

    Both records name the SHA-256 of ``run.json``'s text as their group, so that a ``run.parquet``
    copied from another run fails :func:`load_log` (the log is written first, the description
    that completes the run last).
    """
    text = json.dumps(json_safe(info), indent=2) + "\n"
    group = hashlib.sha256(text.encode("utf-8")).hexdigest()
    # No dictionary encoding: a log's floats hardly repeat, and trying it made a 1500 s planar log
    # (150,000 rows) take 2.6 s to write instead of 0.25 s, and a bigger file; that write is on the
    # path of a Ctrl-C, which must end within 2 s (issue 25).
    write_checked(folder / RUN_LOG, lambda tmp: pq.write_table(table, tmp, use_dictionary=False), group)
    write_checked(folder / RUN_INFO, lambda tmp: tmp.write_text(text), group)


RUN_AGAIN = "run `uvms simulate --out DIR` (or `uvms compare --out DIR`) again, with --force"


def comparison_group(directory: str | os.PathLike[str], labels: Iterable[str]) -> str:
    """The result id of a comparison's table (``table1.json``, ``spatial.json``): its runs, by label.

    The SHA-256 over each label and the group of its run folder's ``run.json`` record (the SHA-256
    of that run's description, :func:`write_run_files`), ``-`` where the folder holds no run. The
    table's checksum record names it, so that a table copied in from another comparison folder, or
    one whose run folders were swapped or removed since, is refused by its reader, as a part
    swapped between two sweeps is. A run folder's record that cannot be read counts as ``?`` (its
    own reader names it).
    """
    from uvms.atomic import StoredFileError, read_sidecar

    folder = Path(directory)
    h = hashlib.sha256()
    for label in labels:
        path = folder / run_folder(label) / RUN_INFO
        try:
            group = str(read_sidecar(path, "")["group"]) if path.is_file() else "-"
        except StoredFileError:
            group = "?"
        h.update(f"{label}\t{group}\n".encode())
    return h.hexdigest()


def _check_table_group(path: Path, rows: list[dict[str, Any]], again: str) -> None:
    """Refuse a comparison's table that is not of the runs beside it (:func:`comparison_group`).

    Each run's own record is checked first, so that a damaged run folder is named as itself, not
    as a table of other runs.
    """
    labels = [str(r["label"]) for r in rows]
    for label in labels:
        info = path.parent / run_folder(label) / RUN_INFO
        if info.is_file():
            verify(info, None, again)
    verify(path, comparison_group(path.parent, labels), again)


def load_log(directory: str | os.PathLike[str], again: str = RUN_AGAIN) -> pd.DataFrame:
    """The log of a saved run as a DataFrame (``pandas.read_parquet`` of ``run.parquet``), verified.

    Its columns are the log schema's (:data:`uvms.simulation.log.SCHEMA`): a file written before
    it has its old names renamed on read (:func:`uvms.simulation.log.upgrade`).

    Raises
    ------
    uvms.atomic.StoredFileError
        (a ``ValueError``) If ``run.json`` or ``run.parquet`` fails its checksum, has none, or the
        log belongs to another run; the message names the file and ends with ``again``.
    """
    folder = Path(directory)
    record = verify(folder / RUN_INFO, None, again)
    verify(folder / RUN_LOG, str(record["group"]), again)
    try:
        return upgrade(pd.read_parquet(folder / RUN_LOG))
    except (OSError, ValueError, pa.ArrowException) as exc:
        raise ValueError(f"{folder / RUN_LOG}: cannot be read ({exc}); {again}") from None


def load_info(directory: str | os.PathLike[str]) -> dict[str, Any]:
    """The ``run.json`` of a saved run, verified (:func:`read_json`)."""
    path = Path(directory) / RUN_INFO
    loaded = read_json(path, "the run's description", RUN_AGAIN)
    if not isinstance(loaded, dict):
        raise ValueError(f"{path}: not a run's description; {RUN_AGAIN}")
    return loaded


# --- typed records ------------------------------------------------------------------------------


@dataclass(frozen=True)
class RunRecord:
    """What a run's ``run.json`` says, typed (see :func:`describe` for the writing side).

    Attributes
    ----------
    directory
        The run's folder.
    label
        The run's label, e.g. ``"nftsmc+do"``.
    controller, observer
        Their registry names (None if the file does not say); a Python controller's run's
        controller is ``python:NAME``.
    seed
        The run's seed.
    gains, observer_gains
        Gains by name (pairs per axis as lists); None if absent. A general run's packed gains
        (``run.json`` ``gains``, one row per task axis) are by task axis (``{"x": [...], ...}``),
        its observer's ``observer_gamma`` as ``{"Gamma": [...]}``.
    scenario
        The scenario as plain types (:meth:`uvms.scenario.Scenario.to_dict`); empty if absent.
    metrics
        Every measure of the one :class:`uvms.metrics.Metrics` (None for NaN).
    completed
        False for a run that diverged (or, in a general run's ``status``, did not complete); None
        if the file does not say.
    t_end
        Time reached [s].
    versions
        The package versions the run was computed with.
    settings_from
        A Python controller's run: the compiled label whose observer and settings it took (None
        for a compiled label's run).
    """

    directory: Path
    label: str
    controller: str | None
    observer: str | None
    seed: int | None
    gains: dict[str, Any] | None
    observer_gains: dict[str, Any] | None
    scenario: dict[str, Any]
    metrics: dict[str, Any]
    completed: bool | None
    t_end: float | None
    versions: dict[str, str]
    settings_from: str | None = None

    @classmethod
    def from_dict(cls, info: dict[str, Any], directory: Path, label: str | None = None) -> RunRecord:
        """The record of a ``run.json``'s content; ``label`` if the file has none."""

        def mapping(key: str) -> dict[str, Any] | None:
            value = info.get(key)
            return value if isinstance(value, dict) else None

        completed = info.get("completed")
        if completed is None and isinstance(info.get("status"), str):  # a general run says its status
            completed = info["status"] == "completed"
        t_end = info.get("t_end")
        seed = info.get("seed")
        gains = info.get("gains")
        if isinstance(gains, list):  # the general loop's packed gains: one row per task axis
            gains = dict(zip(TASK_AXES, gains, strict=False))
        gamma = info.get("observer_gamma")
        return cls(
            directory=directory,
            label=str(info.get("label", label if label is not None else directory.name)),
            controller=None if info.get("controller") is None else str(info["controller"]),
            observer=None if info.get("observer") is None else str(info["observer"]),
            seed=seed if isinstance(seed, int) and not isinstance(seed, bool) else None,
            gains=gains if isinstance(gains, dict) else None,
            observer_gains=mapping("observer_gains")
            or ({"Gamma": gamma} if isinstance(gamma, list) else None),
            scenario=mapping("scenario") or {},
            metrics=mapping("metrics") or {},
            completed=completed if isinstance(completed, bool) else None,
            t_end=float(t_end) if isinstance(t_end, int | float) and not isinstance(t_end, bool) else None,
            versions={str(k): str(v) for k, v in (mapping("versions") or {}).items()},
            settings_from=None if info.get("settings_from") is None else str(info["settings_from"]),
        )

    @property
    def params(self) -> UVMSParams:
        """The plant's parameters (``scenario.params``); ``ValueError`` if the file has none."""
        try:
            return UVMSParams.from_dict(self.scenario["params"])
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"{self.directory / RUN_INFO}: not a run description ({exc!r})") from None


@dataclass(frozen=True)
class ComparisonRecord:
    """What a comparison directory holds (or the one run of ``uvms simulate --out``).

    Attributes
    ----------
    directory
        The folder.
    rows
        Table 1's rows (``table1.json``): label, controller, observer, seed, completed, every
        metric and the paper's numbers as ``paper_<metric>``.
    paper
        The paper's Table 1 by label.
    runs
        The runs whose ``run.json`` is present, by label.
    single
        The directory is one run (``uvms simulate --out``), not a comparison.
    scenario
        The scenario as plain types (``{}`` where the table does not hold it: older files).
    """

    directory: Path
    rows: list[dict[str, Any]]
    paper: dict[str, dict[str, float]]
    runs: dict[str, RunRecord]
    single: bool
    scenario: dict[str, Any] = field(default_factory=dict)


def read_json(path: Path, what: str, again: str) -> Any:
    """The JSON content of ``path``, verified against its checksum record (:func:`uvms.atomic.verify`).

    Raises ``ValueError`` naming the file, ``what`` and what to run ``again``: a failing or
    missing checksum (:class:`uvms.atomic.StoredFileError`), or content that is not JSON.
    """
    if path.exists():  # a missing one is named by the read below
        verify(path, None, again)
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: cannot read {what} ({exc}); {again}") from None


def read_run(
    directory: str | os.PathLike[str], again: str = "run `uvms simulate --out DIR` again"
) -> RunRecord:
    """The :class:`RunRecord` of a run directory's ``run.json``.

    Raises
    ------
    ValueError
        If ``run.json`` is missing, unreadable or not a run's description (no label or no
        metrics); the message ends with ``again``.
    """
    folder = Path(directory)
    info = read_json(folder / RUN_INFO, "the run's description", again)
    if not isinstance(info, dict) or "label" not in info or not isinstance(info.get("metrics"), dict):
        raise ValueError(f"{folder / RUN_INFO}: not a run's description; {again}")
    return _record(info, folder, None, again)


def _record(info: dict[str, Any], folder: Path, label: str | None, again: str) -> RunRecord:
    """The :class:`RunRecord` of a ``run.json``'s content; one line for a folder of an older uvms."""
    if "kind" not in info:
        raise ValueError(f"{folder}: {OLDER_RUN}; {again}")
    return RunRecord.from_dict(info, folder, label)


def save_comparison(comparison: Comparison, directory: str | os.PathLike[str], *, runs: bool = True) -> Path:
    """Write a comparison's run folders (:func:`run_folder` of each label), then its table, last.

    The table (``table1.json`` on the paper's scenario, ``spatial.json`` on a general one:
    :attr:`uvms.comparison.Loop.table`) holds the rows (:meth:`uvms.comparison.Comparison.rows`;
    NaN as null), the scenario and the published numbers beside them (``paper``, where the
    scenario has them); :func:`load_comparison` reads it back. ``runs=False``: the run folders are
    in place already (written as each run finished), only the table is written. The figures are
    the plots'.
    """
    from uvms.comparison import loop_of

    if not comparison.results:
        raise ValueError("comparison: no runs to save")
    folder = Path(directory)
    if runs:
        for result in comparison.results:
            save_run(result, folder / run_folder(result.label))
    loop = loop_of(comparison.results[0].scenario)
    rows = comparison.rows()
    doc: dict[str, Any] = {"rows": rows, "scenario": comparison.results[0].scenario.to_dict()}
    if loop.reference:
        doc["paper"] = loop.reference
    group = comparison_group(folder, (r["label"] for r in rows))
    write_json_checked(folder / loop.table, doc, group)
    return folder


def _runs_of(out: Path, rows: list[dict[str, Any]], again: str) -> dict[str, RunRecord]:
    """The :class:`RunRecord` of each row's run folder that has a ``run.json``, by label."""
    runs: dict[str, RunRecord] = {}
    for entry in rows:
        label = str(entry["label"])
        folder = out / run_folder(label)
        if (folder / RUN_INFO).is_file():
            info = read_json(folder / RUN_INFO, "the run's description", again)
            if isinstance(info, dict):
                runs[label] = _record(info, folder, label, again)
    return runs


TABLES = {
    TABLE1_FILE: ("Table 1", "a Table 1", "uvms compare --out {}"),
    SPATIAL_FILE: (
        "the spatial comparison",
        "a spatial comparison",
        "uvms compare --scenario spatial --out {}",
    ),
}
"""The comparison tables a folder may hold (either loop's), what each is called and what writes it."""


def read_table(path: Path) -> tuple[list[dict[str, Any]], dict[str, Any], dict[str, dict[str, float]] | None]:
    """A comparison table's rows, scenario (plain form; ``{}`` if absent) and published numbers.

    The one reader of :data:`TABLES`, verified against its checksum and the runs beside it.
    Raises ``ValueError`` naming the file and the command to run again: missing, unreadable, or
    not what :func:`save_comparison` writes (a non-empty list of rows, each with a label; a
    scenario that is an object or null).
    """
    what, kind, command = TABLES[path.name]
    again = f"run `{command.format(path.parent)}` again"
    doc = read_json(path, what, again)
    rows = doc.get("rows") if isinstance(doc, dict) else None
    scenario = (doc.get("scenario") or {}) if isinstance(doc, dict) else None
    if (
        not isinstance(rows, list)
        or not rows
        or not all(isinstance(r, dict) and "label" in r for r in rows)
        or not isinstance(scenario, dict)
    ):
        raise ValueError(f"{path}: not {kind} (no rows of {what} with a label, or no scenario); {again}")
    _check_table_group(path, rows, again)
    paper = doc.get("paper") if isinstance(doc, dict) else None
    return rows, scenario, paper if isinstance(paper, dict) else None


def load_comparison(directory: str | os.PathLike[str]) -> ComparisonRecord:
    """Read what ``uvms compare --out DIR`` (or ``uvms simulate --out DIR``) wrote.

    Either loop's comparison (its table, :data:`TABLES`: ``table1.json`` with the paper's numbers,
    ``spatial.json`` without), or one run (``run.json``).

    Raises
    ------
    ValueError
        If the folder holds no comparison and no run (the message says what to run first), or
        if its table or ``run.json`` cannot be read.
    """
    out = Path(directory)
    make = f"run `uvms compare --out {out}` first"
    if not out.is_dir():
        raise ValueError(f"no results directory at {out}: {make}")
    for name, (_, _, command) in TABLES.items():
        if (out / name).is_file():
            rows, scenario, paper = read_table(out / name)
            if paper is None:
                paper = TABLE1 if name == TABLE1_FILE else {}  # a table1.json always held them
            again = f"run `{command.format(out)}` again"
            return ComparisonRecord(
                out, rows, paper, _runs_of(out, rows, again), single=False, scenario=scenario
            )
    if (out / RUN_INFO).is_file():
        record = read_run(out, f"run `uvms simulate --out {out}` again")
        row: dict[str, Any] = {
            "label": record.label,
            "controller": record.controller,
            "observer": record.observer,
            "seed": record.seed,
            "completed": True if record.completed is None else record.completed,
            **record.metrics,
        }
        for name, value in TABLE1.get(record.label, {}).items():
            row[f"paper_{name}"] = value
        return ComparisonRecord(
            out, [row], TABLE1, {record.label: record}, single=True, scenario=record.scenario
        )
    if (out / "sweep.json").is_file():
        raise ValueError(  # the comparison goes elsewhere: --out refuses a folder with a sweep in it
            f"{out} holds a sweep, not a comparison: run `uvms compare --out DIR` into a new folder DIR, "
            f"then `uvms report DIR --sweep {out}`"
        )
    raise ValueError(f"{out} holds nothing to report (no table1.json, spatial.json or run.json): {make}")


def load_comparison_rows(directory: str | os.PathLike[str]) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """The rows and the scenario of a folder's ``spatial.json`` (:func:`read_table`)."""
    rows, scenario, _ = read_table(Path(directory) / SPATIAL_FILE)
    return rows, scenario


def is_general_run(directory: str | os.PathLike[str]) -> bool:
    """Whether ``directory`` holds a run whose scenario names its machine (``model``).

    Its views are its machine's (:func:`uvms.plots.motion.motion_of_folder`); a paper run, whose
    scenario is the planar one, has the paper's animation. ``run.json`` says ``"kind": "spatial"``
    (every run folder of this uvms).
    """
    path = Path(directory) / RUN_INFO
    if not path.is_file():
        return False
    try:
        info = json.loads(path.read_text())
    except (OSError, ValueError):
        return False
    scenario = info.get("scenario") if isinstance(info, dict) else None
    return (
        isinstance(info, dict)
        and info.get("kind") == "spatial"
        and isinstance(scenario, dict)
        and "model" in scenario
    )


def read_general_run(directory: str | os.PathLike[str]) -> tuple[dict[str, Any], pd.DataFrame]:
    """A saved general-loop run's description (``run.json``) and log (``run.parquet``), verified.

    Raises ``ValueError`` naming the file if either is missing or unreadable.
    """
    folder = Path(directory)
    again = "run `uvms compare --scenario spatial --out DIR` again"
    info = read_json(folder / RUN_INFO, "the run's description", again)
    if not isinstance(info, dict) or info.get("kind") != "spatial":  # the general loop's stored kind
        raise ValueError(f"{folder / RUN_INFO}: not the description of a run of the one loop; {again}")
    return info, load_log(folder, again)


__all__ = [
    "SPATIAL_FILE",
    "TABLE1_FILE",
    "TABLES",
    "ComparisonRecord",
    "RunRecord",
    "SweepData",
    "SweepStore",
    "atomic_write",
    "comparison_group",
    "describe",
    "is_finished",
    "is_general_run",
    "is_spatial_sweep",
    "load_comparison",
    "load_comparison_rows",
    "load_info",
    "load_log",
    "load_spatial_comparison",
    "load_sweep",
    "log_frame",
    "read_general_run",
    "read_json",
    "read_run",
    "read_table",
    "run_folder",
    "save_comparison",
    "save_run",
    "versions",
    "write_json",
]


# --- the old names of the general loop's store: thin aliases of the one path above ----------------


spatial_log_frame = log_frame
"""The old name of :func:`log_frame`."""
describe_spatial = describe
"""The old name of :func:`describe`."""
save_spatial_run = save_run
"""The old name of :func:`save_run`."""
save_spatial_comparison = save_comparison
"""The old name of :func:`save_comparison`."""
load_spatial_comparison = load_comparison_rows
"""The old name of :func:`load_comparison_rows`."""
is_spatial_run = is_general_run
"""The old name of :func:`is_general_run`."""
read_spatial_run = read_general_run
"""The old name of :func:`read_general_run`."""
