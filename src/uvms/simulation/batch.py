"""The batch of the general closed loop: N runs of any machines in one compiled call, on every core.

:func:`run_batch` runs N runs of :func:`uvms.simulation.kernel.run` in a Numba ``prange``
loop. Each run copies its own tables, configuration and generator state out of the stacked inputs
and works on private work arrays, log and accumulators (a copy is an array of its own: views of
the shared arrays would share one reference count, which every thread would then update
atomically on each call inside the loop), so runs share nothing but the stop flag, and the result
of a run depends neither on the thread that computes it nor on the number of threads: it is, bit
for bit, :func:`~uvms.simulation.general.run_general`'s (tested with 1 and 2 threads).

**Different machines in one batch.** The runs of a batch may differ in their models: a sweep
varies a model's numbers, each seed perturbs the controller's model differently, and a model file
may change its shape. The tables (:mod:`uvms.model.multibody.tables`) have one dtype for every
model and differ only in their number of records (bodies, frames), so they are stacked into
arrays padded to the largest run's count; :data:`SIZES` holds each run's own counts and the run
copies exactly its records, so that the kernel sees the very tables that a single run sees. The
kernel's records (``CONFIG``, ``OUT``, ``LOG``) have fixed sizes already (``MAX_NV``, ...).

**What comes back.** Each run's :data:`~uvms.simulation.kernel.OUT` record, and either its
whole log (``logs``: what :func:`~uvms.simulation.general.simulate_general` keeps) or only the
norm ``‖e‖`` of its true task error on each log row (``traces``: what a sweep keeps; the log then
lives only while its run runs, one per thread). :func:`simulate_batch` is the Python face: it packs
resolved runs (:class:`~uvms.simulation.general.GeneralRun`) as
:func:`~uvms.simulation.general.run_general` does (:func:`~uvms.simulation.general.pack_general`),
runs the batch and reads each run's outputs with the one reader of a run
(:func:`~uvms.simulation.general.run_result`). It is the batch of every general run: a
sweep's chunk (:func:`uvms.sweeps.spatial_runs.run_spatial_chunk`), a general tuning study's
trials, and the place for a comparison's labels. :func:`run_records` gives the kernel's own
records instead, for a reader of its own (a study's trials, :mod:`uvms.tune.measure`), with a log
decimated at ``log_every``.

The module lives in :mod:`uvms.simulation` beside the kernel it runs, not in :mod:`uvms.sweeps`:
nothing in it is about grids, and the layers above the simulation (sweeps, comparison, tuning)
all call it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt
from numba import prange

from uvms._jit import jit, jit_parallel, registered
from uvms.model.multibody.tables import BODY, FRAME, INFO
from uvms.model.multibody.tables import WORK as TABLE_WORK
from uvms.rng import seed_state
from uvms.simulation import kernel as SK
from uvms.simulation.budget import check_memory
from uvms.simulation.general import GeneralRun, pack_general, run_result
from uvms.simulation.interrupt import call_interruptibly, stop_flag
from uvms.simulation.result import Result

__all__ = [
    "SIZES",
    "BatchInputs",
    "BatchRecords",
    "BatchResult",
    "log_rows",
    "pack_batch",
    "run_batch",
    "run_records",
    "simulate_batch",
]

Array = npt.NDArray[np.float64]

SIZES = np.dtype(
    [
        ("nb", np.int64),  # bodies of the true model (its records in the stacked ``bodies``)
        ("nf", np.int64),  # frames of the true model
        ("m_nb", np.int64),  # bodies of the controller's model
        ("m_nf", np.int64),  # frames of the controller's model
        ("rows", np.int64),  # log rows of the run (its own log's length)
    ]
)
"""Each run's own record counts in the padded, stacked inputs of :func:`run_batch`."""


@registered  # it links SK.run, which calls the controllers' dispatch
@jit
def _run_one(
    info: npt.NDArray[np.void],
    bodies: npt.NDArray[np.void],
    frames: npt.NDArray[np.void],
    m_info: npt.NDArray[np.void],
    m_bodies: npt.NDArray[np.void],
    m_frames: npt.NDArray[np.void],
    config: npt.NDArray[np.void],
    sizes: npt.NDArray[np.void],
    rng: npt.NDArray[np.uint64],
    logs: npt.NDArray[np.void],
    traces: Array,
    out: npt.NDArray[np.void],
    stop: npt.NDArray[np.int64],
    i: int | np.int64,
) -> None:
    """Run ``i`` of :func:`run_batch` on private copies of its inputs and outputs.

    A function of its own, not the body of the ``prange`` loop: Numba's parallel pass would turn
    the ``np.zeros`` of the records into loops of its own, which it cannot do for records.
    """
    z = sizes[i]
    nb = z["nb"]
    m_nb = z["m_nb"]
    c = config[i : i + 1].copy()
    state = rng[i].copy()
    log = np.zeros(z["rows"], SK.LOG)
    o = np.zeros(1, SK.OUT)
    SK.run(
        info[i : i + 1].copy(),
        bodies[i, :nb].copy(),
        frames[i, : z["nf"]].copy(),
        np.zeros(nb, TABLE_WORK),
        m_info[i : i + 1].copy(),
        m_bodies[i, :m_nb].copy(),
        m_frames[i, : z["m_nf"]].copy(),
        np.zeros(m_nb, TABLE_WORK),
        c,
        np.zeros(1, SK.WORK),
        state,
        log,
        o,
        c[0]["n_ctrl"],  # the whole run in one call
        stop,
    )
    out[i] = o[0]
    rng[i] = state
    rows = o[0]["rows"]
    m = c[0]["m"]
    for r in range(traces.shape[1]):
        if r < rows:
            e = log[r]["e"]
            e2 = 0.0
            for a in range(m):
                e2 += e[a] * e[a]
            traces[i, r] = math.sqrt(e2)
        else:
            traces[i, r] = np.nan
    for r in range(min(rows, logs.shape[1])):
        logs[i, r] = log[r]


@registered
@jit_parallel
def run_batch(
    info: npt.NDArray[np.void],
    bodies: npt.NDArray[np.void],
    frames: npt.NDArray[np.void],
    m_info: npt.NDArray[np.void],
    m_bodies: npt.NDArray[np.void],
    m_frames: npt.NDArray[np.void],
    config: npt.NDArray[np.void],
    sizes: npt.NDArray[np.void],
    rng: npt.NDArray[np.uint64],
    logs: npt.NDArray[np.void],
    traces: Array,
    out: npt.NDArray[np.void],
    stop: npt.NDArray[np.int64],
) -> None:
    """Run ``config.shape[0]`` runs of the general closed loop in parallel.

    Run i's inputs: record i of ``info`` (:data:`~uvms.model.multibody.tables.INFO`), the first
    ``sizes[i]["nb"]`` records of row i of ``bodies`` (n × max bodies,
    :data:`~uvms.model.multibody.tables.BODY`) and the first ``sizes[i]["nf"]`` of row i of
    ``frames`` (:data:`~uvms.model.multibody.tables.FRAME`): the true model's tables; ``m_*`` the
    controller's model's, likewise; record i of ``config``
    (:data:`~uvms.simulation.kernel.CONFIG`); row i of ``rng``, its generator state
    (advanced in place). Its outputs: record i of ``out``
    (:data:`~uvms.simulation.kernel.OUT`); if ``logs`` has columns, its first
    ``out[i]["rows"]`` log rows in row i of ``logs`` (n × max rows,
    :data:`~uvms.simulation.kernel.LOG`); if ``traces`` has columns, row i of
    ``traces`` (n × points) receives ``‖e‖`` (the norm of the true task error's m axes [m]) of
    each log row, NaN after the last. ``stop`` (one int64) is every run's stop flag: raised, each
    running run ends at its next look (a few milliseconds) and each run not yet started at once,
    with status 2 (interrupted) in ``out``.
    """
    for i in prange(config.shape[0]):
        _run_one(  # i as int64: the parallel pass types prange's index both signed and unsigned
            info,
            bodies,
            frames,
            m_info,
            m_bodies,
            m_frames,
            config,
            sizes,
            rng,
            logs,
            traces,
            out,
            stop,
            np.int64(i),
        )


@dataclass(frozen=True)
class BatchInputs:
    """The packed inputs of :func:`run_batch` for a sequence of resolved runs (row i: run i)."""

    runs: tuple[GeneralRun, ...]
    info: np.ndarray
    bodies: np.ndarray
    frames: np.ndarray
    m_info: np.ndarray
    m_bodies: np.ndarray
    m_frames: np.ndarray
    config: np.ndarray
    sizes: np.ndarray
    rng: np.ndarray


@dataclass(frozen=True)
class BatchResult:
    """What a batch gave, in the order of its runs."""

    results: tuple[Result | None, ...]
    """Each run's result, its status included (``completed``, ``diverged`` or ``interrupted``);
    None for a run that Ctrl-C stopped before it was packed."""
    traces: Array
    """n × points: ``‖e‖`` at each log row (NaN after a run's last); no columns unless asked."""
    status: npt.NDArray[np.int64]
    """Each run's :data:`~uvms.simulation.kernel.STATUS` code (2: interrupted)."""


def log_rows(run: GeneralRun, log_every: int | None = None) -> int:
    """The rows of ``run``'s log: one per ``log_period`` (as :func:`run_general`'s), or per ``log_every``."""
    sc = run.scenario
    return math.ceil(sc.control_samples() / (log_every or sc.controls_per_log()))


def pack_batch(
    runs: Sequence[GeneralRun],
    stop: npt.NDArray[np.int64] | None = None,
    log_every: Sequence[int] | None = None,
) -> BatchInputs | None:
    """The inputs of :func:`run_batch` for ``runs``: each packed as :func:`run_general` packs it.

    The tables of the runs are stacked, padded to the largest count of bodies and of frames
    (:data:`SIZES`). ``stop``, if given, is looked at before each run is packed (packing takes
    some milliseconds a run): raised, None is returned. ``log_every``, if given, is each run's
    control periods per log row in place of its scenario's ``log_period`` (which changes what is
    logged and nothing that is simulated or measured).
    """
    n = len(runs)
    every = [None] * n if log_every is None else [int(k) for k in log_every]
    packed = []
    for run in runs:
        if stop is not None and stop[0] != 0:
            return None
        packed.append(pack_general(run))
    sizes = np.zeros(n, SIZES)
    for i, (run, (_, true, model)) in enumerate(zip(runs, packed, strict=True)):
        rows = log_rows(run, every[i])
        sizes[i] = (len(true.bodies), len(true.frames), len(model.bodies), len(model.frames), rows)
    info = np.zeros(n, INFO)
    m_info = np.zeros(n, INFO)
    bodies = np.zeros((n, max(sizes["nb"], default=0)), BODY)
    frames = np.zeros((n, max(sizes["nf"], default=0)), FRAME)
    m_bodies = np.zeros((n, max(sizes["m_nb"], default=0)), BODY)
    m_frames = np.zeros((n, max(sizes["m_nf"], default=0)), FRAME)
    config = np.zeros(n, SK.CONFIG)
    rng = np.zeros((n, 4), dtype=np.uint64)
    for i, (run, (C, true, model)) in enumerate(zip(runs, packed, strict=True)):
        info[i] = true.info[0]
        bodies[i, : len(true.bodies)] = true.bodies
        frames[i, : len(true.frames)] = true.frames
        m_info[i] = model.info[0]
        m_bodies[i, : len(model.bodies)] = model.bodies
        m_frames[i, : len(model.frames)] = model.frames
        config[i] = C[0]
        if every[i] is not None:
            config[i]["log_every"] = every[i]
        _, seq = np.random.SeedSequence(run.seed).spawn(2)  # the noise's, as run_general draws it
        rng[i] = seed_state(seq)
    return BatchInputs(tuple(runs), info, bodies, frames, m_info, m_bodies, m_frames, config, sizes, rng)


@dataclass(frozen=True)
class BatchRecords:
    """The kernel's own records of a batch, in the order of its runs (what :func:`run_records` gives)."""

    inputs: BatchInputs | None
    """The packed inputs (None if Ctrl-C stopped the batch before every run was packed)."""
    logs: np.ndarray
    """n × rows of :data:`~uvms.simulation.kernel.LOG` (no columns unless asked)."""
    traces: Array
    """n × points: ``‖e‖`` at each log row (NaN after a run's last); no columns unless asked."""
    out: np.ndarray
    """Each run's :data:`~uvms.simulation.kernel.OUT` record."""
    status: npt.NDArray[np.int64]
    """Each run's :data:`~uvms.simulation.kernel.STATUS` code (2: interrupted)."""


def run_records(
    runs: Sequence[GeneralRun],
    *,
    keep_logs: bool = True,
    trace: bool = False,
    log_every: Sequence[int] | None = None,
    threads: int = 0,
    stop: npt.NDArray[np.int64] | None = None,
) -> BatchRecords:
    """Run resolved runs in one batch on every core: the kernel's records of each.

    What :func:`simulate_batch` does before it reads the results (see there for ``keep_logs``,
    ``trace``, ``threads``, ``stop`` and Ctrl-C); ``log_every`` is :func:`pack_batch`'s (with
    ``trace``, the trace's decimation: one point every ``log_every[i]`` control periods).
    """
    n = len(runs)
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 0:
        raise ValueError(f"threads = {threads!r}: must be an integer >= 0 (0: Numba's default)")
    every = [None] * n if log_every is None else list(log_every)
    longest = max((log_rows(run, k) for run, k in zip(runs, every, strict=True)), default=0)
    workers = min(n, threads or numba.get_num_threads())
    kept = n * longest if keep_logs else workers * longest  # a log per run, or one per thread
    check_memory(
        kept * SK.LOG.itemsize + (n * longest * 8.0 if trace else 0.0),
        f"the logs of {n:,} runs of up to {longest:,} rows",
        "shorten the duration, or set a coarser log_period",
    )
    flag = stop_flag() if stop is None else stop
    inputs = pack_batch(runs, flag, log_every)
    traces = np.full((n, longest if trace else 0), np.nan)
    logs = np.zeros((n, longest if keep_logs and inputs is not None else 0), SK.LOG)
    out = np.zeros(n, SK.OUT)
    if inputs is None:
        status = np.full(n, SK.STATUS["interrupted"], dtype=np.int64)
        return BatchRecords(None, logs, traces, out, status)
    args = (
        inputs.info,
        inputs.bodies,
        inputs.frames,
        inputs.m_info,
        inputs.m_bodies,
        inputs.m_frames,
        inputs.config,
        inputs.sizes,
        inputs.rng,
        logs,
        traces,
        out,
    )

    def kernel(*a: np.ndarray) -> None:
        # Numba's thread count and chunk size are the calling thread's own. Chunks of one run: a
        # thread takes the next run when it is done with one, so runs of unequal lengths (a swept
        # duration, a run that diverges early) do not leave a thread idle behind a long share.
        if threads > 0:
            numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))  # type: ignore[attr-defined]
        chunk = numba.set_parallel_chunksize(1)
        try:
            run_batch(*a)
        finally:
            numba.set_parallel_chunksize(chunk)

    if stop is None:
        call_interruptibly(kernel, flag, *args)
    else:
        kernel(*args, flag)
    return BatchRecords(inputs, logs, traces, out, out["status"].copy())


def simulate_batch(
    runs: Sequence[GeneralRun],
    *,
    keep_logs: bool = True,
    trace: bool = False,
    threads: int = 0,
    stop: npt.NDArray[np.int64] | None = None,
) -> BatchResult:
    """Simulate resolved runs in one batch on every core; each result is :func:`run_general`'s.

    ``keep_logs``: each result holds its whole log (as :func:`run_general`'s), else an empty one
    (its metrics, status and end state are all there). ``trace``: the result's ``traces`` hold each
    run's ``‖e‖`` per log row (set a scenario's ``log_period`` to the trace's period). ``threads``
    > 0 sets Numba's thread count for this call's thread (0 keeps it, all cores by default).
    Nothing is raised for a run that diverged or was interrupted: its status says so.

    Ctrl-C: with ``stop`` None, the runs are packed in this thread (where Ctrl-C raises
    ``KeyboardInterrupt``) and the batch runs in a worker thread, Ctrl-C raising its own flag
    (:func:`~uvms.simulation.interrupt.call_interruptibly`); a caller that runs this in a worker
    thread of its own passes its ``stop`` flag, which is looked at before each run is packed and
    by every run. Interrupted runs have status 2 (None as their result if the flag rose before the
    kernel started); runs that finished keep their results.
    Before any work, the logs' memory is checked (:func:`~uvms.simulation.budget.check_memory`).
    The kernel's records come from :func:`run_records`.
    """
    rec = run_records(runs, keep_logs=keep_logs, trace=trace, threads=threads, stop=stop)
    if rec.inputs is None:
        return BatchResult((None,) * len(runs), rec.traces, rec.status)
    config = rec.inputs.config
    results = tuple(
        run_result(run, config[i : i + 1], rec.logs[i], rec.out[i : i + 1]) for i, run in enumerate(runs)
    )
    return BatchResult(results, rec.traces, rec.status)
