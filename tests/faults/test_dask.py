"""Dask faults seen from the command line: the scheduler dies, or never answers; zero workers.

The command's own one line, and nothing from Dask's loggers (``distributed.client - ERROR`` with
chained ``CommClosedError``/``CancelledError`` tracebacks) beside it; then a local ``--resume``
finishes the sweep identical to one that ran undisturbed. All with ``make faults``.
"""

from __future__ import annotations

import signal
import socket
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.faults.framework import LOST, RECOVERED_IDENTICAL, TRACEBACK, classify, digest, record, uvms
from tests.sweeps.conftest import Cluster, cluster, free_port  # noqa: F401 (the fixture)

pytestmark = pytest.mark.faults

SWEEP = ["sweep", "--uncertainty", "0.2,0.6", "--labels", "csmc", "--seeds", "8", "--duration", "30"]
SUMMARY = ("runs.parquet", "traces.parquet")


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("ref") / "s"
    ran = uvms(*SWEEP, "--out", str(out), "--quiet", timeout=600)
    assert ran.code == 0, ran.stderr
    return out


def _no_dask_logs(stderr: str) -> bool:
    return "distributed." not in stderr and "Traceback" not in stderr


def _resumed_identical(out: Path, reference: Path) -> bool:
    again = uvms(*SWEEP, "--out", str(out), "--resume", "--quiet", timeout=600)
    return again.code == 0 and all(digest(out / f) == digest(reference / f) for f in SUMMARY)


@pytest.mark.parametrize("moment", [2.0, 6.0])
def test_the_scheduler_dying_is_one_line(
    cluster: Cluster,  # noqa: F811
    reference: Path,
    tmp_path: Path,
    moment: float,
) -> None:
    out = tmp_path / "s"
    killer = threading.Timer(moment, cluster.scheduler.send_signal, (signal.SIGKILL,))
    killer.start()
    try:
        ran = uvms(
            *SWEEP, "--backend", "dask", "--scheduler", cluster.address, "--out", str(out), timeout=120
        )
    finally:
        killer.cancel()
    fault = f"scheduler killed at {moment:g} s"
    outcome = classify(ran)
    if ran.code == 0:
        outcome = (
            RECOVERED_IDENTICAL if all(digest(out / f) == digest(reference / f) for f in SUMMARY) else LOST
        )
    if not _no_dask_logs(ran.stderr):
        outcome = TRACEBACK
    record("sweep", "dask", fault, outcome, ran.stderr[-3000:])
    assert _resumed_identical(out, reference)


@pytest.fixture
def silent_listener() -> Iterator[str]:
    """A loopback socket that accepts connections and never answers (a scheduler that hangs)."""
    server = socket.socket()
    server.bind(("127.0.0.1", free_port()))
    server.listen(8)
    held: list[socket.socket] = []
    stop = threading.Event()

    def accept() -> None:
        server.settimeout(0.2)
        while not stop.is_set():
            try:
                held.append(server.accept()[0])
            except TimeoutError:
                continue

    thread = threading.Thread(target=accept, daemon=True)
    thread.start()
    try:
        yield f"tcp://127.0.0.1:{server.getsockname()[1]}"
    finally:
        stop.set()
        thread.join()
        for conn in held:
            conn.close()
        server.close()


def test_a_scheduler_that_does_not_answer_is_one_line_in_time(silent_listener: str, tmp_path: Path) -> None:
    t0 = time.monotonic()
    ran = uvms(
        *SWEEP, "--backend", "dask", "--scheduler", silent_listener, "--out", str(tmp_path / "s"), timeout=90
    )
    outcome = classify(ran)
    if not _no_dask_logs(ran.stderr):
        outcome = TRACEBACK
    record(
        "sweep",
        "dask",
        "scheduler accepts, never answers",
        outcome,
        f"{time.monotonic() - t0:.1f} s: {ran.stderr[-2000:]}",
    )


def test_zero_workers_is_one_line(tmp_path: Path) -> None:
    import subprocess

    from tests.faults.framework import UVMS

    port = free_port()
    scheduler = subprocess.Popen(
        [
            str(UVMS.parent / "dask"),
            "scheduler",
            "--host",
            "127.0.0.1",
            "--port",
            str(port),
            "--no-dashboard",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        time.sleep(3)
        ran = uvms(
            *SWEEP,
            "--backend",
            "dask",
            "--scheduler",
            f"tcp://127.0.0.1:{port}",
            "--worker-timeout",
            "5",
            "--out",
            str(tmp_path / "s"),
            timeout=90,
        )
    finally:
        scheduler.terminate()
        scheduler.wait(timeout=20)
    outcome = classify(ran)
    if not _no_dask_logs(ran.stderr):
        outcome = TRACEBACK
    record("sweep", "dask", "zero workers", outcome, ran.stderr[-2000:])
