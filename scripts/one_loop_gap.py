"""How far the general kernel's run of the paper is from the planar kernel's, seed for seed.

The paper's scenario in the form the general kernel takes today (``benchmarks.backend``: the
default circle, no null-space command, so that no setting lacks a counterpart; docs/one-loop.md)
runs on the planar kernel (:func:`uvms.simulation.closed_loop.simulate`) and on the general kernel
with the planar backend (:func:`benchmarks.backend.general_loop`), for each label and seed. Printed:
each run's RMS of the true error per axis [m] on both, and their relative gap. The general RMS is
shown twice: as the kernel sums it (∫ e² dt by the left Riemann sum of every RK4 step) and with
the planar kernel's trapezoid end correction ``+ dt/2 (e(T)² − e(0)²)`` added here.

    python scripts/one_loop_gap.py [--noise off|zero-mean] [--seeds 5] [--duration 200] [--json]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository: benchmarks/

from benchmarks.backend import general_loop, paper_scenario

from uvms.model.multibody import Multibody
from uvms.models import from_planar_params
from uvms.simulation.closed_loop import resolve, simulate

LABELS = ("csmc", "ntsmc", "nftsmc", "nftsmc+do")


def gap(label: str, seed: int, duration: float, noise: str) -> dict[str, float]:
    """The planar and the general run of one label and seed, and their RMS per axis."""
    sc = paper_scenario(duration, noise)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        planar = simulate(sc, label, seed=seed)
        run = resolve(sc, label, seed=seed)
    once, _ = general_loop(run, "planar")
    status, out, log = once()
    if status != 0:
        raise RuntimeError(f"{label} seed {seed}: the general run stopped at t = {out['t_end']:g} s")
    T = float(out["t_end"])
    dt = sc.dt
    mu_end = Multibody(from_planar_params(sc.params)).frame_position(out["q_end"][:5], "end_effector")
    desired_end = sc.trajectory.evaluate(T)[0, :2]
    e_end = desired_end - mu_end[:2]
    e_start = log[0]["e"][:2]
    row: dict[str, float] = {"label": label, "seed": seed}  # type: ignore[dict-item]
    for a, axis in enumerate("xy"):
        e2 = float(out["e2"][a])
        corrected = e2 + 0.5 * dt * (e_end[a] ** 2 - e_start[a] ** 2)
        p = float(getattr(planar.metrics, f"rms_{axis}"))
        row[f"planar_{axis}"] = p
        row[f"general_{axis}"] = math.sqrt(e2 / T)
        row[f"general_trapezoid_{axis}"] = math.sqrt(corrected / T)
        row[f"gap_{axis}"] = abs(math.sqrt(corrected / T) - p) / p
    return row


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--noise", default="off", choices=("off", "zero-mean"))
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--duration", type=float, default=200.0)
    parser.add_argument("--label", action="append", choices=LABELS)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    rows = [gap(lb, s, args.duration, args.noise) for lb in args.label or LABELS for s in range(args.seeds)]
    if args.json:
        print(json.dumps(rows))
        return
    print(
        f"noise {args.noise}, {args.duration:g} s; RMS of the true error [m]: planar kernel, general kernel"
    )
    print("(as summed; with the trapezoid end correction), relative gap of the corrected one")
    for r in rows:
        print(
            f"  {r['label']:10s} seed {r['seed']}  x {r['planar_x']:.9f} {r['general_x']:.9f} "
            f"{r['general_trapezoid_x']:.9f} ({r['gap_x']:.1e})  y {r['planar_y']:.9f} {r['general_y']:.9f} "
            f"{r['general_trapezoid_y']:.9f} ({r['gap_y']:.1e})"
        )
    worst = max(max(r["gap_x"], r["gap_y"]) for r in rows)
    print(f"largest relative gap: {worst:.2e}")


if __name__ == "__main__":
    main()
