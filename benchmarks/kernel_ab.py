"""Two versions of the closed-loop kernel, timed against each other in one process, copy by copy.

The same kernel source compiled under another module name runs up to 5 % faster or slower
(docs/one-loop.md, "Speed, stop 38": where LLVM places the code), and the C yardstick moves as
much between runs, so one run of ``benchmarks/closed_loop.py`` cannot tell a change of 5 % from
none. Here each version of ``src/uvms/simulation/kernel.py`` is compiled ``--copies`` times
under distinct module names in one process, and all copies run the paper's scenario
(``nftsmc+do``, zero-mean noise, 20 % uncertainty, seed 0, 200 s; :func:`benchmarks.backend.
paper_planar_loop`) in alternating rounds. Printed: each copy's minimum over the rounds in µs
per step, and the ratio of the versions, the median of B's copies over the median of A's. The
baseline is A, the working tree's kernel; B is ``--against`` (a git revision or a file), or
the working tree again: the method's own noise floor, which a real change must clear.

Before timing, every copy's ``OUT`` record and log must equal the first copy's to the last bit
(a change for speed must not change the run); ``--allow-different`` times a change that does.

    python benchmarks/kernel_ab.py                        # A against itself: the noise floor
    python benchmarks/kernel_ab.py --against HEAD~1       # the working tree against a revision
    python benchmarks/kernel_ab.py --against my_kernel.py --copies 3 --rounds 12

The copies are files under the compile cache (``uvms._jit.CACHE_DIR/kernel-ab``), named by
their content, so that a second run loads them compiled; the package's own cache is untouched.
The first run compiles each copy: about a minute each on a laptop core.
"""

from __future__ import annotations

import argparse
import hashlib
import importlib
import json
import statistics
import subprocess
import sys
import time
import warnings
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository: benchmarks/

from benchmarks.yardstick import fail

ROOT = Path(__file__).resolve().parents[1]
KERNEL = "src/uvms/simulation/kernel.py"


def source_of(against: str | None) -> str:
    """The kernel's source of version B: a file, a git revision's ``kernel.py``, or the working tree's."""
    if against is None:
        return (ROOT / KERNEL).read_text(encoding="utf-8")
    path = Path(against)
    if path.is_file():
        return path.read_text(encoding="utf-8")
    shown = subprocess.run(
        ["git", "-C", str(ROOT), "show", f"{against}:{KERNEL}"], capture_output=True, text=True, check=False
    )
    if shown.returncode != 0:
        fail(f"--against {against}: neither a file nor a git revision with {KERNEL} ({shown.stderr.strip()})")
    return shown.stdout


def copies(source: str, version: str, n: int) -> list[Any]:
    """``n`` modules compiled from ``source``, each under its own name (``_ab_<version><i>_<digest>``)."""
    from uvms._jit import CACHE_DIR

    folder = CACHE_DIR / "kernel-ab"
    folder.mkdir(parents=True, exist_ok=True)
    if str(folder) not in sys.path:
        sys.path.insert(0, str(folder))
    digest = hashlib.sha256(source.encode()).hexdigest()[:10]
    modules = []
    for i in range(n):
        name = f"_ab_{version}{i + 1}_{digest}"
        path = folder / f"{name}.py"
        if not path.is_file():
            path.write_text(source, encoding="utf-8")
        modules.append(importlib.import_module(name))
    return modules


def same_run(first: tuple[int, Any, Any], other: tuple[int, Any, Any]) -> bool:
    """Whether two runs' status, ``OUT`` record and log rows are equal, byte for byte."""
    (s0, out0, log0), (s1, out1, log1) = first, other
    return s0 == s1 and out0.tobytes() == out1.tobytes() and log0.tobytes() == log1.tobytes()


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--against", help="version B: a git revision or a kernel file (default: the working tree)"
    )
    parser.add_argument("--copies", type=int, default=2, help="copies of each version (default 2)")
    parser.add_argument("--rounds", type=int, default=10, help="alternating rounds, min taken (default 10)")
    parser.add_argument(
        "--duration", type=float, default=200.0, help="simulated seconds per run (default 200)"
    )
    parser.add_argument("--allow-different", action="store_true", help="time B even if its run differs")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON only")
    args = parser.parse_args()
    for name, value, least in (("--copies", args.copies, 1), ("--rounds", args.rounds, 1)):
        if value < least:
            fail(f"{name} = {value}: must be at least {least}")
    if not args.duration > 0:
        fail(f"--duration = {args.duration}: must be a positive number of seconds")

    from benchmarks.backend import paper_planar_loop

    versions = {
        "A": copies((ROOT / KERNEL).read_text(encoding="utf-8"), "a", args.copies),
        "B": copies(source_of(args.against), "b", args.copies),
    }
    runs = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for version, modules in versions.items():
            for i, module in enumerate(modules):
                once, steps = paper_planar_loop(duration=args.duration, kernel=module)
                runs[f"{version}{i + 1}"] = once
    first = runs["A1"]()
    for name, once in runs.items():  # every copy compiled and checked before any timing
        if not same_run(first, once()) and not (args.allow_different and name.startswith("B")):
            fail(f"copy {name} does not run as A1 does, bit for bit; --allow-different times it anyway")

    best = dict.fromkeys(runs, float("inf"))
    for _ in range(args.rounds):
        for name, once in runs.items():
            t0 = time.perf_counter()
            once()
            best[name] = min(best[name], (time.perf_counter() - t0) / steps * 1e6)
    medians = {v: statistics.median(best[n] for n in runs if n.startswith(v)) for v in versions}
    ratio = medians["B"] / medians["A"]
    if args.json:
        print(json.dumps({"us_per_step": best, "median_us_per_step": medians, "ratio_b_to_a": ratio}))
        return
    against = args.against or "the working tree (the noise floor)"
    print(
        f"A: the working tree's kernel; B: {against}; {args.rounds} rounds of {args.duration:g} s [µs/step]"
    )
    for name, value in best.items():
        print(f"  {name}  {value:.3f}")
    for v in versions:
        own = [best[n] for n in runs if n.startswith(v)]
        print(f"{v}: median {medians[v]:.3f}, its copies' spread {max(own) / min(own) - 1:.1%}")
    print(f"B/A = {ratio:.3f}")


if __name__ == "__main__":
    main()
