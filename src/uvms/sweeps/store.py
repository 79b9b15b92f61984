"""The sweep store: the one description of a sweep directory's format, written, checked and read here.

A sweep directory holds

- ``sweep.json``: the store's ``format``, the resolved specification, its ``fingerprint``, the seed
  of every seed index, the package ``versions`` the sweep started with (and ``version_changes``, the
  versions of each resume under others, allowed with ``--allow-version-change``);
- ``chunks/runs-<start>-<stop>.parquet`` and ``chunks/traces-<start>-<stop>.npy``: each finished
  chunk of runs, written atomically as it finishes (traces first, then the table that marks the
  chunk as done). The table's Parquet metadata (key ``uvms.chunk``) says what the chunk is: the
  store format, the sweep's fingerprint, the run range, the row count, a SHA-256 of the table's and
  the traces' content, and the versions that computed it. A resumed sweep keeps only the chunks
  that match (:meth:`SweepStore.verified`); one that does not is moved to ``chunks/rejected/`` with a
  ``.reason.json`` beside it, and its runs are computed again;
- ``runs.parquet`` (one row per run: the swept values, label, seed and every metric of a single
  run; Table 1's as ``rms_x``, ``rms_y``, ``l2_x``, ``l2_y``) and ``traces.parquet`` (``run``, then
  the true error norm ‖e‖ [m] at the times in the column names [s]), written when all runs are in
  and every chunk is verified again, themselves checked (one row per run, every run, the seeds the
  specification derives) and read back;
- ``sweep.json.sha256``, ``runs.parquet.sha256`` and ``traces.parquet.sha256``: their checksum records
  (:func:`uvms.atomic.write_checked`), each naming the sweep's fingerprint, so that
  :func:`load_sweep` never passes on a damaged summary, nor one copied from another sweep, nor a
  ``sweep.json`` edited by hand; ``--resume`` rebuilds the summary from the verified chunks;
- ``.uvms.lock`` while a writer works there (:mod:`uvms.lock`).

:class:`SweepStore` writes a directory while :func:`uvms.sweeps.runner.run_sweep` runs;
:func:`load_sweep` reads a finished one into a :class:`SweepData`. The module sits in the sweeps
layer because the runner writes the store as it goes (and the layers point down only:
``sweeps < io``); everything above the sweeps reads and writes stores through :mod:`uvms.io`,
which exports these names.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from uvms.atomic import (
    StoredFileError,
    atomic_write,
    remove_temporaries,
    verify,
    write_checked,
    write_json,
    write_json_checked,
)
from uvms.lock import LOCK, Lock, LockError, acquire
from uvms.sweeps.spec import SweepSpec
from uvms.versions import versions

Array = npt.NDArray[np.float64]

FORMAT = 3
"""The store format this uvms writes and the only one it reads.

3: a paper run's row has every column a run of any machine has (the one loop's sweep,
:mod:`uvms.sweeps.loops`: ``e_max``, ``tau_rms``, ``saturation_share`` ... beside the paper's), so
a store of format 2, whose paper rows had the paper's columns only, is refused rather than resumed
with rows of two shapes. 2: every run's row is the one :class:`uvms.metrics.Metrics`' (a general
run's ``chattering`` per second, was the total; a paper run's row has the general columns, ``rms``
among them, and no ``chattering_tau_*`` or ``duration``). A store of format 1 holds other numbers
under the same names, so it is refused in one line (:func:`format_problem`), never resumed or read."""
META = "sweep.json"
RUNS = "runs.parquet"
TRACES = "traces.parquet"
CHUNKS = "chunks"
REJECTED = "rejected"
OLDER = (
    "from an older uvms, whose rows measure chattering and the paper's runs otherwise "
    "(docs/sweeps.md); run the sweep again into a new folder, or read it with that uvms"
)
"""What a store of an older format is told (:func:`format_problem`)."""


def format_problem(path: Path, found: Any) -> str | None:
    """Why a store whose ``sweep.json`` at ``path`` says ``format = found`` is not read; None if it is."""
    if isinstance(found, bool) or not isinstance(found, int) or found < 1:
        return f"{path}: format = {found!r} is no store format (an integer >= 1)"
    if found > FORMAT:
        return (
            f"{path} is a store of format {found}, from a newer uvms (this one reads format "
            f"{FORMAT}); use that version"
        )
    if found < FORMAT:
        return f"{path} is a store of format {found} (this uvms reads format {FORMAT}), {OLDER}"
    return None


CHUNK = re.compile(r"^runs-(\d{7})-(\d{7})\.parquet$")
"""File name of a chunk's table; its traces are the same name with ``traces-`` and ``.npy``."""
CHUNK_KEY = b"uvms.chunk"
"""The key of a chunk's record in its table's Parquet metadata."""
IDENTITY = ("uvms", "numba", "numpy")
"""The packages whose versions are part of a sweep's identity: a resume under others is refused."""
_REQUIRED_COLUMNS = ("run", "label", "seed_index", "completed")

Chunk = tuple[pd.DataFrame, Array]
"""A chunk's table rows and its traces (runs × trace times)."""
Notice = Callable[[str], None]
"""Where the store reports what it did on its own (a chunk moved aside, a stale lock taken over)."""


class SweepError(RuntimeError):
    """A sweep that cannot start or go on: the message says why."""


@dataclass(frozen=True)
class SweepResult:
    """A finished sweep: the table of runs and their error-norm traces."""

    spec: SweepSpec
    table: pd.DataFrame
    traces: np.ndarray
    """Error norm ‖e‖ [m], runs × trace times, in run order."""
    times: np.ndarray
    """Trace times [s]."""


def _traces_path(runs: Path) -> Path:
    return runs.with_name(runs.name.replace("runs-", "traces-").replace(".parquet", ".npy"))


def fingerprint(spec: SweepSpec) -> str:
    """SHA-256 of the resolved specification (base seed included): what every chunk must match."""
    text = json.dumps(spec.to_dict(), sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def checksum(table: pd.DataFrame, traces: Array) -> str:
    """SHA-256 of a chunk's content: every column (name, type and values) and the traces."""
    digest = hashlib.sha256()
    for name in table.columns:
        values = table[name].to_numpy()
        digest.update(f"{name}\0".encode())
        if values.dtype.kind in "biuf":
            exact = np.ascontiguousarray(values, dtype=values.dtype.newbyteorder("<"))
            digest.update(exact.dtype.str.encode())
            digest.update(exact.tobytes())
        else:
            digest.update(b"text\0" + "\0".join(map(str, values)).encode("utf-8", "surrogatepass"))
    grid = np.ascontiguousarray(traces, dtype="<f8")
    digest.update(repr(grid.shape).encode())
    digest.update(grid.tobytes())
    return digest.hexdigest()


def table_problems(spec: SweepSpec, table: pd.DataFrame, runs: range) -> list[str]:
    """What is wrong with ``table`` as the rows of ``runs``: missing, extra or repeated runs, seeds.

    Every run must be there once, in order, with the seed index, label and seed that the
    specification derives for it (:meth:`SweepSpec.locate`, :meth:`SweepSpec.run_seed`).
    """
    for column in ("run", "seed_index", "seed", "label"):
        if column not in table.columns:
            return [f"no column {column!r}"]
    run = table["run"].to_numpy()
    expected = np.arange(runs.start, runs.stop)
    problems = []
    if run.size != expected.size or not np.array_equal(run, expected):
        unique, counts = np.unique(run, return_counts=True)
        missing = np.setdiff1d(expected, unique)
        extra = np.setdiff1d(unique, expected)
        repeated = unique[counts > 1]
        for what, which in (("missing", missing), ("repeated", repeated), ("outside the range", extra)):
            if which.size:
                problems.append(f"{which.size} runs {what} (first {which[0]})")
        if not problems:
            problems.append("runs out of order")
        return problems
    seed_index = run % spec.seeds
    labels = np.asarray(spec.labels, dtype=object)[(run // spec.seeds) % len(spec.labels)]
    # Only the seed indices present: a chunk's check costs its own runs, not the sweep's seeds.
    present, where = np.unique(seed_index, return_inverse=True)
    seeds = np.array([spec.run_seed(int(j)) for j in present], dtype=np.int64)[where]
    for column, want in (("seed_index", seed_index), ("label", labels), ("seed", seeds)):
        have = table[column].to_numpy()
        wrong = np.flatnonzero(have != want)
        if wrong.size:
            r = int(run[wrong[0]])
            problems.append(
                f"{wrong.size} runs with another {column} than the specification's "
                f"(run {r}: {have[wrong[0]]!r}, expected {want[wrong[0]]!r})"
            )
    return problems


class _Rejected(Exception):
    """A chunk that does not match: the reason."""


class SweepStore:
    """The result store of one sweep in ``folder``: locked, checked, started, filled, verified, merged.

    Nothing but the lock is written before :meth:`begin`, so a sweep that fails its checks (a busy
    directory, an unreachable scheduler) leaves the directory as it found it.
    """

    def __init__(self, folder: str | os.PathLike[str], notice: Notice | None = None) -> None:
        self.folder = Path(folder)
        self.notice: Notice = notice or (lambda _message: None)
        self._versions = versions()

    def __repr__(self) -> str:
        return f"SweepStore({str(self.folder)!r})"

    @contextmanager
    def _io(self, doing: str, path: Path | None = None) -> Iterator[None]:
        """Turn an OSError (disk full, read-only, permission) into one SweepError naming the path."""
        try:
            yield
        except OSError as exc:
            where = exc.filename or path or self.folder
            raise SweepError(f"cannot {doing} {where}: {exc.strerror or exc}") from None

    # --- one writer ----------------------------------------------------------------------------
    def lock(self, command: str = "uvms sweep") -> Lock:
        """Take the folder's lock (:func:`uvms.lock.acquire`) before anything else is written.

        It also probes that the folder can be written. A stale lock taken over is reported.
        """
        if self.folder.exists() and not self.folder.is_dir():
            raise SweepError(f"{self.folder} exists and is not a directory")
        try:
            lock = acquire(self.folder, command)
        except LockError as exc:
            raise SweepError(str(exc)) from None
        if lock.took_over is not None:
            self.notice(f"took over the stale lock of {self.folder}: {lock.took_over} is gone")
        return lock

    # --- the folder and its description --------------------------------------------------------
    def chunk_files(self) -> list[tuple[int, int, Path]]:
        """``(start, stop, path)`` of every chunk table named as one (not yet verified)."""
        found = []
        for path in sorted((self.folder / CHUNKS).glob("runs-*.parquet")):
            match = CHUNK.match(path.name)
            if match:
                found.append((int(match.group(1)), int(match.group(2)), path))
        return found

    def stored(self) -> dict[str, Any]:
        """``sweep.json``, checked: JSON, a known format, a specification and versions.

        Raises
        ------
        SweepError
            One line naming the file: not JSON (or empty), a newer format, a missing key.
        """
        path = self.folder / META
        # Not checked against its record here: a resume compares the description with the
        # request itself (the differences, the versions) and writes it again (begin()); the
        # readers of a finished sweep check it (load_sweep).
        with self._io("read", path):
            text = path.read_text(encoding="utf-8", errors="replace")
        try:
            meta = json.loads(text)
        except json.JSONDecodeError as exc:
            what = "is empty" if not text.strip() else f"is not JSON ({exc})"
            raise SweepError(f"{path} {what}: not a sweep description") from None
        if not isinstance(meta, dict):
            raise SweepError(f"{path} holds a {type(meta).__name__}, not a sweep description (an object)")
        problem = format_problem(path, meta.get("format", FORMAT))
        if problem is not None:
            raise SweepError(problem)
        for key in ("spec", "versions"):
            if not isinstance(meta.get(key), dict):
                raise SweepError(f"{path} has no {key!r} (an object): not a whole sweep description")
        try:
            meta["spec"] = SweepSpec.from_dict(meta["spec"])
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise SweepError(f"{path}: its 'spec' is not a sweep specification ({exc!r})") from None
        return meta

    def check(self, spec: SweepSpec, resume: bool, allow_version_change: bool = False) -> bool:
        """Check the folder against the request (nothing is written); whether there is a sweep to go on.

        Raises
        ------
        SweepError
            If the folder is a file, is not empty without ``resume``, holds no valid ``sweep.json``
            to resume, holds a different sweep (the message lists the differences), or one started
            under other versions of :data:`IDENTITY` without ``allow_version_change``.
        """
        out = self.folder
        if out.exists() and not out.is_dir():
            raise SweepError(f"{out} exists and is not a directory")
        with self._io("read", out):
            entries = [e for e in out.iterdir() if e.name != LOCK] if out.exists() else []
        if entries and not resume:
            raise SweepError(
                f"{out} is not empty; give an empty or new directory, or --resume to go on with it"
            )
        if not entries:
            return False
        if not (out / META).exists():
            raise SweepError(
                f"{out} holds no sweep.json: it is not a sweep directory, so there is nothing to resume"
            )
        meta = self.stored()
        differences = meta["spec"].differences(spec)
        if differences:
            raise SweepError(
                f"{out} holds a different sweep; refusing to resume it: " + "; ".join(differences)
            )
        changed = self.version_changes(meta["versions"])
        if changed and not allow_version_change:
            raise SweepError(
                f"{out} was started under other versions ({'; '.join(changed)}); refusing to mix "
                "them in one sweep; give --allow-version-change to go on anyway (every chunk "
                "records the versions that computed it)"
            )
        return True

    def version_changes(self, started: dict[str, Any]) -> list[str]:
        """How the running versions of :data:`IDENTITY` differ from ``started``, one item each."""
        now = self._versions
        return [
            f"{name} {started.get(name, 'unrecorded')} then, {now.get(name)} now"
            for name in IDENTITY
            if started.get(name) != now.get(name)
        ]

    def begin(self, spec: SweepSpec, resuming: bool = False) -> None:
        """Write ``sweep.json``; a resumed sweep keeps the versions it started with.

        Also removes what a killed writer left behind: the temporary files of unfinished writes.
        """
        meta: dict[str, Any] = {
            "format": FORMAT,
            "spec": spec.to_dict(),
            "fingerprint": fingerprint(spec),
            "runs": spec.n_runs,
            "seeds": {str(j): spec.run_seed(j) for j in range(spec.seeds)},
            "versions": self._versions,
        }
        if resuming:
            stored = self.stored()
            meta["versions"] = stored["versions"]
            changes = list(stored.get("version_changes") or [])
            if self.version_changes(stored["versions"]):
                changes.append({"versions": self._versions, "at": time.time()})
            if changes:
                meta["version_changes"] = changes
        path = self.folder / META
        with self._io("write", path):
            for folder in (self.folder, self.folder / CHUNKS):
                for litter in remove_temporaries(folder):
                    self.notice(f"removed {litter}, left by an unfinished write")
            write_json_checked(path, meta, group=meta["fingerprint"])

    # --- chunks --------------------------------------------------------------------------------
    def add(self, spec: SweepSpec, start: int, stop: int, table: pd.DataFrame, traces: Array) -> None:
        """Keep the chunk of runs ``start`` to ``stop − 1``: its traces, then the table that marks it done.

        The table's Parquet metadata records what the chunk is (see the module's description).
        """
        folder = self.folder / CHUNKS
        name = f"{start:07d}-{stop:07d}"
        record = {
            "format": FORMAT,
            "fingerprint": fingerprint(spec),
            "start": start,
            "stop": stop,
            "rows": len(table),
            "checksum": checksum(table, traces),
            "versions": self._versions,
        }
        arrow = pa.Table.from_pandas(table, preserve_index=False)
        arrow = arrow.replace_schema_metadata(
            {**(arrow.schema.metadata or {}), CHUNK_KEY: json.dumps(record).encode()}
        )

        def save_traces(tmp: Path) -> None:
            with tmp.open("wb") as handle:
                np.save(handle, traces)

        with self._io("write", folder / f"traces-{name}.npy"):
            atomic_write(folder / f"traces-{name}.npy", save_traces)
        with self._io("write", folder / f"runs-{name}.parquet"):
            atomic_write(folder / f"runs-{name}.parquet", lambda tmp: pq.write_table(arrow, tmp))

    def verified(self, spec: SweepSpec) -> dict[int, Chunk]:
        """Every chunk that matches ``spec``, by its first run; the others are moved aside.

        A chunk is kept only if it reads, records this sweep's fingerprint and the run range of its
        name, holds that many rows and traces with its checksum, holds exactly its runs with the
        seeds the specification derives, and overlaps no chunk kept before it. Any other is moved to
        ``chunks/rejected/`` with a ``.reason.json`` (and reported); its runs are then missing, so
        the runner computes them again. Nothing is deleted.
        """
        from uvms.sweeps.execute import trace_points

        kept: dict[int, Chunk] = {}
        covered = np.zeros(spec.n_runs, dtype=bool)
        expected = fingerprint(spec)
        width = trace_points(spec)
        with self._io("read", self.folder / CHUNKS):
            names = sorted((self.folder / CHUNKS).glob("runs-*.parquet"))
        for path in names:
            try:
                match = CHUNK.match(path.name)
                if not match:
                    raise _Rejected("its name is not runs-<start>-<stop>.parquet (7 digits each)")
                start, stop = int(match.group(1)), int(match.group(2))
                table, traces = self._verify(spec, expected, width, start, stop, path)
                if covered[start:stop].any():
                    first = start + int(np.argmax(covered[start:stop]))
                    raise _Rejected(f"it overlaps runs already held by another chunk (run {first})")
            except _Rejected as exc:
                self._reject(path, str(exc))
                continue
            covered[start:stop] = True
            kept[start] = (table, traces)
        return kept

    def _verify(self, spec: SweepSpec, expected: str, width: int, start: int, stop: int, path: Path) -> Chunk:
        if not start < stop <= spec.n_runs:
            raise _Rejected(f"runs {start}-{stop} are no range of this sweep's {spec.n_runs} runs")
        try:
            arrow = pq.read_table(path)
        except Exception as exc:  # any failure to read means: do not trust it
            raise _Rejected(f"it is not a readable Parquet file ({type(exc).__name__}: {exc})") from None
        raw = (arrow.schema.metadata or {}).get(CHUNK_KEY)
        if raw is None:
            raise _Rejected("its metadata holds no chunk record (written by an older uvms, or by hand)")
        try:
            record = json.loads(raw)
            found = (record["format"], record["fingerprint"], record["start"], record["stop"])
            rows, digest = int(record["rows"]), str(record["checksum"])
        except (ValueError, KeyError, TypeError) as exc:
            raise _Rejected(f"its chunk record is not readable ({exc!r})") from None
        if found[0] != FORMAT:
            raise _Rejected(f"its chunk record has format {found[0]!r}; this uvms reads format {FORMAT}")
        if found[1] != expected:
            raise _Rejected(
                f"it belongs to another sweep (fingerprint {str(found[1])[:12]}..., this sweep's "
                f"{expected[:12]}...): another specification or base seed"
            )
        if (found[2], found[3]) != (start, stop):
            raise _Rejected(f"it is named for runs {start}-{stop} but records runs {found[2]}-{found[3]}")
        try:
            table = arrow.to_pandas()
        except Exception as exc:
            raise _Rejected(f"its table does not decode ({type(exc).__name__}: {exc})") from None
        traces_path = _traces_path(path)
        if not traces_path.exists():
            raise _Rejected(f"its traces file {traces_path.name} is missing")
        try:
            traces = np.load(traces_path, allow_pickle=False)
        except Exception as exc:
            raise _Rejected(
                f"its traces {traces_path.name} do not read ({type(exc).__name__}: {exc})"
            ) from None
        if rows != stop - start or len(table) != rows:
            raise _Rejected(f"it records {rows} rows and holds {len(table)} for {stop - start} runs")
        if traces.dtype != np.float64 or traces.shape != (rows, width):
            raise _Rejected(f"its traces are {traces.dtype}{traces.shape}; expected float64({rows}, {width})")
        if checksum(table, traces) != digest:
            raise _Rejected("its content does not match its checksum (a damaged file)")
        problems = table_problems(spec, table, range(start, stop))
        if problems:
            raise _Rejected("; ".join(problems))
        return table, traces

    def _reject(self, path: Path, reason: str) -> None:
        """Move a chunk (table and traces) to ``chunks/rejected/`` with ``<name>.reason.json``."""
        folder = self.folder / CHUNKS / REJECTED
        with self._io("move aside", path):
            folder.mkdir(parents=True, exist_ok=True)
            n = 0
            while True:
                tag = "" if n == 0 else f".{n}"
                target = folder / f"{path.name}{tag}"
                if not target.exists() and not (folder / f"{path.name}{tag}.reason.json").exists():
                    break
                n += 1
            traces = _traces_path(path)
            moved = [path.name]
            if traces.exists() and CHUNK.match(path.name):
                os.replace(traces, folder / f"{traces.name}{tag}")
                moved.append(traces.name)
            os.replace(path, target)
            write_json(
                folder / f"{path.name}{tag}.reason.json",
                {"files": moved, "reason": reason, "rejected_at": time.time(), "versions": self._versions},
            )
        self.notice(f"{path} rejected: {reason}; moved to {target}, its runs are computed again")

    # --- the merged tables ---------------------------------------------------------------------
    def finish(self, result: SweepResult) -> None:
        """Write the merged ``runs.parquet`` and ``traces.parquet``, checked, and read them back.

        Raises
        ------
        SweepError
            If the table is not one row per run with the specification's seeds, or a file does
            not read back as written.
        """
        spec, table = result.spec, result.table
        problems = table_problems(spec, table, range(spec.n_runs))
        if problems:
            raise SweepError(f"the merged table of {self.folder} is wrong: " + "; ".join(problems))
        frame = pd.DataFrame(result.traces, columns=[f"{t:g}" for t in result.times])
        frame.insert(0, "run", table["run"].to_numpy())
        group = fingerprint(spec)
        for name, data in ((RUNS, table), (TRACES, frame)):
            path = self.folder / name

            def write(tmp: Path, data: pd.DataFrame = data) -> None:
                data.to_parquet(tmp, index=False)

            with self._io("write", path):
                write_checked(path, write, group)
                back = pd.read_parquet(path)
            if not back.equals(data):
                raise SweepError(f"{path} does not read back as written (a failing disk?)")


# --- reading a finished sweep -------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class SweepData:
    """A finished sweep as read from its directory: what the sweep figures and the report take.

    Attributes
    ----------
    spec
        The resolved specification (``sweep.json``'s ``"spec"``): ``grid`` (field → values),
        ``labels``, ``seeds``, ``duration`` [s], ``noise``, ``trace_period`` [s], ...
    table
        One row per run, in run order (``runs.parquet``): the swept values, ``label``,
        ``seed_index``, ``completed`` and every metric (``rms_x``, ``rms_y`` [m], ...).
    traces
        True end-effector error norm ‖e‖ [m], runs × trace times; row ``i`` belongs to row ``i`` of
        ``table``; NaN from a divergence on.
    times
        Trace times [s].
    versions
        The package versions the sweep was computed with (``sweep.json``'s ``"versions"``; empty
        for a sweep still in memory).
    """

    spec: dict[str, Any]
    table: pd.DataFrame
    traces: Array
    times: Array
    versions: dict[str, str] | None = None

    def __post_init__(self) -> None:
        grid = self.spec.get("grid")
        if not isinstance(grid, dict) or not grid:
            raise ValueError("spec: no grid of swept fields (expected spec['grid'] = {field: values})")
        missing = [c for c in (*_REQUIRED_COLUMNS, *grid) if c not in self.table.columns]
        if missing:
            raise ValueError(f"the table of runs has no column {', '.join(map(repr, missing))}")
        if self.traces.ndim != 2 or self.traces.shape != (len(self.table), self.times.size):
            raise ValueError(
                f"traces are {self.traces.shape}; expected runs × times = "
                f"({len(self.table)}, {self.times.size})"
            )

    @property
    def fields(self) -> tuple[str, ...]:
        """The swept fields, in the grid's order."""
        return tuple(self.spec["grid"])

    @property
    def labels(self) -> tuple[str, ...]:
        """The run labels, in the specification's order (the order of legends and colours)."""
        given = [str(label) for label in self.spec.get("labels", ())]
        present = set(self.table["label"])
        return tuple([label for label in given if label in present] + sorted(present - set(given)))

    @property
    def diverged(self) -> int:
        """Number of runs that did not complete."""
        return int((~self.table["completed"].to_numpy(dtype=bool)).sum())

    @classmethod
    def from_result(cls, result: SweepResult) -> SweepData:
        """The data of a sweep still in memory (what :func:`uvms.sweep` returns)."""
        return cls(
            spec=result.spec.to_dict(),
            table=result.table,
            traces=np.asarray(result.traces, dtype=np.float64),
            times=np.asarray(result.times, dtype=np.float64),
        )


def is_finished(directory: str | os.PathLike[str]) -> bool:
    """Whether ``directory`` holds a finished sweep (``sweep.json`` and the merged ``runs.parquet``)."""
    path = Path(directory)
    return (path / META).is_file() and (path / RUNS).is_file()


def is_spatial_sweep(directory: str | os.PathLike[str]) -> bool:
    """Whether ``directory`` holds a sweep of the spatial scenario (its ``sweep.json`` says so)."""
    try:
        meta = json.loads((Path(directory) / META).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    return (
        isinstance(meta, dict)
        and isinstance(meta.get("spec"), dict)
        and meta["spec"].get("scenario") == "spatial"
    )


def load_sweep(directory: str | os.PathLike[str]) -> SweepData:
    """Read a finished sweep directory: ``sweep.json``, ``runs.parquet`` and ``traces.parquet``.

    Parameters
    ----------
    directory
        The folder given to ``uvms sweep ... --out DIR`` (or ``uvms.sweep(..., out=DIR)``).

    Returns
    -------
    SweepData
        The specification, the table of runs sorted by run, the traces ‖e‖ [m] in the table's
        row order, the trace times [s] and the versions the sweep was computed with.

    Raises
    ------
    ValueError
        If the folder does not exist, holds no sweep, or holds a sweep that has not finished (no
        ``runs.parquet`` yet), with the command that makes or finishes it; or if its files do not
        agree with each other. :class:`uvms.atomic.StoredFileError` (a ``ValueError``) if a file
        fails its checksum, has none (an older uvms), belongs to another sweep, or ``sweep.json``
        no longer matches its fingerprint: ``--resume`` rebuilds the summary from the chunks.
    """
    path = Path(directory)
    make = f"run `uvms sweep ... --out {path}` first"
    if not path.is_dir():
        raise ValueError(f"no sweep directory at {path}: {make}")
    meta_path, runs_path, traces_path = path / META, path / RUNS, path / TRACES
    if not runs_path.is_file() or not traces_path.is_file():
        started = meta_path.is_file()
        how = f"run `uvms sweep ... --out {path}` (or `--resume`) first" if started else make
        absent = TRACES if runs_path.is_file() else RUNS
        raise ValueError(f"{path} holds no finished sweep (no {absent} yet): {how}")
    if not meta_path.is_file():
        raise ValueError(f"{path} has runs.parquet but no sweep.json, so its sweep is unknown: {make}")
    try:
        meta = json.loads(meta_path.read_text(encoding="utf-8"))
        spec = meta["spec"]
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, KeyError, TypeError) as exc:
        raise ValueError(f"{meta_path}: not a sweep description ({exc!r})") from None
    problem = format_problem(meta_path, meta.get("format", FORMAT))
    if problem is not None:
        raise ValueError(problem)
    again = f"`uvms sweep ... --out {path} --resume` rebuilds it from the chunks"
    try:
        group = fingerprint(SweepSpec.from_dict(spec))
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise ValueError(f"{meta_path}: its 'spec' is not a sweep specification ({exc!r})") from None
    verify(meta_path, group, again)
    if meta.get("fingerprint") != group:
        raise StoredFileError(f"{meta_path}: its spec does not match its fingerprint (edited by hand?)")
    verify(runs_path, group, again)
    verify(traces_path, group, again)
    stored_versions = meta.get("versions")
    try:
        table = pd.read_parquet(runs_path).sort_values("run", kind="stable").reset_index(drop=True)
        frame = pd.read_parquet(traces_path)
    except (OSError, ValueError, pa.ArrowException) as exc:  # passed its checksum: written broken
        raise ValueError(f"{runs_path.parent}: its summary does not read ({exc}); {again}") from None
    if "run" not in frame.columns:
        raise ValueError(f"{traces_path} has no 'run' column")
    try:
        times = np.array([float(c) for c in frame.columns if c != "run"], dtype=np.float64)
    except ValueError:
        raise ValueError(f"{traces_path}: every column but 'run' must be a trace time in seconds") from None
    runs = table["run"].to_numpy()
    if not np.array_equal(np.sort(frame["run"].to_numpy()), runs):
        raise ValueError(f"{traces_path} and {runs_path} do not hold the same runs")
    traces = frame.set_index("run").loc[runs].to_numpy(dtype=np.float64)
    return SweepData(
        spec=spec,
        table=table,
        traces=traces,
        times=times,
        versions=dict(stored_versions) if isinstance(stored_versions, dict) else None,
    )
