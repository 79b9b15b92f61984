"""Control periods per second with a controller in Python (:class:`uvms.Simulator`), beside the compiled loop.

A trivial Python controller (a constant command: the first observation's ``N̂_μ``) drives
``uvms.Simulator`` one kernel call per control period, on the paper's scenario (``csmc``, noise
on, 1 ms control period, one RK4 step a period) and on the spatial one (``bluerov2-heavy-alpha``,
10 ms, five RK4 steps a period); beside each, the compiled ``csmc`` on the same scenario, the very
kernel in one call. Each figure is the best of ``--rounds`` alternating rounds (the same machine
load for both). Target: at least 20,000 periods per second on the paper's scenario.

    python benchmarks/python_controller.py [--duration 5] [--rounds 3] [--json]
"""

from __future__ import annotations

import argparse
import json
import time
import warnings
from typing import Any

import numpy as np

import uvms
from uvms.scenario import paper, spatial
from uvms.simulation import kernel as SK
from uvms.simulation.closed_loop import resolve_run
from uvms.simulation.general import pack_general, run_kernel


def python_rate(scenario: Any) -> float:
    """Control periods per second of a constant-command Python controller on ``scenario``."""
    sim = uvms.Simulator(scenario, 0, label="csmc")
    t0 = time.perf_counter()
    ob = sim.reset()
    command = np.array(ob["N_mu"])  # constant from here on
    done = sim.done
    n = 0
    while not done:
        ob, done = sim.step(command)
        n += 1
    return n / (time.perf_counter() - t0)


def compiled_rate(scenario: Any) -> float:
    """Control periods per second of the compiled ``csmc`` on ``scenario`` (one kernel call)."""
    run = resolve_run(scenario, "csmc", seed=0)
    C, true, model = pack_general(run)
    log = np.zeros(int(C[0]["n_ctrl"]) + 1, SK.LOG)
    out = np.zeros(1, SK.OUT)
    t0 = time.perf_counter()
    run_kernel(C, true, model, 0, log, out)
    elapsed = time.perf_counter() - t0
    return float(out[0]["t_end"]) / float(C[0]["dt"] * C[0]["n_sub"]) / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--duration", type=float, default=5.0, help="simulated seconds per run (default 5)")
    parser.add_argument("--rounds", type=int, default=3, help="alternating rounds, best taken (default 3)")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON only")
    args = parser.parse_args()
    scenarios = {"paper": paper(duration=args.duration), "spatial": spatial(duration=args.duration)}
    best: dict[str, float] = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for sc in scenarios.values():  # compile or load the cache
            python_rate(sc)
            compiled_rate(sc)
        for _ in range(args.rounds):
            for name, sc in scenarios.items():
                for kind, rate in (("python", python_rate), ("compiled", compiled_rate)):
                    key = f"{name}_{kind}_periods_per_s"
                    best[key] = max(best.get(key, 0.0), rate(sc))
    if args.json:
        print(json.dumps(best))
        return
    for name in scenarios:
        p, c = best[f"{name}_python_periods_per_s"], best[f"{name}_compiled_periods_per_s"]
        print(
            f"{name:8s} python controller {p:10,.0f} periods/s   compiled {c:10,.0f} periods/s   "
            f"ratio {c / p:6.1f}"
        )
    target = best["paper_python_periods_per_s"]
    print(f"target >= 20,000 periods/s on the paper's scenario: {'met' if target >= 20_000 else 'NOT met'}")


if __name__ == "__main__":
    main()
