"""Concurrency on every writer: two writers at once, a stale lock, ``--force`` on a file or another kind.

For ``simulate`` and ``compare`` (planar and spatial), ``tune`` and ``benchmark`` (and ``replay``
for the file case):

- **two writers at once** on one ``--out``: while the first runs (its lock is there), the second
  is refused in one line naming the holder, exit 1, and touches nothing; the first, stopped with
  Ctrl-C, leaves a folder that reads back whole (never a mix of two writers' files);
- **a stale lock**: a writer killed (SIGKILL) leaves its lock; the next writer takes it over with a
  ``warning:`` line saying so, and finishes;
- **``--force`` on a file**: one line, exit 1, the file untouched;
- **a folder of another kind** (a finished sweep) given to another command: refused without
  ``--force``; with it, replaced whole (the sweep's files gone, the new result in their place).

All with ``make faults`` but the file and stale-lock cases of ``simulate``, which are lean.
"""

from __future__ import annotations

import signal
import subprocess
import time
from pathlib import Path

import pytest

from tests.faults.framework import (
    LOST,
    QUICK,
    RECOVERED,
    REFUSED,
    TRACEBACK,
    UVMS,
    classify,
    one_line,
    read_back,
    record,
    uvms,
)

LONG = {
    ("simulate", "planar"): ["simulate", "--controller", "csmc", "--observer", "none", "--duration", "4000"],
    ("simulate", "spatial"): [
        "simulate", "--scenario", "spatial", "--controller", "csmc", "--observer", "none",
        "--duration", "600",
    ],
    ("compare", "planar"): ["compare", "--labels", "csmc,ntsmc", "--duration", "2000"],
    ("compare", "spatial"): ["compare", "--scenario", "spatial", "--labels", "csmc,ctc", "--duration", "400"],
    ("tune", "planar"): [
        "tune", "--labels", "csmc", "--trials", "400", "--train-seeds", "1", "--test-seeds", "1",
        "--duration", "2",
    ],
    ("tune", "spatial"): [
        "tune", "--scenario", "spatial", "--labels", "csmc", "--trials", "400", "--train-seeds", "1",
        "--test-seeds", "1", "--duration", "2",
    ],
    ("benchmark", "planar"): ["benchmark", "--labels", "csmc,ntsmc,nftsmc"],
    ("benchmark", "spatial"): ["benchmark", "--scenario", "spatial", "--labels", "csmc,ntsmc,nftsmc"],
}  # fmt: skip
"""Commands that run long enough to be caught in the act."""

SHORT = {which: QUICK[which] for which in LONG}
"""The same commands, quick (:data:`~tests.faults.framework.QUICK`): the second writer, the rerun."""


def _start(args: list[str], out: Path) -> subprocess.Popen[str]:
    process = subprocess.Popen(
        [str(UVMS), *args, "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    t0 = time.monotonic()
    while not (out / ".uvms.lock").exists() and process.poll() is None and time.monotonic() - t0 < 120:
        time.sleep(0.05)
    return process


def _stop(process: subprocess.Popen[str], sig: int = signal.SIGINT) -> tuple[int, str]:
    import os

    if process.poll() is None:
        os.killpg(process.pid, sig)
    try:
        _, err = process.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        _, err = process.communicate()
        return -999, err
    return process.returncode, err


@pytest.mark.faults
@pytest.mark.parametrize("which", list(LONG), ids=lambda w: "-".join(w))
def test_two_writers_at_once_never_mix(tmp_path: Path, which: tuple[str, str]) -> None:
    command, machine = which
    out = tmp_path / "o"
    first = _start(LONG[which], out)
    try:
        assert (out / ".uvms.lock").exists(), first.stderr.read() if first.stderr else ""
        second = uvms(*SHORT[which], "--out", str(out), timeout=300)
        outcome = classify(second)  # exit 0 is lost data: two writers wrote the folder
        if outcome == REFUSED and "in use by" not in second.stderr:
            outcome = TRACEBACK  # one line, but not the lock's
    finally:
        code, err = _stop(first)
    if code == -999:
        record(command, machine, "two writers at once", "hang", err[-2000:])
    if "Traceback" in err:
        record(command, machine, "two writers at once", TRACEBACK, err[-2000:])
    if out.exists() and any(p.name != ".uvms.lock" for p in out.iterdir()):
        try:
            read_back(out, command)  # what the first kept reads back whole
        except ValueError as exc:
            if not one_line(str(exc)):
                outcome = TRACEBACK
    record(command, machine, "two writers at once", outcome, second.stderr[-2000:])


@pytest.mark.parametrize(
    "which",
    [
        pytest.param(w, marks=() if w == ("simulate", "planar") else pytest.mark.faults, id="-".join(w))
        for w in LONG
    ],
)
def test_a_killed_writers_lock_is_taken_over_with_a_line(tmp_path: Path, which: tuple[str, str]) -> None:
    command, machine = which
    out = tmp_path / "o"
    first = _start(LONG[which], out)
    _stop(first, signal.SIGKILL)
    assert (out / ".uvms.lock").exists(), "the killed writer left no lock"
    ran = uvms(*SHORT[which], "--out", str(out), "--force", timeout=600)
    outcome = RECOVERED if ran.code == 0 else classify(ran)
    warned = [line for line in ran.stderr.splitlines() if "stale lock" in line]
    if ran.code == 0 and (len(warned) != 1 or not warned[0].startswith("warning:")):
        outcome = LOST  # taken over without a word
    if ran.code == 0:
        read_back(out, command)
        assert not (out / ".uvms.lock").exists()  # released
    record(command, machine, "stale lock (writer killed)", outcome, ran.stderr[-2000:])


@pytest.mark.parametrize(
    "which",
    [
        pytest.param(w, marks=() if w == ("simulate", "planar") else pytest.mark.faults, id="-".join(w))
        for w in SHORT
    ],
)
def test_force_on_a_file_is_one_line_and_the_file_untouched(tmp_path: Path, which: tuple[str, str]) -> None:
    command, machine = which
    target = tmp_path / "notes.txt"
    target.write_text("mine\n")
    ran = uvms(*SHORT[which], "--out", str(target), "--force", timeout=300)
    outcome = classify(ran)
    if target.read_text() != "mine\n":
        outcome = LOST
    if outcome == REFUSED and str(target) not in ran.stderr:
        outcome = TRACEBACK
    record(command, machine, "--force on a file", outcome, ran.stderr[-2000:])


@pytest.fixture(scope="module")
def a_sweep(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("sweep") / "s"
    ran = uvms(
        "sweep", "--uncertainty", "0.2", "--labels", "csmc", "--seeds", "1", "--duration", "0.5",
        "--out", str(out), "--quiet", timeout=600,
    )  # fmt: skip
    assert ran.code == 0, ran.stderr
    return out


@pytest.mark.faults
@pytest.mark.parametrize("which", list(SHORT), ids=lambda w: "-".join(w))
def test_a_folder_of_another_kind_is_refused_then_replaced_whole(
    a_sweep: Path, tmp_path: Path, which: tuple[str, str]
) -> None:
    import shutil

    command, machine = which
    out = tmp_path / "s"
    shutil.copytree(a_sweep, out)
    ran = uvms(*SHORT[which], "--out", str(out), timeout=300)
    outcome = classify(ran)
    if outcome == REFUSED and not any(
        w in ran.stderr for w in ("already holds results", "holds other files")
    ):
        outcome = TRACEBACK
    if not (out / "sweep.json").exists():
        outcome = LOST
    record(command, machine, "a sweep's folder, no --force", outcome, ran.stderr[-2000:])
    forced = uvms(*SHORT[which], "--out", str(out), "--force", "--quiet", timeout=600)
    outcome = RECOVERED if forced.code == 0 else classify(forced)
    left = {"sweep.json", "chunks", "traces.parquet"} & {p.name for p in out.iterdir()}
    if forced.code == 0 and left:
        outcome = LOST  # a mix of the two
    if forced.code == 0:
        read_back(out, command)
    record(
        command,
        machine,
        "a sweep's folder, --force",
        outcome,
        f"left {sorted(left)}: {forced.stderr[-2000:]}",
    )
