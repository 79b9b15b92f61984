"""Throughput of sweeps: run-steps per second on all cores, beside cores x the C yardstick's speed.

In one process: the issue's sweep (``--uncertainty 0.2:0.8:7 --seeds 10``: 210 runs of 200 s,
the three paper labels) goes through ``run_sweep`` with the local backend (the general loop's
batch, ``prange`` over runs on every core, on the planar dynamics backend; input preparation and
the result table included). Beside it:

- the C yardstick's single-run speed (:mod:`benchmarks.yardstick`, the paper's closed loop in
  plain C), measured before and after the sweep (min), times the number of cores: the ideal;
- some of the same runs through the single-run kernel (the one loop) called in a Python loop (one core);
- with ``--breakdown``, the same runs as one :func:`~uvms.sweeps.execute.run_chunk` call (inputs,
  batch kernel, table: no chunking, no store), so that the sweep engine's own share shows.

``--quick`` runs 2 uncertainty values, 4 seeds and 50 s; ``--seeds N`` sets the seed count (not
with ``--quick``). ``--json`` prints ``{"run_steps_per_s": value, ...}`` only.
Target: at least 0.7 x cores x the C yardstick's single-run speed.

``--scenario spatial``: the general loop's sweep, 64 runs of 20 s of the spatial scenario
(BlueROV2 Heavy + Alpha, ``nftsmc+do``, the current from 8 directions x 8 seeds; ``--quick``: 8
runs of 5 s) through ``run_sweep`` (the general batch, :mod:`uvms.simulation.batch`), beside the
single-run speed measured in the same process: ``run_general`` on some of the same runs one after
another (one core, packing included, as the sweep's time includes it), and the C yardstick's
(the paper's planar loop, a reference of what a step costs in plain C). Target: at least
0.8 x cores x the single-run speed. The per-core efficiency (the single runs' CPU time over the
sweep's, per run-step) is printed too: on a machine shared with other sessions, a process's share
of the cores may not grow with its threads (Linux's autogroup scheduling shares the CPU between
sessions), and then only the CPU time shows what the batch costs.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository: benchmarks/

from benchmarks.yardstick import Yardstick, build, check_rounds


def main() -> None:
    from benchmarks.backend import general_loop
    from uvms.controllers import GainWarning
    from uvms.simulation.closed_loop import resolve
    from uvms.sweeps import SweepSpec
    from uvms.sweeps.execute import run_chunk
    from uvms.sweeps.runner import run_sweep

    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--quick", action="store_true", help="fewer, shorter runs")
    parser.add_argument("--seeds", type=int, help="seeds per point and label (default 10)")
    parser.add_argument("--breakdown", action="store_true", help="also time the runs as one run_chunk call")
    parser.add_argument("--yardstick", help="folder of the C yardstick (default ../shared/yardstick)")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON only")
    parser.add_argument(
        "--scenario", choices=("paper", "spatial"), default="paper", help="the paper's sweep or a spatial one"
    )
    args = parser.parse_args()
    check_rounds(args.quick, args.seeds, "--seeds")
    if args.scenario == "spatial":
        spatial_sweep(args)
        return
    grid, seeds, duration = (
        ((0.2, 0.8), 4, 50.0) if args.quick else (tuple(np.linspace(0.2, 0.8, 7)), args.seeds or 10, 200.0)
    )
    warnings.simplefilter("ignore", GainWarning)
    spec = SweepSpec(grid={"uncertainty": grid}, seeds=seeds, duration=duration)
    steps = spec.n_runs * round(duration / 1e-3)
    threads = numba.get_num_threads()
    c = build(args.yardstick)
    yardstick = c if isinstance(c, Yardstick) else None
    c_us = yardstick.us_per_step(2) if yardstick is not None else float("inf")

    run_chunk(spec.to_dict(), 0, 2)  # compile or load the batch kernel
    t0 = time.perf_counter()
    c0 = time.process_time()
    run_sweep(spec)
    batch = time.perf_counter() - t0
    batch_cpu = time.process_time() - c0  # all threads: per-core efficiency, whatever the load
    if yardstick is not None:
        c_us = min(c_us, yardstick.us_per_step(1))
    chunk = None
    if args.breakdown:
        t0 = time.perf_counter()
        run_chunk(spec.to_dict(), 0, spec.n_runs)
        chunk = time.perf_counter() - t0

    # Baseline: the single-run kernel (the one loop) in a Python loop over the same runs.
    runs = []
    baseline_runs = min(spec.n_runs, 12)
    for r in range(baseline_runs):
        p, lab, j = spec.locate(r)
        scenario = spec.scenario_at(spec.points()[p])
        gains, obs = spec.gains_at(spec.points()[p], spec.labels[lab])
        seed = spec.run_seed(j)
        resolved = resolve(scenario, spec.labels[lab], seed=seed, gains=gains, observer_gains=obs)
        runs.append(general_loop(resolved)[0])
    runs[0]()  # compile or load the cache
    t0 = time.perf_counter()
    c0 = time.process_time()
    for once in runs:
        once()
    loop = (time.perf_counter() - t0) * spec.n_runs / baseline_runs  # the same number of runs
    loop_cpu = (time.process_time() - c0) * spec.n_runs / baseline_runs
    ideal = threads / c_us * 1e6 if yardstick is not None else None
    figures = {
        "run_steps_per_s": steps / batch,
        "ideal_run_steps_per_s": ideal,
        "ratio_to_ideal": steps / batch / ideal if ideal is not None else None,
        "c_us_per_step": c_us if yardstick is not None else None,
        "loop_run_steps_per_s": steps / loop,
        "cpu_us_per_run_step": batch_cpu / steps * 1e6,
        "loop_cpu_us_per_run_step": loop_cpu / steps * 1e6,
        "run_chunk_run_steps_per_s": steps / chunk if chunk is not None else None,
        "threads": threads,
        "runs": spec.n_runs,
        "steps_per_run": steps // spec.n_runs,
    }
    if args.json:
        print(json.dumps(figures))
        return
    print(f"{spec.n_runs} runs of {duration:g} s ({figures['steps_per_run']} steps each), {threads} threads:")
    print(f"  run_sweep (local backend):          {steps / batch:.3g} run-steps/s ({batch:.2f} s)")
    if chunk is not None:
        print(f"  one run_chunk (no chunking, store): {steps / chunk:.3g} run-steps/s ({chunk:.2f} s)")
    print(
        f"  single-run kernel in a Python loop: {steps / loop:.3g} run-steps/s "
        f"({loop:.2f} s, timed on {baseline_runs} runs)"
    )
    print(
        f"  CPU time per run-step: sweep {batch_cpu / steps * 1e6:.3f} µs (all threads), "
        f"single-run loop {loop_cpu / steps * 1e6:.3f} µs (per-core efficiency {loop_cpu / batch_cpu:.2f})"
    )
    if ideal is not None and yardstick is not None:
        print(f"  {threads} x C yardstick single run:       {ideal:.3g} run-steps/s ({c_us:.3f} µs/step)")
        print(f"  ratio {steps / batch / ideal:.2f} (target >= 0.7)")
    else:
        print(f"  {c}")


def spatial_sweep(args: argparse.Namespace) -> None:
    """The spatial case: the general batch's sweep beside ``run_general`` one run after another."""
    import os

    from uvms.controllers import GainWarning
    from uvms.simulation.general import run_general
    from uvms.sweeps import SweepSpec
    from uvms.sweeps.execute import run_chunk
    from uvms.sweeps.runner import run_sweep

    warnings.simplefilter("ignore", GainWarning)
    directions, seeds, duration = (4, 2, 5.0) if args.quick else (8, args.seeds or 8, 20.0)
    spec = SweepSpec(
        grid={"current_direction": tuple(np.linspace(0.0, 315.0, 8)[:directions])},
        labels=("nftsmc+do",),
        seeds=seeds,
        duration=duration,
        scenario="spatial",
    )
    scenario = spec.scenario_at(spec.points()[0])
    steps_per_run = scenario.control_samples() * scenario.steps_per_control()
    steps = spec.n_runs * steps_per_run
    threads = numba.get_num_threads()
    c = build(args.yardstick)
    yardstick = c if isinstance(c, Yardstick) else None
    c_us = yardstick.us_per_step(2) if yardstick is not None else float("inf")
    load_before = os.getloadavg()

    run_chunk(spec.to_dict(), 0, 2)  # compile or load the batch
    t0 = time.perf_counter()
    c0 = time.process_time()
    run_sweep(spec)
    batch = time.perf_counter() - t0
    batch_cpu = time.process_time() - c0

    # The single-run speed: run_general on some of the same runs, one after another, one core.
    k = min(spec.n_runs, 2 if args.quick else 8)
    points = spec.points()
    runs = []
    for i in range(k):  # the sweep's own runs i, resolved as its chunks resolve them
        p, lab, j = spec.locate(i)
        scenario_p = spec.scenario_at(points[p])
        runs.append(
            spec.loop.resolve(scenario_p, points[p], spec.labels[lab], spec.run_seed(j), spec.base_gains)
        )
    run_general(runs[0])  # compile or load the single-run kernel
    t0 = time.perf_counter()
    c0 = time.process_time()
    for run in runs:
        run_general(run)
    single = (time.perf_counter() - t0) * spec.n_runs / k
    single_cpu = (time.process_time() - c0) * spec.n_runs / k
    if yardstick is not None:
        c_us = min(c_us, yardstick.us_per_step(1))
    single_speed = steps / single
    figures = {
        "scenario": "spatial",
        "run_steps_per_s": steps / batch,
        "single_run_steps_per_s": single_speed,
        "target_run_steps_per_s": 0.8 * threads * single_speed,
        "ratio_to_cores_x_single": steps / batch / (threads * single_speed),
        "cpu_us_per_run_step": batch_cpu / steps * 1e6,
        "single_cpu_us_per_run_step": single_cpu / steps * 1e6,
        "per_core_efficiency": single_cpu / batch_cpu,
        "c_run_steps_per_s": 1e6 / c_us if yardstick is not None else None,
        "c_us_per_step": c_us if yardstick is not None else None,
        "threads": threads,
        "runs": spec.n_runs,
        "steps_per_run": steps_per_run,
        "load_before": load_before[0],
        "load_after": os.getloadavg()[0],
    }
    if args.json:
        print(json.dumps(figures))
        return
    print(
        f"spatial sweep: {spec.n_runs} runs of {duration:g} s ({steps_per_run} steps each), "
        f"{threads} threads (load {load_before[0]:.1f} before, {figures['load_after']:.1f} after):"
    )
    print(f"  run_sweep (general batch):     {steps / batch:.3g} run-steps/s ({batch:.2f} s)")
    print(
        f"  run_general one after another: {single_speed:.3g} run-steps/s "
        f"({single:.2f} s for as many runs, timed on {k})"
    )
    print(
        f"  ratio {figures['ratio_to_cores_x_single']:.2f} of {threads} x the single run (target >= 0.8); "
        f"CPU per run-step: sweep {figures['cpu_us_per_run_step']:.2f} µs (all threads), single "
        f"{figures['single_cpu_us_per_run_step']:.2f} µs "
        f"(per-core efficiency {figures['per_core_efficiency']:.2f})"
    )
    if yardstick is not None:
        print(f"  C yardstick (planar loop), one run: {1e6 / c_us:.3g} run-steps/s ({c_us:.3f} µs/step)")
    else:
        print(f"  {c}")


if __name__ == "__main__":
    main()
