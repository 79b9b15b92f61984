"""One writer per ``--out`` of ``simulate`` and ``compare``: the lock, its takeover, ``--force``'s swap."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner, Result

from uvms import atomic
from uvms.cli import app
from uvms.lock import LOCK, Holder, LockHeld, acquire

runner = CliRunner()
SIMULATE = ["simulate", "--controller", "csmc", "--observer", "none", "--duration", "0.5", "--quiet"]
COMPARE = ["compare", "--labels", "csmc,ntsmc", "--duration", "0.5", "--quiet"]


def one_error_line(result: Result) -> str:
    assert result.exit_code == 1, result.output
    assert "Traceback" not in result.output
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1, lines
    assert lines[0].startswith("error: ")
    return lines[0]


@pytest.mark.parametrize("command", [SIMULATE, COMPARE], ids=["simulate", "compare"])
def test_a_locked_out_is_refused_naming_the_holder(tmp_path: Path, command: list[str]) -> None:
    out = tmp_path / "out"
    with acquire(out, "uvms sweep --seeds 3"):
        line = one_error_line(runner.invoke(app, [*command, "--out", str(out)]))
        assert sorted(p.name for p in out.iterdir()) == [LOCK]  # nothing written beside the lock
    assert line.startswith(f"error: --out {out} is in use by `uvms sweep --seeds 3` PID {os.getpid()} on ")
    assert not out.exists()


def test_a_lock_of_a_live_process_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    sleeper = subprocess.Popen(["sleep", "30"])
    try:
        holder = {"pid": sleeper.pid, "host": socket.gethostname(), "started": time.time(), "token": "t"}
        (out / LOCK).write_text(json.dumps(holder))
        line = one_error_line(runner.invoke(app, [*COMPARE, "--out", str(out)]))
    finally:
        sleeper.kill()
        sleeper.wait()
    assert f"is in use by PID {sleeper.pid} on {socket.gethostname()}" in line
    assert sorted(p.name for p in out.iterdir()) == [LOCK]


def test_a_stale_lock_is_taken_over_and_reported(tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    gone = subprocess.Popen(["true"])
    gone.wait()
    holder = {"pid": gone.pid, "host": socket.gethostname(), "started": time.time(), "token": "y"}
    (out / LOCK).write_text(json.dumps(holder))
    result = runner.invoke(app, [*SIMULATE, "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert f"warning: took over the stale lock of {out}: PID {gone.pid}" in result.output
    assert (out / "run.json").exists()
    assert not (out / LOCK).exists()


@pytest.mark.parametrize("exchange", [True, False], ids=["one-rename", "two-renames"])
def test_force_swaps_the_new_results_in_with_the_lock(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, exchange: bool
) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "run.json").write_text('{"seed": 99}')
    (out / "old-only.txt").write_text("old")
    real = atomic.swap
    seen: list[object] = []

    def watched(new: Path, old: Path) -> bool:
        assert (new / LOCK).exists()
        assert (old / LOCK).exists()
        done = real(new, old) if exchange else False
        if done:
            holder = Holder.read(old / LOCK)
            seen.append(holder.pid if holder else None)
            with pytest.raises(LockHeld):  # at no moment could a second writer get in
                acquire(old)
        return done

    monkeypatch.setattr(atomic, "swap", watched)
    result = runner.invoke(app, [*SIMULATE, "--seed", "4", "--out", str(out), "--force"])
    assert result.exit_code == 0, result.output
    assert seen == ([os.getpid()] if exchange else [])
    assert json.loads((out / "run.json").read_text())["seed"] == 4
    assert not (out / "old-only.txt").exists()
    assert not (out / LOCK).exists()  # released, not left behind
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no staging folder, no old copy


def test_the_staging_folder_of_a_killed_writer_is_removed(tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "run.json").write_text('{"seed": 99}')
    litter = tmp_path / ".out.new-999999"
    litter.mkdir()
    (litter / "run.parquet").write_bytes(b"half")
    result = runner.invoke(app, [*SIMULATE, "--out", str(out), "--force"])
    assert result.exit_code == 0, result.output
    assert f"warning: removed {litter}, left by a writer that was stopped" in result.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


@pytest.mark.parametrize("command", [SIMULATE, COMPARE], ids=["simulate", "compare"])
def test_force_on_a_path_that_is_a_file_is_one_line(tmp_path: Path, command: list[str]) -> None:
    (tmp_path / "file").write_text("x")
    line = one_error_line(runner.invoke(app, [*command, "--out", str(tmp_path / "file"), "--force"]))
    assert line == f"error: --out {tmp_path / 'file'}: exists and is not a directory"
    assert (tmp_path / "file").read_text() == "x"
