"""Cost of one forward-dynamics evaluation of the model, compiled and from Python.

Prints, from one run on this machine:

- ns per ``forward_dynamics_into`` call inside a compiled loop (the closed loop's inner cost), with
  the cost of the same loop doing only the state update subtracted (measured in the same run);
- µs per ``PlanarUVMS.forward_dynamics`` call from Python (input checks and dispatch included);
- the same compiled function run as plain Python (``NUMBA_DISABLE_JIT=1``, in a subprocess), as
  the baseline that compilation is measured against.

``--quick`` runs fewer calls; ``--json`` prints the figures as one JSON object.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np

from uvms import PlanarUVMS, UVMSParams
from uvms._jit import jit
from uvms.model.dynamics import forward_dynamics_into

Q0 = np.array([-3.507, -0.707, 0.1, np.pi / 4, -np.pi / 4])
DQ0 = np.array([0.1, -0.2, 0.3, 0.4, -0.5])


@jit
def _loop(P, q, dq, tau, tau_ext, n, call):  # type: ignore[no-untyped-def]
    ddq = np.empty(5)
    M = np.empty((5, 5))
    h = np.empty(5)
    d = np.empty(5)
    acc = 0.0
    for k in range(n):
        q[2] = 1e-7 * k  # a new state each call, so that nothing is hoisted out of the loop
        if call:
            forward_dynamics_into(P, q, dq, tau, 0.1, 0.2, tau_ext, ddq, M, h, d)
            acc += ddq[0]
        else:
            acc += q[2]
    return acc


def compiled_ns_per_call(n: int, repeats: int) -> float:
    P = PlanarUVMS(UVMSParams.default()).packed
    tau = np.array([1.0, 2.0, 0.3, 0.1, -0.1])
    ext = np.zeros(5)
    _loop(P, Q0.copy(), DQ0.copy(), tau, ext, 10, True)
    _loop(P, Q0.copy(), DQ0.copy(), tau, ext, 10, False)
    best_call = best_empty = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        _loop(P, Q0.copy(), DQ0.copy(), tau, ext, n, True)
        best_call = min(best_call, time.perf_counter() - t0)
        t0 = time.perf_counter()
        _loop(P, Q0.copy(), DQ0.copy(), tau, ext, n, False)
        best_empty = min(best_empty, time.perf_counter() - t0)
    return (best_call - best_empty) / n * 1e9


def python_us_per_call(n: int) -> float:
    model = PlanarUVMS()
    tau = np.array([1.0, 2.0, 0.3, 0.1, -0.1])
    model.forward_dynamics(Q0, DQ0, tau, current=(0.1, 0.2))
    t0 = time.perf_counter()
    for _ in range(n):
        model.forward_dynamics(Q0, DQ0, tau, current=(0.1, 0.2))
    return (time.perf_counter() - t0) / n * 1e6


def interpreted_us_per_call(n: int) -> float:
    """The same compiled function executed by the Python interpreter (Numba disabled)."""
    code = (
        "import time, numpy as np\n"
        "from benchmarks.model import Q0, DQ0\n"
        "from uvms import PlanarUVMS\n"
        "from uvms.model.dynamics import forward_dynamics_into\n"
        "P = PlanarUVMS().packed; tau = np.array([1.0, 2.0, 0.3, 0.1, -0.1]); ext = np.zeros(5)\n"
        "ddq = np.empty(5); M = np.empty((5, 5)); h = np.empty(5); d = np.empty(5)\n"
        f"t0 = time.perf_counter()\nfor _ in range({n}):\n"
        "    forward_dynamics_into(P, Q0, DQ0, tau, 0.1, 0.2, ext, ddq, M, h, d)\n"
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
    parser.add_argument("--quick", action="store_true", help="fewer calls (a few seconds in all)")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = parser.parse_args()
    n, repeats, n_py = (200_000, 3, 2_000) if args.quick else (2_000_000, 7, 20_000)
    figures = {
        "forward_dynamics_compiled_ns": compiled_ns_per_call(n, repeats),
        "forward_dynamics_python_call_us": python_us_per_call(n_py),
        "forward_dynamics_interpreted_us": interpreted_us_per_call(max(n_py // 20, 100)),
        "drag_points": UVMSParams.default().water.drag_points,
    }
    if args.json:
        print(json.dumps(figures))
        return
    ns = figures["forward_dynamics_compiled_ns"]
    print(f"forward dynamics, compiled, inside a compiled loop: {ns:8.1f} ns per call (target <= 500 ns)")
    py_us = figures["forward_dynamics_python_call_us"]
    print(f"forward dynamics, PlanarUVMS method from Python:     {py_us:8.2f} µs per call")
    interp = figures["forward_dynamics_interpreted_us"]
    print(
        f"forward dynamics, same function interpreted:         {interp:8.1f} µs per call "
        f"({interp * 1e3 / ns:.0f}x the compiled cost)"
    )
    points = figures["drag_points"]
    drag = "exact closed-form integral" if points == 0 else f"midpoint rule, {points} points per link"
    print(f"(default link drag: {drag})")


if __name__ == "__main__":
    main()
