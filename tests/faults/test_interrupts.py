"""Interrupts: SIGINT, SIGTERM and SIGKILL at start-up, mid-run, and on every writer; then recovery.

A Ctrl-C (SIGINT to the process group, as at a terminal) must end in one line and exit code 130,
with no ``Exception ignored ...`` trace, however early; SIGTERM and SIGKILL end the process as
the system does. Whatever the signal, the next ``--resume`` (or ``--force``) must give files
identical to an undisturbed run's.

The early Ctrl-C is in the lean part; the rest runs with ``make faults``.
"""

from __future__ import annotations

import json
import signal
from pathlib import Path

import pytest

from tests.faults.framework import (
    HANG,
    LOST,
    RECOVERED,
    RECOVERED_IDENTICAL,
    REFUSED,
    TRACEBACK,
    Ran,
    digest,
    one_line,
    record,
    uvms,
)

SWEEPS = {
    "planar": ["sweep", "--uncertainty", "0.2,0.6", "--labels", "csmc", "--seeds", "6", "--duration", "6"],
    "spatial": [
        "sweep",
        "--scenario",
        "spatial",
        "--grid",
        "current_direction=0:90:2",
        "--labels",
        "csmc",
        "--seeds",
        "2",
        "--duration",
        "4",
    ],
}
SUMMARY = ("runs.parquet", "traces.parquet")
SIGNALS = {"SIGINT": signal.SIGINT, "SIGTERM": signal.SIGTERM, "SIGKILL": signal.SIGKILL}


def _stopped(ran: Ran, sig: int) -> str | None:
    """A bad outcome of the interrupted run itself, or None where it stopped as it should."""
    if ran.hung:
        return HANG
    if "Traceback" in ran.stderr or "Exception ignored" in ran.stderr:
        return TRACEBACK
    if sig == signal.SIGINT and ran.code not in (0, 130):
        return TRACEBACK
    if sig == signal.SIGINT and ran.code == 130 and not one_line(ran.stderr, stderr=True):
        return TRACEBACK
    return None


def _before_main(stderr: str) -> bool:
    """Whether a Ctrl-C landed before ``uvms._console.main`` began: in ``site`` or its own import."""
    return "init_import_site" in stderr or "from uvms._console import main" in stderr


@pytest.mark.parametrize("moment", [0.05, 0.2, 0.4, 0.6, 0.8, 1.2])
def test_an_early_ctrl_c_is_one_line(tmp_path: Path, moment: float) -> None:
    """Ctrl-C while Python imports the CLI or the command its libraries: one line, exit 130."""
    out = tmp_path / "s"
    ran = uvms(*SWEEPS["planar"], "--out", str(out), signal_at=moment, timeout=60)
    while _before_main(ran.stderr):  # the interpreter's own start, before uvms's first line runs
        moment += 0.05  # (Python's message, documented in uvms._console): try a moment later
        ran = uvms(*SWEEPS["planar"], "--out", str(out), signal_at=moment, timeout=60)
    bad = _stopped(ran, signal.SIGINT)
    if bad is None and ran.code == 0:
        bad = LOST  # a sweep of 72 s of runs cannot have finished: the Ctrl-C was lost
    record("sweep", "planar", f"SIGINT at {moment} s (start-up)", bad or REFUSED, ran.stderr[-2000:])
    assert ran.seconds < 2.0, f"exit {ran.seconds:.2f} s after the Ctrl-C"


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    done = {}
    for machine, args in SWEEPS.items():
        out = tmp_path_factory.mktemp(f"ref-{machine}") / "s"
        ran = uvms(*args, "--out", str(out), "--quiet", timeout=600)
        assert ran.code == 0, ran.stderr
        done[machine] = out
    return done


MOMENTS = {"start-up": 0.4, "compiling": 1.5, "mid-run": None}


@pytest.mark.faults
@pytest.mark.parametrize("machine", list(SWEEPS))
@pytest.mark.parametrize("name", list(SIGNALS))
@pytest.mark.parametrize("moment", list(MOMENTS))
def test_a_sweep_interrupted_resumes_identical(
    reference: dict[str, Path], tmp_path: Path, machine: str, name: str, moment: str
) -> None:
    out = tmp_path / "s"
    sig = SIGNALS[name]
    args = [*SWEEPS[machine], "--out", str(out)]
    at = MOMENTS[moment]
    if at is None:
        ran = uvms(*args, wait_glob=(out / "chunks", "runs-*.parquet"), sig=sig, timeout=300)
    else:
        ran = uvms(*args, signal_at=at, sig=sig, timeout=300)
    fault = f"{name} {moment}"
    bad = _stopped(ran, sig)
    if bad is not None:
        record("sweep", machine, fault, bad, ran.stderr[-2000:])
    again = uvms(*args, "--resume", "--quiet", timeout=600)
    if again.code != 0 or "Traceback" in again.stderr:
        record(
            "sweep", machine, fault, TRACEBACK if "Traceback" in again.stderr else LOST, again.stderr[-2000:]
        )
    same = all(digest(out / f) == digest(reference[machine] / f) for f in SUMMARY)
    record("sweep", machine, fault, RECOVERED_IDENTICAL if same else LOST, "resumed, not identical")


RUNS = {
    ("simulate", "planar"): ["simulate", "--controller", "csmc", "--observer", "none", "--duration", "4000"],
    ("simulate", "spatial"): [
        "simulate",
        "--scenario",
        "spatial",
        "--controller",
        "csmc",
        "--observer",
        "none",
        "--duration",
        "600",
    ],
    ("compare", "planar"): ["compare", "--duration", "1500"],
    ("compare", "spatial"): ["compare", "--scenario", "spatial", "--duration", "600"],
}


@pytest.mark.faults
@pytest.mark.parametrize("which", list(RUNS), ids=lambda w: "-".join(w))
@pytest.mark.parametrize("name", list(SIGNALS))
def test_a_run_interrupted_mid_run_keeps_a_whole_folder(
    tmp_path: Path, which: tuple[str, str], name: str
) -> None:
    """Ctrl-C keeps what was computed (one line, 130); any signal leaves a folder that reads or is refused.

    SIGINT: the partial run is written and reads back whole (its checksums hold). SIGTERM and
    SIGKILL: the folder holds nothing, or refuses in one line with what to do, and ``--force``
    writes it again.
    """
    from uvms.io import load_comparison, load_comparison_rows

    command, machine = which
    read = load_comparison_rows if which == ("compare", "spatial") else load_comparison
    out = tmp_path / "o"
    sig = SIGNALS[name]
    ran = uvms(*RUNS[which], "--out", str(out), signal_at=8.0, sig=sig, timeout=120)
    fault = f"{name} mid-run"
    bad = _stopped(ran, sig)
    if bad is not None:
        record(command, machine, fault, bad, ran.stderr[-2000:])
    if sig == signal.SIGINT and ran.code != 0:  # (0: it finished before the signal)
        assert ran.seconds < 2.0, f"exit {ran.seconds:.2f} s after the Ctrl-C"
    try:
        record_ = read(out) if out.exists() and any(out.iterdir()) else None
    except ValueError as exc:
        if not one_line(str(exc)):
            record(command, machine, fault, TRACEBACK, str(exc))
        record_ = None
    except Exception as exc:
        record(command, machine, fault, TRACEBACK, f"{type(exc).__name__}: {exc}")
    if record_ is not None and sig == signal.SIGINT:
        from uvms.io import load_log

        for folder in out.glob("**/run.json"):
            load_log(folder.parent)  # the partial log passes its checksum
    again = uvms(*RUNS[which][:-1], "1", "--out", str(out), "--force", "--quiet", timeout=300)
    if again.code != 0:
        record(
            command, machine, fault, TRACEBACK if "Traceback" in again.stderr else LOST, again.stderr[-2000:]
        )
    read(out)
    record(command, machine, fault, RECOVERED if sig != signal.SIGINT else REFUSED, "")


TUNE = [
    "tune",
    "--labels",
    "csmc",
    "--trials",
    "6",
    "--train-seeds",
    "1",
    "--test-seeds",
    "1",
    "--duration",
    "1",
]


MACHINES = {"planar": [], "spatial": ["--scenario", "spatial"]}
"""The built-in scenario of each kind of machine, as the commands' option."""


@pytest.mark.faults
@pytest.mark.parametrize("machine", list(MACHINES))
@pytest.mark.parametrize("name", list(SIGNALS))
def test_a_study_interrupted_resumes_to_the_same_outcome(tmp_path: Path, name: str, machine: str) -> None:
    study = [*TUNE, *MACHINES[machine]]
    whole = tmp_path / "whole"
    assert uvms(*study, "--out", str(whole), "--quiet", timeout=600).code == 0
    out = tmp_path / "t"
    sig = SIGNALS[name]
    ran = uvms(*study, "--out", str(out), wait_glob=(out, "study.journal.sha256"), sig=sig, timeout=300)
    bad = _stopped(ran, sig)
    fault = f"{name} after a trial"
    if bad is not None:
        record("tune", machine, fault, bad, ran.stderr[-2000:])
    again = uvms(*study, "--out", str(out), "--resume", "--quiet", timeout=600)
    if again.code != 0:
        record("tune", machine, fault, LOST, again.stderr[-2000:])

    def outcome(folder: Path) -> object:
        data = json.loads((folder / "tune.json").read_text())
        data.pop("wall_s")
        return data

    record("tune", machine, fault, RECOVERED_IDENTICAL if outcome(out) == outcome(whole) else LOST, "")


BENCHMARKS = {
    "planar": ["benchmark", "--quick", "--labels", "csmc"],
    "spatial": ["benchmark", "--scenario", "spatial", "--labels", "csmc", "--seeds", "6"],
}
"""A benchmark of each kind that runs past the signal at 4 s (the spatial quick one can end first)."""


@pytest.mark.faults
@pytest.mark.parametrize("machine", list(BENCHMARKS))
@pytest.mark.parametrize("name", list(SIGNALS))
def test_a_benchmark_interrupted_keeps_nothing_and_says_so(tmp_path: Path, name: str, machine: str) -> None:
    out = tmp_path / "b"
    sig = SIGNALS[name]
    ran = uvms(*BENCHMARKS[machine], "--out", str(out), signal_at=4.0, sig=sig, timeout=120)
    bad = _stopped(ran, sig)
    if bad is not None:
        record("benchmark", machine, f"{name} mid-run", bad, ran.stderr[-2000:])
    again = uvms(*BENCHMARKS[machine], "--out", str(out), "--force", "--quiet", timeout=600)
    outcome = RECOVERED if again.code == 0 else (TRACEBACK if "Traceback" in again.stderr else LOST)
    record("benchmark", machine, f"{name} mid-run", outcome, again.stderr[-2000:])


FORCED = {
    (
        "compare",
        "planar",
    ): (  # 0.1 ms steps: long enough to be interrupted mid-run (the paper's 1 ms: ~1 µs each)
        ["compare", "--duration", "1"],
        ["compare", "--duration", "1500", "--dt", "0.0001", "--control-period", "0.0001"],
    ),
    ("compare", "spatial"): (
        ["compare", "--scenario", "spatial", "--duration", "1"],
        ["compare", "--scenario", "spatial", "--duration", "600"],
    ),
}


@pytest.mark.parametrize(
    "which",
    [pytest.param(("compare", "planar")), pytest.param(("compare", "spatial"), marks=pytest.mark.faults)],
    ids=lambda w: "-".join(w),
)
def test_an_interrupted_force_keeps_the_old_results_whole(tmp_path: Path, which: tuple[str, str]) -> None:
    """Ctrl-C of ``--force`` over finished results: the old ones stay whole, the partial runs beside them.

    Swapping the partial runs in would lose complete results for part of new ones (the outside
    fault pass: "Interrupted --force commits").
    """
    from uvms.io import load_comparison, load_comparison_rows

    command, machine = which
    read = load_comparison_rows if machine == "spatial" else load_comparison
    first, long = FORCED[which]
    out = tmp_path / "o"
    done = uvms(*first, "--out", str(out), "--quiet", timeout=600)
    assert done.code == 0, done.stderr

    def files() -> str:
        return digest(*sorted(p for p in out.rglob("*") if p.is_file() and not p.name.startswith(".uvms")))

    before = files()
    ran = uvms(*long, "--out", str(out), "--force", "--quiet", signal_at=10.0, timeout=300)
    kept = tmp_path / "o.interrupted"
    whole = before == files()
    outcome = REFUSED if ran.code == 130 and whole and one_line(ran.stderr, stderr=True) else LOST
    record(command, machine, "SIGINT of --force over results", outcome, ran.stderr[-2000:])
    assert ran.code == 130, ran.stderr
    assert whole, "the old results changed"
    assert "old results are kept whole" in ran.stderr, ran.stderr
    assert str(kept) in ran.stderr
    read(out)  # the old results read, checksums and all
    from uvms.io import load_log

    partial = list(kept.glob("**/run.json"))
    assert partial, f"nothing computed is kept in {kept}"
    for folder in partial:
        load_log(folder.parent)  # what was computed, beside them, passes its checksums
    assert not (kept / ".uvms.lock").exists()
