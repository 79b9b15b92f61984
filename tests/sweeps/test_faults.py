"""Fault injection: every way a sweep store can be damaged, shared or starved, and what comes of it.

Each test injects one fault and asserts one of two outcomes: the sweep recovers and its table and
traces are identical to an undisturbed sweep's (the damaged piece moved to ``chunks/rejected/``
with its reason, never used and never deleted), or it is refused with one line that names the
problem, with nothing lost. The issue "Results you can trust" lists the faults.

The tally, with ``test_disk_full.py``, ``tests/cli/test_output_lock.py`` and the Ctrl-C tests
of ``tests/cli/test_sweep.py``: 58 faults tried (one, the read-only folder, is skipped as root);
21 recover identical, 2 recover without an identity check, 35 are refused or stopped in one line;
0 lose data. (The last four added: a worker stopped before the sweep; Ctrl-C while the workers
of a local cluster spawn, while they import, and after a chunk is done.)
"""

from __future__ import annotations

import errno
import json
import os
import shutil
import signal
import socket
import subprocess
import threading
import time
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pytest

from tests.sweeps.conftest import Cluster, warm_up
from uvms import atomic, lock
from uvms.simulation.kernel import STATUS
from uvms.sweeps import SweepError, SweepSpec
from uvms.sweeps import cluster as cluster_module
from uvms.sweeps import runner as runner_module
from uvms.sweeps import store as store_module
from uvms.sweeps.runner import run_sweep
from uvms.sweeps.store import REJECTED, SweepResult, SweepStore, fingerprint, table_problems

SPEC = SweepSpec(grid={"uncertainty": (0.2, 0.6)}, seeds=2, duration=2.0)  # 12 runs of 2 s
CHUNK = 4  # three chunks: runs 0-4, 4-8, 8-12


@pytest.fixture(scope="module")
def reference() -> SweepResult:
    return run_sweep(SPEC)


@pytest.fixture(scope="module")
def pristine(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("pristine") / "sweep"
    run_sweep(SPEC, out, chunk_size=CHUNK)
    return out


@pytest.fixture
def store(pristine: Path, tmp_path: Path) -> Path:
    """A copy of a finished store, its merged tables removed: as a sweep stopped before the merge."""
    out = tmp_path / "sweep"
    shutil.copytree(pristine, out)
    (out / "runs.parquet").unlink()
    (out / "traces.parquet").unlink()
    return out


def chunk(out: Path, start: int, kind: str = "runs") -> Path:
    suffix = "parquet" if kind == "runs" else "npy"
    return out / "chunks" / f"{kind}-{start:07d}-{start + CHUNK:07d}.{suffix}"


def in_process_cluster(n_workers: int) -> Any:
    """A Dask scheduler on 127.0.0.1 with ``n_workers`` single-threaded workers in this process."""
    from distributed import LocalCluster

    return LocalCluster(
        n_workers=n_workers,
        threads_per_worker=1,
        processes=False,
        protocol="tcp",
        host="127.0.0.1",
        dashboard_address=":0",  # the scheduler's HTTP server on a free port: 8787 may be taken
        scheduler_kwargs={"dashboard": False},
    )


def resume(out: Path, spec: SweepSpec = SPEC, **options: object) -> tuple[SweepResult, list[str]]:
    notes: list[str] = []
    result = run_sweep(spec, out, chunk_size=CHUNK, resume=True, notice=notes.append, **options)  # type: ignore[arg-type]
    return result, notes


def assert_identical(result: SweepResult, reference: SweepResult, out: Path) -> None:
    pd.testing.assert_frame_equal(result.table, reference.table, check_exact=True)
    np.testing.assert_array_equal(result.traces, reference.traces)
    pd.testing.assert_frame_equal(pd.read_parquet(out / "runs.parquet"), reference.table, check_exact=True)
    stored = pd.read_parquet(out / "traces.parquet").drop(columns="run").to_numpy()
    np.testing.assert_array_equal(stored, reference.traces)


def rejected(out: Path) -> dict[str, str]:
    """File name → reason of every chunk moved aside."""
    folder = out / "chunks" / REJECTED
    reasons = {}
    for path in sorted(folder.glob("*.reason.json")) if folder.is_dir() else []:
        info = json.loads(path.read_text())
        name = path.name.removesuffix(".reason.json")
        assert (folder / name).exists()  # moved aside, not deleted
        reasons[name] = info["reason"]
    return reasons


# --- damaged or foreign chunks: rejected, recomputed, identical ----------------------------------


def test_a_flipped_bit_in_a_chunk_is_rejected_and_recomputed(store: Path, reference: SweepResult) -> None:
    # The fault: one bit of a stored rms_x flipped (an exponent bit: 1.97e-3 became 3.0e-8).
    path = chunk(store, 4)
    data = bytearray(path.read_bytes())
    at = data.find(np.float64(reference.table.loc[5, "rms_x"]).tobytes())
    assert at >= 0
    data[at + 6] ^= 0x10
    path.write_bytes(bytes(data))
    result, notes = resume(store)
    assert_identical(result, reference, store)
    assert rejected(store) == {
        "runs-0000004-0000008.parquet": "its content does not match its checksum (a damaged file)"
    }
    assert (store / "chunks" / REJECTED / "runs-0000004-0000008.parquet").read_bytes() == bytes(data)
    assert any("runs-0000004-0000008.parquet rejected" in note for note in notes)


@pytest.mark.parametrize("where", [0.1, 0.3, 0.5, 0.7, 0.9])
def test_a_flipped_bit_anywhere_never_reaches_the_table(
    store: Path, reference: SweepResult, where: float
) -> None:
    # Where the bit lands in no value (padding, statistics), the chunk may stay; the table never moves.
    path = chunk(store, 4)
    data = bytearray(path.read_bytes())
    data[int(len(data) * where)] ^= 0x10
    path.write_bytes(bytes(data))
    result, _ = resume(store)
    assert_identical(result, reference, store)


def test_a_flipped_bit_in_the_traces_is_rejected(store: Path, reference: SweepResult) -> None:
    path = chunk(store, 8, "traces")
    data = bytearray(path.read_bytes())
    data[-3] ^= 0x01  # in the last trace value
    path.write_bytes(bytes(data))
    result, _ = resume(store)
    assert_identical(result, reference, store)
    assert "checksum" in rejected(store)["runs-0000008-0000012.parquet"]
    assert (store / "chunks" / REJECTED / "traces-0000008-0000012.npy").exists()


def test_a_chunk_named_for_other_runs_is_rejected(store: Path, reference: SweepResult) -> None:
    shutil.copy(chunk(store, 0), chunk(store, 4))  # runs 0-4 under the name of runs 4-8
    shutil.copy(chunk(store, 0, "traces"), chunk(store, 4, "traces"))
    result, _ = resume(store)
    assert_identical(result, reference, store)
    assert "named for runs 4-8 but records runs 0-4" in rejected(store)["runs-0000004-0000008.parquet"]


def test_a_stray_overlapping_chunk_is_rejected(store: Path, reference: SweepResult) -> None:
    # A genuine chunk of this sweep, runs 2-6, beside the chunks 0-4 and 4-8 that it overlaps.
    rows = reference.table.iloc[2:6].reset_index(drop=True)
    SweepStore(store).add(SPEC, 2, 6, rows, reference.traces[2:6])
    result, _ = resume(store)
    assert len(result.table) == SPEC.n_runs
    assert_identical(result, reference, store)
    assert "overlaps runs already held" in rejected(store)["runs-0000002-0000006.parquet"]


def test_a_hand_edited_base_seed_recomputes_every_chunk(store: Path, pristine: Path) -> None:
    meta = json.loads((store / "sweep.json").read_text())
    meta["spec"]["base_seed"] = 1
    (store / "sweep.json").write_text(json.dumps(meta))
    other = SweepSpec(grid={"uncertainty": (0.2, 0.6)}, seeds=2, duration=2.0, base_seed=1)
    result, _ = resume(store, other)
    fresh = run_sweep(other)
    assert_identical(result, fresh, store)
    reasons = rejected(store)
    assert len(reasons) == 3
    assert all("belongs to another sweep" in r for r in reasons.values())
    assert json.loads((store / "sweep.json").read_text())["seeds"]["0"] == other.run_seed(0)


@pytest.mark.parametrize("kind", ["runs", "traces"])
def test_a_truncated_chunk_is_rejected(store: Path, reference: SweepResult, kind: str) -> None:
    path = chunk(store, 0, kind)
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    result, _ = resume(store)
    assert_identical(result, reference, store)
    assert list(rejected(store)) == ["runs-0000000-0000004.parquet"]


def test_a_chunk_without_its_record_is_rejected(store: Path, reference: SweepResult) -> None:
    pd.read_parquet(chunk(store, 4)).to_parquet(chunk(store, 4), index=False)  # as an older uvms wrote it
    result, _ = resume(store)
    assert_identical(result, reference, store)
    assert "no chunk record" in rejected(store)["runs-0000004-0000008.parquet"]


def test_a_chunk_with_a_wrong_seed_is_rejected(store: Path, reference: SweepResult) -> None:
    rows = reference.table.iloc[4:8].reset_index(drop=True)
    rows.loc[1, "seed"] = 12345  # recorded as this sweep's chunk, checksum and all, but not its seed
    SweepStore(store).add(SPEC, 4, 8, rows, reference.traces[4:8])
    result, _ = resume(store)
    assert_identical(result, reference, store)
    assert "another seed than the specification's (run 5" in rejected(store)["runs-0000004-0000008.parquet"]


def test_a_chunk_damaged_before_the_merge_is_recomputed(
    store: Path, reference: SweepResult, monkeypatch: pytest.MonkeyPatch
) -> None:
    # The last chunk is written damaged (as by a failing disk): the check before the merge finds it.
    shutil.rmtree(store / "chunks")
    damaged: list[int] = []
    real = store_module.pq.write_table

    def write_damaged(table: pa.Table, where: Path, **options: object) -> None:
        if "runs-0000008" in str(where) and not damaged:  # one bit of one measure flipped on the way
            rms = table.column("rms").to_numpy().copy()
            rms.view(np.uint64)[1] ^= np.uint64(1 << 40)
            table = table.set_column(table.schema.get_field_index("rms"), "rms", pa.array(rms))
            damaged.append(1)
        real(table, where, **options)

    monkeypatch.setattr(store_module.pq, "write_table", write_damaged)
    result, _ = resume(store)
    assert damaged
    assert_identical(result, reference, store)
    assert list(rejected(store)) == ["runs-0000008-0000012.parquet"]


def test_litter_of_a_killed_writer_is_removed(store: Path, reference: SweepResult) -> None:
    litter = [store / "chunks" / ".runs-0000004-0000008.k2j3h.tmp.parquet", store / ".sweep.x8x.tmp.json"]
    for path in litter:
        path.write_bytes(b"")
    result, notes = resume(store)
    assert_identical(result, reference, store)
    assert not any(path.exists() for path in litter)
    assert sum("left by an unfinished write" in note for note in notes) == 2
    assert not list(store.rglob("*.tmp*"))


def test_the_merged_table_is_checked(reference: SweepResult) -> None:
    table = reference.table
    runs = range(SPEC.n_runs)
    assert table_problems(SPEC, table, runs) == []
    doubled = pd.concat([table, table.iloc[[3]]]).sort_values("run", kind="stable").reset_index(drop=True)
    assert table_problems(SPEC, doubled, runs) == ["1 runs repeated (first 3)"]
    assert table_problems(SPEC, table.drop(index=[5, 6]), runs) == ["2 runs missing (first 5)"]
    swapped = table.copy()
    swapped.loc[7, "seed"] = swapped.loc[6, "seed"]
    assert table_problems(SPEC, swapped, runs)[0].startswith("1 runs with another seed")
    relabelled = table.copy()
    relabelled.loc[0, "label"] = "ntsmc"
    assert "another label" in table_problems(SPEC, relabelled, runs)[0]


def test_a_wrong_merged_table_is_not_written(tmp_path: Path, reference: SweepResult) -> None:
    wrong = SweepResult(SPEC, reference.table.drop(index=[0]), reference.traces[1:], reference.times)
    out = tmp_path / "s"
    out.mkdir()
    with pytest.raises(SweepError, match=r"merged table .* wrong: 1 runs missing"):
        SweepStore(out).finish(wrong)
    assert not (out / "runs.parquet").exists()


def test_a_chunk_records_what_it_is(pristine: Path) -> None:
    import pyarrow.parquet as pq

    record = json.loads(pq.read_schema(chunk(pristine, 4)).metadata[b"uvms.chunk"])
    assert record["fingerprint"] == fingerprint(SPEC)
    assert (record["start"], record["stop"], record["rows"]) == (4, 8, 4)
    assert len(record["checksum"]) == 64
    assert "numba" in record["versions"]
    other = SweepSpec(grid={"uncertainty": (0.2, 0.6)}, seeds=2, duration=2.0, base_seed=1)
    assert fingerprint(other) != fingerprint(SPEC)


# --- versions ------------------------------------------------------------------------------------


def test_a_resume_under_other_versions_is_refused_unless_allowed(store: Path, reference: SweepResult) -> None:
    meta = json.loads((store / "sweep.json").read_text())
    meta["versions"]["numba"] = "0.1.0"
    (store / "sweep.json").write_text(json.dumps(meta))
    before = sorted(p.relative_to(store) for p in store.rglob("*"))
    with pytest.raises(
        SweepError,
        match=r"started under other versions \(numba 0\.1\.0 then, .* now\).*--allow-version-change",
    ):
        resume(store)
    assert sorted(p.relative_to(store) for p in store.rglob("*")) == before  # nothing written
    result, _ = resume(store, allow_version_change=True)
    assert_identical(result, reference, store)
    stored = json.loads((store / "sweep.json").read_text())
    assert stored["versions"]["numba"] == "0.1.0"  # the versions it started with stay
    assert stored["version_changes"][0]["versions"]["numba"] != "0.1.0"


# --- one writer ----------------------------------------------------------------------------------


def test_a_second_writer_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "s"
    with lock.acquire(out, "uvms sweep --seeds 5"):
        with pytest.raises(SweepError, match=r"in use by `uvms sweep --seeds 5` PID \d+ on .*started"):
            run_sweep(SPEC, out)
        assert [p.name for p in out.iterdir()] == [lock.LOCK]
    assert not out.exists()  # the folder made for the lock goes with it


def test_a_live_lock_of_another_process_is_refused(store: Path) -> None:
    sleeper = subprocess.Popen(["sleep", "30"])
    try:
        (store / lock.LOCK).write_text(
            json.dumps(
                {"pid": sleeper.pid, "host": socket.gethostname(), "started": time.time(), "token": "x"}
            )
        )
        with pytest.raises(SweepError, match=f"PID {sleeper.pid} on"):
            resume(store)
    finally:
        sleeper.kill()
        sleeper.wait()
    assert not (store / "runs.parquet").exists()


def test_a_lock_from_another_host_is_refused(store: Path) -> None:
    (store / lock.LOCK).write_text(json.dumps({"pid": 1, "host": "elsewhere.example", "started": 0.0}))
    with pytest.raises(SweepError, match=r"in use by PID 1 on elsewhere\.example"):
        resume(store)


def test_a_stale_lock_is_taken_over_and_reported(store: Path, reference: SweepResult) -> None:
    gone = subprocess.Popen(["true"])
    gone.wait()
    (store / lock.LOCK).write_text(
        json.dumps({"pid": gone.pid, "host": socket.gethostname(), "started": time.time(), "token": "y"})
    )
    result, notes = resume(store)
    assert_identical(result, reference, store)
    assert any(f"took over the stale lock of {store}: PID {gone.pid}" in note for note in notes)
    assert not (store / lock.LOCK).exists()


def test_two_writers_at_once_one_wins(tmp_path: Path) -> None:
    out = tmp_path / "s"
    outcomes: list[str] = []
    barrier = threading.Barrier(8)

    def take() -> None:
        barrier.wait()
        try:
            lock.acquire(out)
            outcomes.append("held")
        except lock.LockHeld:
            outcomes.append("refused")

    threads = [threading.Thread(target=take) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert sorted(outcomes) == ["held"] + ["refused"] * 7


# --- environmental faults: one line, nothing lost ------------------------------------------------


def test_a_full_disk_stops_with_one_line_and_keeps_the_finished_chunks(
    tmp_path: Path, reference: SweepResult, monkeypatch: pytest.MonkeyPatch
) -> None:
    out = tmp_path / "s"
    real = store_module.pq.write_table
    calls: list[int] = []

    def full(table: object, where: Path, **options: object) -> None:
        calls.append(1)
        if len(calls) == 2:
            Path(where).write_bytes(b"PAR1 half")  # a partial write, then the disk is full
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        real(table, where, **options)

    monkeypatch.setattr(store_module.pq, "write_table", full)
    with pytest.raises(
        SweepError, match=r"^cannot write .*runs-0000004-0000008.parquet: No space left on device$"
    ):
        run_sweep(SPEC, out, chunk_size=CHUNK)
    monkeypatch.setattr(store_module.pq, "write_table", real)
    assert [p.name for p in (out / "chunks").glob("runs-*")] == ["runs-0000000-0000004.parquet"]
    assert not list(out.rglob("*.tmp*"))  # the temporary files are gone
    assert not (out / lock.LOCK).exists()
    result, _ = resume(out)
    assert_identical(result, reference, out)
    assert not rejected(out)


def test_an_unwritable_out_is_refused_before_any_work(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    out = tmp_path / "s"
    out.mkdir()

    def read_only(*_args: object, **_kw: object) -> tuple[int, str]:
        raise OSError(errno.EROFS, os.strerror(errno.EROFS))

    monkeypatch.setattr(lock.tempfile, "mkstemp", read_only)
    computed: list[int] = []
    with pytest.raises(SweepError, match=f"^cannot write to {out}: Read-only file system$"):
        run_sweep(SPEC, out, progress=lambda done, total: computed.append(done))
    assert computed == []


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes through the permission bits")
def test_a_read_only_folder_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "s"
    out.mkdir()
    out.chmod(0o555)
    try:
        with pytest.raises(SweepError, match=f"cannot write to {out}: Permission denied"):
            run_sweep(SPEC, out)
    finally:
        out.chmod(0o755)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", r"sweep.json is empty: not a sweep description"),
        ("{ nope", r"sweep.json is not JSON \("),
        ("[1, 2]", r"sweep.json holds a list, not a sweep description"),
        ('{"versions": {}}', r"sweep.json has no 'spec'"),
        ('{"spec": {"grid": 1}, "versions": {}}', r"sweep.json: its 'spec' is not a sweep specification"),
        ('{"format": 99, "spec": {}, "versions": {}}', r"store of format 99, from a newer uvms"),
        (
            '{"format": 1, "spec": {}, "versions": {}}',
            r"store of format 1 \(this uvms reads format 3\), from an older",
        ),
    ],
)
def test_a_bad_sweep_json_is_one_line(store: Path, text: str, message: str) -> None:
    (store / "sweep.json").write_text(text)
    before = sorted(p.relative_to(store) for p in store.rglob("*"))
    with pytest.raises(SweepError, match=message) as caught:
        resume(store)
    assert "\n" not in str(caught.value)
    assert str(store / "sweep.json") in str(caught.value)
    assert sorted(p.relative_to(store) for p in store.rglob("*")) == before


def test_atomic_writes_are_fsynced(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    synced: list[str] = []
    real = os.fsync

    def fsync(fd: int) -> None:
        synced.append("dir" if os.path.isdir(f"/proc/self/fd/{fd}") else "file")
        real(fd)

    monkeypatch.setattr(atomic.os, "fsync", fsync)
    atomic.write_json(tmp_path / "a.json", {"x": 1})
    assert synced == ["file", "dir"]


# --- no hangs ------------------------------------------------------------------------------------


def test_a_scheduler_without_workers_is_reported(tmp_path: Path) -> None:
    out = tmp_path / "s"
    with in_process_cluster(0) as cluster:
        t0 = time.monotonic()
        with pytest.raises(
            SweepError, match=r"no Dask worker joined the scheduler at tcp://127\.0\.0\.1:\d+ within 0\.5 s"
        ):
            run_sweep(SPEC, out, backend="dask", scheduler=cluster.scheduler_address, worker_timeout=0.5)
        assert time.monotonic() - t0 < 10.0
    assert not out.exists()


def test_a_worker_of_other_versions_stops_the_sweep_before_any_task(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from uvms.versions import versions

    monkeypatch.setattr(cluster_module, "versions", lambda: {**versions(), "numpy": "0.0.1"})
    out = tmp_path / "s"
    with (
        in_process_cluster(1) as cluster,
        pytest.raises(
            SweepError, match=r"the Dask worker tcp://.* runs other versions \(numpy .* there, 0\.0\.1 here\)"
        ),
    ):
        run_sweep(SPEC, out, backend="dask", scheduler=cluster.scheduler_address)
    assert not out.exists()


def test_workers_that_keep_dying_are_one_line_and_keep_the_finished_chunks(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from distributed import KilledWorker

    real = cluster_module.run_chunk

    def dies_on_the_second(spec_dict: dict[str, object], start: int, stop: int, threads: int) -> object:
        if start == CHUNK:
            raise KilledWorker(
                f"run_chunk-{start}", SimpleNamespace(address="tcp://127.0.0.1:1"), allowed_failures=3
            )
        return real(spec_dict, start, stop, threads)

    monkeypatch.setattr(cluster_module, "run_chunk", dies_on_the_second)
    out = tmp_path / "s"
    with (
        in_process_cluster(1) as cluster,
        pytest.raises(
            SweepError,
            match=r"^Dask workers kept dying on runs 4-8 \(KilledWorker; "
            r"the last was tcp://127\.0\.0\.1:1\); the finished chunks are kept, --resume goes on$",
        ),
    ):
        run_sweep(SPEC, out, backend="dask", scheduler=cluster.scheduler_address, chunk_size=CHUNK)
    assert not (out / "chunks" / "runs-0000004-0000008.parquet").exists()
    assert not (out / lock.LOCK).exists()


@pytest.mark.faults
def test_a_lost_scheduler_is_one_line_and_keeps_the_finished_chunks(cluster: Cluster, tmp_path: Path) -> None:
    spec = SweepSpec(grid={"uncertainty": (0.2, 0.6)}, seeds=4, duration=5.0)  # 24 runs
    out = tmp_path / "s"

    def lose_the_scheduler(done: int, total: int) -> None:
        if done >= 2 and cluster.scheduler.poll() is None:
            cluster.scheduler.kill()

    # Seen where a result is read, or where the workers are looked at (then with the error's type).
    with pytest.raises(
        SweepError, match=rf"^lost the Dask scheduler at {cluster.address}( \(\w+\))? while runs \d+-\d+"
    ):
        run_sweep(
            spec, out, backend="dask", scheduler=cluster.address, chunk_size=2, progress=lose_the_scheduler
        )
    assert list((out / "chunks").glob("runs-*.parquet"))  # what finished is kept
    result, _ = resume(out, spec)
    pd.testing.assert_frame_equal(result.table, run_sweep(spec).table, check_exact=True)


def test_interrupted_runs_leave_the_chunk_in_finished_pieces() -> None:
    done, cut = STATUS["completed"], STATUS["interrupted"]
    status = np.array([done, STATUS["diverged"], cut, cut, done, done, cut], dtype=np.int64)
    assert runner_module._finished_ranges(10, status) == [(10, 12), (14, 16)]
    assert runner_module._finished_ranges(0, np.full(3, cut, dtype=np.int64)) == []


def test_ctrl_c_stops_a_chunk_at_once_and_keeps_its_finished_runs(tmp_path: Path) -> None:
    spec = SweepSpec(grid={"uncertainty": (0.2, 0.6)}, seeds=2, duration=60.0)
    reference = run_sweep(spec)
    out = tmp_path / "s"
    sent: list[float] = []

    def interrupt_soon(done: int, total: int) -> None:
        if not sent:
            timer = threading.Timer(
                0.3, lambda: (sent.append(time.monotonic()), os.kill(os.getpid(), signal.SIGINT))
            )
            timer.start()
            sent.append(0.0)

    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec, out, chunk_size=spec.n_runs, progress=interrupt_soon)
    latency = time.monotonic() - sent[1]
    assert latency < 2.0, latency
    assert not (out / "runs.parquet").exists()
    result, _ = resume(out, spec)
    pd.testing.assert_frame_equal(result.table, reference.table, check_exact=True)
    np.testing.assert_array_equal(result.traces, reference.traces)
    assert not rejected(out)


# --- Dask: late joiners, stalled tasks, stopped workers, Ctrl-C ----------------------------------


def slowed(seconds: float, record: list[str] | None = None) -> Any:
    """``run_chunk`` that takes at least ``seconds``, noting which worker ran each chunk."""
    from distributed import get_worker

    real = cluster_module.run_chunk

    def run(spec_dict: dict[str, object], start: int, stop: int, threads: int) -> object:
        if record is not None:
            record.append(get_worker().address)
        time.sleep(seconds)
        return real(spec_dict, start, stop, threads)

    return run


def test_a_worker_of_other_versions_that_joins_late_stops_the_sweep_before_it_runs_a_task(
    tmp_path: Path, reference: SweepResult, monkeypatch: pytest.MonkeyPatch
) -> None:
    from uvms.versions import versions

    ran_on: list[str] = []
    monkeypatch.setattr(cluster_module, "run_chunk", slowed(0.3, ran_on))
    out = tmp_path / "s"
    with in_process_cluster(1) as cluster:
        early = next(iter(cluster.workers.values())).address

        def a_late_joiner(done: int, total: int) -> None:
            if done >= 1 and len(cluster.worker_spec) == 1:  # the sweep has begun: the early check passed
                other = {**versions(), "numba": "0.0.2"}
                monkeypatch.setattr(cluster_module, "worker_versions", lambda: other)
                cluster.scale(2)

        with pytest.raises(SweepError) as caught:
            run_sweep(
                SPEC, out, backend="dask", scheduler=cluster.scheduler_address, chunk_size=1,
                progress=a_late_joiner,
            )  # fmt: skip
        late = [w.address for w in cluster.workers.values() if w.address != early]
    message = str(caught.value)
    assert len(late) == 1
    assert f"the Dask worker {late[0]}" in message
    assert "runs other versions" in message
    assert "numba 0.0.2 there" in message
    assert "the finished chunks are kept, --resume goes on" in message
    assert "\n" not in message
    assert set(ran_on) == {early}  # not one task ran on the late joiner
    assert 1 <= len(list((out / "chunks").glob("runs-*.parquet"))) < SPEC.n_runs
    assert not (out / lock.LOCK).exists()
    monkeypatch.undo()
    result, _ = resume(out)
    assert_identical(result, reference, out)


def test_a_stalled_task_is_submitted_again(
    tmp_path: Path, reference: SweepResult, monkeypatch: pytest.MonkeyPatch
) -> None:
    real = cluster_module.run_chunk
    release = threading.Event()
    stalled: list[int] = []

    def stalls_once(spec_dict: dict[str, object], start: int, stop: int, threads: int) -> object:
        if start == CHUNK and not stalled:  # a task that hangs on a worker that still answers
            stalled.append(start)
            release.wait(60)
        return real(spec_dict, start, stop, threads)

    monkeypatch.setattr(cluster_module, "run_chunk", stalls_once)
    out = tmp_path / "s"
    notes: list[str] = []
    try:
        with in_process_cluster(2) as cluster:
            t0 = time.monotonic()
            result = run_sweep(
                SPEC, out, backend="dask", scheduler=cluster.scheduler_address, chunk_size=CHUNK,
                worker_timeout=1.0, notice=notes.append,
            )  # fmt: skip
            took = time.monotonic() - t0
            release.set()
    finally:
        release.set()
    assert stalled == [CHUNK]
    assert took < 20.0, took
    assert_identical(result, reference, out)
    assert any(n.startswith("runs 4-8 have run") and n.endswith("submitted again") for n in notes), notes


def test_ctrl_c_on_dask_stops_at_once_and_keeps_the_finished_chunks(
    tmp_path: Path, reference: SweepResult, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(cluster_module, "run_chunk", slowed(0.4))
    out = tmp_path / "s"
    sent: list[float] = []

    def interrupt_after_two(done: int, total: int) -> None:
        if done >= 2 and not sent:
            sent.append(time.monotonic())
            os.kill(os.getpid(), signal.SIGINT)

    with in_process_cluster(1) as cluster:
        with pytest.raises(KeyboardInterrupt):
            run_sweep(
                SPEC, out, backend="dask", scheduler=cluster.scheduler_address, chunk_size=1,
                progress=interrupt_after_two,
            )  # fmt: skip
        latency = time.monotonic() - sent[0]
    assert latency < 2.0, latency  # the issue asks for 2 s at most
    kept = sorted(p.name for p in (out / "chunks").glob("runs-*.parquet"))
    assert 2 <= len(kept) < SPEC.n_runs
    assert not (out / lock.LOCK).exists()
    assert not list(out.rglob("*.tmp*"))
    monkeypatch.undo()
    result, _ = resume(out)
    assert_identical(result, reference, out)
    assert not rejected(out)


@pytest.mark.faults
def test_sweep_survives_a_killed_worker(cluster: Cluster, tmp_path: Path) -> None:
    spec = SweepSpec(grid={"uncertainty": (0.2, 0.6)}, seeds=4, duration=5.0)  # 24 runs
    reference = run_sweep(spec).table
    killed: list[bool] = []

    def kill_one(done: int, total: int) -> None:
        if done >= 2 and not killed:
            cluster.workers[0].kill()
            killed.append(True)

    result = run_sweep(spec, tmp_path / "sweep", backend="dask", scheduler=cluster.address, chunk_size=2,
                       progress=kill_one)  # fmt: skip
    assert killed
    assert cluster.workers[0].poll() is not None
    pd.testing.assert_frame_equal(result.table, reference, check_exact=True)


@pytest.mark.faults
def test_a_stopped_worker_is_reported_and_its_runs_go_to_the_others(cluster: Cluster, tmp_path: Path) -> None:
    import psutil

    warm_up(cluster)
    spec = SweepSpec(grid={"uncertainty": (0.2, 0.6)}, seeds=4, duration=5.0)  # 24 runs
    out = tmp_path / "s"
    stopped: list[psutil.Process] = []
    notes: list[str] = []

    def stop_one(done: int, total: int) -> None:
        if done >= 2 and not stopped:  # SIGSTOP the worker and its nanny: a machine that froze
            nanny = psutil.Process(cluster.workers[0].pid)
            stopped.extend([nanny, *nanny.children(recursive=True)])
            for process in stopped:
                process.suspend()

    try:
        t0 = time.monotonic()
        result = run_sweep(
            spec, out, backend="dask", scheduler=cluster.address, chunk_size=2, worker_timeout=5.0,
            progress=stop_one, notice=notes.append,
        )  # fmt: skip
        took = time.monotonic() - t0
    finally:
        for process in stopped:
            process.resume()
    assert stopped
    assert took < 120.0, took
    pd.testing.assert_frame_equal(result.table, run_sweep(spec).table, check_exact=True)
    silent = [n for n in notes if "has not answered for 5 s (no heartbeat)" in n]
    assert len(silent) == 1, notes
    assert silent[0].startswith("the Dask worker tcp://127.0.0.1:"), notes


@pytest.mark.faults
def test_no_answering_worker_is_reported_within_the_timeout(cluster: Cluster, tmp_path: Path) -> None:
    import psutil

    warm_up(cluster)
    spec = SweepSpec(grid={"uncertainty": (0.2, 0.6)}, seeds=4, duration=5.0)
    out = tmp_path / "s"
    stopped: list[psutil.Process] = []
    when: list[float] = []

    def stop_all(done: int, total: int) -> None:
        if done >= 2 and not stopped:
            for worker in cluster.workers:
                nanny = psutil.Process(worker.pid)
                stopped.extend([nanny, *nanny.children(recursive=True)])
            for process in stopped:
                process.suspend()
            when.append(time.monotonic())

    try:
        with pytest.raises(SweepError) as caught:
            run_sweep(
                spec, out, backend="dask", scheduler=cluster.address, chunk_size=2, worker_timeout=5.0,
                progress=stop_all, notice=lambda _message: None,
            )  # fmt: skip
        waited = time.monotonic() - when[0]
    finally:
        for process in stopped:
            process.resume()
    message = str(caught.value)
    assert message.startswith(f"no Dask worker has answered the scheduler at {cluster.address} for 5 s")
    assert "(waited for runs " in message
    assert "the finished chunks are kept" in message
    assert waited < 5.0 + 10.0, waited  # the timeout, a heartbeat and a look at the workers
    assert list((out / "chunks").glob("runs-*.parquet"))
    result, _ = resume(out, spec)
    pd.testing.assert_frame_equal(result.table, run_sweep(spec).table, check_exact=True)


@pytest.mark.faults
def test_a_worker_stopped_before_the_sweep_is_named_within_the_timeout(
    cluster: Cluster, tmp_path: Path, reference: SweepResult
) -> None:
    # The version check at the start asks every worker; one already stopped (SIGSTOP) never answers.
    import psutil
    from distributed import Client

    with Client(cluster.address, timeout="20s") as client:
        pids = client.run(os.getpid)
        client.run(cluster_module.worker_versions)  # imported: the one that answers answers at once
    nanny = psutil.Process(cluster.workers[0].pid)
    stopped = [nanny, *nanny.children(recursive=True)]
    address = next(a for a, pid in pids.items() if pid in {p.pid for p in stopped})
    out = tmp_path / "s"
    for process in stopped:
        process.suspend()
    try:
        t0 = time.monotonic()
        with pytest.raises(SweepError) as caught:
            run_sweep(SPEC, out, backend="dask", scheduler=cluster.address, worker_timeout=2.0)
        took = time.monotonic() - t0
    finally:
        for process in stopped:
            process.resume()
    message = str(caught.value)
    assert message == (
        f"the Dask worker {address} did not answer the version check within 2 s (stopped or hung?); "
        "nothing was computed or written: restart or remove it, or give a longer --worker-timeout"
    )
    assert took < 2.0 + 8.0, took  # the timeout, and connecting to the scheduler
    assert not out.exists()  # nothing written: the folder made for the lock went with it
    # Once it answers again, the same sweep runs on both workers.
    result = run_sweep(SPEC, out, backend="dask", scheduler=cluster.address, chunk_size=CHUNK)
    assert_identical(result, reference, out)


def _distributed_log_level() -> int:
    import logging

    return logging.getLogger("distributed.core").getEffectiveLevel()


@pytest.mark.faults
def test_the_workers_of_a_local_cluster_log_errors_only_from_their_start() -> None:
    # LocalCluster's silence_logs quiets a worker's handlers only while its Worker lives: a worker
    # that closed after a Ctrl-C printed "Received 'close-stream' ...; closing." (INFO) beside the
    # CLI's one line (CI, 2026-12-17). The workers' own loggers now say errors only.
    import logging

    client = cluster_module.connect(None, 2, timeout=30.0, worker_timeout=30.0)
    try:
        levels = client.run(_distributed_log_level)
    finally:
        cluster_module.close(client)
    assert len(levels) == 2
    assert set(levels.values()) == {logging.ERROR}, levels
