"""Running a sweep on a backend, with its result store.

A sweep directory holds

- ``sweep.json``: the resolved specification, the seed of every seed index, the package versions;
- ``chunks/runs-<start>-<stop>.parquet`` and ``chunks/traces-<start>-<stop>.npy``: each finished
  chunk of runs, written atomically as it finishes; ``resume`` skips the runs they hold, so an
  interrupt or a crash loses at most the chunks in flight;
- ``runs.parquet`` (one row per run: the swept values, label, seed and every metric of a single
  run; Table 1's as ``rms_x``, ``rms_y``, ``l2_x``, ``l2_y``) and ``traces.parquet`` (``run``, then
  the true error norm ‖e‖ [m] at the times in the column names [s]), written when all runs are in.

Backends: ``local`` runs chunks one after the other, each on every core (the batch kernel);
``dask`` sends chunks to a Dask cluster (``scheduler`` = its address, else a ``LocalCluster`` of
``workers`` single-threaded processes). The table is the same, bit for bit, whatever the backend,
the chunk size or the number of workers.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from uvms.io import atomic_write, versions, write_json
from uvms.sweeps.execute import run_chunk, trace_times
from uvms.sweeps.spec import SweepSpec

CHUNK = re.compile(r"^runs-(\d{7})-(\d{7})\.parquet$")
Progress = Callable[[int, int], None]
"""``progress(done, total)``: called when runs complete (``done`` counts resumed runs too)."""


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


def _chunk_files(folder: Path) -> list[tuple[int, int, Path]]:
    found = []
    for path in sorted((folder / "chunks").glob("runs-*.parquet")):
        match = CHUNK.match(path.name)
        traces = path.with_name(path.name.replace("runs-", "traces-").replace(".parquet", ".npy"))
        if match and traces.exists():
            found.append((int(match.group(1)), int(match.group(2)), path))
    return found


def _pending(n_runs: int, done: Iterable[tuple[int, int]], chunk: int) -> list[tuple[int, int]]:
    """Ranges of at most ``chunk`` runs that no finished chunk covers."""
    covered = np.zeros(n_runs, dtype=bool)
    for start, stop in done:
        covered[start:stop] = True
    ranges = []
    run = 0
    while run < n_runs:
        if covered[run]:
            run += 1
            continue
        stop = run
        while stop < n_runs and not covered[stop] and stop - run < chunk:
            stop += 1
        ranges.append((run, stop))
        run = stop
    return ranges


def prepare(spec: SweepSpec, out: Path, resume: bool) -> list[tuple[int, int]]:
    """Check ``out`` against the request; return the finished chunks' ranges (nothing is written)."""
    if out.exists() and not out.is_dir():
        raise SweepError(f"{out} exists and is not a directory")
    entries = list(out.iterdir()) if out.exists() else []
    if entries and not resume:
        raise SweepError(f"{out} is not empty; give an empty or new directory, or --resume to go on with it")
    if not entries:
        return []
    stored_path = out / "sweep.json"
    if not stored_path.exists():
        raise SweepError(
            f"{out} holds no sweep.json: it is not a sweep directory, so there is nothing to resume"
        )
    stored = SweepSpec.from_dict(json.loads(stored_path.read_text())["spec"])
    differences = stored.differences(spec)
    if differences:
        raise SweepError(f"{out} holds a different sweep; refusing to resume it: " + "; ".join(differences))
    return [(start, stop) for start, stop, _ in _chunk_files(out)]


def _write_chunk(out: Path, start: int, stop: int, table: pd.DataFrame, traces: np.ndarray) -> None:
    folder = out / "chunks"

    # Traces first, then the table that marks the chunk as done.
    def save_traces(tmp: Path) -> None:
        with tmp.open("wb") as handle:
            np.save(handle, traces)

    atomic_write(folder / f"traces-{start:07d}-{stop:07d}.npy", save_traces)
    atomic_write(
        folder / f"runs-{start:07d}-{stop:07d}.parquet", lambda tmp: table.to_parquet(tmp, index=False)
    )


def _assemble(
    spec: SweepSpec, out: Path | None, parts: dict[int, tuple[pd.DataFrame, np.ndarray]]
) -> SweepResult:
    starts = sorted(parts)
    table = pd.concat([parts[s][0] for s in starts], ignore_index=True)
    traces = np.concatenate([parts[s][1] for s in starts])
    times = trace_times(spec)
    if out is not None:
        atomic_write(out / "runs.parquet", lambda tmp: table.to_parquet(tmp, index=False))
        frame = pd.DataFrame(traces, columns=[f"{t:g}" for t in times])
        frame.insert(0, "run", table["run"].to_numpy())
        atomic_write(out / "traces.parquet", lambda tmp: frame.to_parquet(tmp, index=False))
    return SweepResult(spec=spec, table=table, traces=traces, times=times)


def _load_chunk(path: Path) -> tuple[pd.DataFrame, np.ndarray]:
    traces = path.with_name(path.name.replace("runs-", "traces-").replace(".parquet", ".npy"))
    return pd.read_parquet(path), np.load(traces)


def _dask_client(scheduler: str | None, workers: int | None) -> Any:
    try:
        from distributed import Client, LocalCluster
    except ImportError as exc:  # pragma: no cover - a declared dependency
        raise SweepError("the dask backend needs the 'distributed' package") from exc
    if scheduler is not None:
        try:
            return Client(scheduler, timeout="10s")  # type: ignore[no-untyped-call]
        except (OSError, TimeoutError) as exc:
            raise SweepError(f"cannot reach the Dask scheduler at {scheduler} within 10 s: {exc}") from None
    cluster = LocalCluster(  # type: ignore[no-untyped-call]
        n_workers=workers or 2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=40
    )
    return Client(cluster)  # type: ignore[no-untyped-call]


def run_sweep(
    spec: SweepSpec,
    out: str | Path | None = None,
    *,
    backend: str = "local",
    scheduler: str | None = None,
    workers: int | None = None,
    resume: bool = False,
    chunk_size: int = 32,
    progress: Progress | None = None,
) -> SweepResult:
    """Run every run of ``spec`` and return the table; with ``out``, keep the result store there.

    Everything is checked before the first run: the directory (empty, or ``resume`` of the same
    specification), the backend and, for Dask, the scheduler (reachable within 10 s).
    """
    if backend not in ("local", "dask"):
        raise SweepError(f"backend = {backend!r}: known backends are local, dask")
    if backend == "local" and (scheduler is not None or workers is not None):
        raise SweepError("--scheduler and --workers go with --backend dask")
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size < 1:
        raise SweepError(f"chunk_size = {chunk_size!r}: must be an integer >= 1")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise SweepError(f"workers = {workers!r}: must be an integer >= 1")
    folder = None if out is None else Path(out)
    done = [] if folder is None else prepare(spec, folder, resume)
    client = _dask_client(scheduler, workers) if backend == "dask" else None
    try:
        if folder is not None:
            meta = {
                "spec": spec.to_dict(),
                "runs": spec.n_runs,
                "seeds": {str(j): spec.run_seed(j) for j in range(spec.seeds)},
                "versions": versions(),
            }
            write_json(folder / "sweep.json", meta)
        parts: dict[int, tuple[pd.DataFrame, np.ndarray]] = {}
        if folder is not None:
            for start, _stop, path in _chunk_files(folder):
                parts[start] = _load_chunk(path)
        n_done = sum(len(t) for t, _ in parts.values())
        if progress is not None:
            progress(n_done, spec.n_runs)
        pending = _pending(spec.n_runs, done, chunk_size)
        spec_dict = spec.to_dict()

        def finished(start: int, stop: int, table: pd.DataFrame, traces: np.ndarray) -> None:
            nonlocal n_done
            if folder is not None:
                _write_chunk(folder, start, stop, table, traces)
            parts[start] = (table, traces)
            n_done += stop - start
            if progress is not None:
                progress(n_done, spec.n_runs)

        if client is None:
            for start, stop in pending:
                finished(start, stop, *run_chunk(spec_dict, start, stop))
        else:
            from distributed import as_completed

            futures = {
                client.submit(run_chunk, spec_dict, start, stop, 1, pure=False): (start, stop)
                for start, stop in pending
            }
            for future in as_completed(futures):  # type: ignore[no-untyped-call]
                start, stop = futures[future]
                finished(start, stop, *future.result())
        return _assemble(spec, folder, parts)
    finally:
        if client is not None:
            cluster = getattr(client, "cluster", None)
            client.close()
            if cluster is not None:
                cluster.close()
