"""How the paper's ranking (nftsmc+do < ntsmc < csmc) holds over a grid of K and Φ.

For each (K, Φ) on the grid, all three controllers get the same K and Φ (the fair rule of
docs/controllers.md; the other gains at their defaults) and run the paper's scenario (20 %
uncertainty, zero-mean noise) for each seed. Prints a Markdown table: the median over the seeds of
each label's RMS (mean of the x and y RMS, in mm) and how many seeds keep the full ranking on both
axes. ``--quick`` uses a smaller grid, fewer seeds and 50 s runs.

    python scripts/ranking_grid.py            # the table in docs/controllers.md
"""

from __future__ import annotations

import argparse
import itertools
import sys
import time
import warnings

import numpy as np

from uvms.controllers import CSMCGains, GainWarning, NFTSMCGains, NTSMCGains
from uvms.scenario import planar_paper
from uvms.simulation.closed_loop import simulate

LABELS = ("csmc", "ntsmc", "nftsmc+do")


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--seeds", type=int, default=3)
    args = parser.parse_args()
    Ks = (1.0, 5.0) if args.quick else (0.5, 1.0, 2.0, 5.0, 10.0)
    Phis = (0.05,) if args.quick else (0.01, 0.05, 0.2)
    seeds = range(1 if args.quick else args.seeds)
    scenario = planar_paper(noise="zero-mean", uncertainty=0.2, duration=50.0 if args.quick else 200.0)
    t0 = time.perf_counter()
    print("| K [m/s²] | Φ | CSMC [mm] | NTSMC [mm] | NFTSMC+DO [mm] | seeds ranked |")
    print("|---:|---:|---:|---:|---:|---:|")
    warnings.simplefilter("ignore", GainWarning)
    for K, Phi in itertools.product(Ks, Phis):
        gains = {
            "csmc": CSMCGains(K=K, Phi=Phi),
            "ntsmc": NTSMCGains(K=K, Phi=Phi),
            "nftsmc+do": NFTSMCGains(K=K, Phi=Phi),
        }
        rms = {label: [] for label in LABELS}  # type: dict[str, list[tuple[float, float]]]
        for seed in seeds:
            for label in LABELS:
                m = simulate(scenario, label, seed=seed, gains=gains[label]).metrics
                rms[label].append((m.rms_x, m.rms_y))
        ranked = sum(
            all(rms["nftsmc+do"][i][a] < rms["ntsmc"][i][a] < rms["csmc"][i][a] for a in (0, 1))
            for i in range(len(seeds))
        )
        med = {label: 1e3 * float(np.median([np.mean(v) for v in rms[label]])) for label in LABELS}
        print(
            f"| {K:g} | {Phi:g} | {med['csmc']:.3f} | {med['ntsmc']:.3f} | {med['nftsmc+do']:.4f} "
            f"| {ranked}/{len(seeds)} |"
        )
        sys.stdout.flush()
    print(f"\n({time.perf_counter() - t0:.0f} s)", file=sys.stderr)


if __name__ == "__main__":
    main()
