"""How far the general kernel's run of the paper is from the planar kernel's, seed for seed.

The paper's scenario (``benchmarks.backend.paper_scenario``) runs on the planar kernel
(:func:`uvms.simulation.closed_loop.run_spec`, ``kernel="planar"``) and on the general kernel with
the planar backend (:func:`benchmarks.backend.general_loop`: the run mapped by
:func:`uvms.simulation.one_loop.spatial_run`), for each label and seed. Printed: each run's RMS of
the true error per axis [m] on both (the general one from the kernel's ∫ e² dt, the trapezoid rule
as the planar kernel's), and their relative gap (0 when the runs are the same bit for bit).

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

from uvms.simulation.closed_loop import resolve, run_spec

LABELS = ("csmc", "ntsmc", "nftsmc", "nftsmc+do")


def gap(label: str, seed: int, duration: float, noise: str) -> dict[str, float]:
    """The planar and the general run of one label and seed, and their RMS per axis."""
    sc = paper_scenario(duration, noise)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        planar = run_spec(resolve(sc, label, seed=seed), kernel="planar")
        run = resolve(sc, label, seed=seed)
    once, _ = general_loop(run, "planar")
    status, out, _ = once()
    if status != 0:
        raise RuntimeError(f"{label} seed {seed}: the general run stopped at t = {out['t_end']:g} s")
    T = float(out["t_end"])
    row: dict[str, float] = {"label": label, "seed": seed}  # type: ignore[dict-item]
    for a, axis in enumerate("xy"):
        g = math.sqrt(float(out["e2"][a]) * (1.0 / T))  # the kernel's trapezoid rule, the planar rounding
        p = float(getattr(planar.metrics, f"rms_{axis}"))
        row[f"planar_{axis}"] = p
        row[f"general_{axis}"] = g
        row[f"gap_{axis}"] = abs(g - p) / p
    return row


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--noise", default="off", choices=("off", "zero-mean", "paper"))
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
    for r in rows:
        print(
            f"  {r['label']:10s} seed {r['seed']}"
            f"  x {r['planar_x']:.12g} {r['general_x']:.12g} ({r['gap_x']:.1e})"
            f"  y {r['planar_y']:.12g} {r['general_y']:.12g} ({r['gap_y']:.1e})"
        )
    worst = max(max(r["gap_x"], r["gap_y"]) for r in rows)
    print(f"largest relative gap: {worst:.2e}")


if __name__ == "__main__":
    main()
