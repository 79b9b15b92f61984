"""``uvms replay`` and ``uvms identify`` in the fault suite: interrupts, damaged inputs and results, folders.

Their stored files: ``replay --out`` writes ``run.parquet`` and ``run.json`` (each with its
checksum record, tied to the run, :func:`uvms.io.write_run_files`), ``replay.png/svg`` and
``view.html``; ``identify --out`` writes ``inputs.json`` and ``identify.json`` (each with its
record, tied to the inputs), which :func:`uvms.identify.read_identification` reads back
(``validation/hinsdale_2023.py --identified``). The inputs are small synthetic logs made here: a
CSV of one joint's angle for replay, the identification tests' three logs of a small machine for
identify.

- interrupts: SIGINT, SIGTERM and SIGKILL mid-run; a Ctrl-C is one line, exit 130, within 2 s, and
  keeps what was computed (replay: the run up to then, which reads back whole); any signal leaves
  the folder readable or refused in one line, and ``--force`` writes it again;
- damaged inputs: a log truncated mid-row (CSV) or cut in half (Parquet), a byte flipped in a
  Parquet log: refused in one line naming the file, before any work;
- damaged results: every stored file flipped, truncated, deleted, duplicated, swapped with another
  result's: the reader refuses it in one line naming the file;
- folders: a read-only ``--out``, a missing parent, ``--out`` a file.

The damaged results (and one damaged log, one unwritable ``--out``) are in the lean part; the rest
runs with ``make faults``.
"""

from __future__ import annotations

import contextlib
import shutil
import signal
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest

from tests.faults.framework import (
    CORRUPTIONS,
    HANG,
    LOST,
    RECOVERED,
    REFUSED,
    TRACEBACK,
    Ran,
    classify,
    one_line,
    read_only,
    record,
    swap_in,
    uvms,
)

MODEL = "bluerov2-heavy-alpha"
JOINT = "m1_link"
SIGNALS = {"SIGINT": signal.SIGINT, "SIGTERM": signal.SIGTERM, "SIGKILL": signal.SIGKILL}


def _joint_log(path: Path, seconds: float, phase: float = 0.0) -> Path:
    """A log of one joint of the Alpha swinging slowly (0.3 rad, 8 s period), 10 Hz, as CSV or Parquet."""
    t = np.arange(0.0, seconds + 1e-9, 0.1)
    frame = pd.DataFrame({"t": t, "a": 0.3 * np.sin(2 * np.pi * t / 8.0 + phase)})
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".csv":
        frame.to_csv(path, index=False)
    else:
        frame.to_parquet(path, index=False)
    return path


def _replay(log: Path, *extra: str) -> list[str]:
    return ["replay", MODEL, str(log), "--joint", f"{JOINT}=a", "--settle", "0.5", *extra]


# --- replay: its stored results damaged ------------------------------------------------------------


@pytest.fixture(scope="module")
def replays(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """Two replays' folders (two logs of another phase): the pristine result and its sibling."""
    made = []
    for k in range(2):
        folder = tmp_path_factory.mktemp(f"replay-{k}")
        log = _joint_log(folder / "log.csv", 3.0, phase=1.1 * k)
        out = folder / "rep"
        ran = uvms(*_replay(log, "--out", str(out), "--quiet"), timeout=600)
        assert ran.code == 0, ran.stderr
        made.append(out)
    return made[0], made[1]


def _read_replay(folder: Path) -> Any:
    from uvms.io import load_info, load_log

    return load_info(folder), load_log(folder)


def _damaged(
    pristine: Path,
    sibling: Path,
    tmp_path: Path,
    name: str,
    how: str,
    read: Callable[[Path], Any],
    command: str,
    files: tuple[str, ...] = (),
) -> None:
    """Damage ``name`` of a copy of ``pristine`` and read it: refused in one line naming a file of it.

    (A swapped ``run.json`` is found by its ``run.parquet``, whose record names the other run.)
    """
    out = tmp_path / "result"
    shutil.copytree(pristine, out)
    if how == "swapped":
        swap_in(sibling / name, out / name)
    else:
        CORRUPTIONS[how](out / name)
    fault = f"{name} {how}"
    try:
        read(out)
    except ValueError as exc:
        message = str(exc)
        good = one_line(message) and any(f"/{f}" in message for f in (name, *files))
        record(command, "spatial", fault, REFUSED if good else TRACEBACK, message)
    except Exception as exc:  # anything else would reach the user as a traceback
        record(command, "spatial", fault, TRACEBACK, f"{type(exc).__name__}: {exc}")
    else:
        record(command, "spatial", fault, LOST, "the reader used the damaged file")


@pytest.mark.parametrize("how", [*CORRUPTIONS, "swapped"])
@pytest.mark.parametrize("name", ["run.json", "run.parquet"])
def test_a_damaged_replay_result_is_never_used(
    replays: tuple[Path, Path], tmp_path: Path, name: str, how: str
) -> None:
    _damaged(*replays, tmp_path, name, how, _read_replay, "replay", ("run.json", "run.parquet"))


@pytest.mark.faults
def test_a_damaged_replay_result_is_refused_by_the_commands_that_read_folders(
    replays: tuple[Path, Path], tmp_path: Path
) -> None:
    """``uvms report`` on a replay folder whose ``run.json`` has a flipped byte: one line, exit 1."""
    from tests.faults.framework import flip

    out = tmp_path / "rep"
    shutil.copytree(replays[0], out)
    flip(out / "run.json")
    ran = uvms("report", str(out), timeout=120)
    outcome = classify(ran)
    if outcome == REFUSED and "run.json" not in ran.stderr:
        outcome = TRACEBACK  # one line, but not naming the file
    record("replay", "spatial", "run.json flipped, read by report", outcome, ran.stderr[-2000:])


# --- replay and identify: damaged inputs ----------------------------------------------------------


def _cut_csv(path: Path) -> None:
    """The CSV cut in the middle of a row (a copy that stopped): the last line is half a row."""
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * 0.6)].rstrip(b"\n")[:-3])


def _cut_half(path: Path) -> None:
    with path.open("r+b") as handle:
        handle.truncate(path.stat().st_size // 2)


INPUTS = {
    "CSV cut mid-row": ("log.csv", _cut_csv),
    "CSV empty": ("log.csv", lambda p: p.write_bytes(b"")),
    "Parquet cut in half": ("log.parquet", _cut_half),
    "Parquet byte flipped": ("log.parquet", lambda p: CORRUPTIONS["flipped byte"](p)),
    "Parquet not Parquet": ("log.parquet", lambda p: p.write_text("t,a\n0,0\n")),
}


@pytest.mark.parametrize(
    "fault", [pytest.param(f, marks=() if f == "Parquet cut in half" else pytest.mark.faults) for f in INPUTS]
)
def test_a_damaged_replay_log_is_one_line_before_any_work(tmp_path: Path, fault: str) -> None:
    """A damaged log: refused in one line, exit 1; or, if it still reads, replayed as it reads.

    A CSV cut mid-row still has whole rows before the cut; what it replays must read back.
    """
    name, damage = INPUTS[fault]
    log = _joint_log(tmp_path / name, 3.0)
    damage(log)
    out = tmp_path / "rep"
    ran = uvms(*_replay(log, "--out", str(out), "--quiet"), timeout=300)
    if ran.code == 0:  # read what was left: a shorter log, whole rows only
        from uvms.io import load_log

        outcome = RECOVERED if len(load_log(out)) > 0 else LOST
    else:
        outcome = classify(ran)
        if outcome == REFUSED and (str(log) not in ran.stderr or out.exists()):
            outcome = TRACEBACK  # not naming the file, or work (a folder) before the refusal
    record("replay", "spatial", f"input {fault}", outcome, ran.stderr[-2000:])


# --- identify ---------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def fit_files(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The identification tests' small model (start values) as a file and its three logs as CSV."""
    from tests.identify.helpers import small_model
    from tests.identify.test_fit import logs
    from uvms.models.files import to_toml

    folder = tmp_path_factory.mktemp("identify")
    (folder / "small.toml").write_text(to_toml(small_model()), encoding="utf-8")
    for log in logs():
        q, _, _ = log.trajectory.evaluate(log.t)
        frame = pd.DataFrame({"t": log.t, "roll_deg": log.roll, "pitch_deg": log.pitch, "angle": q[:, 0]})
        frame.to_csv(folder / f"{log.name}.csv", index=False, float_format="%.17g")
    return folder


def _identify(folder: Path, *extra: str, train: str = "log[01].csv") -> list[str]:
    from tests.identify.helpers import SETTINGS

    return [
        "identify", str(folder / "small.toml"), "--train", str(folder / train), "--joint", "link=angle",
        "--dt", str(SETTINGS.dt), "--settle", str(SETTINGS.settle), "--start", "level",
        "--smoothing", "cubic", "--workers", "1", "--param", "bodies.vehicle.cob[0]=0:-0.02:0.03",
        "--param", "bodies.vehicle.linear_damping[4]=1.2:0.1:2", *extra,
    ]  # fmt: skip


@pytest.fixture(scope="module")
def fits(fit_files: Path, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """Two identifications' folders (held out: log2, or log0): the pristine result and its sibling."""
    made = []
    for k, (train, test) in enumerate((("log[01].csv", "log2.csv"), ("log[12].csv", "log0.csv"))):
        out = tmp_path_factory.mktemp(f"fit-{k}") / "fit"
        args = _identify(
            fit_files, "--test", str(fit_files / test), "--out", str(out), "--quiet", train=train
        )
        ran = uvms(*args, timeout=600)
        assert ran.code == 0, ran.stderr
        made.append(out)
    return made[0], made[1]


def _read_fit(folder: Path) -> Any:
    from uvms.identify import read_identification

    return read_identification(folder / "identify.json")


@pytest.mark.parametrize("how", [*CORRUPTIONS, "swapped"])
@pytest.mark.parametrize("name", ["identify.json", "inputs.json"])
def test_a_damaged_identify_result_is_never_used(
    fits: tuple[Path, Path], tmp_path: Path, name: str, how: str
) -> None:
    """Flipped, truncated, deleted, duplicated, or swapped with another identification's: one line.

    The sibling identification was fitted on other logs, so its ``identify.json`` (copied in with
    its record) names other inputs than the ``inputs.json`` beside it, and the reverse.
    """
    _damaged(*fits, tmp_path, name, how, _read_fit, "identify", ("identify.json", "inputs.json"))


def test_a_stored_identification_reads_back(fits: tuple[Path, Path]) -> None:
    """The reader passes an intact result: what it returns is what the command wrote."""
    import json

    data = _read_fit(fits[0])
    assert data == json.loads((fits[0] / "identify.json").read_text())
    assert data["split"]["test"] == ["log2"]


@pytest.mark.faults
@pytest.mark.parametrize("fault", ["CSV cut mid-row", "CSV empty"])
def test_a_damaged_training_log_is_one_line_before_any_work(
    fit_files: Path, tmp_path: Path, fault: str
) -> None:
    folder = tmp_path / "in"
    shutil.copytree(fit_files, folder)
    (folder / "log1.csv").unlink()
    shutil.copyfile(fit_files / "log1.csv", folder / "bad.csv")
    INPUTS[fault][1](folder / "bad.csv")
    out = tmp_path / "fit"
    ran = uvms(*_identify(folder, "--out", str(out), "--quiet", train="[lb]*[0d].csv"), timeout=300)
    if ran.code == 0:
        from uvms.identify import read_identification

        read_identification(out / "identify.json")
        outcome = RECOVERED  # the whole rows before the cut were fitted
    else:
        outcome = classify(ran)
        if outcome == REFUSED and "bad.csv" not in ran.stderr:
            outcome = TRACEBACK
    record("identify", "spatial", f"input {fault}", outcome, ran.stderr[-2000:])


# --- folders: read-only, missing parent, a file ------------------------------------------------------


def _folder_cases(tmp_path: Path) -> dict[str, Path]:
    ro = tmp_path / "ro"  # made read-only by the test (framework.read_only)
    ro.mkdir()
    a_file = tmp_path / "a-file"
    a_file.write_text("mine\n")
    return {
        "read-only folder": ro / "out",
        "missing parent": tmp_path / "no" / "such" / "out",
        "a file": a_file,
    }


@pytest.mark.parametrize(
    ("command", "case"),
    [
        pytest.param(c, f, marks=() if (c, f) == ("replay", "a file") else pytest.mark.faults)
        for c in ("replay", "identify")
        for f in ("read-only folder", "missing parent", "a file")
    ],
)
def test_an_output_folder_that_cannot_be_written_is_one_line_before_any_work(
    fit_files: Path, tmp_path: Path, command: str, case: str
) -> None:
    """Refused in one line before any work (read-only, a file); a missing parent is made, as mkdir -p.

    The read-only folder is read-only to root too (:func:`~tests.faults.framework.read_only`).
    """
    out = _folder_cases(tmp_path)[case]
    log = _joint_log(tmp_path / "log.csv", 2.0)
    args = _replay(log) if command == "replay" else _identify(fit_files)
    with read_only(tmp_path / "ro") if case == "read-only folder" else contextlib.nullcontext():
        ran = uvms(*args, "--out", str(out), "--quiet", timeout=300)
    if case == "missing parent":
        made = out / ("run.json" if command == "replay" else "identify.json")
        outcome = RECOVERED if ran.code == 0 and made.is_file() else classify(ran, 0)
    else:
        outcome = classify(ran)
        if case == "a file" and (tmp_path / "a-file").read_text() != "mine\n":
            outcome = LOST
    record(command, "spatial", f"--out {case}", outcome, ran.stderr[-2000:])


# --- interrupts --------------------------------------------------------------------------------------


def _stopped(ran: Ran, sig: int) -> str | None:
    if ran.hung:
        return HANG
    if "Traceback" in ran.stderr or "Exception ignored" in ran.stderr:
        return TRACEBACK
    if sig == signal.SIGINT and (ran.code != 130 or not one_line(ran.stderr, stderr=True)):
        return TRACEBACK if ran.code != 0 else LOST  # 0: the run finished, the Ctrl-C was lost
    return None


@pytest.mark.faults
@pytest.mark.parametrize("name", list(SIGNALS))
def test_a_replay_interrupted_keeps_a_whole_folder(
    replays: tuple[Path, Path], tmp_path: Path, name: str
) -> None:
    """Mid-run: a Ctrl-C writes the run up to then (which reads back whole) within 2 s, one line."""
    from uvms.io import load_log

    log = _joint_log(tmp_path / "long.csv", 3000.0)
    out = tmp_path / "rep"
    sig = SIGNALS[name]
    # the lock is taken once the log is read and its spline made, just before the replay runs
    ran = uvms(*_replay(log, "--out", str(out)), wait_for=out / ".uvms.lock", delay=4.0, sig=sig, timeout=300)
    fault = f"{name} mid-run"
    bad = _stopped(ran, sig)
    if bad is not None:
        record("replay", "spatial", fault, bad, ran.stderr[-2000:])
    if sig == signal.SIGINT:
        assert ran.seconds < 2.0, f"exit {ran.seconds:.2f} s after the Ctrl-C"
        assert "the run up to then is written" in ran.stderr, ran.stderr
        assert len(load_log(out)) > 0  # the partial log passes its checksum
    elif out.exists() and (out / "run.json").exists():
        try:
            load_log(out)
        except ValueError as exc:
            if not one_line(str(exc)):
                record("replay", "spatial", fault, TRACEBACK, str(exc))
    short = _joint_log(tmp_path / "short.csv", 2.0)
    again = uvms(*_replay(short, "--out", str(out), "--force", "--quiet"), timeout=300)
    if again.code != 0:
        record("replay", "spatial", fault, TRACEBACK if "Traceback" in again.stderr else LOST, again.stderr)
    load_log(out)
    record("replay", "spatial", fault, REFUSED if sig == signal.SIGINT else RECOVERED, "")


@pytest.mark.faults
@pytest.mark.parametrize("name", list(SIGNALS))
def test_an_identification_interrupted_leaves_nothing_half_written(
    fit_files: Path, tmp_path: Path, name: str
) -> None:
    """Mid-fit: one line and exit 130 within 2 s for a Ctrl-C, no identify.json (nothing was fitted)."""
    out = tmp_path / "fit"
    sig = SIGNALS[name]
    args = _identify(fit_files, "--restarts", "200", "--out", str(out))
    ran = uvms(*args, wait_for=out / ".uvms.lock", delay=4.0, sig=sig, timeout=300)  # the logs read
    fault = f"{name} mid-fit"
    bad = _stopped(ran, sig)
    if bad is not None:
        record("identify", "spatial", fault, bad, ran.stderr[-2000:])
    if sig == signal.SIGINT:
        assert ran.seconds < 2.0, f"exit {ran.seconds:.2f} s after the Ctrl-C"
    if (out / "identify.json").exists():
        record("identify", "spatial", fault, LOST, "an interrupted fit wrote identify.json")
    again = uvms(*_identify(fit_files, "--out", str(out), "--force", "--quiet"), timeout=300)
    if again.code != 0:
        record("identify", "spatial", fault, TRACEBACK if "Traceback" in again.stderr else LOST, again.stderr)
    _read_fit(out)
    record("identify", "spatial", fault, REFUSED if sig == signal.SIGINT else RECOVERED, "")
