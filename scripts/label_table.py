"""Every registered label on the paper's and the spatial scenario: RMS, control energy, chattering, completed.

Runs ``uvms compare --labels <every label> --json --seed S --duration D -q`` (and the same with
``--scenario spatial``) for each seed, and prints one Markdown table: per scenario and label the
RMS of the task error [mm], the control energy ∫‖τ‖² dt [N² s] and the chattering (the total
variation of τ per second [N/s]), each as ``seed 0 / seed 1 / ...``, and whether every seed's run
completed. The labels are the registry's (:func:`uvms.benchmark.run.registered_labels`: every
controller with every observer), so a controller or observer added later is in the table.

    python scripts/label_table.py                  # seeds 0-2, 20 s
    python scripts/label_table.py --seeds 1 --duration 2 --labels csmc,stsmc
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from typing import Any

SCENARIOS = {"paper": [], "spatial": ["--scenario", "spatial"]}


def rows_of(scenario: list[str], labels: str, seed: int, duration: float) -> list[dict[str, Any]]:
    """The rows ``uvms compare --json`` prints for one seed."""
    args = ["compare", *scenario, "--labels", labels, "--seed", str(seed), "--duration", str(duration)]
    done = subprocess.run(
        [sys.executable, "-c", "from uvms.cli import app; app()", *args, "--json", "-q"],
        capture_output=True,
        text=True,
        check=True,
    )
    rows: list[dict[str, Any]] = json.loads(done.stdout)["rows"]
    return rows


def main() -> None:
    from uvms.benchmark.run import registered_labels

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3, help="seeds 0 .. N-1 (default 3)")
    parser.add_argument("--duration", type=float, default=20.0, help="simulated time [s] (default 20)")
    parser.add_argument("--labels", default=",".join(registered_labels()), help="default: every label")
    a = parser.parse_args()
    labels = a.labels.split(",")
    print(f"seeds 0-{a.seeds - 1}, {a.duration:g} s; each cell is seed 0 / seed 1 / ...\n")
    print("| scenario | label | RMS [mm] | control energy [N² s] | chattering [N/s] | completed |")
    print("|---|---|---|---|---|---|")
    for name, scenario in SCENARIOS.items():
        by_label: dict[str, list[dict[str, Any]]] = {label: [] for label in labels}
        for seed in range(a.seeds):
            for row in rows_of(scenario, a.labels, seed, a.duration):
                by_label[row["label"]].append(row)
            print(f"{name}: seed {seed} done", file=sys.stderr)
        for label in labels:
            runs = by_label[label]

            def cells(key: str, scale: float, fmt: str, runs: list[dict[str, Any]] = runs) -> str:
                return " / ".join(format(r[key] * scale, fmt) for r in runs)

            done = "yes" if all(r["completed"] for r in runs) else "no"
            energy = cells("control_energy", 1.0, ".0f")
            print(
                f"| {name} | `{label}` | {cells('rms', 1e3, '.3g')} | {energy} | "
                f"{cells('chattering', 1.0, '.0f')} | {done} |"
            )


if __name__ == "__main__":
    main()
