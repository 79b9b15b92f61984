r"""The Ctrl-C latency of a uvms command: from SIGINT to its exit, measured a few times.

Runs ``uvms ARGS`` (in its own process group, as a terminal's foreground job), sends SIGINT to the
group ``--at`` seconds after the start (or once ``--after FILE`` exists), and times the exit.
``--out DIR`` in ARGS is emptied before each try (so each writes afresh); the target of issue 25 is
at most 2 s.

    python scripts/ctrl_c_latency.py --at 12 --repeat 3 -- simulate --scenario spatial \\
        --controller csmc --observer none --duration 600 --out /tmp/lat

Prints one line per try (the seconds, the exit code, the command's last line of error) and the
largest; exits 1 if any try did not exit 130 or took more than ``--limit`` seconds.
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

UVMS = Path(sys.executable).parent / "uvms"


def once(args: list[str], at: float, after: Path | None, timeout: float) -> tuple[float, int | None, str]:
    """One try: the seconds from the SIGINT to the exit, the exit code (None: hung) and standard error."""
    process = subprocess.Popen(
        [str(UVMS), *args],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    t0 = time.monotonic()
    if after is not None:
        while not after.exists() and process.poll() is None and time.monotonic() - t0 < timeout:
            time.sleep(0.02)
    else:
        time.sleep(at)
    os.killpg(process.pid, signal.SIGINT)
    sent = time.monotonic()
    try:
        _, err = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        _, err = process.communicate()
        return time.monotonic() - sent, None, err
    return time.monotonic() - sent, process.returncode, err


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--at", type=float, default=10.0, help="seconds after the start to send SIGINT")
    p.add_argument("--after", type=Path, help="send it once this file exists instead")
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--limit", type=float, default=2.0, help="the most seconds allowed [s]")
    p.add_argument("--timeout", type=float, default=300.0)
    p.add_argument("command", nargs=argparse.REMAINDER, help="-- then the uvms arguments")
    ns = p.parse_args(argv)
    args = ns.command[1:] if ns.command[:1] == ["--"] else ns.command
    if not args:
        p.error("give the uvms command after --")
    out = Path(args[args.index("--out") + 1]) if "--out" in args else None
    worst, ok = 0.0, True
    for k in range(ns.repeat):
        if out is not None and out.exists():
            shutil.rmtree(out)
        seconds, code, err = once(args, ns.at, ns.after, ns.timeout)
        lines = [line for line in err.splitlines() if line.strip()]
        print(f"try {k + 1}: {seconds:.2f} s, exit {code}: {lines[-1] if lines else ''}", flush=True)
        worst = max(worst, seconds)
        ok = ok and code == 130 and seconds <= ns.limit
    print(f"largest: {worst:.2f} s (limit {ns.limit:g} s)")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
