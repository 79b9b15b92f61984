"""A real full disk: a small tmpfs (mounted here where we may, else skipped with the reason).

Each test fills the disk part of the way a sweep or a comparison needs, runs it, and asserts one
line naming the file that did not fit, no temporary file or lock left behind, nothing earlier lost,
and (for a sweep) the same table as an undisturbed sweep once there is room again.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from uvms.cli import app
from uvms.lock import LOCK
from uvms.sweeps import SweepError, SweepSpec
from uvms.sweeps.runner import run_sweep

SPEC = SweepSpec(grid={"uncertainty": (0.2, 0.6)}, seeds=2, duration=2.0)  # 12 runs of 2 s
CHUNK = 4
SIZE = 1 << 20  # the tmpfs: 1 MiB


@pytest.fixture
def disk(tmp_path: Path) -> Iterator[Path]:
    """A 1 MiB tmpfs mounted on a fresh folder, unmounted after the test."""
    where = tmp_path / "disk"
    where.mkdir()
    if not sys.platform.startswith("linux") or os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("a real full disk needs a small tmpfs: mounting one needs root on Linux")
    mounted = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", f"size={SIZE},mode=0755", "tmpfs", str(where)],
        capture_output=True,
        text=True,
    )
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {mounted.stderr.strip() or mounted.returncode}")
    try:
        yield where
    finally:
        subprocess.run(["umount", "-l", str(where)], check=False)


def fill(disk: Path, leave: int) -> Path:
    """Take all of ``disk`` but about ``leave`` bytes; return the filler file (remove it to free the room)."""
    stat = os.statvfs(disk)
    free = stat.f_bavail * stat.f_frsize
    filler = disk / "filler"
    with filler.open("wb") as handle:
        handle.write(b"\0" * max(free - leave, 0))
    return filler


def used(folder: Path) -> int:
    """What ``folder``'s files take on a disk of 4 KiB pages."""
    return sum(-(-p.stat().st_size // 4096) * 4096 for p in folder.rglob("*") if p.is_file())


def litter(folder: Path) -> list[Path]:
    return [p for p in folder.rglob("*") if ".tmp" in p.name or p.name.startswith(LOCK)]


def test_a_sweep_on_a_full_disk_stops_in_one_line_and_resumes_identical(disk: Path, tmp_path: Path) -> None:
    reference_dir = tmp_path / "reference"
    reference = run_sweep(SPEC, reference_dir, chunk_size=CHUNK)
    out = disk / "sweep"
    filler = fill(disk, used(reference_dir) // 2)  # room for about half of the store
    with pytest.raises(SweepError) as caught:
        run_sweep(SPEC, out, chunk_size=CHUNK)
    message = str(caught.value)
    assert message.startswith(f"cannot write {out}/")
    assert message.endswith(": No space left on device")
    assert "\n" not in message
    assert litter(out) == []  # no temporary file, no lock
    kept = sorted(p.name for p in (out / "chunks").glob("runs-*.parquet"))
    assert len(kept) < 3
    filler.unlink()
    result = run_sweep(SPEC, out, chunk_size=CHUNK, resume=True, notice=lambda _m: None)
    pd.testing.assert_frame_equal(result.table, reference.table, check_exact=True)
    np.testing.assert_array_equal(result.traces, reference.traces)
    pd.testing.assert_frame_equal(pd.read_parquet(out / "runs.parquet"), reference.table, check_exact=True)
    assert not (out / "chunks" / "rejected").exists()  # every chunk written before the fault holds


def test_uvms_sweep_on_a_full_disk_is_one_line(disk: Path) -> None:
    out = disk / "sweep"
    fill(disk, 8192)
    args = ["sweep", "--uncertainty", "0.2,0.6", "--seeds", "2", "--duration", "2", "--quiet"]
    result = CliRunner().invoke(app, [*args, "--out", str(out)])
    assert result.exit_code == 1, result.output
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1, lines
    assert lines[0].startswith(f"error: cannot write {out}/"), lines
    assert lines[0].endswith("No space left on device")
    assert litter(out) == []


@pytest.mark.parametrize("force", [False, True], ids=["new", "force"])
def test_compare_on_a_full_disk_is_one_line_and_leaves_the_folder_as_it_was(disk: Path, force: bool) -> None:
    out = disk / "compare"
    old = {"seed": 99}
    if force:
        out.mkdir()
        (out / "run.json").write_text(json.dumps(old))
    fill(disk, 96 * 1024)  # the runs fit, their figures do not
    command = ["compare", "--labels", "csmc,ntsmc", "--duration", "0.5", "--quiet", "--out", str(out)]
    result = CliRunner().invoke(app, [*command, *(["--force"] if force else [])])
    assert result.exit_code == 1, result.output
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1, lines
    assert lines[0].startswith("error: cannot write ")
    assert lines[0].endswith("No space left on device")
    assert str(disk) in lines[0]
    if force:  # the old results untouched, nothing of the new ones beside them
        assert sorted(p.name for p in out.iterdir()) == ["run.json"]
        assert json.loads((out / "run.json").read_text()) == old
    else:
        assert not out.exists()
    assert sorted(p.name for p in disk.iterdir()) == (["compare", "filler"] if force else ["filler"])
