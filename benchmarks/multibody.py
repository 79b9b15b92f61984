"""Cost of one forward dynamics of the general multibody core, compiled, beside Pinocchio.

For each model (every shipped preset, and a 6-DOF vehicle with a 4-joint arm, nv = 10, built here
if the ``bluerov2-heavy-alpha`` preset is not shipped yet) prints:

- ns per forward dynamics inside a compiled loop, by CRBA + Cholesky and by ABA, the loop's own
  cost (a state update) subtracted;
- today's planar kernel (``uvms.model.dynamics.forward_dynamics_into``) measured in the same run,
  as the yardstick for a loaded machine;
- µs per Pinocchio ``aba`` and ``computeAllTerms`` call from Python, on the same rigid model
  (the water's terms off: Pinocchio has none), when Pinocchio is installed.

``--quick`` runs fewer calls; ``--json`` prints ``{"forward_dynamics_ns": {model: ns}, ...}``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository: benchmarks/, tests/

from uvms._jit import jit
from uvms.model.multibody import Multibody
from uvms.model.multibody import algorithms as A
from uvms.models import PRESETS, Base, Body, Cylinder, Inertia, Joint, ModelSpec, Water, preset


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
def _loop(info, bodies, work, q, v, tau, tau_ext, current, n, call):  # type: ignore[no-untyped-def]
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


def compiled_ns(mb: Multibody, n: int, rounds: int = 7) -> tuple[float, float]:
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
        _loop(*args, 10, call)
    for _ in range(rounds):
        for call in (0, 1, 2):
            t0 = time.perf_counter()
            _loop(*args, n, call)
            best[call] = min(best[call], time.perf_counter() - t0)
    return (best[1] - best[0]) / n * 1e9, (best[2] - best[0]) / n * 1e9


def pinocchio_us(spec: ModelSpec, n: int) -> dict[str, float] | None:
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer calls")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--sweep", action="store_true", help="CRBA + Cholesky against ABA for nv = 6..12")
    args = parser.parse_args()
    n = 20_000 if args.quick else 200_000
    if args.sweep:
        for joints in range(7):
            mb = Multibody(vehicle_with_arm(joints))
            crba, aba_ns = compiled_ns(mb, n)
            label = f"free base, {joints} joints, nv = {mb.nv:2d}"
            print(f"{label}: CRBA + Cholesky {crba:6.0f} ns, ABA {aba_ns:6.0f} ns")
        return
    specs = {name: preset(name) for name in PRESETS}
    if "bluerov2-heavy-alpha" not in specs:
        specs["vehicle-4dof-arm (built here)"] = vehicle_with_arm()
    fd = {}
    aba = {}
    pin_figures = {}
    for name, spec in specs.items():
        mb = Multibody(spec)
        fd[name], aba[name] = compiled_ns(mb, n)
        figures = pinocchio_us(spec, max(2000, n // 20))
        if figures is not None:
            pin_figures[name] = figures
        if not args.json:
            line = (
                f"{name:32s} nv = {mb.nv:2d}  forward dynamics {fd[name]:6.0f} ns (CRBA + Cholesky), "
                f"{aba[name]:6.0f} ns (ABA) compiled"
            )
            if figures is not None:
                line += (
                    f"   Pinocchio from Python: aba {figures['aba']:.2f} µs, "
                    f"computeAllTerms {figures['computeAllTerms']:.2f} µs"
                )
            print(line)
    from benchmarks.model import compiled_ns_once

    planar = min(compiled_ns_once(n) for _ in range(5))
    if not args.json:
        label = "today: PlanarUVMS kernel"
        print(f"{label:32s} nv =  5  forward dynamics {planar:8.0f} ns compiled (same run)")
    if args.json:
        figures = {
            "forward_dynamics_ns": fd,
            "aba_ns": aba,
            "planar_kernel_ns": planar,
            "pinocchio_us": pin_figures,
        }
        print(json.dumps(figures))


if __name__ == "__main__":
    main()
