"""Running a sweep on a backend, keeping its result store as it goes.

The store's format (``sweep.json``, the chunks, the merged ``runs.parquet`` and ``traces.parquet``)
is described and written by :mod:`uvms.sweeps.store`; this module decides what to run and where.

Backends: ``local`` runs chunks one after the other, each on every core (the batch kernel: the
planar one, or the general loop's for a spatial sweep, :mod:`uvms.simulation.batch`);
``dask`` sends chunks to a Dask cluster (``scheduler`` = its address, else a ``LocalCluster`` of
``workers`` single-threaded processes), watched by :mod:`uvms.sweeps.cluster`. The table is the
same, bit for bit, whatever the backend, the chunk size or the number of workers.
"""

from __future__ import annotations

import contextlib
import math
import warnings
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pandas as pd

from uvms.simulation.interrupt import call_interruptibly, stop_flag
from uvms.simulation.kernel import STATUS
from uvms.sweeps.execute import run_chunk_status, trace_times
from uvms.sweeps.spec import SweepSpec
from uvms.sweeps.store import Chunk, Notice, SweepError, SweepResult, SweepStore

Progress = Callable[[int, int], None]
"""``progress(done, total)``: called when runs complete (``done`` counts resumed runs too)."""

SCHEDULER_TIMEOUT = 10.0
"""Seconds to wait for a Dask scheduler given by address before giving up, unless told otherwise."""

WORKER_TIMEOUT = 60.0
"""Seconds to wait for a Dask worker (the first to join, a silent one to answer), unless told otherwise."""

MAX_PASSES = 3
"""Passes over the store before a sweep whose chunks keep failing their check gives up."""

__all__ = [
    "SCHEDULER_TIMEOUT",
    "WORKER_TIMEOUT",
    "Progress",
    "SweepError",
    "SweepNotice",
    "SweepResult",
    "SweepStore",
    "check_backend",
    "dask_chunk_size",
    "dask_client",
    "run_sweep",
]


class SweepNotice(UserWarning):
    """What a sweep did on its own: a chunk rejected and recomputed, a stale lock taken over."""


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


def _finished_ranges(start: int, status: npt.NDArray[np.int64]) -> list[tuple[int, int]]:
    """The ranges of runs of a chunk from ``start`` that were not interrupted (status 2)."""
    done = status != STATUS["interrupted"]
    ranges = []
    i = 0
    while i < done.size:
        if not done[i]:
            i += 1
            continue
        j = i
        while j < done.size and done[j]:
            j += 1
        ranges.append((start + i, start + j))
        i = j
    return ranges


def _assemble(spec: SweepSpec, parts: dict[int, Chunk]) -> SweepResult:
    starts = sorted(parts)
    table = pd.concat([parts[s][0] for s in starts], ignore_index=True)
    traces = np.concatenate([parts[s][1] for s in starts])
    return SweepResult(spec=spec, table=table, traces=traces, times=trace_times(spec))


def _check_timeout(name: str, value: object) -> float:
    if (
        isinstance(value, bool)
        or not isinstance(value, int | float)
        or not (math.isfinite(value) and value > 0)
    ):
        raise SweepError(f"{name} = {value!r}: must be a finite number of seconds > 0")
    return float(value)


def check_backend(backend: str, scheduler: str | None = None, workers: int | None = None) -> None:
    """Refuse a backend and its settings that do not go together, in one line (a ``SweepError``).

    ``backend`` is ``local`` or ``dask``; ``scheduler`` and ``workers`` go with ``dask`` only, and
    ``workers`` is an integer >= 1. What ``uvms sweep`` and ``uvms benchmark`` check before any work.
    """
    if backend not in ("local", "dask"):
        raise SweepError(f"backend = {backend!r}: known backends are local, dask")
    if backend == "local" and (scheduler is not None or workers is not None):
        raise SweepError("--scheduler and --workers go with --backend dask")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise SweepError(f"workers = {workers!r}: must be an integer >= 1")


@contextmanager
def dask_client(
    scheduler: str | None = None,
    workers: int | None = None,
    scheduler_timeout: float | None = None,
    worker_timeout: float | None = None,
) -> Iterator[Any]:
    """A Dask client, connected and checked once, for as many sweeps (and studies) as run in it.

    The scheduler at ``scheduler`` (reachable within ``scheduler_timeout`` seconds, default
    :data:`SCHEDULER_TIMEOUT`), else a ``LocalCluster`` of ``workers`` single-threaded processes
    started here (default 2); a worker joined within ``worker_timeout`` seconds (default
    :data:`WORKER_TIMEOUT`) and every worker there running the versions that run here
    (:mod:`uvms.sweeps.cluster`). Closed on leaving (a ``LocalCluster`` stopped), without waiting
    after Ctrl-C. Give it to :func:`run_sweep` as ``client``: ``uvms benchmark --backend dask``
    runs all its sweeps and its tuning batches on one client.
    """
    from uvms.sweeps import cluster

    s_timeout = _check_timeout(
        "scheduler_timeout", SCHEDULER_TIMEOUT if scheduler_timeout is None else scheduler_timeout
    )
    w_timeout = _check_timeout("worker_timeout", WORKER_TIMEOUT if worker_timeout is None else worker_timeout)
    check_backend("dask", scheduler, workers)
    client = cluster.connect(scheduler, workers, s_timeout, w_timeout)
    interrupted = False
    try:
        cluster.wait_for_workers(client, w_timeout)
        cluster.check_versions(client, w_timeout)
        yield client
    except BaseException as exc:
        interrupted = _after_ctrl_c(exc)
        raise
    finally:
        cluster.close(client, interrupted)


def _after_ctrl_c(exc: BaseException | None) -> bool:
    """Whether ``exc`` is a Ctrl-C, or was raised while handling one (a command's one-line stop)."""
    seen = 0
    while exc is not None and seen < 16:
        if isinstance(exc, KeyboardInterrupt):
            return True
        exc, seen = exc.__context__, seen + 1
    return False


def dask_chunk_size(client: Any, n_runs: int, most: int) -> int:
    """Runs per chunk on ``client``'s cluster: about two chunks per worker, at most ``most``.

    A batch of a few dozen runs in one chunk would keep one worker busy and the others idle;
    the results are the same whatever the chunk size.
    """
    try:
        n_workers = max(len(client.scheduler_info(n_workers=-1)["workers"]), 1)
    except Exception:  # the watch of run_on_dask reports a lost scheduler in its own words
        n_workers = 1
    return max(1, min(most, math.ceil(n_runs / (2 * n_workers))))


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
    scheduler_timeout: float | None = None,
    worker_timeout: float | None = None,
    allow_version_change: bool = False,
    notice: Notice | None = None,
    client: Any = None,
) -> SweepResult:
    """Run every run of ``spec`` and return the table; with ``out``, keep the result store there.

    Everything is checked before the first run: the directory (locked against a second writer,
    writable, and empty, or ``resume`` of the same specification under the same versions of uvms,
    numba and numpy unless ``allow_version_change``), the backend and, for Dask, the scheduler
    (reachable within ``scheduler_timeout`` seconds; default :data:`SCHEDULER_TIMEOUT`, 10 s) and
    its workers (one joined within ``worker_timeout`` seconds; default :data:`WORKER_TIMEOUT`, 60 s,
    each running the versions of uvms, numba and numpy that run here, also those that join later).
    On Dask, a worker silent for ``worker_timeout`` seconds is reported and its chunks submitted
    again, a stalled chunk is submitted again, and a cluster where no worker answers stops the
    sweep (:mod:`uvms.sweeps.cluster`).

    ``client``: a Dask client already connected and checked (:func:`dask_client`), shared by
    several sweeps: the sweep runs on it (``backend`` ``dask``, no ``scheduler`` or ``workers`` of
    its own) and leaves it open.

    Every stored chunk is verified on resume and again before the merge (:meth:`SweepStore.verified`);
    one that does not match is moved aside and its runs computed again. ``notice(message)`` hears
    of each such repair (default: a :class:`SweepNotice` warning). Ctrl-C stops within about a
    second, keeping the finished runs (on the local backend those of the running chunk too, on
    Dask the chunks already done), then ``KeyboardInterrupt`` is raised.
    """
    _check_timeout("scheduler_timeout", SCHEDULER_TIMEOUT if scheduler_timeout is None else scheduler_timeout)
    w_timeout = _check_timeout("worker_timeout", WORKER_TIMEOUT if worker_timeout is None else worker_timeout)
    check_backend(backend, scheduler, workers)
    if client is not None and (backend != "dask" or scheduler is not None or workers is not None):
        raise SweepError(
            "client: a connected Dask client goes with backend = 'dask' and no scheduler or workers"
        )
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size < 1:
        raise SweepError(f"chunk_size = {chunk_size!r}: must be an integer >= 1")
    tell: Notice = notice or (lambda message: warnings.warn(message, SweepNotice, stacklevel=3))
    store = None if out is None else SweepStore(out, tell)
    lock = None if store is None else store.lock()
    try:
        resuming = False if store is None else store.check(spec, resume, allow_version_change)
        with contextlib.ExitStack() as stack:
            if backend == "dask" and client is None:
                client = stack.enter_context(
                    dask_client(scheduler, workers, scheduler_timeout, worker_timeout)
                )
            if store is not None:
                store.begin(spec, resuming)
            return _run(spec, store, client, chunk_size, progress, w_timeout, tell)
    finally:
        if lock is not None:
            lock.release()


def _run(
    spec: SweepSpec,
    store: SweepStore | None,
    client: Any,
    chunk_size: int,
    progress: Progress | None,
    timeout: float,
    notice: Notice,
) -> SweepResult:
    """Compute what the store lacks, verify the store, again until every chunk holds; merge."""
    spec_dict = spec.to_dict()
    parts: dict[int, Chunk] = {}
    if store is not None:
        parts = store.verified(spec)
    n_done = sum(len(t) for t, _ in parts.values())
    if progress is not None:
        progress(n_done, spec.n_runs)

    def finished(start: int, stop: int, table: pd.DataFrame, traces: np.ndarray) -> None:
        nonlocal n_done
        if store is not None:
            store.add(spec, start, stop, table, traces)
        parts[start] = (table, traces)
        n_done += stop - start
        if progress is not None:
            progress(n_done, spec.n_runs)

    for _pass in range(MAX_PASSES):
        pending = _pending(spec.n_runs, [(s, s + len(t)) for s, (t, _) in parts.items()], chunk_size)
        if client is None:
            for start, stop in pending:
                (table, traces, status), interrupted = call_interruptibly(
                    run_chunk_status, stop_flag(), spec_dict, start, stop, 0
                )
                for a, b in _finished_ranges(start, status):
                    rows = slice(a - start, b - start)
                    finished(a, b, table.iloc[rows].reset_index(drop=True), traces[rows])
                if interrupted or (status == STATUS["interrupted"]).any():
                    raise KeyboardInterrupt
        else:
            from uvms.sweeps.cluster import run_on_dask

            run_on_dask(client, spec_dict, pending, lambda a, b, got: finished(a, b, *got), timeout, notice)
        if store is None:
            break
        # Verify what is on disk, as it will be merged: a chunk damaged since is computed again.
        parts = store.verified(spec)
        n_done = sum(len(t) for t, _ in parts.values())
        if n_done == spec.n_runs:
            break
    else:
        raise SweepError(
            f"{store.folder if store else 'the sweep'}: chunks kept failing their check after "
            f"{MAX_PASSES} passes (see {'chunks/rejected' if store else 'the notices'}); is the disk failing?"
        )
    result = _assemble(spec, parts)
    if store is not None:
        store.finish(result)
    return result
