"""Cost of the compiled closed loop, in µs per simulated step, beside the plain-C yardstick.

For each label, the one loop (the general kernel on ``paper-planar``) runs the paper's scenario
(zero-mean noise, 20 % uncertainty, seed 0). The paper's system (``nftsmc+do``, 200 s) is timed
in alternating rounds with the C yardstick of :mod:`benchmarks.yardstick` (the same closed loop
in plain C on the same frozen inputs), so that both see the same machine load; each figure is the
minimum over the rounds and the ratio is printed. Beside them, the very same kernel executed as
plain Python (``NUMBA_DISABLE_JIT=1``, in a subprocess, on a 0.2 s horizon) as the baseline.

Beside the planar figure, the spatial one: ``nftsmc+do`` on :func:`uvms.scenario.general`
(``bluerov2-heavy-alpha``, nv = 10, m = 3, 8 thrusters with allocation and lag, the observer, RK4
at 2 ms with control every 10 ms), in µs per RK4 step, min of the same rounds; and the same on
the pose task (m = 6, ``spatial_pose_us_per_step``), per step the run took.

``--json`` prints ``{"us_per_step": {label: value}, "c_us_per_step": ..., "ratio_to_c": ...,
"spatial_us_per_step": ..., "spatial_cpu_us_per_step": ...}`` (CPU time: ``*_cpu``). Targets:
``nftsmc+do`` at most 1.5x the C yardstick (goal 1.2x), and at most 2.5 µs per step; the spatial
step at most 15 µs.

``--processes N`` runs all of this in ``N`` fresh processes one after another and prints each
one's ratio to C beside their median, least and largest (``--json``: ``{"processes": [figures of
each], "ratio_to_c": {"median", "min", "max"}, ...}``). The same compiled code runs at another
speed in another process (where its code and data land; ``benchmarks/kernel_ab.py`` measures that
within one process), by more than the minimum over rounds can remove, so one process's ratio is
one draw: the median over processes is the figure to hold against the goal.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository: benchmarks/

from benchmarks.yardstick import Yardstick, build, check_rounds, fail

LABELS = ("csmc", "ntsmc", "nftsmc", "nftsmc+do")
PAPER = "nftsmc+do"


def kernel_timer(label: str, duration: float) -> Callable[[], tuple[float, float]]:
    """A function that runs the one loop on the paper's scenario once: wall-clock and CPU µs per step.

    The general kernel on ``paper-planar`` (:func:`benchmarks.backend.paper_planar_loop`, the
    backend ``compile_spec`` picks: the planar one), zero-mean noise, seed 0.
    """
    from benchmarks.backend import paper_planar_loop

    run, steps = paper_planar_loop(duration=duration, label=label)
    run()  # compile or load the cache

    def once() -> tuple[float, float]:
        t0 = time.perf_counter()
        c0 = time.thread_time()
        run()
        return (time.perf_counter() - t0) / steps * 1e6, (time.thread_time() - c0) / steps * 1e6

    return once


def spatial_timer(duration: float, task_dim: int = 3) -> Callable[[], tuple[float, float]]:
    """A function that runs the spatial kernel once (``nftsmc+do``, seed 0): wall-clock, CPU µs per step.

    The steps are those the run took (``t_end / dt``), so that a run that stops early is not
    charged for steps it did not take. The pose task runs without the joint disturbance, under
    which it winds the wrist and stops within 0.1 s (docs/spatial.md, "The reaching condition"), so
    that its figure is of a whole run.
    """
    from uvms.rng import seed_state
    from uvms.scenario import spatial
    from uvms.simulation import kernel as SK
    from uvms.simulation.general import kernel_tables, pack_general, resolve_general

    scenario = spatial(duration=duration, task_dim=task_dim)
    if task_dim == 6:
        scenario = scenario.replace(joint_disturbance=0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run = resolve_general(scenario, PAPER, seed=0)
        C, true, model = pack_general(run)
    sc = run.scenario
    log = np.zeros(sc.control_samples() // sc.controls_per_log() + 1, SK.LOG)
    out = np.zeros(1, SK.OUT)
    stop = np.zeros(1, np.int64)
    tables = kernel_tables(true, model)  # as every run passes them: one compilation of the kernel

    def once() -> tuple[float, float]:
        state = np.zeros(1, SK.WORK)
        t0 = time.perf_counter()
        c0 = time.process_time()
        SK.run(*tables, C, state, seed_state(0), log, out, C[0]["n_ctrl"], stop)
        cpu = time.process_time() - c0
        elapsed = time.perf_counter() - t0
        steps = max(1, round(float(out[0]["t_end"]) / sc.dt))
        return elapsed / steps * 1e6, cpu / steps * 1e6

    once()  # compile or load the cache
    return once


def kernel_us_per_step(label: str, duration: float, repeats: int) -> float:
    """Best µs per step of ``repeats`` kernel calls (the interpreted baseline uses it too)."""
    once = kernel_timer(label, duration)
    return min(once()[0] for _ in range(repeats))


def interpreted_us_per_step(label: str, duration: float) -> float:
    """The same kernel run by the Python interpreter, in a subprocess with Numba disabled."""
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    code = (
        "from benchmarks.closed_loop import kernel_us_per_step\n"
        f"print(kernel_us_per_step({label!r}, {duration!r}, 1))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], env=env, cwd=root, capture_output=True, text=True, check=True
    )
    return float(done.stdout.strip().splitlines()[-1])


def measure(labels: tuple[str, ...], duration: float, rounds: int, c: Yardstick | None) -> dict[str, float]:
    """Min over ``rounds`` alternating rounds: each label's kernel, the paper's at 200 s, then C.

    The paper's run, C and the spatial runs are timed in wall-clock and in CPU time (``*_cpu``): on a loaded
    machine the CPU time leaves out the time the process waited for a core.
    """
    timers = {label: kernel_timer(label, duration) for label in labels}
    paper = kernel_timer(PAPER, 200.0)
    spatial = spatial_timer(10.0 if duration < 200.0 else 60.0)
    pose = spatial_timer(10.0 if duration < 200.0 else 60.0, task_dim=6)
    names = (
        *labels,
        "paper",
        "paper_cpu",
        "c",
        "c_cpu",
        "spatial",
        "spatial_cpu",
        "spatial_pose",
        "spatial_pose_cpu",
    )
    best = {name: float("inf") for name in names}
    for _ in range(rounds):
        for name, timer in (("spatial", spatial), ("spatial_pose", pose)):
            wall, cpu = timer()
            best[name] = min(best[name], wall)
            best[f"{name}_cpu"] = min(best[f"{name}_cpu"], cpu)
        for label, once in timers.items():
            best[label] = min(best[label], once()[0])
        wall, cpu = paper()
        best["paper"] = min(best["paper"], wall)
        best["paper_cpu"] = min(best["paper_cpu"], cpu)
        if c is not None:
            wall, cpu = c.us_per_step_wall_cpu(1)
            best["c"] = min(best["c"], wall)
            best["c_cpu"] = min(best["c_cpu"], cpu)
    return best


ACROSS = ("ratio_to_c", "paper_200s_us_per_step", "c_us_per_step", "spatial_us_per_step")
"""The figures that ``--processes`` gathers from each process: the ratio, the two steps, the spatial step."""


def across(runs: list[dict[str, object]]) -> dict[str, dict[str, float]]:
    """Median, least and largest over processes of each of :data:`ACROSS` that every run has."""
    out: dict[str, dict[str, float]] = {}
    for name in ACROSS:
        values = [run.get(name) for run in runs]
        if not values or any(not isinstance(v, int | float) for v in values):
            continue
        numbers = np.array(values, dtype=np.float64)
        out[name] = {
            "median": float(np.median(numbers)),
            "min": float(numbers.min()),
            "max": float(numbers.max()),
        }
    return out


def in_processes(n: int, argv: list[str], as_json: bool) -> None:
    """Run the script with ``argv`` in ``n`` fresh processes in turn; their figures side by side."""
    forwarded = [a for a in argv if a != "--json"]
    runs: list[dict[str, object]] = []
    for i in range(n):
        done = subprocess.run(
            [sys.executable, __file__, *forwarded, "--processes", "1", "--json"],
            capture_output=True,
            text=True,
            check=False,
        )
        if done.returncode != 0:
            fail(f"process {i + 1} of {n} failed: {done.stderr.strip().splitlines()[-1:]}")
        runs.append(json.loads(done.stdout))
        if not as_json:
            run = runs[-1]
            ratio = run["ratio_to_c"]
            shown = "no C" if ratio is None else f"{ratio:.2f}x"
            print(
                f"  process {i + 1}: kernel {run['paper_200s_us_per_step']:.3f} µs/step, C "
                f"{run['c_us_per_step'] or float('nan'):.3f}, ratio {shown}; spatial "
                f"{run['spatial_us_per_step']:.3f} µs/step",
                flush=True,
            )
    summary = across(runs)
    if as_json:
        print(json.dumps({"processes": runs, **summary}))
        return
    for name, label in (("ratio_to_c", "ratio to C"), ("paper_200s_us_per_step", "kernel µs/step")):
        if name in summary:
            f = summary[name]
            print(
                f"{label} over {n} processes: median {f['median']:.3f}, "
                f"least {f['min']:.3f}, largest {f['max']:.3f}"
            )
    if "ratio_to_c" in summary:
        print("  (target <= 1.5x, goal 1.2x: the median's)")


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--quick", action="store_true", help="3 rounds, 20 s runs for the label table")
    parser.add_argument("--rounds", type=int, help="alternating rounds, min taken (default 7)")
    parser.add_argument("--label", action="append", help=f"label to time, repeatable: {', '.join(LABELS)}")
    parser.add_argument("--yardstick", help="folder of the C yardstick (default ../shared/yardstick)")
    parser.add_argument("--no-interpreted", action="store_true", help="skip the interpreted baseline")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON only")
    parser.add_argument(
        "--processes", type=int, default=1, help="run in N fresh processes and give the median (default 1)"
    )
    args = parser.parse_args()
    check_rounds(args.quick, args.rounds)
    if args.processes < 1:
        fail(f"--processes {args.processes}: must be 1 or more")
    labels = tuple(args.label or LABELS)
    unknown = [label for label in labels if label not in LABELS]
    if unknown:
        fail(f"unknown label {unknown[0]!r}; allowed: {', '.join(LABELS)}")
    duration, rounds = (20.0, 3) if args.quick else (200.0, args.rounds or 7)
    if args.processes > 1:
        argv = sys.argv[1:]
        keep = [
            a for i, a in enumerate(argv) if a != "--processes" and (i == 0 or argv[i - 1] != "--processes")
        ]
        in_processes(args.processes, [a for a in keep if not a.startswith("--processes=")], args.json)
        return

    c = build(args.yardstick)
    yardstick = c if isinstance(c, Yardstick) else None
    best = measure(labels, duration, rounds, yardstick)
    interpreted = None if args.no_interpreted else interpreted_us_per_step(PAPER, 0.2)
    c_us = best["c"] if yardstick is not None else None
    ratio = best["paper"] / c_us if c_us is not None else None
    if args.json:
        figures = {
            "us_per_step": {label: best[label] for label in labels},
            "paper_200s_us_per_step": best["paper"],
            "c_us_per_step": c_us,
            "ratio_to_c": ratio,
            "paper_200s_cpu_us_per_step": best["paper_cpu"],
            "c_cpu_us_per_step": best["c_cpu"] if yardstick is not None else None,
            "c_compiler": yardstick.compiler if yardstick is not None else None,
            "rounds": rounds,
            "interpreted_us_per_step": {PAPER: interpreted},
            "spatial_us_per_step": best["spatial"],
            "spatial_pose_us_per_step": best["spatial_pose"],
            "spatial_cpu_us_per_step": best["spatial_cpu"],
            "spatial_pose_cpu_us_per_step": best["spatial_pose_cpu"],
        }
        print(json.dumps(figures))
        return
    print(f"closed loop, {duration:g} s runs at 1 ms (RK4, control every step), min of {rounds} rounds:")
    for label in labels:
        us = best[label]
        print(f"  {label:10s} {us:7.3f} µs/step  ({us * 200_000 / 1e6:5.2f} s per 200 s run)")
    print(f"the paper's system ({PAPER}, zero-mean noise, 200 s), alternating with C, min of {rounds}:")
    print(f"  Numba kernel  {best['paper']:7.3f} µs/step  (CPU time {best['paper_cpu']:.3f})")
    if yardstick is not None and c_us is not None and ratio is not None:
        print(f"  C yardstick   {c_us:7.3f} µs/step  (CPU time {best['c_cpu']:.3f}; {yardstick.compiler})")
        cpu_ratio = best["paper_cpu"] / best["c_cpu"]
        print(f"  ratio         {ratio:7.2f}x  (CPU time {cpu_ratio:.2f}x; target <= 1.5x, goal 1.2x)")
    else:
        print(f"  {c}")
    print(
        f"the spatial scenario ({PAPER}, bluerov2-heavy-alpha: nv = 10, m = 3, 8 thrusters, RK4 at 2 ms):\n"
        f"  Numba kernel  {best['spatial']:7.3f} µs/step  (CPU {best['spatial_cpu']:.3f}; target <= 15)\n"
        f"  pose, m = 6   {best['spatial_pose']:7.3f} µs/step  (CPU {best['spatial_pose_cpu']:.3f};"
        " joint_disturbance = 0; no target)"
    )
    if interpreted is not None:
        print(
            f"  {PAPER} interpreted (same kernel, NUMBA_DISABLE_JIT=1): {interpreted:8.1f} µs/step "
            f"({interpreted / best['paper']:.0f}x the compiled cost)"
        )


if __name__ == "__main__":
    main()
