"""Resources: a memory limit on every kind of writer (``RLIMIT_AS``, as ``ulimit -v`` sets it).

Each command runs under an address-space limit from too small to start up to enough to finish
(after a warm-up without the limit, so that the kernels are compiled: LLVM's own "Unable to
allocate section memory" while compiling aborts from C and cannot be caught, see
:mod:`uvms._console`). It must end in one ``error:`` line (exit 1) or finish; either way
nothing half-written: every run folder it left reads back whole (its checksums hold).

A read-only ``--out`` (the folder itself, or its parent) of the same commands: one line naming it,
before any work. Read-only to root too (:func:`~tests.faults.framework.read_only`: ``chattr +i``
or a read-only bind mount where ``chmod`` does not stop root; skipped, saying so, only where no way
works). Those of ``replay`` and ``identify`` are in ``test_replay_identify.py``; a full disk in
``tests/sweeps/test_disk_full.py``.

All with ``make faults``.
"""

from __future__ import annotations

import resource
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
    Ran,
    classify,
    one_line,
    read_back,
    read_only,
    record,
    uvms,
)

pytestmark = pytest.mark.faults

COMMANDS = QUICK
LIMITS_MB = (300, 500, 700, 900, 1200, 1500)
"""Under ``uvms._console.MIN_ADDRESS_SPACE_MB`` (1300) refused before any work; 1500 must finish or
end in one line (a spatial sweep needs 1200 MB: its numbers are in that constant's docstring)."""


def _limited(args: list[str], megabytes: int, timeout: float = 600.0) -> Ran:
    limit = megabytes * 1024 * 1024

    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    t0 = time.monotonic()
    process = subprocess.Popen(
        [str(UVMS), *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=cap
    )
    try:
        out, err = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        process.kill()
        out, err = process.communicate()
        return Ran(None, out, err, time.monotonic() - t0)
    return Ran(process.returncode, out, err, time.monotonic() - t0)


@pytest.fixture(scope="module", autouse=True)
def _warm(tmp_path_factory: pytest.TempPathFactory) -> None:
    """Each command once without a limit: its kernels compiled and cached."""
    for args in COMMANDS.values():
        out = tmp_path_factory.mktemp("warm") / "o"  # tune and benchmark write only with --out
        ran = _limited([*args, "--out", str(out), "--quiet"], 1 << 20)
        assert ran.code == 0, ran.stderr


def _whole(out: Path) -> str | None:
    """None if everything under ``out`` reads back whole (:func:`read_back`); else what failed."""
    try:
        read_back(out)
    except ValueError as exc:
        return str(exc)
    return None


@pytest.mark.parametrize("megabytes", LIMITS_MB)
@pytest.mark.parametrize("which", list(COMMANDS), ids=lambda w: "-".join(w))
def test_a_memory_limit_is_one_line_and_leaves_nothing_half_written(
    tmp_path: Path, which: tuple[str, str], megabytes: int
) -> None:
    command, machine = which
    out = tmp_path / "o"
    ran = _limited([*COMMANDS[which], "--out", str(out), "--quiet"], megabytes)
    fault = f"memory limit {megabytes} MB"
    if ran.code == 0:
        outcome = RECOVERED
    else:
        outcome = classify(ran)
        if ran.code not in (0, 1) and not ran.hung:
            outcome = TRACEBACK  # e.g. 134: an abort from C, no uvms line
    if out.exists():
        broken = _whole(out)
        if broken is not None:
            outcome = LOST if one_line(broken) else TRACEBACK
    if outcome == REFUSED and not any(w in ran.stderr for w in ("memory", "could not load", "ulimit -v")):
        outcome = TRACEBACK  # one line, but not saying why
    record(command, machine, fault, outcome, f"exit {ran.code}: {ran.stderr[-2000:]}")


@pytest.mark.parametrize("where", ["the folder", "its parent"])
@pytest.mark.parametrize("which", list(COMMANDS), ids=lambda w: "-".join(w))
def test_a_read_only_out_is_one_line_before_any_work(
    tmp_path: Path, which: tuple[str, str], where: str
) -> None:
    command, machine = which
    folder = tmp_path / "ro"
    folder.mkdir()
    out = folder if where == "the folder" else folder / "o"
    with read_only(folder) as how:
        ran = uvms(*COMMANDS[which], "--out", str(out), "--quiet", timeout=300)
        left = sorted(p.name for p in folder.iterdir())
    outcome = classify(ran)
    if outcome == REFUSED and (str(out) not in ran.stderr or "cannot write" not in ran.stderr):
        outcome = TRACEBACK  # one line, but not naming the folder and why
    if left:
        outcome = LOST  # something was written where nothing can be: not read-only after all
    record(
        command,
        machine,
        f"--out read-only ({where})",
        outcome,
        f"{how}; exit {ran.code}: {ran.stderr[-2000:]}",
    )
