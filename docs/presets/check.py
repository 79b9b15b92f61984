"""Independent checks of the preset model files (reads only the TOML, shares no code with build.py).

    python docs/presets/check.py

Per body: mass > 0, volume > 0, inertia symmetric positive definite and satisfying the
triangle inequality (I1 + I2 >= I3 for the principal moments), added mass 6x6 symmetric PSD,
damping non-negative, joint and cylinder axes unit, parent and frame bodies exist, names unique.
Then rho g V against m g per body (printed; arm links are heavy in water, as real ones are) and
asserted for the vehicle body (within 5 % of its weight) and the whole machine (within 10 %),
with the vehicle's and the whole machine's CG and CB at q = 0, and the BlueROV2 Heavy thruster layout: unit directions, allocation rank, the
beta_3 question and the T200 curve's monotonicity; then each joint's actuator ratings (effort, velocity)
against the sources and their source entries. Exits non-zero on the first failed rule.
"""

from __future__ import annotations

import math
import sys
import tomllib
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
SHIPPED = HERE.parents[1] / "src" / "uvms" / "models" / "presets"  # the model files as shipped
PRESETS = [
    "bluerov2-heavy.toml",
    "bluerov2-heavy-alpha.toml",
    "rexrov.toml",
    "alpha5-fixed.toml",
    "paper-planar-thrusters.toml",
]
TOL = 1e-9
failures: list[str] = []


def need(cond: bool, what: str) -> None:
    if not cond:
        failures.append(what)
        print("  FAIL:", what)


def rot(rpy) -> np.ndarray:
    r, p, y = rpy
    rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    return rz @ ry @ rx


def six(x, field: str, body: str) -> np.ndarray:
    a = np.asarray(x, float)
    if a.shape == (6,):
        return np.diag(a)
    need(a.shape == (6, 6), f"{body}.{field}: 6 numbers or 6x6, got shape {a.shape}")
    return a


def inertia3(d: dict) -> np.ndarray:
    g = lambda k: float(d.get(k, 0.0))
    return np.array(
        [[g("ixx"), g("ixy"), g("ixz")], [g("ixy"), g("iyy"), g("iyz")], [g("ixz"), g("iyz"), g("izz")]]
    )


def check_body(b: dict, rho: float, grav: float) -> None:
    n = b["name"]
    m, v = float(b["mass"]), float(b.get("volume", 0.0))
    need(m > 0, f"{n}.mass > 0 (got {m})")
    need(v > 0, f"{n}.volume > 0 (got {v})")
    inertia = inertia3(b["inertia"])
    ev = np.linalg.eigvalsh(inertia)
    need(ev.min() > 0, f"{n}.inertia positive definite (eigenvalues {ev})")
    s = np.sort(ev)
    need(s[0] + s[1] >= s[2] * (1 - 1e-12), f"{n}.inertia triangle inequality (principal {s})")
    ma = six(b.get("added_mass", [0.0] * 6), "added_mass", n)
    need(np.allclose(ma, ma.T, atol=1e-12, rtol=0), f"{n}.added_mass symmetric")
    eva = np.linalg.eigvalsh(0.5 * (ma + ma.T))
    need(eva.min() >= -1e-9 * max(1.0, eva.max()), f"{n}.added_mass PSD (min eigenvalue {eva.min()})")
    for key in ("linear_damping", "quadratic_damping"):
        d = six(b.get(key, [0.0] * 6), key, n)
        need(np.all(np.diag(d) >= 0), f"{n}.{key} diagonal non-negative")
        need(np.linalg.eigvalsh(0.5 * (d + d.T)).min() >= -1e-12, f"{n}.{key} PSD (dissipative)")
    # the body's rigid + added 6x6 about its frame origin (added mass moved from hydro_origin)
    c = np.asarray(b["com"], float)
    sc = np.array([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])
    mrb = np.block([[m * np.eye(3), -m * sc], [m * sc, inertia - m * sc @ sc]])
    ho = b.get("hydro_origin", {"xyz": [0, 0, 0], "rpy": [0, 0, 0]})
    r_h, p_h = rot(ho.get("rpy", [0, 0, 0])), np.asarray(ho.get("xyz", [0, 0, 0]), float)
    sp = np.array([[0, -p_h[2], p_h[1]], [p_h[2], 0, -p_h[0]], [-p_h[1], p_h[0], 0]])
    # wrench/twist map from the hydro frame to the body frame: v_h = X v_b
    x = np.block([[r_h.T, -r_h.T @ sp], [np.zeros((3, 3)), r_h.T]])
    mtot = mrb + x.T @ ma @ x
    need(np.linalg.eigvalsh(0.5 * (mtot + mtot.T)).min() > 0, f"{n}: rigid + added 6x6 positive definite")
    if "cylinder" in b:
        cy = b["cylinder"]
        need(abs(np.linalg.norm(cy["axis"]) - 1) < 1e-9, f"{n}.cylinder.axis unit")
        need(cy["length"] > 0 and cy["diameter"] > 0 and cy["cd"] >= 0, f"{n}.cylinder dimensions")
    if "joint" in b:
        j = b["joint"]
        need(j["type"] in ("revolute", "prismatic"), f"{n}.joint.type")
        need(
            abs(np.linalg.norm(j["axis"]) - 1) < 1e-9,
            f"{n}.joint.axis unit (|a| = {np.linalg.norm(j['axis'])})",
        )
        need(float(j.get("friction", 0.0)) >= 0, f"{n}.joint.friction >= 0")
    net = rho * grav * v - m * grav
    print(
        f"  {n:14s} m = {m:10.5g} kg  V = {v:10.5g} m^3  rho g V = {rho * grav * v:11.5g} N  "
        f"m g = {m * grav:11.5g} N  net buoyancy = {net:+10.4g} N"
    )


def check_model(path: Path) -> None:
    d = tomllib.loads(path.read_text())
    rho, grav = float(d["water"]["density"]), float(d["water"]["gravity"])
    print(f"\n{path.name}: rho = {rho} kg/m^3, g = {grav} m/s^2, base = {d['base']['joint']}")
    bodies = d["bodies"]
    names = [b["name"] for b in bodies] + [f["name"] for f in d.get("frames", [])]
    need(len(names) == len(set(names)), f"{path.name}: names unique {names}")
    byname = {b["name"]: b for b in bodies}
    need(d["base"]["body"] in byname, "base body exists")
    for b in bodies:
        need("sources" in b and len(b["sources"]) > 0, f"{b['name']} has sources")
        if b["name"] != d["base"]["body"]:
            need(b.get("parent") in byname, f"{b['name']}.parent exists")
            need("joint" in b, f"{b['name']} has a joint")
        check_body(b, rho, grav)
    for f in d.get("frames", []):
        need(f["body"] in byname, f"frame {f['name']} body exists")
    # forward kinematics at q = 0: pose of every body in the base frame
    pose = {d["base"]["body"]: (np.eye(3), np.zeros(3))}
    for b in bodies:
        if b["name"] in pose:
            continue
        rp, pp = pose[b["parent"]]
        j = b["joint"]
        pose[b["name"]] = (rp @ rot(j["rpy"]), rp @ np.asarray(j["xyz"], float) + pp)
    mt = sum(float(b["mass"]) for b in bodies)
    vt = sum(float(b["volume"]) for b in bodies)
    cg = (
        sum(
            float(b["mass"]) * (pose[b["name"]][0] @ np.asarray(b["com"], float) + pose[b["name"]][1])
            for b in bodies
        )
        / mt
    )
    cb = (
        sum(
            float(b["volume"]) * (pose[b["name"]][0] @ np.asarray(b["cob"], float) + pose[b["name"]][1])
            for b in bodies
        )
        / vt
    )
    veh = byname[d["base"]["body"]]
    bg_v = float(veh["com"][2]) - float(veh["cob"][2])
    print(f"  vehicle alone: CB is {bg_v * 1000:.2f} mm above its CG (z_CG - z_CB, FRD)")
    print(
        f"  whole machine at q = 0: m = {mt:.6g} kg, V = {vt:.6g} m^3, CG = {np.round(cg, 5)}, CB = {np.round(cb, 5)} (vehicle frame, FRD)"
    )
    net = rho * grav * vt - mt * grav
    print(
        f"  whole machine: rho g V = {rho * grav * vt:.6g} N, m g = {mt * grav:.6g} N, net buoyancy = {net:+.5g} N ({100 * net / (mt * grav):+.2f} % of weight)"
    )
    print(
        f"  whole machine at q = 0: CB {1000 * (cg[2] - cb[2]):.2f} mm above CG, horizontal offset {1000 * np.hypot(*(cb - cg)[:2]):.2f} mm"
    )
    veh_net = rho * grav * float(veh["volume"]) - float(veh["mass"]) * grav
    if d["base"]["joint"] != "fixed":  # a fixed base holds the arm up: nothing need float
        need(
            abs(veh_net) < 0.05 * float(veh["mass"]) * grav,
            f"{path.name}: vehicle |net buoyancy| < 5 % of its weight",
        )
        need(abs(net) < 0.10 * mt * grav, f"{path.name}: machine |net buoyancy| < 10 % of its weight")
    if d["base"]["joint"] == "free":  # roll and pitch restoring exist only for a free base
        need(bg_v > 0, f"{path.name}: vehicle CB above CG")
    for f in d.get("frames", []):
        r, p = pose[f["body"]]
        pf = r @ np.asarray(f["xyz"], float) + p
        print(f"  frame {f['name']} at q = 0: {np.round(pf, 4)} m in the vehicle frame")
        if path.name in SOURCE_CHAINS:
            chain, tip = SOURCE_CHAINS[path.name][:2]
            # FLU -> FRD for a vehicle's ROS base frame; none for the fixed arm, whose base is its own link frame
            conv = (
                SOURCE_CHAINS[path.name][2]
                if len(SOURCE_CHAINS[path.name]) > 2
                else np.diag([1.0, -1.0, -1.0])
            )
            rr, pp = np.eye(3), np.zeros(3)
            for xyz, rpy in chain:
                pp, rr = pp + rr @ np.asarray(xyz, float), rr @ rot(rpy)
            ref = conv @ (pp + rr @ np.asarray(tip, float))
            how = (
                "own FLU chain (mount as published, then FLU -> FRD)"
                if len(SOURCE_CHAINS[path.name]) < 3
                else "own chain (its base link frame, no mount)"
            )
            print(f"  same frame from the source's {how}: {np.round(ref, 4)}")
            need(np.allclose(pf, ref, atol=1e-6), f"{path.name}: end effector agrees with the source chain")


PI = math.pi
# the published chains, written straight from the sources in ROS FLU (mount first), to test the
# FLU -> FRD conversion of the first joint: uuv_simulator rexrov_oberon7.xacro + oberon7 xacros,
# and HippoCampusRobotics/uvms mount + Reach SDK alpha_5.urdf.xacro
SOURCE_CHAINS = {
    "rexrov.toml": (
        [
            ((1.3, -0.5, -0.615), (0, 0, 0)),
            ((0, 0, 0), (0, 0, 0)),
            ((0.06955, 0.00015, 0.01536), (PI / 2, 0, 0)),
            ((0.55616, -0.01229, 0), (0, 0, 0)),
            ((0.1349014, -0.1936267, 0), (PI / 2, 0, 0)),
            ((0, 0, 0.31595760629823427), (-PI / 2, -PI / 2, 0)),
            ((0.19304, 0, 0), (-PI / 2, 0, 0)),
        ],
        (0.0444267 + 0.06431 + 0.10205, 0, 0),
    ),
    "bluerov2-heavy-alpha.toml": (
        [
            ((0.203, 0, -0.1317), (PI, 0, 0)),
            ((0, 0, 0.014), (0, 0, 0)),
            ((-0.02, 0, 0.033), (0, 0, 0)),
            ((-0.04, 0, -0.1453), (0, 0, 3.14159)),
            ((0.02, 0, 0.033), (0, 0, 2.09439)),
        ],
        (0, 0, 0.09975 + 0.0069 + 0.09),
    ),
    # the Reach SDK chain alone from alpha_m3_inline_link (no mount, no frame conversion)
    "alpha5-fixed.toml": (
        [
            ((0, 0, 0.014), (0, 0, 0)),
            ((-0.02, 0, 0.033), (0, 0, 0)),
            ((-0.04, 0, -0.1453), (0, 0, 3.14159)),
            ((0.02, 0, 0.033), (0, 0, 2.09439)),
        ],
        (0, 0, 0.09975 + 0.0069 + 0.09),
        np.eye(3),
    ),
}


# the actuator ratings (<limit effort> [N m], <limit velocity> [rad/s]) per moving body, in chain order,
# written straight from the sources: Reach SDK alpha_5.urdf.xacro axes E, D, C, B; uuv_manipulators
# oberon7 serial_arm.xacro azimuth ... pitch and parallel_gripper.xacro wrist (gripper_velocity = 0.15)
SOURCE_RATINGS = {
    "bluerov2-heavy-alpha.toml": [(9.0, 0.5)] * 4,
    "rexrov.toml": [(200.0, 0.17), (5000.0, 0.17), (300.0, 0.15), (1000.0, 0.25), (50.0, 0.3), (10.0, 0.15)],
    "bluerov2-heavy.toml": [],
    "alpha5-fixed.toml": [(9.0, 0.5)] * 4,
    "paper-planar-thrusters.toml": [(None, None)] * 2,
}
# joint position limits (<limit lower upper> [rad]) per moving body, straight from the sources: Reach SDK
# alpha_5.urdf.xacro axes E, D, C, B; None where the preset gives none
SOURCE_LIMITS = {
    "alpha5-fixed.toml": [(0.0, 6.3), (0.0, 3.8), (0.0, 3.5), (0.0, 6.2)],
}


def check_ratings(path: Path, d: dict | None = None) -> None:
    d = tomllib.loads(path.read_text()) if d is None else d
    moving = [b for b in d["bodies"] if "joint" in b]
    got = [(b["joint"].get("effort"), b["joint"].get("velocity")) for b in moving]
    print(f"  {path.name}: joint ratings (effort N m, velocity rad/s) {got}")
    need(got == SOURCE_RATINGS[path.name], f"{path.name}: joint ratings as the sources give them")
    limits = [(b["joint"].get("lower"), b["joint"].get("upper")) for b in moving]
    print(f"  {path.name}: joint limits (lower, upper rad) {limits}")
    need(
        limits == SOURCE_LIMITS.get(path.name, [(None, None)] * len(moving)),
        f"{path.name}: joint limits as the sources give them",
    )
    for b in moving:
        for key in ("effort", "velocity", "lower", "upper"):
            if key in b["joint"]:
                if key in ("effort", "velocity"):
                    need(b["joint"][key] > 0, f"{b['name']}.joint.{key} > 0")
                need(bool(b["sources"].get(f"joint.{key}", "").strip()), f"{b['name']}: sources.joint.{key}")


def check_thrusters(path: Path) -> None:
    d = tomllib.loads(path.read_text())
    print(f"\n{path.name}:")
    th = d["thrusters"]
    pos = np.array([t["position"] for t in th], float)
    dirs = np.array([t["direction"] for t in th], float)
    for t, e in zip(th, dirs):
        need(abs(np.linalg.norm(e) - 1) < 1e-9, f"{t['name']} direction unit")

    def alloc(dd):
        return np.vstack([dd.T, np.cross(pos, dd).T])

    b = alloc(dirs)
    sv = np.linalg.svd(b, compute_uv=False)
    print(
        f"  allocation matrix 6x{len(th)}: rank {np.linalg.matrix_rank(b)}, singular values {np.round(sv, 4)}"
    )
    need(np.linalg.matrix_rank(b) == 6, "allocation rank 6")
    horiz = dirs[:4]
    print(f"  sum of horizontal directions (all +1): {np.round(horiz.sum(axis=0), 12)}")
    mirror = np.diag([1, -1, 1])
    print(
        f"  mirror symmetry about x-z: T3 = mirror(T4)? {np.allclose(dirs[2], mirror @ dirs[3])}; T1 = mirror(T2)? {np.allclose(dirs[0], mirror @ dirs[1])}"
    )
    # the alternative beta_3 = 3 pi/4
    e0 = np.array([1.0, -1.0, 0.0]) / math.sqrt(2)
    c, s = math.cos(3 * math.pi / 4), math.sin(3 * math.pi / 4)
    alt = dirs.copy()
    alt[2] = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ e0
    ba = alloc(alt)
    ang = math.degrees(math.atan2(alt[2][1], alt[2][0]))
    print(
        f"  beta_3 = 3pi/4 instead: T3 direction {np.round(alt[2], 4)} (at {ang:.0f} deg, i.e. athwartships, not at 45 deg), "
        f"rank {np.linalg.matrix_rank(ba)}, mirror(T4) = T3? {np.allclose(alt[2], mirror @ dirs[3])}, "
        f"horizontal sum {np.round(alt[:4].sum(axis=0), 4)}"
    )
    cur = d["curves"]["t200_16v"]
    cmd, f = np.asarray(cur["command"]), np.asarray(cur["thrust"])
    need(np.all(np.diff(cmd) > 0), "curve command increasing")
    need(np.all(np.diff(f) >= 0), "curve thrust monotone non-decreasing")
    print(
        f"  T200 16 V: {len(cmd)} points, max forward {f[-1]} N, max reverse {-f[0]} N, monotone {bool(np.all(np.diff(f) >= 0))}"
    )
    v = np.linspace(-1, 1, 20001)
    k = [8.9, 176.0, -404.1, 389.9, -140.3]  # [vB22] via [P-VNF]: F(V) of V, V^3, V^5, V^7, V^9
    fv = sum(ci * v ** (2 * i + 1) for i, ci in enumerate(k))
    print(
        f"  paper's static polynomial: F(1) = {fv[-1]:.4g} N, max {fv.max():.4g} N at V = {v[fv.argmax()]:.3f}, monotone {bool(np.all(np.diff(fv) >= 0))}"
    )


def check_planar_thrusters(path: Path, d: dict | None = None) -> None:
    """A planar base's thrusters: horizontal, unit, and spanning surge, sway and yaw (rank 3)."""
    d = tomllib.loads(path.read_text()) if d is None else d
    print(f"\n{path.name}:")
    th = d["thrusters"]
    pos = np.array([t["position"] for t in th], float)
    dirs = np.array([t["direction"] for t in th], float)
    for t, e in zip(th, dirs):
        need(abs(np.linalg.norm(e) - 1) < 1e-9, f"{t['name']} direction unit")
        need(abs(e[2]) < 1e-12, f"{t['name']} direction horizontal")
    b = np.vstack([dirs[:, 0], dirs[:, 1], np.cross(pos, dirs)[:, 2]])  # rows X, Y, N
    rank = np.linalg.matrix_rank(b)
    print(
        f"  allocation matrix (X, Y, N) 3x{len(th)}: rank {rank}, singular values {np.round(np.linalg.svd(b, compute_uv=False), 4)}"
    )
    need(rank == 3, f"{path.name}: planar allocation rank 3")
    for name, cur in d["curves"].items():
        cmd, f = np.asarray(cur["command"]), np.asarray(cur["thrust"])
        need(np.all(np.diff(cmd) > 0), f"curve {name} command increasing")
        need(np.all(np.diff(f) >= 0), f"curve {name} thrust monotone non-decreasing")
        # the four at full command along x: sum of F cos 45 = the source's 150 N per horizontal axis
        print(
            f"  {name}: max {f[-1]:.5g} N per thruster, x thrust at full command {f[-1] * dirs[:, 0].sum():.5g} N"
        )
        need(abs(f[-1] * dirs[:, 0].sum() - 150.0) < 1e-6, f"{path.name}: 150 N along x at full command")


def self_test() -> None:
    """Each rule must catch a planted fault (so that a pass means something)."""
    import copy

    d0 = tomllib.loads((SHIPPED / "bluerov2-heavy-alpha.toml").read_text())
    rho, grav = d0["water"]["density"], d0["water"]["gravity"]
    faults = {
        "triangle": lambda b: b["inertia"].update(ixx=1.0, iyy=1e-4, izz=1e-4),
        "not PD": lambda b: b["inertia"].update(ixy=1.0),
        "added mass asymmetric": lambda b: b.update(
            added_mass=(np.diag([1.0] * 6) + np.eye(6, k=1)).tolist()
        ),
        "added mass not PSD": lambda b: b.update(added_mass=[1.0, 1.0, -1.0, 0.0, 0.0, 0.0]),
        "axis not unit": lambda b: b["joint"].update(axis=[0.0, 0.0, 2.0]),
        "negative volume": lambda b: b.update(volume=-1e-4),
        "zero mass": lambda b: b.update(mass=0.0),
    }
    print("self-test (planted faults must be caught):")
    for name, plant in faults.items():
        b = copy.deepcopy(d0["bodies"][2])
        plant(b)
        before = len(failures)
        check_body(b, rho, grav)
        caught = len(failures) > before
        del failures[before:]
        print(f"  {name:24s} caught: {caught}")
        if not caught:
            failures.append(f"self-test: {name} not caught")
    rating_faults = {
        "effort not the source's": lambda b: b["joint"].update(effort=10.0),
        "velocity missing": lambda b: b["joint"].pop("velocity"),
        "rating without source": lambda b: b["sources"].pop("joint.effort"),
    }
    for name, plant in rating_faults.items():
        d = copy.deepcopy(d0)
        plant(d["bodies"][2])
        before = len(failures)
        check_ratings(SHIPPED / "bluerov2-heavy-alpha.toml", d)
        caught = len(failures) > before
        del failures[before:]
        print(f"  {name:24s} caught: {caught}")
        if not caught:
            failures.append(f"self-test: {name} not caught")
    # the new presets: a limit not the source's, a missing limit source, a planar thruster turned so that
    # all four are parallel (rank 2), a thruster tilted out of the plane, a weaker curve
    fixed = tomllib.loads((SHIPPED / "alpha5-fixed.toml").read_text())
    planar = tomllib.loads((SHIPPED / "paper-planar-thrusters.toml").read_text())
    s2 = 1 / math.sqrt(2)
    new_faults = {
        "alpha5 limit not source's": (
            fixed,
            check_ratings,
            "alpha5-fixed.toml",
            lambda d: d["bodies"][2]["joint"].update(upper=3.49),
        ),
        "alpha5 limit w/o source": (
            fixed,
            check_ratings,
            "alpha5-fixed.toml",
            lambda d: d["bodies"][1]["sources"].pop("joint.lower"),
        ),
        "alpha5 rating changed": (
            fixed,
            check_ratings,
            "alpha5-fixed.toml",
            lambda d: d["bodies"][4]["joint"].update(velocity=1.18),
        ),
        "planar rank 2": (
            planar,
            check_planar_thrusters,
            "paper-planar-thrusters.toml",
            lambda d: [t.update(direction=[s2, -s2, 0.0]) for t in d["thrusters"]],
        ),
        "planar thruster tilted": (
            planar,
            check_planar_thrusters,
            "paper-planar-thrusters.toml",
            lambda d: d["thrusters"][0].update(direction=[s2, 0.0, s2]),
        ),
        "planar curve weaker": (
            planar,
            check_planar_thrusters,
            "paper-planar-thrusters.toml",
            lambda d: d["curves"]["uwsim_square"]["thrust"].__setitem__(-1, 40.0),
        ),
    }
    for name, (d0_, check, fname, plant) in new_faults.items():
        d = copy.deepcopy(d0_)
        plant(d)
        before = len(failures)
        check(SHIPPED / fname, d)
        caught = len(failures) > before
        del failures[before:]
        print(f"  {name:24s} caught: {caught}")
        if not caught:
            failures.append(f"self-test: {name} not caught")


if "--self-test" in sys.argv:
    self_test()
for p in PRESETS:
    check_model(SHIPPED / p)
print()
for p in PRESETS:
    check_ratings(SHIPPED / p)
check_thrusters(SHIPPED / "bluerov2-heavy.toml")
check_thrusters(SHIPPED / "bluerov2-heavy-alpha.toml")
check_planar_thrusters(SHIPPED / "paper-planar-thrusters.toml")
print()
if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
print("all checks passed")
