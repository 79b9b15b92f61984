"""Table 1 of the paper through the one loop: the general kernel against the frozen reference.

For seeds 0 to ``--seeds − 1`` and noise ``zero-mean`` and ``off``, each of the paper's labels
(csmc, ntsmc, nftsmc+do) runs on the paper's scenario (:func:`uvms.scenario.paper`, 200 s) through
the general kernel (:func:`uvms.simulation.one_loop.general_run_of`, then
:func:`uvms.simulation.general.run_general`: ``paper-planar`` on the planar backend). Printed: the
largest relative gap of Table 1's numbers (rms_x, rms_y, l2_x, l2_y) against the frozen reference
(``/work/shared/reference/paper-table1.json``; 0.0 means bit for bit).

    python scripts/table1_one_loop.py [--seeds 5] [--duration 200] [--reference FILE] [--json]
"""

from __future__ import annotations

import argparse
import json
import math
import warnings
from pathlib import Path
from typing import Any

from uvms.scenario import planar_paper
from uvms.simulation.closed_loop import PAPER_LABELS, resolve
from uvms.simulation.general import run_general
from uvms.simulation.one_loop import general_run_of

REFERENCE = Path("/work/shared/reference/paper-table1.json")
TABLE = ("rms_x", "rms_y", "l2_x", "l2_y")


def relative(a: float, b: float) -> float:
    """``|a − b| / |b|``, 0 for two NaN (a metric undefined in both)."""
    if math.isnan(a) and math.isnan(b):
        return 0.0
    return 0.0 if a == b else abs(a - b) / max(abs(b), 1e-300)


def one(label: str, seed: int, noise: str, duration: float) -> dict[str, float]:
    """The general run's Table 1 numbers."""
    sc = planar_paper(noise=noise, duration=duration)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        general = run_general(general_run_of(resolve(sc, label, seed=seed)))
    g: dict[str, Any] = general.metrics.to_dict()
    g["rms_x"], g["rms_y"] = general.metrics.rms_axes
    return {k: float(g[k]) for k in TABLE}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--duration", type=float, default=200.0)
    parser.add_argument("--reference", type=Path, default=REFERENCE)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    table = json.loads(args.reference.read_text())["table1"] if args.duration == 200.0 else None
    worst_ref = 0.0
    where_ref = ""
    for seed in range(args.seeds):
        for noise in ("zero-mean", "off"):
            for label in PAPER_LABELS:
                numbers = one(label, seed, noise, args.duration)
                if table is not None:
                    ref = table[f"{seed}/{noise}"][label]
                    for k in TABLE:
                        r = relative(numbers[k], ref[k])
                        if r >= worst_ref:
                            worst_ref, where_ref = r, f"{label} seed {seed} {noise} {k}"
    if args.json:
        print(json.dumps({"reference": worst_ref if table else None}))
        return
    if table is not None:
        print(f"largest relative gap to {args.reference} (rms, l2 per axis): {worst_ref!r} ({where_ref})")
    else:
        print("(the reference is of 200 s runs: not compared)")


if __name__ == "__main__":
    main()
