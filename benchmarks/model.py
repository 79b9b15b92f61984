"""Cost of one forward-dynamics evaluation of the model, compiled and from Python, beside C.

Prints, from one run on this machine:

- ns per forward dynamics inside a compiled loop, inlined as in the kernel's RK4 (the closed loop's
  inner cost: the kinematics of the state, the terms, the Cholesky factor and the solve), with the
  cost of the same loop doing only the state update subtracted (measured in the same run);
- the same in the plain-C yardstick (:mod:`benchmarks.yardstick`), timed in alternating rounds
  with the compiled loop (min of each), and the ratio;
- µs per ``PlanarUVMS.forward_dynamics`` call from Python (input checks and dispatch included);
- the same compiled function run as plain Python (``NUMBA_DISABLE_JIT=1``, in a subprocess), as
  the baseline that compilation is measured against.

``--quick`` runs fewer calls and 5 rounds; ``--json`` prints the figures as one JSON object,
``{"forward_dynamics_ns": {"paper-planar": ns}, ...}``. Target: at most 1.5x the C yardstick.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository: benchmarks/

from benchmarks.yardstick import Yardstick, build, check_rounds
from uvms import PlanarUVMS, UVMSParams
from uvms._jit import jit
from uvms.model.dynamics import forward_dynamics_inline
from uvms.model.kinematics import frames_of
from uvms.model.plant import plant

PRESET = "paper-planar"
Q0 = np.array([-3.507, -0.707, 0.1, np.pi / 4, -np.pi / 4])
DQ0 = np.array([0.1, -0.2, 0.3, 0.4, -0.5])
TAU = np.array([1.0, 2.0, 0.3, 0.1, -0.1])


@jit
def _loop(P, q0, dq0, tau0, n, call):  # type: ignore[no-untyped-def]
    p = plant(P)
    dq = (dq0[0], dq0[1], dq0[2], dq0[3], dq0[4])
    tau = (tau0[0], tau0[1], tau0[2], tau0[3], tau0[4])
    ext = (0.0, 0.0, 0.0, 0.0, 0.0)
    acc = 0.0
    for k in range(n):
        q = (q0[0], q0[1], 1e-7 * k, q0[3], q0[4])  # a new state each call: nothing is hoisted
        if call:
            _, ddq = forward_dynamics_inline(p, frames_of(p, q), dq, tau, 0.1, 0.2, ext)
            acc += ddq[0]
        else:
            acc += q[2]
    return acc


def compiled_ns_once(n: int) -> float:
    """One timed loop of ``n`` calls minus one of ``n`` empty iterations, per call [ns]."""
    P = PlanarUVMS(UVMSParams.default()).packed
    t0 = time.perf_counter()
    _loop(P, Q0, DQ0, TAU, n, True)
    call = time.perf_counter() - t0
    t0 = time.perf_counter()
    _loop(P, Q0, DQ0, TAU, n, False)
    empty = time.perf_counter() - t0
    return (call - empty) / n * 1e9


def measure(n: int, rounds: int, c: Yardstick | None) -> tuple[float, float | None]:
    """Min over ``rounds`` alternating rounds of the compiled loop and the C loop [ns per call]."""
    P = PlanarUVMS(UVMSParams.default()).packed
    _loop(P, Q0, DQ0, TAU, 10, True)  # compile or load the cache
    _loop(P, Q0, DQ0, TAU, 10, False)
    best = best_c = float("inf")
    for _ in range(rounds):
        best = min(best, compiled_ns_once(n))
        if c is not None:
            best_c = min(best_c, c.fd_ns(n, 1))
    return best, (best_c if c is not None else None)


def python_us_per_call(n: int) -> float:
    model = PlanarUVMS()
    model.forward_dynamics(Q0, DQ0, TAU, current=(0.1, 0.2))
    t0 = time.perf_counter()
    for _ in range(n):
        model.forward_dynamics(Q0, DQ0, TAU, current=(0.1, 0.2))
    return (time.perf_counter() - t0) / n * 1e6


def interpreted_us_per_call(n: int) -> float:
    """The same compiled function executed by the Python interpreter (Numba disabled)."""
    code = (
        "import time, numpy as np\n"
        "from benchmarks.model import Q0, DQ0, TAU\n"
        "from uvms import PlanarUVMS\n"
        "from uvms.model.dynamics import forward_dynamics_of\n"
        "from uvms.model.kinematics import frames_of\n"
        "from uvms.model.plant import plant, vec5\n"
        "p = plant(PlanarUVMS().packed); q = vec5(Q0); dq = vec5(DQ0); tau = vec5(TAU); ext = (0.0,) * 5\n"
        f"t0 = time.perf_counter()\nfor _ in range({n}):\n"
        "    forward_dynamics_of(p, frames_of(p, q), dq, tau, 0.1, 0.2, ext)\n"
        f"print((time.perf_counter() - t0) / {n} * 1e6)\n"
    )
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, cwd=root, capture_output=True, text=True, check=True
    )
    return float(out.stdout.strip())


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--quick", action="store_true", help="fewer calls and 5 rounds (a few seconds)")
    parser.add_argument("--rounds", type=int, help="alternating rounds, min taken (default 7)")
    parser.add_argument("--yardstick", help="folder of the C yardstick (default ../shared/yardstick)")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = parser.parse_args()
    check_rounds(args.quick, args.rounds)
    n, rounds, n_py = (500_000, 5, 2_000) if args.quick else (2_000_000, args.rounds or 7, 20_000)
    c = build(args.yardstick)
    yardstick = c if isinstance(c, Yardstick) else None
    ns, c_ns = measure(n, rounds, yardstick)
    figures = {
        "forward_dynamics_ns": {PRESET: ns},
        "c_forward_dynamics_ns": c_ns,
        "ratio_to_c": ns / c_ns if c_ns is not None else None,
        "c_compiler": yardstick.compiler if yardstick is not None else None,
        "rounds": rounds,
        "forward_dynamics_python_call_us": python_us_per_call(n_py),
        "forward_dynamics_interpreted_us": interpreted_us_per_call(max(n_py // 20, 100)),
        "drag_points": UVMSParams.default().water.drag_points,
    }
    if args.json:
        print(json.dumps(figures))
        return
    print(f"forward dynamics ({PRESET}), min of {rounds} alternating rounds of {n} calls:")
    print(f"  compiled, inside a compiled loop: {ns:8.1f} ns per call (target <= 500 ns)")
    if c_ns is not None and yardstick is not None:
        print(f"  C yardstick, same loop:           {c_ns:8.1f} ns per call ({yardstick.compiler})")
        print(f"  ratio                             {ns / c_ns:8.2f}x (target <= 1.5x)")
    else:
        print(f"  {c}")
    py_us = figures["forward_dynamics_python_call_us"]
    print(f"  PlanarUVMS method from Python:    {py_us:8.2f} µs per call")
    interp = figures["forward_dynamics_interpreted_us"]
    print(
        f"  same function interpreted:        {interp:8.1f} µs per call ({interp * 1e3 / ns:.0f}x compiled)"
    )
    points = figures["drag_points"]
    drag = "exact closed-form integral" if points == 0 else f"midpoint rule, {points} points per link"
    print(f"(default link drag: {drag})")


if __name__ == "__main__":
    main()
