"""The plain-C yardstick of the closed loop, built and timed beside the Numba kernel.

``../shared/yardstick/`` (relative to the repository root, or ``--yardstick DIR``) holds
``uvms_same.c``, a plain-C transcription of the compiled closed loop on equal work, and its frozen
inputs (the paper's system, ``nftsmc+do``, seed 0, zero-mean noise, 200 s). It is built here into a
temporary folder, never copied into the package: clang-22 is preferred (the LLVM major version of
Numba's llvmlite), then clang, then cc or gcc (with ``-fno-tree-slp-vectorize``, as its README says:
GCC's SLP vectorizer fuses multiply-adds). A missing folder or compiler is a one-line note.
"""

from __future__ import annotations

import atexit
import json
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SOURCE = "uvms_same.c"
INPUT = "paper-nftsmc-do-seed0-200s.txt"
FLAGS = ["-O3", "-march=native", "-ffp-contract=off", "-fno-math-errno"]
COMPILERS = ("clang-22", "clang", "cc", "gcc")


@dataclass(frozen=True)
class Yardstick:
    """A built yardstick: the executable, its input file and the compiler that built it."""

    exe: Path
    input: Path
    compiler: str

    def us_per_step(self, reps: int = 1) -> float:
        """Best µs per closed-loop step over ``reps`` 200 s runs (after one warm-up run)."""
        return self.us_per_step_wall_cpu(reps)[0]

    def us_per_step_wall_cpu(self, reps: int = 1) -> tuple[float, float]:
        """Best wall-clock and CPU-time µs per closed-loop step over ``reps`` 200 s runs."""
        timing = self._call("time", str(reps))
        return float(timing["min_us_per_step"]), float(timing["cpu_min_us_per_step"])

    def fd_ns(self, n: int, reps: int) -> float:
        """Forward dynamics in a C loop [ns per call], the empty loop subtracted (as benchmarks/model.py)."""
        return float(self._call("fd", str(n), str(reps))["forward_dynamics_ns"])

    def _call(self, *args: str) -> dict[str, float]:
        done = subprocess.run(
            [str(self.exe), args[0], str(self.input), *args[1:]], capture_output=True, text=True, check=True
        )
        result: dict[str, float] = json.loads(done.stdout)
        return result


def _is_gcc(compiler: str) -> bool:
    try:
        version = subprocess.run([compiler, "--version"], capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return False
    return "clang" not in version.lower()


def default_folder() -> Path:
    """``../shared/yardstick`` from the repository root; for a git worktree, from its main checkout."""
    here = ROOT.parent / "shared" / "yardstick"
    if here.is_dir():
        return here
    try:
        common = subprocess.run(
            ["git", "rev-parse", "--path-format=absolute", "--git-common-dir"],
            cwd=ROOT,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return here
    main = Path(common).parent.parent / "shared" / "yardstick"
    return main if main.is_dir() else here


def build(folder: str | Path | None = None) -> Yardstick | str:
    """Build the yardstick from ``folder`` (default :func:`default_folder`), or say why not (a note)."""
    where = Path(folder) if folder is not None else default_folder()
    source = where / SOURCE
    data = where / INPUT
    if not source.is_file() or not data.is_file():
        return f"C yardstick: no {SOURCE} and {INPUT} in {where}; skipped"
    compiler = next((c for c in COMPILERS if shutil.which(c)), None)
    if compiler is None:
        return f"C yardstick: no C compiler found ({', '.join(COMPILERS)}); skipped"
    tmp = Path(tempfile.mkdtemp(prefix="uvms-yardstick-"))
    atexit.register(shutil.rmtree, tmp, True)
    exe = tmp / "uvms_same"
    extra = ["-fno-tree-slp-vectorize"] if _is_gcc(compiler) else []
    done = subprocess.run(
        [compiler, *FLAGS, *extra, "-o", str(exe), str(source), "-lm"], capture_output=True, text=True
    )
    if done.returncode != 0:
        first = (done.stderr.strip().splitlines() or ["no message"])[0]
        return f"C yardstick: {compiler} failed ({first}); skipped"
    return Yardstick(exe=exe, input=data, compiler=" ".join([compiler, *FLAGS, *extra]))


def fail(message: str) -> None:
    """A one-line error on bad input, exit status 1."""
    print(f"{Path(sys.argv[0]).name}: error: {message}", file=sys.stderr)
    raise SystemExit(1)


def check_rounds(quick: bool, rounds: int | None, what: str = "--rounds") -> None:
    """Refuse ``--quick`` combined with a count (``--quick`` sets its own), and a count below 1."""
    if quick and rounds is not None:
        fail(f"--quick sets its own count; give --quick or {what} N, not both")
    if rounds is not None and rounds < 1:
        fail(f"{what} must be at least 1, got {rounds}")
