"""The paper's plant through the general closed loop: the planar backend against the general core.

Three figures on ``paper-planar`` (nv = 5), each the minimum over alternating rounds:

1. one RK4 step of the general kernel (:func:`uvms.simulation.kernel.rk4_step`, in a
   compiled loop) with the planar backend (the paper's closed forms,
   :mod:`uvms.model.multibody.backend`: its fast path on values), the general step on the same
   backend (:func:`~uvms.simulation.kernel.rk4_general`: arrays, a call per stage, as
   before the fast path), with the general core (the ABA), and the planar kernel's own step
   (:func:`uvms.simulation.rk4.rk4_of`), in µs per step;
2. the general kernel's closed-loop step (:func:`uvms.simulation.kernel.run`,
   ``nftsmc+do``) on ``paper-planar`` with direct actuation, both backends, in µs per step;
3. the plain-C yardstick of the paper's closed loop (:mod:`benchmarks.yardstick`) in the same
   rounds, and the ratio of figure 2 (planar backend) to it: issue 20 asks for at most 1.2×.

The closed loop is the paper's scenario (:func:`paper_scenario`: its path and null-space
command, zero-mean noise, 20 % uncertainty, seed 0) mapped onto the general kernel
(:func:`general_loop`, by :func:`uvms.simulation.one_loop.general_run_of`).

``--json`` prints the figures as JSON. ``--quick``: 3 rounds of 20 s runs (default 5 of 200 s).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository: benchmarks/

from benchmarks.yardstick import Yardstick, build, check_rounds
from uvms._jit import jit
from uvms.model.kinematics import frames_of
from uvms.model.plant import plant, vec5
from uvms.simulation import kernel as SK
from uvms.simulation.rk4 import rk4_of

PAPER = "nftsmc+do"


def paper_scenario(duration: float, noise: str = "zero-mean") -> Any:
    """The paper's scenario (:func:`uvms.scenario.paper`): its path, null-space command and noise."""
    from uvms.scenario import planar_paper

    return planar_paper(noise=noise, duration=duration)


def general_loop(
    planar_run: Any, backend: str = "auto", kernel: Any = SK
) -> tuple[Callable[[], tuple[int, Any, Any]], int]:
    """A function that runs the planar stack's resolved run through the general kernel, and its steps.

    ``planar_run`` is a :class:`uvms.simulation.closed_loop.RunSpec` (``resolve(scenario, label,
    seed=...)``), mapped by :func:`uvms.simulation.one_loop.general_run_of` (which refuses what has
    no general counterpart) and packed by :func:`uvms.simulation.general.pack_general`; ``backend``
    is :func:`~uvms.model.multibody.tables.compile_spec`'s, for both models. The function returns
    ``(status, out, log)``: the kernel's status, its :data:`~uvms.simulation.kernel.OUT`
    record and its log rows. ``kernel``: the kernel's module (a copy of it, ``benchmarks/kernel_ab.py``).
    """
    from uvms.rng import seed_state
    from uvms.simulation.general import kernel_tables, pack_general
    from uvms.simulation.one_loop import general_run_of

    C, true, model = pack_general(general_run_of(planar_run), backend)
    c = C[0]
    n_ctrl = int(c["n_ctrl"])
    n_rows = n_ctrl // int(c["log_every"]) + 1
    tables = kernel_tables(true, model)  # as every run passes them: one compilation of the kernel
    _, noise = np.random.SeedSequence(planar_run.seed).spawn(2)  # the planar stack's noise stream

    def once() -> tuple[int, Any, Any]:
        log = np.zeros(n_rows, kernel.LOG)
        out = np.zeros(1, kernel.OUT)
        status = kernel.run(
            *tables,
            C,
            np.zeros(1, kernel.WORK),
            seed_state(noise),
            log,
            out,
            C[0]["n_ctrl"],
            np.zeros(1, np.int64),
        )
        return int(status), out[0], log[: int(out[0]["rows"])]

    return once, n_ctrl


def paper_planar_loop(
    backend: str = "auto",
    duration: float = 20.0,
    label: str = PAPER,
    seed: int = 0,
    noise: str = "zero-mean",
    kernel: Any = SK,
) -> tuple[Callable[[], tuple[int, Any, Any]], int]:
    """:func:`general_loop` of :func:`paper_scenario` for ``label`` and ``seed``, on ``kernel``."""
    from uvms.simulation.closed_loop import resolve

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run = resolve(paper_scenario(duration, noise), label, seed=seed)
    return general_loop(run, backend, kernel)


def rk4_timers(n: int) -> dict[str, Callable[[], float]]:
    """Functions that run ``n`` RK4 steps of paper-planar in compiled code: µs per step, by way.

    ``planar`` and ``core``: the general kernel's :func:`~uvms.simulation.kernel.rk4_step`
    on each backend; ``planar_general``: :func:`~uvms.simulation.kernel.rk4_general` on
    the planar backend (the step without its fast path); ``rk4_of``: the planar kernel's step. The
    same start, input and current.
    """
    from uvms.model.multibody.tables import compile_spec, work_array
    from uvms.model.plant import pack
    from uvms.models import preset
    from uvms.params import UVMSParams
    from uvms.scenario import planar_paper

    sc = planar_paper()
    q0, v0 = sc.initial_state()
    tau = np.array([5.0, -3.0, 1.0, 0.5, -0.2])
    tau_ext = np.array(sc.disturbance, dtype=np.float64)
    current = np.array([*sc.current, 0.0])
    timers: dict[str, Callable[[], float]] = {}
    for name, backend, general in (("planar", "planar", False), ("planar_general", "planar", True),
                                   ("core", "core", False)):  # fmt: skip
        t = compile_spec(preset("paper-planar"), backend)
        tip = t.frame_index["end_effector"]
        args = (t.info, t.bodies, t.frames, work_array(t))

        def once(args: tuple[Any, ...] = args, tip: int = tip, general: bool = general) -> float:
            q, v = q0.copy(), v0.copy()
            t0 = time.perf_counter()
            _general_steps(*args, q, v, tau, tau_ext, current, sc.dt, n, tip, general)
            return (time.perf_counter() - t0) / n * 1e6

        timers[name] = once
    P = pack(UVMSParams.default())

    def planar_kernel() -> float:
        t0 = time.perf_counter()
        _planar_steps(P, q0, v0, tau, tau_ext, current[0], current[1], sc.dt, n)
        return (time.perf_counter() - t0) / n * 1e6

    timers["rk4_of"] = planar_kernel
    for once in timers.values():
        once()  # compile or load the cache
    return timers


@jit
def _general_steps(info, bodies, frames, work, q, v, tau, tau_ext, current, dt, n, f, general):  # type: ignore[no-untyped-def]
    """``n`` steps of the general kernel's RK4 step from ``(q, v)`` (advanced in place).

    ``general``: :func:`~uvms.simulation.kernel.rk4_general` instead of ``rk4_step``.
    """
    nq = q.shape[0]
    nv = v.shape[0]
    qn = np.empty(nq)
    vn = np.empty(nv)
    S = np.empty((SK.STEP_ROWS, max(nq, nv, 6)))
    M = np.empty((6, 6))
    R = np.empty((3, 3))
    p = np.empty(3)
    for _ in range(n):
        if general:
            SK.rk4_general(info, bodies, frames, work, q, v, tau, tau_ext, current, dt, qn, vn, S, M, f, R, p)
        else:
            SK.rk4_step(info, bodies, frames, work, q, v, tau, tau_ext, current, dt, qn, vn, S, M, f, R, p)
        q[:] = qn
        v[:] = vn
    return p[0]


@jit
def _planar_steps(P, q, dq, tau, tau_ext, vcx, vcy, dt, n):  # type: ignore[no-untyped-def]
    """``n`` steps of the planar kernel's RK4 step (values in registers, as in its time loop)."""
    p = plant(P)
    qv = vec5(q)
    dv = vec5(dq)
    tv = vec5(tau)
    te = vec5(tau_ext)
    for _ in range(n):
        _, qv, dv, _ = rk4_of(p, qv, dv, frames_of(p, qv), tv, vcx, vcy, te, dt)
    return qv[0]


def measure(duration: float, rounds: int, c: Yardstick | None) -> dict[str, float]:
    """Min over ``rounds`` alternating rounds of every figure (µs per step)."""
    rk4 = rk4_timers(20_000)
    loops = {}
    for backend in ("planar", "core"):
        once, steps = paper_planar_loop(backend, duration)
        once()  # compile or load the cache

        def timed(once: Callable[[], tuple[int, Any, Any]] = once, steps: int = steps) -> float:
            t0 = time.perf_counter()
            once()
            return (time.perf_counter() - t0) / steps * 1e6

        loops[f"loop_{backend}"] = timed
    best = {name: float("inf") for name in (*rk4, *loops, "c")}
    for _ in range(rounds):
        for name, f in (*rk4.items(), *loops.items()):
            best[name] = min(best[name], f())
        if c is not None:
            best["c"] = min(best["c"], c.us_per_step(1))
    return best


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--quick", action="store_true", help="3 rounds of 20 s runs")
    parser.add_argument("--rounds", type=int, help="alternating rounds, min taken (default 5)")
    parser.add_argument("--yardstick", help="folder of the C yardstick (default ../shared/yardstick)")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON only")
    args = parser.parse_args()
    check_rounds(args.quick, args.rounds)
    duration, rounds = (20.0, 3) if args.quick else (200.0, args.rounds or 5)
    built = build(args.yardstick)
    c = built if isinstance(built, Yardstick) else None
    best = measure(duration, rounds, c)
    c_us = best["c"] if c is not None else None
    ratio = best["loop_planar"] / c_us if c_us is not None else None
    if args.json:
        print(json.dumps({**best, "c": c_us, "ratio_to_c": ratio, "rounds": rounds, "duration": duration}))
        return
    print(f"paper-planar, RK4 at 1 ms, min of {rounds} rounds (µs per step):")
    print(f"  RK4 step, general kernel, planar backend  {best['planar']:7.3f}")
    print(f"    the same without its fast path           {best['planar_general']:7.3f}")
    print(f"  RK4 step, general kernel, general core    {best['core']:7.3f}")
    print(f"  RK4 step, planar kernel (rk4_of)          {best['rk4_of']:7.3f}")
    print(f"closed loop ({PAPER}, {duration:g} s, control every step), general kernel:")
    print(f"  planar backend  {best['loop_planar']:7.3f}")
    print(f"  general core    {best['loop_core']:7.3f}")
    if c is not None and c_us is not None and ratio is not None:
        print(f"  C yardstick     {c_us:7.3f}  ({c.compiler}; the paper's loop, 200 s)")
        print(f"  ratio           {ratio:7.2f}x  (planar backend / C; issue 20: at most 1.2x)")
    else:
        print(f"  {built}")


if __name__ == "__main__":
    main()
