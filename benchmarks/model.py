"""Cost of one forward-dynamics evaluation of every model, compiled and from Python, beside C and Pinocchio.

Prints, from one run on this machine:

- the paper's planar kernel (what ``PlanarUVMS`` and the paper's closed loop run): ns per forward
  dynamics inside a compiled loop, inlined as in the kernel's RK4 (the kinematics of the state, the
  terms, the Cholesky factor and the solve), with the cost of the same loop doing only the state
  update subtracted (measured in the same run); the same in the plain-C yardstick
  (:mod:`benchmarks.yardstick`), timed in alternating rounds with the compiled loop (min of each),
  and the ratio; µs per ``PlanarUVMS.forward_dynamics`` call from Python; the same compiled function
  run as plain Python (``NUMBA_DISABLE_JIT=1``, in a subprocess);
- the general multibody core on every preset: ns per forward dynamics inside a compiled loop by
  CRBA + Cholesky (``algorithms.forward_dynamics``) and by the ABA
  (``algorithms.forward_dynamics_aba``), min over alternating rounds, the loop's own cost
  subtracted; beside it µs per Pinocchio ``aba`` and ``computeAllTerms`` call from Python on the
  same rigid model (the water's terms off: Pinocchio has none), when Pinocchio is installed.

``--quick`` runs fewer calls and 5 rounds; ``--sweep`` compares CRBA + Cholesky with the ABA on a
free vehicle with 0-6 arm joints (nv = 6..12). ``--json`` prints the figures as one JSON object:
``{"forward_dynamics_ns": {preset: ns, ...}, ...}`` with, for each preset, the fastest compiled
forward dynamics that uvms runs for it (``paper-planar``: the planar kernel; the others: the
faster of the core's two), ``core_forward_dynamics_ns`` ``{preset: {"crba": ns, "aba": ns}}``
(``paper-planar`` through the core too) and ``pinocchio_us`` ``{preset: {"aba": µs,
"computeAllTerms": µs}}``. Targets: the planar kernel at most 1.5x the C yardstick;
``bluerov2-heavy-alpha`` (nv = 10) at most 3 µs.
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
from uvms.model.multibody import Multibody
from uvms.model.multibody import algorithms as A
from uvms.model.plant import plant
from uvms.models import PRESETS, Base, Body, Cylinder, Inertia, Joint, ModelSpec, Water, preset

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


# --- the general multibody core ------------------------------------------------------------------


def vehicle_with_arm(joints: int = 4) -> ModelSpec:
    """A BlueROV2-Heavy-sized vehicle (von Benzon et al. 2022) carrying an arm of cylinders."""
    vehicle = Body(
        name="vehicle",
        mass=13.5,
        inertia=Inertia(ixx=0.26, iyy=0.23, izz=0.37),
        added_mass=(6.36, 7.12, 18.68, 0.189, 0.135, 0.222),
        linear_damping=(13.7, 0.0, 33.0, 0.0, 0.8, 0.0),
        quadratic_damping=(141.0, 217.0, 190.0, 1.19, 0.47, 1.5),
        volume=0.0134,
        cob=(0.0, 0.0, -0.01),
    )
    bodies = [vehicle]
    axes = [
        ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0), (0.0, 1.0, 0.0), (1.0, 0.0, 0.0))[k % 4] for k in range(joints)
    ]
    parent, xyz = "vehicle", (0.2, 0.0, 0.1)
    for k, axis in enumerate(axes, start=1):
        length, d = 0.15, 0.04
        m_a = 1000.0 * np.pi * d * d / 4 * length
        bodies.append(
            Body(
                name=f"link{k}",
                parent=parent,
                joint=Joint(type="revolute", axis=axis, xyz=xyz, friction=0.5),
                mass=0.3,
                com=(0.5 * length, 0.0, 0.0),
                inertia=Inertia(ixx=1e-4, iyy=6e-4, izz=6e-4),
                added_mass=(0.1 * m_a, m_a, m_a, 0.0, m_a * length**2 / 12, m_a * length**2 / 12),
                volume=0.0002,
                cob=(0.5 * length, 0.0, 0.0),
                cylinder=Cylinder(length=length, diameter=d, cd=1.2),
            )
        )
        parent, xyz = f"link{k}", (length, 0.0, 0.0)
    return ModelSpec(
        name=f"vehicle-{joints}dof-arm",
        base=Base(body="vehicle", joint="free"),
        bodies=tuple(bodies),
        water=Water(drag_points=4),
    )


@jit
def _core_loop(info, bodies, work, q, v, tau, tau_ext, current, n, call):  # type: ignore[no-untyped-def]
    nv = v.shape[0]
    vdot = np.empty(nv)
    M = np.empty((max(nv, 6), max(nv, 6)))
    acc = 0.0
    for k in range(n):
        if call == 1:
            A.forward_dynamics(info, bodies, work, q, v, tau, tau_ext, current, vdot, M)
        elif call == 2:
            A.forward_dynamics_aba(info, bodies, work, q, v, tau, tau_ext, current, vdot, M)
        else:
            for i in range(nv):
                vdot[i] = 1e-9 * k
        acc += vdot[0]
        v[0] += 1e-12 * vdot[nv - 1]
    return acc


def core_ns(mb: Multibody, n: int, rounds: int = 7) -> tuple[float, float]:
    """Ns per forward dynamics by CRBA + Cholesky and by ABA: min over alternating rounds."""
    rng = np.random.default_rng(0)
    q = mb.neutral()
    joints = mb.nv - {"free": 6, "planar": 3, "fixed": 0}[mb.base]
    q[mb.nq - joints :] = rng.uniform(-1.0, 1.0, joints)
    v = rng.uniform(-0.5, 0.5, mb.nv)
    tau = rng.uniform(-5, 5, mb.nv)
    zero = np.zeros(mb.nv)
    current = np.array([0.2, -0.1, 0.0])
    t = mb.tables
    args = (t.info, t.bodies, mb._work, q, v, tau, zero, current)
    best = [np.inf, np.inf, np.inf]
    for call in (0, 1, 2):
        _core_loop(*args, 10, call)
    for _ in range(rounds):
        for call in (0, 1, 2):
            t0 = time.perf_counter()
            _core_loop(*args, n, call)
            best[call] = min(best[call], time.perf_counter() - t0)
    return (best[1] - best[0]) / n * 1e9, (best[2] - best[0]) / n * 1e9


def pinocchio_us(spec: ModelSpec, n: int) -> dict[str, float] | None:
    """µs per Pinocchio ``aba`` and ``computeAllTerms`` call from Python, on ``spec``'s rigid model."""
    try:
        import pinocchio as pin
        from tests.model.multibody_helpers import pin_model, to_pin_q
    except ImportError:
        return None
    model, _, _ = pin_model(spec.rigid_body_only())
    data = model.createData()
    mb = Multibody(spec)
    q = to_pin_q(spec, mb.neutral())
    v = np.full(mb.nv, 0.1)
    tau = np.ones(mb.nv)
    out = {}
    for name, call in (
        ("aba", lambda: pin.aba(model, data, q, v, tau)),
        ("computeAllTerms", lambda: pin.computeAllTerms(model, data, q, v)),
    ):
        call()
        t0 = time.perf_counter()
        for _ in range(n):
            call()
        out[name] = (time.perf_counter() - t0) / n * 1e6
    return out


def core_figures(
    n: int, rounds: int, quiet: bool
) -> tuple[dict[str, dict[str, float]], dict[str, dict[str, float]]]:
    """The core's ns per forward dynamics and Pinocchio's µs per call, for every preset."""
    core: dict[str, dict[str, float]] = {}
    pin_figures: dict[str, dict[str, float]] = {}
    for name in PRESETS:
        spec = preset(name)
        mb = Multibody(spec)
        crba_ns, aba_ns = core_ns(mb, n, rounds)
        core[name] = {"crba": crba_ns, "aba": aba_ns}
        figures = pinocchio_us(spec, max(2000, n // 20))
        if figures is not None:
            pin_figures[name] = figures
        if not quiet:
            line = f"  {name:22s} nv = {mb.nv:2d}  CRBA + Cholesky {crba_ns:6.0f} ns, ABA {aba_ns:6.0f} ns"
            if figures is not None:
                aba_us, terms_us = figures["aba"], figures["computeAllTerms"]
                line += f"   Pinocchio from Python: aba {aba_us:.2f} µs, computeAllTerms {terms_us:.2f} µs"
            print(line)
    if not quiet:
        print("  (target: bluerov2-heavy-alpha, nv = 10, at most 3000 ns)")
    return core, pin_figures


def sweep(n: int, rounds: int) -> None:
    """CRBA + Cholesky against the ABA on a free vehicle with 0-6 arm joints."""
    for joints in range(7):
        mb = Multibody(vehicle_with_arm(joints))
        crba_ns, aba_ns = core_ns(mb, n, rounds)
        label = f"free base, {joints} joints, nv = {mb.nv:2d}"
        print(f"{label}: CRBA + Cholesky {crba_ns:6.0f} ns, ABA {aba_ns:6.0f} ns")


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--quick", action="store_true", help="fewer calls and 5 rounds (a few seconds)")
    parser.add_argument("--rounds", type=int, help="alternating rounds, min taken (default 7)")
    parser.add_argument("--yardstick", help="folder of the C yardstick (default ../shared/yardstick)")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    parser.add_argument("--sweep", action="store_true", help="CRBA + Cholesky against ABA for nv = 6..12")
    args = parser.parse_args()
    check_rounds(args.quick, args.rounds)
    n, rounds, n_py = (500_000, 5, 2_000) if args.quick else (2_000_000, args.rounds or 7, 20_000)
    n_core = n // 25
    if args.sweep:
        sweep(n_core, rounds)
        return
    c = build(args.yardstick)
    yardstick = c if isinstance(c, Yardstick) else None
    ns, c_ns = measure(n, rounds, yardstick)
    if not args.json:
        print(f"general multibody core, forward dynamics inside a compiled loop, min of {rounds} rounds:")
    core, pin_figures = core_figures(n_core, rounds, args.json)
    fastest = {name: min(f.values()) for name, f in core.items()}
    fastest[PRESET] = ns
    figures = {
        "forward_dynamics_ns": fastest,
        "core_forward_dynamics_ns": core,
        "pinocchio_us": pin_figures,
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
    print(f"planar kernel, forward dynamics ({PRESET}), min of {rounds} alternating rounds of {n} calls:")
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
