r"""Peak memory of sweeps against their run count: it must be flat (issue 25).

Runs each sweep below under ``/usr/bin/time -v`` (a fresh ``--out`` each, after one warm-up sweep
of each kind so that the kernels come from the cache) and prints the peak resident set size
("Maximum resident set size") beside the number of runs and the wall time:

- planar: ``--uncertainty 0.2,0.6 --labels csmc --seeds N`` (2 N runs) of ``--duration`` s,
  N = 100 and 1000: 200 and 2,000 runs;
- spatial: ``--grid current_direction=0:90:2 --labels csmc --seeds N`` (2 N runs), N = 10 and
  50: 20 and 100 runs.

    python scripts/peak_memory.py [--duration 2] [--spatial-duration 2] [--keep DIR]

The last column is the peak over the smaller sweep of its kind; flat is about 1.0 (the store
writes chunk by chunk and merges the summary in streaming passes, so the peak is the chunk's and
the interpreter's, not the run count's). Exits 1 if a sweep fails or a ratio exceeds ``--limit``.
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

UVMS = Path(sys.executable).parent / "uvms"
TIME = "/usr/bin/time"

SWEEPS = {
    "planar": (["sweep", "--uncertainty", "0.2,0.6", "--labels", "csmc"], (100, 1000)),
    "spatial": (
        ["sweep", "--scenario", "spatial", "--grid", "current_direction=0:90:2", "--labels", "csmc"],
        (10, 50),
    ),
}
"""Each kind: its sweep's arguments and the seeds of the small and the large sweep (2 points each)."""


def peak(args: list[str], out: Path) -> tuple[float, float]:
    """Peak RSS [MB] and wall time [s] of ``uvms args --out out`` under ``/usr/bin/time -v``."""
    if out.exists():
        shutil.rmtree(out)
    t0 = time.monotonic()
    ran = subprocess.run(
        [TIME, "-v", str(UVMS), *args, "--out", str(out), "--quiet"],
        capture_output=True,
        text=True,
        check=False,
    )
    wall = time.monotonic() - t0
    if ran.returncode != 0:
        raise SystemExit(f"uvms {' '.join(args)}: exit {ran.returncode}: {ran.stderr[-1500:]}")
    found = re.search(r"Maximum resident set size \(kbytes\): (\d+)", ran.stderr)
    if found is None:
        raise SystemExit(f"{TIME} -v printed no peak: {ran.stderr[-500:]}")
    return int(found.group(1)) / 1024, wall


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=2.0, help="simulated time of a planar run [s]")
    p.add_argument("--spatial-duration", type=float, default=2.0, help="of a spatial run [s]")
    p.add_argument("--limit", type=float, default=1.25, help="largest peak ratio counted flat")
    p.add_argument("--keep", type=Path, help="write the sweeps there (default: a temporary folder)")
    ns = p.parse_args(argv)
    if not Path(TIME).exists():
        raise SystemExit(f"{TIME} not found (GNU time: apt-get install time)")
    base = ns.keep or Path(tempfile.mkdtemp(prefix="uvms-peak-"))
    base.mkdir(parents=True, exist_ok=True)
    durations = {"planar": ns.duration, "spatial": ns.spatial_duration}
    print(f"{'sweep':8} {'runs':>6} {'peak RSS [MB]':>14} {'wall [s]':>9} {'ratio':>6}", flush=True)
    ok = True
    for kind, (args, seeds) in SWEEPS.items():
        common = [*args, "--duration", f"{durations[kind]:g}"]
        peak([*common, "--seeds", "1"], base / f"{kind}-warm")  # the kernels compiled and cached
        first = None
        for n in seeds:
            mb, wall = peak([*common, "--seeds", str(n)], base / f"{kind}-{2 * n}")
            first = first or mb
            ok = ok and mb / first <= ns.limit
            print(f"{kind:8} {2 * n:>6} {mb:>14.0f} {wall:>9.1f} {mb / first:>6.2f}", flush=True)
    if ns.keep is None:
        shutil.rmtree(base, ignore_errors=True)
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
