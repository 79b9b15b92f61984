"""Cost of a replay (prescribed joint motion), in µs per RK4 step, beside the spatial closed loop.

The replay is one real log: ``../shared/reference/hinsdale-2023/trials/traj_alt_009-0.csv`` (27 s,
the Alpha's joints E, D, C, B; E shifted by −3.07 rad to the model's zero) on the preset
``bluerov2-heavy-alpha`` with the base free, RK4 at 4 ms (the default), a 10 s settle, the whole
:func:`uvms.simulation.prescribed.replay` call timed (spline sampling, the compiled loop, the
result), per RK4 step. Each RK4 step is four evaluations of CRBA + RNEA + a 6 × 6 Cholesky.

Beside it, in the same run: the spatial closed loop's step (``nftsmc+do`` on
:func:`uvms.scenario.spatial`, :func:`benchmarks.closed_loop.spatial_timer`), four ABA forward
dynamics plus the controller per RK4 step on the same model. Each figure is the minimum over
alternating rounds. ``--json`` prints ``{"replay_us_per_step": ..., "spatial_us_per_step": ...,
"replay_seconds_per_log": ...}``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository: benchmarks/

from benchmarks.closed_loop import spatial_timer

LOG = (
    Path(__file__).resolve().parents[2]
    / "shared"
    / "reference"
    / "hinsdale-2023"
    / "trials"
    / "traj_alt_009-0.csv"
)
JOINTS = {
    "m2_1_1_link": "axis_e_rad",
    "m2_joint_link": "axis_d_rad",
    "m2_1_2_link": "axis_c_rad",
    "m1_link": "axis_b_rad",
}
OFFSET = {"m2_1_1_link": -3.07}


def replay_timer(path: Path, settle: float) -> tuple[object, float]:
    """A function that replays the log once (µs per RK4 step, seconds), and the log's duration."""
    import pandas as pd

    from uvms.simulation.joint_trajectory import JointTrajectory
    from uvms.simulation.prescribed import replay

    df = pd.read_csv(path)
    angles = {j: df[c].to_numpy() + OFFSET.get(j, 0.0) for j, c in JOINTS.items()}
    traj = JointTrajectory.from_samples(df["t"].to_numpy(), angles)

    def once() -> tuple[float, float]:
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = replay("bluerov2-heavy-alpha", traj, settle=settle)
        elapsed = time.perf_counter() - t0
        steps = round((res.t[-1] - res.t[0]) / res.settings["dt"])
        return elapsed / steps * 1e6, elapsed

    once()  # compile or load the cache
    return once, traj.t_end - traj.t_start


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="one round, a 2 s spatial run")
    ap.add_argument("--json", action="store_true", help="print only JSON")
    ap.add_argument("--log", type=Path, default=LOG, help="the log to replay (default: traj_alt_009-0)")
    args = ap.parse_args()
    if not args.log.is_file():
        print(
            f"{args.log}: no such log (../shared must hold the Hinsdale pack); nothing measured",
            file=sys.stderr,
        )
        sys.exit(1)
    rounds = 1 if args.quick else 3
    rep, duration = replay_timer(args.log, settle=10.0)
    spatial = spatial_timer(2.0 if args.quick else 10.0)
    r_us, r_s, s_us = [], [], []
    for _ in range(rounds):
        us, sec = rep()  # type: ignore[operator]
        r_us.append(us)
        r_s.append(sec)
        s_us.append(spatial())
    out = {
        "replay_us_per_step": min(r_us),
        "replay_seconds_per_log": min(r_s),
        "log_seconds": duration,
        "spatial_us_per_step": min(s_us),
    }
    if args.json:
        print(json.dumps(out))
        return
    print(f"replay of {args.log.name} ({duration:.1f} s + 10 s settle, dt 4 ms):")
    print(f"  {out['replay_us_per_step']:.2f} µs per RK4 step, {out['replay_seconds_per_log']:.3f} s per log")
    print(f"spatial closed loop (nftsmc+do, same model): {out['spatial_us_per_step']:.2f} µs per RK4 step")


if __name__ == "__main__":
    main()
