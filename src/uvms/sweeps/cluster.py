"""Running a sweep's chunks on a Dask cluster, and watching it so that nothing hangs or mixes.

Imported only for the ``dask`` backend (it imports ``distributed``). :func:`connect` reaches the
scheduler (or starts a ``LocalCluster``), :func:`wait_for_workers` and :func:`check_versions` check
the workers there at the start, and :func:`run_on_dask` runs the chunks:

- **Versions at the start.** :func:`check_versions` asks each worker on its own, for at most the
  worker timeout: a worker of other versions, or one that does not answer (stopped, hung), stops
  the sweep before anything is written, named by its address.
- **Versions, also of workers that join late.** A worker plugin (:class:`VersionGuard`) is set up
  on every worker, those there and those that join later, before the worker runs a task; it
  compares the worker's versions of :data:`~uvms.sweeps.store.IDENTITY` with the client's. A
  mismatch is reported at once (an event the client listens to) and the sweep stops; the task
  itself (:func:`checked_chunk`) refuses to compute on such a worker, and on one without the guard.
- **Workers that stop answering** (a stopped process, a lost machine) send no heartbeat. One silent
  for ``timeout`` seconds is reported, and the chunks it holds are submitted again to the others;
  if no worker answers (or none is connected) for ``timeout`` seconds, the sweep stops with one
  line saying what it waited for. On a ``LocalCluster`` of its own the scheduler also drops such a
  worker itself (Dask's ``worker-ttl``).
- **Stalled tasks** on a worker that still answers: once chunks have finished, a chunk running
  :data:`STALL_FACTOR` times longer than the measured time per run predicts (and at least
  ``timeout``) is submitted again; the first copy to finish is kept (the results are the same
  bit for bit), the others are cancelled. After :data:`MAX_ATTEMPTS` copies it is an error.
- **Ctrl-C** is seen within :data:`POLL` seconds: the chunks that finished are kept (those already
  done on the cluster are fetched within :data:`GRACE` seconds), the rest are cancelled. The
  worker processes of a ``LocalCluster`` started here never take SIGINT themselves
  (:func:`_loop_without_sigint`): this process stops them, also while they start.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import os
import signal
import statistics
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import CancelledError
from dataclasses import dataclass, field
from typing import Any

from distributed import Client, Future, KilledWorker, LocalCluster, WorkerPlugin, get_worker
from distributed.comm.core import CommClosedError

from uvms.sweeps.execute import run_chunk
from uvms.sweeps.store import IDENTITY, Notice, SweepError
from uvms.versions import versions

__all__ = [
    "MAX_ATTEMPTS",
    "POLL",
    "STALL_FACTOR",
    "VersionGuard",
    "check_versions",
    "checked_chunk",
    "close",
    "connect",
    "run_on_dask",
    "wait_for_workers",
]

Finished = Callable[[int, int, Any], None]
"""``finished(start, stop, result)``: a chunk's result (a sweep's ``(table, traces)``), to be kept."""

Task = Callable[[Any, int, int, int], Any]
"""``task(payload, start, stop, threads)``: the work of one chunk, a module-level function (sent by
name): :func:`~uvms.sweeps.execute.run_chunk` for a sweep, a study's batch for :mod:`uvms.tune`."""

POLL = 0.1
"""Seconds between looks at the futures: the latency of Ctrl-C and of a finished chunk."""
CHECK_EVERY = 1.0
"""Seconds between looks at the workers' heartbeats and the running tasks."""
STALL_FACTOR = 5.0
"""A chunk running this many times longer than the measured time per run predicts is stalled."""
MAX_ATTEMPTS = 3
"""Copies of a chunk submitted before a chunk that keeps stalling is an error."""
GRACE = 0.5
"""Seconds that Ctrl-C leaves for fetching chunks already finished on the cluster."""
TOPIC = "uvms-versions"
"""The event topic on which a worker's :class:`VersionGuard` reports other versions."""
_KEEP = " the finished chunks are kept, --resume goes on"


def _changes(theirs: dict[str, Any], here: dict[str, Any]) -> list[str]:
    return [
        f"{n} {theirs.get(n)} there, {here.get(n)} here" for n in IDENTITY if theirs.get(n) != here.get(n)
    ]


def worker_versions() -> dict[str, str]:
    """The versions of this process's packages (what a worker reports; looked up where it runs)."""
    from uvms import versions as module

    return module.versions()


class VersionGuard(WorkerPlugin):
    """Set up on every worker when it joins: compares its versions with the client's (``expected``).

    A mismatch is kept (:attr:`problem`, which :func:`checked_chunk` looks at before any work) and
    reported on the event topic :data:`TOPIC`.
    """

    def __init__(self, expected: dict[str, str], name: str) -> None:
        self.expected = {package: expected.get(package) for package in IDENTITY}
        self.name = name
        self.problem: str | None = None

    def setup(self, worker: Any) -> None:
        """Compare the joining worker's versions; keep and report a mismatch."""
        changed = _changes(worker_versions(), self.expected)
        if changed:
            self.problem = "; ".join(changed)
            worker.log_event(TOPIC, {"worker": worker.address, "problem": self.problem, "guard": self.name})


class VersionMismatch(RuntimeError):
    """A task refused on a worker whose versions differ from the client's (or that has no guard)."""


def checked_chunk(guard: str, task: Task | None, payload: Any, start: int, stop: int, threads: int) -> Any:
    """``task(payload, start, stop, threads)`` on a Dask worker, after its :class:`VersionGuard` passed.

    ``task`` None: a sweep's :func:`~uvms.sweeps.execute.run_chunk`, looked up where it runs.
    """
    worker = get_worker()
    plugin = worker.plugins.get(guard)
    if not isinstance(plugin, VersionGuard):
        raise VersionMismatch(f"{worker.address}: no version check ran on this worker ({guard})")
    if plugin.problem is not None:
        raise VersionMismatch(f"{worker.address}: {plugin.problem}")
    return (run_chunk if task is None else task)(payload, start, stop, threads)


# --- the cluster ------------------------------------------------------------------------------


def connect(scheduler: str | None, workers: int | None, timeout: float, worker_timeout: float) -> Any:
    """A client of the scheduler at ``scheduler``, or of a new ``LocalCluster`` of ``workers``."""
    if scheduler is not None:
        return _client_in_time(scheduler, timeout)
    import dask

    loop = _loop_without_sigint()
    # The worker processes log errors only, from the moment they import distributed: LocalCluster's
    # silence_logs quiets their handlers only while their Worker lives, and a worker closing after
    # a Ctrl-C printed "Received 'close-stream' ...; closing." beside the CLI's one line.
    spawn_env = {
        **dask.config.get("distributed.nanny.pre-spawn-environ"),
        "DASK_LOGGING__DISTRIBUTED": "error",
    }
    settings = {
        # Dask's own watch: the scheduler restarts a worker silent for worker_timeout (default 5 min).
        "distributed.scheduler.worker-ttl": f"{max(worker_timeout, 1.0)}s",
        "distributed.nanny.pre-spawn-environ": spawn_env,
    }
    try:
        with dask.config.set(settings):
            cluster = LocalCluster(  # type: ignore[no-untyped-call]
                n_workers=workers or 2,
                threads_per_worker=1,
                processes=True,
                dashboard_address=":0",  # its HTTP server on a free port, not 8787 (maybe in use)
                scheduler_kwargs={"dashboard": False},
                silence_logs=40,
                loop=loop.loop,
            )
        client = Client(cluster)  # type: ignore[no-untyped-call]
    except BaseException:  # Ctrl-C (or a failure) while the cluster starts: stop what has started
        _abandon(loop)
        raise
    _LOOPS[id(client)] = loop
    return client


def _client_in_time(scheduler: str, timeout: float) -> Any:
    """A client of ``scheduler``, or a ``SweepError`` within about ``timeout`` seconds.

    ``Client``'s own timeout covers the TCP connection, not the handshake after it: a scheduler
    that accepts and never answers (stopped with SIGSTOP, hung) held the sweep until the socket
    closed (100 s, 400 s). The client is therefore made in a thread that is given up on after
    ``timeout`` + 5 s (the thread is a daemon; the command ends with the error).
    """
    box: dict[str, Any] = {}

    def make() -> None:
        try:
            box["client"] = Client(scheduler, timeout=f"{timeout}s")  # type: ignore[no-untyped-call]
        except BaseException as exc:  # handed to the caller's thread
            box["error"] = exc

    thread = threading.Thread(target=make, name="uvms-dask-connect", daemon=True)
    thread.start()
    thread.join(timeout + 5.0)
    if thread.is_alive():
        raise SweepError(
            f"the Dask scheduler at {scheduler} accepted the connection but did not answer within "
            f"{timeout + 5.0:g} s (stopped or hung?); nothing was computed or written"
        )
    error = box.get("error")
    if isinstance(error, OSError | TimeoutError):
        raise SweepError(
            f"cannot reach the Dask scheduler at {scheduler} within {timeout:g} s: {error}"
        ) from None
    if error is not None:
        raise error
    return box["client"]


_LOOPS: dict[int, Any] = {}
"""The event loop (a ``LoopRunner``) of each ``LocalCluster`` started here, by its client's id."""


def _loop_without_sigint() -> Any:
    """An event loop in a thread of its own that never takes SIGINT, for a ``LocalCluster``.

    Threads inherit the signal mask of the thread that starts them, and processes that of the
    thread that forks them: the nannies on this loop start their worker processes with SIGINT
    blocked. A Ctrl-C at the terminal (SIGINT to the whole process group) then reaches only this
    process, which decides and stops the workers (:func:`close`); a worker interrupted while it
    starts would print its own traceback. A SIGINT that arrives while the mask is set here waits
    and is raised when it is lifted.
    """
    from multiprocessing import resource_tracker

    from distributed.utils import LoopRunner

    # Started from a thread, multiprocessing's resource tracker unblocks SIGINT in that thread
    # when it starts (on the first queue a nanny makes): start it here, beforehand.
    resource_tracker.ensure_running()
    runner = LoopRunner()
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        runner.start()  # type: ignore[no-untyped-call]
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)
    return runner


def _kill_workers(cluster: Any) -> None:
    """Kill the worker processes of the ``LocalCluster`` ``cluster`` at once (they may be computing)."""
    for nanny in list(getattr(cluster, "workers", {}).values()):
        process: Any = getattr(getattr(nanny, "process", None), "process", None)
        with contextlib.suppress(Exception):
            process.kill()


@contextlib.contextmanager
def _no_logs(quiet: bool = True) -> Iterator[None]:
    """No log records while a cluster is torn down after Ctrl-C: the user hears one line, from the CLI.

    (The scheduler complains of the workers it can no longer reach, the nannies of their processes.)
    """
    level = logging.root.manager.disable
    if quiet:
        logging.disable(logging.CRITICAL)
    try:
        yield
    finally:
        logging.disable(level)


def _drop_complaints(runner: Any) -> None:
    """Its loop's late reports of tasks that failed because their workers were killed are dropped.

    (asyncio reports such a task when it is garbage-collected, maybe at exit, after :func:`_no_logs`.)
    """
    with contextlib.suppress(Exception):
        runner.loop.asyncio_loop.set_exception_handler(lambda _loop, _context: None)


def _abandon(runner: Any) -> None:
    """Tear down a ``LocalCluster`` whose start on ``runner``'s loop was interrupted, and the loop."""
    from distributed.deploy.spec import SpecCluster

    _drop_complaints(runner)
    with _no_logs():
        for cluster in [c for c in list(SpecCluster._instances) if c.loop is runner.loop]:
            # distributed's exit hook would close it again, and fail on the workers that never started.
            SpecCluster._instances.discard(cluster)
            _kill_workers(cluster)
            with contextlib.suppress(Exception):
                cluster.close(timeout=1)
            _kill_workers(cluster)  # one that a nanny started meanwhile
        with contextlib.suppress(Exception):
            runner.stop(timeout=1)


def close(client: Any, interrupted: bool = False) -> None:
    """Close ``client`` and the ``LocalCluster`` it started, if any; after Ctrl-C without waiting."""
    cluster = getattr(client, "cluster", None)
    loop = _LOOPS.pop(id(client), None)
    if loop is not None and interrupted:
        _drop_complaints(loop)
    with _no_logs(interrupted):
        with contextlib.suppress(Exception):
            client.close(timeout=1 if interrupted else None)
        if cluster is not None:
            if interrupted:
                _kill_workers(cluster)
            with contextlib.suppress(Exception):
                cluster.close(timeout=2 if interrupted else None)
        if loop is not None:
            with contextlib.suppress(Exception):
                loop.stop(timeout=1 if interrupted else 10)


def _address(client: Any) -> str:
    return str(getattr(client.scheduler, "address", "?"))


def wait_for_workers(client: Any, timeout: float) -> None:
    """Wait until a worker has joined; a scheduler without any is reported within ``timeout`` s."""
    try:
        client.wait_for_workers(1, timeout=timeout)
    except TimeoutError:
        address = _address(client)
        raise SweepError(
            f"no Dask worker joined the scheduler at {address} within {timeout:g} s (waited for 1 "
            f"worker); start workers with `dask worker {address}`, or give --worker-timeout"
        ) from None


def check_versions(client: Any, timeout: float) -> None:
    """Stop before any task runs if a worker there now runs other versions of :data:`IDENTITY`.

    Every worker is asked on its own, all at once, for at most ``timeout`` seconds. One that does
    not answer (a stopped or hung process) stops the sweep too, named: nothing is computed on a
    worker whose code is unknown, and the scheduler would go on sending it tasks. (A worker that
    stops answering later, during the sweep, is worked around: its runs go to the others.)
    """
    here = versions()
    asked = sorted(client.scheduler_info(n_workers=-1)["workers"])
    answers: dict[str, Any] = client.sync(_ask_versions, client, asked, timeout)
    present = set(client.scheduler_info(n_workers=-1)["workers"])
    silent = [w for w in asked if not isinstance(answers[w], dict) and w in present]  # not one that left
    if silent:
        them = "it" if len(silent) == 1 else "them"
        raise SweepError(
            f"the Dask worker{'s' if len(silent) > 1 else ''} {', '.join(silent)} did not answer the "
            f"version check within {timeout:g} s ({answers[silent[0]]}); nothing was computed or "
            f"written: restart or remove {them}, or give a longer --worker-timeout"
        )
    for worker in asked:
        theirs = answers[worker]
        changed = _changes(theirs, here) if isinstance(theirs, dict) else []
        if changed:
            raise SweepError(
                f"the Dask worker {worker} runs other versions ({'; '.join(changed)}); refusing to mix "
                "them in one sweep: install the same versions on every worker"
            )


async def _ask_versions(client: Any, workers: list[str], timeout: float) -> dict[str, Any]:
    """Each worker's versions, or why it gave none (no answer within ``timeout`` s, an error)."""

    async def ask(worker: str) -> Any:
        try:
            answer = await asyncio.wait_for(client._run(worker_versions, workers=[worker]), timeout)
        except TimeoutError:
            return "stopped or hung?"
        except Exception as exc:
            return " ".join(f"{type(exc).__name__}: {exc}".split())
        return answer.get(worker, "no answer")

    return dict(zip(workers, await asyncio.gather(*(ask(w) for w in workers)), strict=True))


# --- running the chunks -----------------------------------------------------------------------


@dataclass
class _Chunk:
    start: int
    stop: int
    copies: list[Future[Any]] = field(default_factory=list)
    submitted: float = 0.0
    since: float | None = None
    """When a copy was first seen running on a worker (monotonic seconds)."""
    done: bool = False

    @property
    def runs(self) -> str:
        return f"{self.start}-{self.stop}"


class _Watch:
    """The workers' heartbeats, as the client sees them change (no clocks compared across hosts)."""

    def __init__(self, timeout: float) -> None:
        self.timeout = timeout
        self.heard: dict[str, tuple[float, float]] = {}
        """Worker → (its last heartbeat as the scheduler stamped it, when we saw that stamp change)."""
        self.reported: set[str] = set()
        self.none_since: float | None = None

    def look(self, workers: dict[str, Any], now: float) -> tuple[list[str], list[str]]:
        """The workers that answer and those silent for ``timeout`` seconds."""
        for address, info in workers.items():
            stamp = float(info.get("last_seen", 0.0))
            if address not in self.heard or self.heard[address][0] != stamp:
                self.heard[address] = (stamp, now)
        vanished = [self.heard[gone][1] for gone in set(self.heard) - set(workers)]
        for gone in set(self.heard) - set(workers):
            del self.heard[gone]
        silent = [a for a, (_, seen) in self.heard.items() if now - seen > self.timeout]
        answering = [a for a in self.heard if a not in silent]
        if workers:
            self.none_since = None
        elif self.none_since is None:
            # Workers that the scheduler dropped (its worker-ttl) were last heard when their
            # heartbeat last changed: the silence counts from then, not from their removal.
            self.none_since = max(vanished) if vanished else now
        return answering, silent

    def quiet_for(self, now: float) -> float:
        """Seconds since any worker was last heard (0 while one answers)."""
        if self.none_since is not None and not self.heard:
            return now - self.none_since
        if not self.heard:
            return 0.0
        return now - max(seen for _, seen in self.heard.values())

    def lost(self, now: float) -> bool:
        """Whether no worker has answered for ``timeout`` seconds (or none has been connected)."""
        if self.none_since is not None:
            return now - self.none_since > self.timeout
        return bool(self.heard) and all(now - seen > self.timeout for _, seen in self.heard.values())


def run_on_dask(
    client: Any,
    payload: Any,
    pending: list[tuple[int, int]],
    finished: Finished,
    timeout: float,
    notice: Notice,
    task: Task | None = None,
) -> None:
    """Run the chunks ``pending`` on the cluster; ``finished`` hears of each as it comes in.

    Each chunk is ``task(payload, start, stop, 1)`` (None: a sweep's
    :func:`~uvms.sweeps.execute.run_chunk`, ``payload`` its plain specification); whatever the
    task, the cluster is watched alike (the module's docstring).

    Raises
    ------
    SweepError
        One line, with the finished chunks kept: a worker of other versions joined, no worker
        answered for ``timeout`` seconds, a chunk kept stalling, workers kept dying on a chunk, a
        task failed, or the scheduler was lost.
    KeyboardInterrupt
        On Ctrl-C, once the chunks already finished are kept and the rest cancelled.
    """
    guard = f"uvms-versions-{os.urandom(6).hex()}"
    mismatches: list[dict[str, Any]] = []

    def heard(event: tuple[float, Any]) -> None:
        if isinstance(event[1], dict) and event[1].get("guard") == guard:  # not an older sweep's
            mismatches.append(event[1])

    client.subscribe_topic(TOPIC, heard)
    with contextlib.suppress(TimeoutError):  # a worker that stopped since: the scheduler holds the
        # guard and hands it over when it answers; until then checked_chunk computes nothing there
        client.sync(
            client._register_worker_plugin,
            VersionGuard(versions(), guard),
            guard,
            False,
            callback_timeout=timeout,
        )
    chunks = [_Chunk(start, stop) for start, stop in pending]
    owner: dict[str, _Chunk] = {}
    per_run: list[float] = []
    watch = _Watch(timeout)

    def submit(chunk: _Chunk, prefer: list[str] | None = None) -> None:
        key = f"uvms-runs-{chunk.start}-{chunk.stop}-{len(chunk.copies)}-{os.urandom(4).hex()}"
        future = client.submit(
            checked_chunk,
            guard,
            task,
            payload,
            chunk.start,
            chunk.stop,
            1,
            key=key,
            pure=False,
            **({"workers": prefer, "allow_other_workers": True} if prefer else {}),
        )
        chunk.copies.append(future)
        chunk.submitted = chunk.submitted or time.monotonic()
        owner[key] = chunk

    def collect(chunk: _Chunk, future: Future[Any]) -> None:
        # Fetching a result waits for its holder, but no longer than the cluster may stay silent:
        # from stopped workers, one wait after another would delay the report by a timeout each.
        wait = max(POLL, timeout - watch.quiet_for(time.monotonic()))
        try:
            result = future.result(timeout=wait)
        except TimeoutError:
            holder = ", ".join(sorted(client.who_has(future).get(future.key, ()))) or "a worker"
            notice(
                f"the result of runs {chunk.runs} did not arrive from {holder} within {wait:.3g} s; "
                "they are computed again"
            )
            chunk.copies.remove(future)
            client.cancel([future])
            submit(chunk)
            return
        except (CancelledError, CommClosedError):  # the scheduler is gone: cancelled, or mid-read
            raise SweepError(
                f"lost the Dask scheduler at {_address(client)} while runs {chunk.runs} ran;{_KEEP}"
            ) from None
        except KilledWorker as exc:
            last = getattr(getattr(exc, "last_worker", None), "address", "?")
            raise SweepError(
                f"Dask workers kept dying on runs {chunk.runs} (KilledWorker; the last was {last});{_KEEP}"
            ) from None
        except VersionMismatch as exc:
            raise SweepError(
                f"the Dask worker {exc} runs other versions; refusing to mix them in one sweep "
                f"(runs {chunk.runs} were not computed there): install the same versions on every "
                f"worker;{_KEEP}"
            ) from None
        except Exception as exc:
            text = " ".join(str(exc).split())
            raise SweepError(
                f"runs {chunk.runs} failed on the Dask cluster at {_address(client)} "
                f"({type(exc).__name__}: {text});{_KEEP}"
            ) from None
        chunk.done = True
        began = chunk.since if chunk.since is not None else chunk.submitted  # queued too: errs long
        per_run.append((time.monotonic() - began) / (chunk.stop - chunk.start))
        client.cancel([f for f in chunk.copies if f is not future])
        finished(chunk.start, chunk.stop, result)

    def check(now: float) -> None:
        if mismatches:
            event = mismatches[0]
            raise SweepError(
                f"the Dask worker {event.get('worker', '?')} that joined during the sweep runs other "
                f"versions ({event.get('problem', '?')}); refusing to mix them in one sweep: install "
                f"the same versions on every worker;{_KEEP}"
            )
        try:
            info = client.scheduler_info(n_workers=-1)["workers"]
            processing = client.processing()
        except (OSError, TimeoutError, CancelledError, CommClosedError) as exc:
            raise SweepError(
                f"lost the Dask scheduler at {_address(client)} ({type(exc).__name__}) while runs "
                f"{', '.join(c.runs for c in chunks if not c.done)[:60]} ran;{_KEEP}"
            ) from None
        answering, silent = watch.look(info, now)
        waiting = [c for c in chunks if not c.done]
        if watch.lost(now):
            what = "no Dask worker is connected to" if not info else "no Dask worker has answered"
            runs = ", ".join(c.runs for c in waiting[:4]) + (", ..." if len(waiting) > 4 else "")
            raise SweepError(
                f"{what} the scheduler at {_address(client)} for {timeout:g} s (waited for runs "
                f"{runs}{'; silent: ' + ', '.join(sorted(silent)) if silent else ''});{_KEEP}"
            )
        for keys in processing.values():
            for key in keys:
                chunk = owner.get(str(key))
                if chunk is not None and chunk.since is None:
                    chunk.since = now
        watch.reported &= set(silent)  # one that answers again may be reported again
        for worker in silent:
            if worker in watch.reported:
                continue
            watch.reported.add(worker)
            mine = [owner.get(str(key)) for key in processing.get(worker, ())]
            held = sorted({chunk.runs for chunk in mine if chunk is not None and not chunk.done})
            sent = f"runs {', '.join(held)} are submitted to the other workers" if held else "it held no runs"
            notice(f"the Dask worker {worker} has not answered for {timeout:g} s (no heartbeat); {sent}")
            for chunk in waiting:
                if chunk.runs in held:
                    submit(chunk, answering)
        if not per_run:
            return
        speed = statistics.median(per_run)
        for chunk in waiting:
            if chunk.since is None:
                continue
            deadline = max(timeout, STALL_FACTOR * speed * (chunk.stop - chunk.start))
            if now - chunk.since <= deadline:
                continue
            if len(chunk.copies) >= MAX_ATTEMPTS:
                raise SweepError(
                    f"runs {chunk.runs} did not finish within {deadline:.3g} s on {len(chunk.copies)} "
                    f"attempts (the others took {speed:.3g} s a run);{_KEEP}"
                )
            notice(
                f"runs {chunk.runs} have run {now - chunk.since:.3g} s, more than {deadline:.3g} s "
                f"({STALL_FACTOR:g} x the measured {speed:.3g} s a run): submitted again"
            )
            chunk.since = now
            submit(chunk, answering)

    for chunk in chunks:
        submit(chunk)
    handled: set[str] = set()
    try:
        next_check = time.monotonic()
        while not all(c.done for c in chunks):
            ready = [
                f
                for c in chunks
                if not c.done
                for f in c.copies
                if str(f.key) not in handled and f.done()  # type: ignore[no-untyped-call]
            ]
            for future in ready:
                chunk = owner[str(future.key)]
                if not chunk.done:
                    handled.add(str(future.key))
                    collect(chunk, future)
            now = time.monotonic()
            if now >= next_check:
                check(now)
                next_check = now + CHECK_EVERY
            if not ready:
                time.sleep(POLL)
    except KeyboardInterrupt:
        _keep_what_is_done(chunks, finished)
        raise
    finally:
        with contextlib.suppress(Exception):
            client.cancel([f for c in chunks for f in c.copies])
        with contextlib.suppress(Exception):
            client.unsubscribe_topic(TOPIC)
        with contextlib.suppress(Exception):  # a silent worker must not make the end hang
            client.sync(client._unregister_worker_plugin, name=guard, callback_timeout=GRACE)


def _keep_what_is_done(chunks: list[_Chunk], finished: Finished) -> None:
    """After Ctrl-C: keep the chunks already computed on the cluster, within :data:`GRACE` seconds."""
    end = time.monotonic() + GRACE
    for chunk in chunks:
        if chunk.done:
            continue
        for future in chunk.copies:
            left = end - time.monotonic()
            if left <= 0:
                return
            if future.status != "finished":
                continue
            try:
                result = future.result(timeout=left)
            except Exception:  # not worth waiting for: it is computed again on --resume
                continue
            chunk.done = True
            finished(chunk.start, chunk.stop, result)
            break
