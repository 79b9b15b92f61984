"""The fault suite's machinery: inject a fault, classify what came of it, tally it per command.

Every case calls :func:`record` with the command, the kind of machine, the fault and its outcome,
then asserts that the outcome is one of :data:`GOOD`. The tally is printed as a table at the end
of the run (``conftest.pytest_terminal_summary``): faults tried per command and machine, how many
recovered identical, recovered, or were refused in one line, and how many lost data, ended in a
traceback or hung (all three must be 0). A command written later (``replay``, ``identify``) joins
by adding cases that call :func:`record` with its name; nothing here names the commands.

The outcomes:

- ``recovered identical``: after the fault (and ``--resume`` or a rerun), the files that matter
  are byte-identical to an undisturbed run's;
- ``recovered``: it works and keeps what it finished, compared on content, not bytes;
- ``refused in one line``: one ``error:`` line (or one exception message) naming the file, nothing
  lost and nothing damaged used;
- ``lost data``: exit 0 (or no exception) with wrong or missing data: the silent case;
- ``traceback``: a traceback, or more than one line of error;
- ``hang``: no exit within the case's deadline.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

RECOVERED_IDENTICAL = "recovered identical"
RECOVERED = "recovered"
REFUSED = "refused in one line"
LOST = "lost data"
TRACEBACK = "traceback"
HANG = "hang"
OUTCOMES = (RECOVERED_IDENTICAL, RECOVERED, REFUSED, LOST, TRACEBACK, HANG)
GOOD = (RECOVERED_IDENTICAL, RECOVERED, REFUSED)
UVMS = Path(sys.executable).parent / "uvms"


@dataclass(frozen=True)
class Outcome:
    """One fault tried: where, what, and what came of it."""

    command: str
    machine: str
    fault: str
    outcome: str
    detail: str = ""


RESULTS: list[Outcome] = []
"""Every fault tried in this test run, in order (the table is drawn from it)."""


def record(command: str, machine: str, fault: str, outcome: str, detail: str = "") -> None:
    """Tally one fault, then fail the test unless its outcome is one of :data:`GOOD`.

    With ``UVMS_FAULTS_RECORD=FILE`` each fault is also appended to ``FILE`` as one JSON line as it
    is tried, so that a run that is stopped still has its tally (``scripts/faults_table.py FILE``).
    """
    assert outcome in OUTCOMES, outcome
    tried = Outcome(command, machine, fault, outcome, detail)
    RESULTS.append(tried)
    if path := os.environ.get("UVMS_FAULTS_RECORD"):
        import dataclasses
        import json

        with open(path, "a", encoding="utf-8") as handle:
            handle.write(json.dumps({**dataclasses.asdict(tried), "detail": detail[-500:]}) + "\n")
    assert outcome in GOOD, f"{command} ({machine}), {fault}: {outcome}: {detail}"


def table(results: list[Outcome]) -> list[str]:
    """The tally as text lines: one row per command and machine, then the total."""
    keys = sorted({(r.command, r.machine) for r in results})
    head = ("command", "machine", "tried", "identical", "recovered", "refused", "lost", "traceback", "hang")
    rows = []
    for command, machine in [*keys, ("all", "")]:
        mine = [r for r in results if command == "all" or (r.command, r.machine) == (command, machine)]
        rows.append(
            (command, machine, str(len(mine)), *(str(sum(r.outcome == o for r in mine)) for o in OUTCOMES))
        )
    widths = [max(len(str(row[i])) for row in [head, *rows]) for i in range(len(head))]

    def line(row: tuple[str, ...]) -> str:
        return "  ".join(
            c.ljust(w) if i < 2 else c.rjust(w) for i, (c, w) in enumerate(zip(row, widths, strict=True))
        )

    return [line(head), *(line(r) for r in rows)]


# --- injecting faults ----------------------------------------------------------------------------


def flip(path: Path, where: float = 0.5, bit: int = 0x04) -> None:
    """Flip one bit of the byte at ``where`` (a fraction of the file's length)."""
    data = bytearray(path.read_bytes())
    data[min(int(len(data) * where), len(data) - 1)] ^= bit
    path.write_bytes(bytes(data))


def truncate(path: Path) -> None:
    """Cut the file to half its length (a copy or a disk that stopped midway)."""
    with path.open("r+b") as handle:
        handle.truncate(path.stat().st_size // 2)


def delete(path: Path) -> None:
    """Remove the file."""
    path.unlink()


def duplicate(path: Path) -> None:
    """The file's content twice over (an append replayed)."""
    path.write_bytes(path.read_bytes() * 2)


CORRUPTIONS: dict[str, Callable[[Path], None]] = {
    "flipped byte": flip,
    "truncated": truncate,
    "deleted": delete,
    "duplicated": duplicate,
}
"""The damage done to each stored file, by name."""


def swap_in(source: Path, target: Path) -> None:
    """Replace ``target`` by ``source``'s file of the same name, its checksum record with it."""
    for suffix in ("", ".sha256"):
        other = source.with_name(source.name + suffix)
        if other.exists():
            shutil.copyfile(other, target.with_name(target.name + suffix))


def _writable(folder: Path) -> bool:
    probe = folder / ".faults-probe"
    try:
        probe.mkdir()
    except OSError:
        return False
    probe.rmdir()
    return True


def _run(*command: str) -> bool:
    return subprocess.run(command, capture_output=True, check=False).returncode == 0


@contextmanager
def read_only(folder: Path) -> Iterator[str]:
    """Make ``folder`` read-only for every process while inside; yields how it was made.

    Not root: ``chmod 555``. Root writes through the permission bits, so then the folder is made
    immutable (``chattr +i``: nothing can be made in it, ``EPERM``), or else mounted on itself
    read-only (a bind mount, ``EROFS``). Each way is tried and kept only if a write into the folder
    then really fails. Where none works the test is skipped, with that reason: the fault cannot be
    made here (never passed vacuously). Undone on the way out.
    """
    import pytest

    ways: list[tuple[str, tuple[tuple[str, ...], ...], tuple[str, ...]]] = [
        ("chmod 555", (("chmod", "555", str(folder)),), ("chmod", "755", str(folder))),
        ("chattr +i", (("chattr", "+i", str(folder)),), ("chattr", "-i", str(folder))),
        (
            "read-only bind mount",
            (("mount", "--bind", str(folder), str(folder)), ("mount", "-o", "remount,bind,ro", str(folder))),
            ("umount", str(folder)),
        ),
    ]
    for how, make, undo in ways:
        if shutil.which(make[0][0]) is None:
            continue
        if all(_run(*step) for step in make) and not _writable(folder):
            try:
                yield how
            finally:
                _run(*undo)
            return
        _run(*undo)
    pytest.skip(
        f"a read-only folder cannot be made here (uid {os.geteuid()}: {', '.join(w[0] for w in ways)})"
    )


def digest(*paths: Path) -> str:
    """SHA-256 over the bytes of ``paths``: what "identical" compares."""
    h = hashlib.sha256()
    for path in paths:
        h.update(path.read_bytes())
    return h.hexdigest()


def one_line(message: str, stderr: bool = False) -> bool:
    """Whether an exception message (or, ``stderr``, a command's standard error) is one line of error.

    Standard error may also hold progress bars and ``warning:`` lines; it must hold exactly one
    ``error:`` line and no traceback.
    """
    if "Traceback" in message or "Exception ignored" in message:
        return False
    lines = [line for line in message.splitlines() if line.strip()]
    if stderr:
        return sum(line.startswith("error:") for line in lines) == 1
    return len(lines) == 1


# --- running the command line --------------------------------------------------------------------


@dataclass(frozen=True)
class Ran:
    """A finished (or stopped) ``uvms`` process."""

    code: int | None
    stdout: str
    stderr: str
    seconds: float
    """From the signal (or the start, without one) to the exit [s]."""

    @property
    def hung(self) -> bool:
        return self.code is None


def uvms(
    *args: str,
    signal_at: float | None = None,
    sig: int = signal.SIGINT,
    wait_for: Path | None = None,
    wait_glob: tuple[Path, str] | None = None,
    timeout: float = 120.0,
    env: dict[str, str] | None = None,
    delay: float = 0.0,
) -> Ran:
    """Run ``uvms args`` and send ``sig`` to its process group at a moment, as Ctrl-C does.

    The moment: ``signal_at`` seconds after the start, or once ``wait_for`` exists, or once
    ``wait_glob`` (a folder and a pattern) matches a file; then ``delay`` seconds more (e.g. the
    lock of ``--out`` is there, and the run has had time to start). A process that has not exited
    ``timeout`` seconds after the start (or the signal) is killed and reported as hung.
    """
    process = subprocess.Popen(
        [str(UVMS), *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        env={**os.environ, **(env or {})},
    )
    t0 = time.monotonic()
    if wait_glob is not None:
        folder, pattern = wait_glob
        wait_for = folder / pattern  # only for the test below
        while process.poll() is None and time.monotonic() - t0 < timeout:
            if folder.is_dir() and any(folder.glob(pattern)):
                break
            time.sleep(0.02)
    elif wait_for is not None:
        while not wait_for.exists() and process.poll() is None and time.monotonic() - t0 < timeout:
            time.sleep(0.02)
    elif signal_at is not None:
        time.sleep(signal_at)
    if delay and process.poll() is None:
        time.sleep(delay)
    if (wait_for is not None or signal_at is not None) and process.poll() is None:
        os.killpg(process.pid, sig)
        t0 = time.monotonic()
    try:
        out, err = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        out, err = process.communicate()
        return Ran(None, out, err, time.monotonic() - t0)
    return Ran(process.returncode, out, err, time.monotonic() - t0)


def classify(ran: Ran, wanted_code: int | tuple[int, ...] = 1) -> str:
    """The outcome of a run expected to stop (exit ``wanted_code``) with one line: refused or not."""
    codes = (wanted_code,) if isinstance(wanted_code, int) else wanted_code
    if ran.hung:
        return HANG
    if "Traceback" in ran.stderr or "Exception ignored" in ran.stderr:
        return TRACEBACK
    if ran.code == 0:
        return LOST
    if ran.code in codes and one_line(ran.stderr, stderr=True):
        return REFUSED
    return TRACEBACK


QUICK = {
    ("simulate", "planar"): ["simulate", "--controller", "csmc", "--observer", "none", "--duration", "1"],
    ("simulate", "spatial"): [
        "simulate", "--scenario", "spatial", "--controller", "csmc", "--observer", "none",
        "--duration", "1",
    ],
    ("compare", "planar"): ["compare", "--labels", "csmc,ntsmc", "--duration", "1"],
    ("compare", "spatial"): ["compare", "--scenario", "spatial", "--labels", "csmc", "--duration", "1"],
    ("sweep", "planar"): [
        "sweep", "--uncertainty", "0.2,0.6", "--labels", "csmc", "--seeds", "2", "--duration", "2",
    ],
    ("sweep", "spatial"): [
        "sweep", "--scenario", "spatial", "--grid", "current_direction=0:90:2", "--labels", "csmc",
        "--seeds", "1", "--duration", "2",
    ],
    ("tune", "planar"): [
        "tune", "--labels", "csmc", "--trials", "2", "--train-seeds", "1", "--test-seeds", "1",
        "--duration", "0.5",
    ],
    ("tune", "spatial"): [
        "tune", "--scenario", "spatial", "--labels", "csmc", "--trials", "2", "--train-seeds", "1",
        "--test-seeds", "1", "--duration", "0.5",
    ],
    ("benchmark", "planar"): ["benchmark", "--quick", "--labels", "csmc"],
    ("benchmark", "spatial"): ["benchmark", "--scenario", "spatial", "--quick", "--labels", "csmc"],
}  # fmt: skip
"""Every writer, (command, kind of machine) → its arguments without ``--out``, each done in seconds:
the second writer, the rerun, the memory limits and the read-only folders. A tune of 0.5 s meets
the default budget on both machines (0.2 s on the spatial one meets none: refused, rightly)."""


def read_back(out: Path, command: str = "") -> None:
    """Read ``out`` as its readers do; raises ``ValueError`` (one line) if something is not whole.

    Every run folder, and the sweep, comparison, tune study or benchmark it holds.

    ``command`` ``"benchmark"`` also requires its ``benchmark.json``: a benchmark that wrote a
    folder has written it.
    """
    from uvms.benchmark import load
    from uvms.benchmark.store import read_runs
    from uvms.io import TABLES, load_comparison, load_log, load_sweep
    from uvms.tune.result import load_tune

    for run in out.glob("**/run.json"):
        load_log(run.parent)
    if command == "benchmark" or (out / "benchmark.json").exists():
        load(out / "benchmark.json")
        read_runs(out)
    elif (out / "runs.parquet").exists():
        load_sweep(out)
    if (out / "tune.json").exists():
        load_tune(out)
    if any((out / name).exists() for name in TABLES):
        load_comparison(out)
