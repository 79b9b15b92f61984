"""Build the preset model files from their sourced numbers.

Every input number below is copied from a cited source (see docs/presets.md, which
names file, commit and licence); every derived number is computed here, so
the derivation can be re-run and audited:

    python docs/presets/build.py [DIR]   (writes the TOML files into DIR, default beside itself; the shipped copies are src/uvms/models/presets/)

Conventions (docs/model-files.md): vehicle body frame forward-right-down (FRD),
arm links in their URDF link frames, 6-vectors [linear; angular], hydrodynamic
coefficients as non-negative magnitudes. URDF rpy means R = Rz(y) Ry(p) Rx(r).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
OUT = Path(sys.argv[1]) if len(sys.argv) > 1 else HERE  # where the TOML files go
PI = math.pi

# ----------------------------------------------------------------------------
# small geometry helpers
# ----------------------------------------------------------------------------


def rpy_matrix(r: float, p: float, y: float) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


AXES = {"x": np.array([1.0, 0, 0]), "y": np.array([0, 1.0, 0]), "z": np.array([0, 0, 1.0])}


class Part:
    """A rigid part: mass, centre of mass and inertia about the com (3x3), in one frame."""

    def __init__(self, mass: float, com, inertia) -> None:
        self.mass = float(mass)
        self.com = np.asarray(com, float)
        self.inertia = np.asarray(inertia, float)

    def moved(self, rot: np.ndarray, trans) -> Part:
        """The same part expressed in a parent frame where this frame sits at (rot, trans)."""
        return Part(self.mass, rot @ self.com + np.asarray(trans, float), rot @ self.inertia @ rot.T)


def lump(parts: list[Part]) -> Part:
    m = sum(p.mass for p in parts)
    c = sum(p.mass * p.com for p in parts) / m
    inertia = np.zeros((3, 3))
    for p in parts:
        d = p.com - c
        inertia += p.inertia + p.mass * (np.dot(d, d) * np.eye(3) - np.outer(d, d))
    return Part(m, c, inertia)


def solid_cylinder(mass: float, radius: float, length: float, centre, axis: str) -> Part:
    ia = 0.5 * mass * radius**2
    in_ = mass * (3 * radius**2 + length**2) / 12.0
    k = "xyz".index(axis)
    diag = [in_, in_, in_]
    diag[k] = ia
    return Part(mass, centre, np.diag(diag))


def box_inertial(mass: float, width: float, length: float, height: float, com) -> Part:
    """uuv_manipulators oberon7 `link_box_inertial` macro, exactly as written there."""
    ixx = 0.083333333 * mass * (width * width + height * height)
    iyy = 0.083333333 * mass * (length * length + height * height)
    izz = 0.083333333 * mass * (width * width + length * length)
    return Part(mass, com, np.diag([ixx, iyy, izz]))


def cylinder_volume(radius: float, length: float) -> float:
    return PI * radius**2 * length


def strip_added_mass(
    rho: float, radius: float, length: float, axis: str, ca: float = 1.0, axial: float = 0.1
):
    """Slender-body strip theory for a circular cylinder, in axes parallel to the link's.

    normal translation: Ca rho pi r^2 l; axial translation: `axial` x displaced mass;
    rotation about a normal axis: Ca rho pi r^2 l^3 / 12; rotation about the axis: 0.
    """
    disp = rho * PI * radius**2 * length
    k = "xyz".index(axis)
    lin = [ca * disp] * 3
    lin[k] = axial * disp
    ang = [ca * rho * PI * radius**2 * length**3 / 12.0] * 3
    ang[k] = 0.0
    return lin + ang


# ----------------------------------------------------------------------------
# TOML writing (tomllib reads only; the structure here is simple)
# ----------------------------------------------------------------------------


def fnum(x: float) -> str:
    x = float(x)
    if x == 0.0:
        return "0.0"
    if abs(x) >= 1e-3 and abs(x) < 1e5:
        s = f"{x:.10g}"
    else:
        s = f"{x:.9e}"
    if "e" not in s and "." not in s:
        s += ".0"
    return s


def fvec(v) -> str:
    return "[" + ", ".join(fnum(x) for x in v) + "]"


def fstr(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def finertia(i: np.ndarray) -> str:
    i = 0.5 * (i + i.T)
    return (
        "{ "
        + ", ".join(
            f"{k} = {fnum(v)}"
            for k, v in (
                ("ixx", i[0, 0]),
                ("iyy", i[1, 1]),
                ("izz", i[2, 2]),
                ("ixy", i[0, 1]),
                ("ixz", i[0, 2]),
                ("iyz", i[1, 2]),
            )
        )
        + " }"
    )


def fsources(d: dict[str, str]) -> str:
    lines = ["[bodies.sources]"]
    for k, v in d.items():
        # a dotted key such as "joint.effort" must be quoted, or TOML reads it as a table
        key = k if k.replace("_", "").replace("-", "").isalnum() else fstr(k)
        lines.append(f"{key} = {fstr(v)}")
    return "\n".join(lines)


def fmatrix(m) -> str:
    rows = ["  " + fvec(r) + "," for r in np.asarray(m)]
    return "[\n" + "\n".join(rows) + "\n]"


def body_block(b: dict) -> str:
    out = ["[[bodies]]", f"name = {fstr(b['name'])}"]
    if "parent" in b:
        out.append(f"parent = {fstr(b['parent'])}")
    out.append(f"mass = {fnum(b['part'].mass)}")
    out.append(f"com = {fvec(b['part'].com)}")
    out.append(f"inertia = {finertia(b['part'].inertia)}")
    for key in ("added_mass", "linear_damping", "quadratic_damping"):
        if key in b:
            v = np.asarray(b[key])
            out.append(f"{key} = {fmatrix(v) if v.ndim == 2 else fvec(v)}")
    out.append(f"volume = {fnum(b['volume'])}")
    out.append(f"cob = {fvec(b['cob'])}")
    if "hydro_origin" in b:
        xyz, rpy = b["hydro_origin"]
        out.append(f"hydro_origin = {{ xyz = {fvec(xyz)}, rpy = {fvec(rpy)} }}")
    if "cylinder" in b:
        c = b["cylinder"]
        out.append(
            f"cylinder = {{ start = {fvec(c['start'])}, axis = {fvec(c['axis'])}, "
            f"length = {fnum(c['length'])}, diameter = {fnum(c['diameter'])}, cd = {fnum(c['cd'])} }}"
        )
    if "joint" in b:
        j = b["joint"]
        ratings = "".join(f", {k} = {fnum(j[k])}" for k in ("effort", "velocity", "lower", "upper") if k in j)
        out.append(
            f"joint = {{ type = {fstr(j['type'])}, axis = {fvec(j['axis'])}, xyz = {fvec(j['xyz'])}, "
            f"rpy = {fvec(j['rpy'])}, friction = {fnum(j.get('friction', 0.0))}{ratings} }}"
        )
    out.append(fsources(b["sources"]))
    return "\n".join(out)


def write_model(
    path: Path,
    header: str,
    name: str,
    description: str,
    references: list[str],
    water,
    bodies,
    frames,
    extra_sources,
    tail=(),
    base=("free", "vehicle"),
) -> None:
    parts = [header.rstrip(), "", "format = 1", f"name = {fstr(name)}", f"description = {fstr(description)}"]
    parts.append("references = [\n" + "\n".join("  " + fstr(r) + "," for r in references) + "\n]")
    parts.append("")
    parts.append("[sources]")
    for k, v in extra_sources.items():
        parts.append(f"{fstr(k)} = {fstr(v)}")
    parts.append("")
    parts.append("[water]")
    parts.append(f"density = {fnum(water['density'])}")
    parts.append(f"gravity = {fnum(water['gravity'])}")
    parts.append(f"drag_points = {water['drag_points']}")
    parts.append("")
    parts.append("[base]")
    parts.append(f"joint = {fstr(base[0])}")
    parts.append(f"body = {fstr(base[1])}")
    for b in bodies:
        parts.append("")
        parts.append(body_block(b))
    for f in frames:
        parts.append("")
        parts.append("[[frames]]")
        parts.append(f"name = {fstr(f['name'])}")
        parts.append(f"body = {fstr(f['body'])}")
        parts.append(f"xyz = {fvec(f['xyz'])}")
        parts.append(f"rpy = {fvec(f['rpy'])}")
    parts.extend(tail)
    path.write_text("\n".join(parts) + "\n")


# ----------------------------------------------------------------------------
# BlueROV2 Heavy: von Benzon et al. 2022, Table A1 (values as in the ports)
# ----------------------------------------------------------------------------

VB22 = (
    "[vB22] M. von Benzon, F. F. Sorensen, E. Uth, J. Jouffroy, J. Liniger, S. Pedersen, "
    "An Open-Source Benchmark Simulator: Control of a BlueROV2 Underwater Robot, "
    "J. Mar. Sci. Eng. 10(12):1898, 2022, doi:10.3390/jmse10121898, Table A1 (CC-BY-4.0)"
)
PORT_VNF = (
    "[P-VNF] V. N. Fernandez-Ayala, bluerov2_dynamics, fossen/BlueROV2.py, "
    "github.com/ViktorNfa/bluerov2_dynamics @ aafc093b891fe5c5ac703a04602147885b90cb27 (MIT): "
    "a Python port of [vB22] Table A1"
)
BLUE_WATER = {"density": 1000.0, "gravity": 9.82, "drag_points": 4}
LABEL = (
    "label (measured/CAD/estimated) not verified: the paper text was not readable here, see docs/presets.md"
)

blue_vehicle = {
    "name": "vehicle",
    "part": Part(13.5, [0, 0, 0], np.diag([0.26, 0.23, 0.37])),
    "added_mass": [6.36, 7.12, 18.68, 0.189, 0.135, 0.222],
    "linear_damping": [13.7, 0.0, 33.0, 0.0, 0.8, 0.0],
    "quadratic_damping": [141.0, 217.0, 190.0, 1.19, 0.47, 1.5],
    "volume": 0.0134,
    "cob": [0.0, 0.0, -0.01],
    "sources": {
        "mass": f"[vB22] Table A1 m = 13.5 kg (= [P-VNF]); {LABEL}",
        "com": "[vB22] Table A1 r_g = (0, 0, 0): the body origin is the CG (= [P-VNF] xg = yg = zg = 0)",
        "inertia": f"[vB22] Table A1 Ix, Iy, Iz = 0.26, 0.23, 0.37 kg m^2, products zero (= [P-VNF]); {LABEL}",
        "added_mass": f"[vB22] Table A1 Xu', Yv', Zw', Kp', Mq', Nr' (printed positive there; [P-VNF] notes the paper drops Fossen's minus sign); diagonal; {LABEL}",
        "linear_damping": f"[vB22] Table A1 Xu, Yv, Zw, Kp, Mq, Nr (printed positive); {LABEL}",
        "quadratic_damping": f"[vB22] Table A1 Xu|u|, Yv|v|, Zw|w|, Kp|p|, Mq|q|, Nr|r| (printed positive); {LABEL}",
        "volume": f"[vB22] Table A1 nabla = 0.0134 m^3 (= [P-VNF]); {LABEL}",
        "cob": "[vB22] Table A1 r_b = (0, 0, -0.01) m in NED body axes: the CB is 1 cm above the CG (righting in roll and pitch)",
    },
}

# ----------------------------------------------------------------------------
# BlueROV2 Heavy thruster layout and T200 curve (both BlueROV2 presets carry them)
# ----------------------------------------------------------------------------


def rz(a: float) -> np.ndarray:
    return rpy_matrix(0.0, 0.0, a)


r1234 = np.array([0.156, 0.111, 0.085])
r5678 = np.array([0.12, 0.218, 0.0])
e1234 = np.array([1.0, -1.0, 0.0]) / math.sqrt(2.0)
alpha_h = [0.0, 5.05, 1.91, PI]
alpha_v = [0.0, 4.15, 1.01, PI]
beta_h = [0.0, PI / 2, 3 * PI / 2, PI]  # 3*pi/2 for T3: [P-VNF] notes "paper has the wrong angle"


# alpha = (0, 5.05, 1.91, pi) are the mirror angles 2pi - 2 atan(y0/x0) = 5.0464 and pi - 2 atan(y0/x0) = 1.9048
# rounded to 2 decimals (vertical: 4.1482, 1.0066): they put the thrusters at the four mirrored corners
# (+-x0, +-y0) to within 1 mm. We write the exact corners, with the signs Rz(alpha) gives.
def corner(r0: np.ndarray, a: float) -> np.ndarray:
    r = rz(a) @ r0
    return np.array([math.copysign(r0[0], r[0]), math.copysign(r0[1], r[1]), r0[2]])


thrusters = []
for i in range(4):
    thrusters.append((f"T{i + 1}", corner(r1234, alpha_h[i]), rz(beta_h[i]) @ e1234))
for i in range(4):
    thrusters.append((f"T{i + 5}", corner(r5678, alpha_v[i]), np.array([0.0, 0.0, -1.0])))

# The T200's lag: [vB22] (as read by [P-VNF]) filters the static thrust by
# K(s) = (6136 s + 108700) / (s^3 + 89 s^2 + 9258 s + 108700), unit DC gain. A first-order lag with
# the same mean delay (first moment of the impulse response: a1/a0 of the denominator minus b1/b0 of
# the numerator) has T_c = (9258 - 6136) / 108700 s.
T200_TIME_CONSTANT = (9258.0 - 6136.0) / 108700.0

import csv

with open(HERE / "t200_16v.csv") as fh:
    rows = [r for r in csv.reader(line for line in fh if not line.startswith("#"))][1:]
pwm_all = [float(r[0]) for r in rows]
fN_all = [float(r[7]) for r in rows]
keep = [
    i for i, pw in enumerate(pwm_all) if int(pw) % 20 == 0 or int(pw) in (1464, 1468, 1472, 1528, 1532, 1536)
]
BR_T200 = "[BR-T200] Blue Robotics, T200 Public Performance Data 10-20 V, September 2019 (xlsx; sheet 16 V); copy in [P-VNF] rosbags/T200/"
THRUSTER_SOURCES = {
    "thrusters.position": "[vB22] via [P-VNF]: r = Rz(alpha_i) r0, r0 = (0.156, 0.111, 0.085) m for T1-T4 with alpha = (0, 5.05, 1.91, pi); r0 = (0.12, 0.218, 0) m for T5-T8 with alpha = (0, 4.15, 1.01, pi); NED body axes, origin at the CG; the alphas are rounded mirror angles, so the exact mirrored corners are written (differences < 1 mm)",
    "thrusters.direction": "[vB22] via [P-VNF]: e = Rz(beta_i) (1, -1, 0)/sqrt2 for T1-T4 with beta = (0, pi/2, 3pi/2, pi) (T3: 3pi/2, not the paper's angle, see docs/presets.md); (0, 0, -1) (up) for T5-T8; thrust along +direction for a positive command",
    "thrusters.time_constant": f"derived: the first-order lag with the mean delay of [vB22]'s K(s) = (6136 s + 108700)/(s^3 + 89 s^2 + 9258 s + 108700) (via [P-VNF]): (9258 - 6136)/108700 = {T200_TIME_CONSTANT:.6g} s",
    "curves.t200_16v": "[BR-T200] 16 V sheet, every 20 us plus the dead-band edges; force_kgf x 9.80665. [vB22]'s own static curve (a 9th-order polynomial in the normalised input) peaks at 30.6 N and is not monotone above V = 0.972, so the measured sheet is used",
}
thruster_lines = []
for name, r, e in thrusters:
    thruster_lines += [
        "",
        "[[thrusters]]",
        f"name = {fstr(name)}",
        f"position = {fvec(r)}",
        f"direction = {fvec(e)}",
        'curve = "t200_16v"',
        f"time_constant = {fnum(T200_TIME_CONSTANT)}",
    ]
thruster_lines += [
    "",
    "[curves.t200_16v]",
    f"command = {fvec([pwm_all[i] for i in keep])}",
    f"thrust = {fvec([round(fN_all[i], 4) for i in keep])}",
    'command_unit = "PWM us (1500 = stop)"',
    "voltage = 16.0",
]

write_model(
    OUT / "bluerov2-heavy.toml",
    "# bluerov2-heavy: made by docs/presets/build.py from the sourced inputs; every number's source is in [sources] and docs/presets.md.",
    "bluerov2-heavy",
    "BlueROV2 Heavy (8 x T200), von Benzon et al. 2022 Table A1; fresh water rho = 1000, g = 9.82 as in the paper's simulator ports",
    [VB22, PORT_VNF, BR_T200],
    BLUE_WATER,
    [blue_vehicle],
    [],
    {
        "water.density": "[vB22] simulator: rho = 1000 kg/m^3 (fresh water), as in [P-VNF] (rho=1000.0)",
        "water.gravity": "[vB22] simulator: g = 9.82 m/s^2, as in [P-VNF] (self.g = 9.82)",
        **THRUSTER_SOURCES,
    },
    thruster_lines,
)

# ----------------------------------------------------------------------------
# BlueROV2 Heavy + Reach Alpha 5 kinematics (4 revolute joints E, D, C, B)
# ----------------------------------------------------------------------------

REACH = (
    "[RSDK] Reach Robotics SDK, ROS2/reach_alpha_description/urdf/alpha_5.urdf.xacro and "
    "end_effectors/standard_jaws.urdf.xacro, github.com/Reach-Robotics/reach_robotics_sdk @ "
    "935ba1e10fb556174b28024b930f8b8e2a786b70 (Reach Robotics licence: use only with Reach products; we take numbers, no code)"
)
RKIN = (
    "[RKIN] RKinDLab/Reach_alpha_Blue_heavy_Sim, description/alpha/urdf/alpha_5_robot.urdf @ "
    "be992af67c23cd9b394ee388ff45584a7e2f1902 (package.xml: Apache-2.0): link masses"
)
KOLANO = (
    "[KOL] H. Kolano, UVMS-SysID-with-EAs, urdf/blue_rov_hardware_fixedjaw_pythonhack.urdf @ "
    "678b485feda2d1534be2751ceeaa3a11f06f2e20 (MIT): the same link masses marked 'Actual'"
)
PALMER = (
    "[EP] E. Palmer, Robotic-Decision-Making-Lab/alpha, alpha_description/xacro/end_effectors/standard_jaws.urdf.xacro @ "
    "5e1a6648b78584d207e79890bc3905b770892dcd (xacro/LICENSE: Reach Robotics terms): jaw masses 0.023 + 2 x 0.055 kg"
)
TUHH = (
    "[TUHH] HippoCampusRobotics/uvms, uvms_sim/config/alpha_base_tf_params_bluerov.yaml @ "
    "34ef28e397e9ef5355052b55a05ea18b93646c92 (no licence file): arm base at (0.203, 0, -0.1317) m, roll pi, in the BlueROV2 FLU base frame"
)
DERIVED = "derived from cylinders, not identified"

rho_b = BLUE_WATER["density"]
R_ALPHA = 0.020  # m, every Reach SDK collision cylinder has radius 0.020

# mount: TUHH FLU (0.203, 0, -0.1317), Rx(pi)  ->  FRD: p = T p = (0.203, 0, 0.1317), R = T Rx(pi) = I
mount_p = np.array([0.203, 0.0, 0.1317])
mount_R = np.eye(3)

# M3 inline module (fixed to the vehicle through alpha_base_link_joint): lumped into the vehicle
inline_len = 0.150
inline_part = solid_cylinder(0.341, R_ALPHA, inline_len, [-0.075, 0, 0], "x").moved(mount_R, mount_p)
inline_vol = cylinder_volume(R_ALPHA, inline_len)
inline_cb = mount_R @ np.array([-0.075, 0, 0]) + mount_p
veh_plus_inline = lump([blue_vehicle["part"], inline_part])
veh_vol = 0.0134 + inline_vol
veh_cb = (0.0134 * np.array([0, 0, -0.01]) + inline_vol * inline_cb) / veh_vol

alpha_vehicle = dict(blue_vehicle)
alpha_vehicle.update(
    {
        "part": veh_plus_inline,
        "volume": veh_vol,
        "cob": veh_cb,
        "sources": dict(
            blue_vehicle["sources"],
            mass="[vB22] 13.5 kg + Reach Alpha M3 inline base module 0.341 kg [RKIN][KOL], lumped (rigidly fixed to the vehicle)",
            com="lumped: vehicle CG at origin [vB22] + M3 inline module com at its collision-cylinder centre [RSDK], mounted per [TUHH]",
            inertia="lumped with the parallel-axis theorem: [vB22] diag(0.26, 0.23, 0.37) + M3 inline as a solid cylinder r = 0.02 m, l = 0.15 m [RSDK]",
            volume="[vB22] 0.0134 m^3 + M3 inline cylinder pi r^2 l (r = 0.02, l = 0.15) [RSDK]; "
            + DERIVED
            + " for the module",
            cob="volume-weighted: [vB22] CB (0, 0, -0.01) and the M3 inline cylinder centre",
            added_mass="[vB22] Table A1, unchanged: the M3 inline module's own added mass (< 3 % of the vehicle's) and drag are neglected",
        ),
    }
)


def arm_link_body(name, parent, parts_in_link, vols, hydro_cyl, joint, rho, src_mass, src_joint, extra=None):
    """parts_in_link: list of Part in link frame; vols: list of (volume, centroid);
    hydro_cyl: (radius, length, centre, axis) for added mass and cross-flow drag."""
    part = lump(parts_in_link)
    vol = sum(v for v, _ in vols)
    cob = sum(v * np.asarray(c, float) for v, c in vols) / vol
    r, l, c, ax = hydro_cyl
    a = AXES[ax]
    body = {
        "name": name,
        "parent": parent,
        "part": part,
        "added_mass": strip_added_mass(rho, r, l, ax),
        "linear_damping": [0.0] * 6,
        "quadratic_damping": [0.0] * 6,
        "volume": vol,
        "cob": cob,
        "hydro_origin": (np.asarray(c, float), [0.0, 0.0, 0.0]),
        "cylinder": {
            "start": np.asarray(c, float) - 0.5 * l * a,
            "axis": a,
            "length": l,
            "diameter": 2 * r,
            "cd": 1.2,
        },
        "joint": joint,
        "sources": {
            "mass": src_mass,
            "com": "uniform-density solid cylinder(s) of the link's collision geometry; " + DERIVED,
            "inertia": "uniform-density solid cylinder(s) about the com, parallel-axis lumped; " + DERIVED,
            "joint": src_joint,
            "volume": "sum of the link's cylinders pi r^2 l; " + DERIVED,
            "cob": "volume-weighted centroid of the link's cylinders; " + DERIVED,
            "added_mass": (
                f"strip theory on a cylinder d = {2 * r:.4g} m, l = {l:.4g} m along link {ax}, at hydro_origin (cylinder centre): "
                "normal Ca rho pi r^2 l (Ca = 1), axial 0.1 x displaced mass, rotation about normal axes Ca rho pi r^2 l^3/12, about the axis 0; "
                + DERIVED
            ),
            "linear_damping": "zero: no source gives it",
            "quadratic_damping": "zero: no source gives it (cross-flow drag is the cylinder entry)",
            "cylinder": "the same cylinder, cross-flow Cd = 1.2; " + DERIVED,
        },
    }
    if extra:
        body["sources"].update(extra)
    return body


A_SRC_MASS = "[RKIN] and [KOL] ('Actual'): {m} kg"
alpha_bodies = [alpha_vehicle]

# axis E: alpha_m3_inline_link -> alpha_m2_1_1_link, origin xyz (0 0 0.014), axis z
l_e = 0.033  # m2_1_1 cylinder from the E origin to the D origin height (choice; [EP] does the same)
alpha_bodies.append(
    arm_link_body(
        "m2_1_1_link",
        "vehicle",
        [solid_cylinder(0.194, R_ALPHA, l_e, [0, 0, l_e / 2], "z")],
        [(cylinder_volume(R_ALPHA, l_e), [0, 0, l_e / 2])],
        (R_ALPHA, l_e, [0, 0, l_e / 2], "z"),
        {
            "type": "revolute",
            "axis": [0, 0, 1],
            "xyz": mount_R @ np.array([0, 0, 0.014]) + mount_p,
            "rpy": [0, 0, 0],
        },
        rho_b,
        A_SRC_MASS.format(m=0.194),
        "[RSDK] alpha_axis_e: origin xyz (0, 0, 0.014) in alpha_m3_inline_link, axis (0, 0, 1); composed with the mount [TUHH] "
        "converted to FRD: base at (0.203, 0, 0.1317), rpy (0, 0, 0) (a choice)",
    )
)

# axis D: m2_1_1 -> m2_joint_link, xyz (-0.02 0 0.033), axis y.  Three collision cylinders in [RSDK].
l_d_main, l_boss = 0.145, 0.040
v_main, v_boss = cylinder_volume(R_ALPHA, l_d_main), cylinder_volume(R_ALPHA, l_boss)
m_d = 0.429
vt = v_main + 2 * v_boss
c_main, c_b1, c_b2 = [-0.02, 0, -0.0725], [0, 0, 0], [-0.040, 0, -0.1453]
alpha_bodies.append(
    arm_link_body(
        "m2_joint_link",
        "m2_1_1_link",
        [
            solid_cylinder(m_d * v_main / vt, R_ALPHA, l_d_main, c_main, "z"),
            solid_cylinder(m_d * v_boss / vt, R_ALPHA, l_boss, c_b1, "y"),
            solid_cylinder(m_d * v_boss / vt, R_ALPHA, l_boss, c_b2, "y"),
        ],
        [(v_main, c_main), (v_boss, c_b1), (v_boss, c_b2)],
        (R_ALPHA, l_d_main, c_main, "z"),
        {"type": "revolute", "axis": [0, 1, 0], "xyz": [-0.02, 0, 0.033], "rpy": [0, 0, 0]},
        rho_b,
        A_SRC_MASS.format(m=0.429) + ", split over the three [RSDK] collision cylinders by volume",
        "[RSDK] alpha_axis_d: origin xyz (-0.02, 0, 0.033), axis (0, 1, 0)",
        {
            "added_mass": "strip theory on the main cylinder d = 0.04 m, l = 0.145 m along link z at hydro_origin; the two 0.04 m joint bosses count in mass, volume and CB only; "
            + DERIVED
        },
    )
)

# axis C: m2_joint_link -> m2_1_2_link, xyz (-0.04 0 -0.1453) rpy (0 0 3.14159), axis y
l_c = 0.033
alpha_bodies.append(
    arm_link_body(
        "m2_1_2_link",
        "m2_joint_link",
        [solid_cylinder(0.115, R_ALPHA, l_c, [0.02, 0, l_c / 2], "z")],
        [(cylinder_volume(R_ALPHA, l_c), [0.02, 0, l_c / 2])],
        (R_ALPHA, l_c, [0.02, 0, l_c / 2], "z"),
        {"type": "revolute", "axis": [0, 1, 0], "xyz": [-0.04, 0, -0.1453], "rpy": [0, 0, 3.14159]},
        rho_b,
        A_SRC_MASS.format(m=0.115),
        "[RSDK] alpha_axis_c: origin xyz (-0.04, 0, -0.1453), rpy (0, 0, 3.14159) as written, axis (0, 1, 0)",
    )
)

# axis B: m2_1_2 -> m1_link, xyz (0.02 0 0.033) rpy (0 0 2.09439), axis (0 0 -1); jaws lumped (closed)
l_b = 0.10975
jaw_base_z = 0.09975  # alpha_jaws_joint origin in m1_link
finger_box = (0.012, 0.03, 0.09)
finger_c = [
    np.array([0, 0.0155 - 0.008, jaw_base_z + 0.0069 + 0.045]),
    np.array([0, -0.0155 + 0.008, jaw_base_z + 0.0069 + 0.045]),
]


def box_part(mass, dims, centre):
    a, b, c = dims
    return Part(
        mass,
        centre,
        np.diag([mass * (b * b + c * c) / 12, mass * (a * a + c * c) / 12, mass * (a * a + b * b) / 12]),
    )


jaw_tip_z = jaw_base_z + 0.0069 + 0.09  # finger pivot + finger box length: 0.19665
v_finger = finger_box[0] * finger_box[1] * finger_box[2]
m1_parts = [
    solid_cylinder(0.333, R_ALPHA, l_b, [0, 0, l_b / 2], "z"),
    solid_cylinder(0.023, R_ALPHA, 0.00975, [0, 0, jaw_base_z + 0.004875], "z"),
    box_part(0.055, finger_box, finger_c[0]),
    box_part(0.055, finger_box, finger_c[1]),
]
alpha_bodies.append(
    arm_link_body(
        "m1_link",
        "m2_1_2_link",
        m1_parts,
        [(cylinder_volume(R_ALPHA, l_b), [0, 0, l_b / 2]), (v_finger, finger_c[0]), (v_finger, finger_c[1])],
        (R_ALPHA, jaw_tip_z, [0, 0, jaw_tip_z / 2], "z"),
        {"type": "revolute", "axis": [0, 0, -1], "xyz": [0.02, 0, 0.033], "rpy": [0, 0, 2.09439]},
        rho_b,
        "[RKIN] and [KOL] ('Actual'): m1_link 0.333 kg, plus the standard jaws lumped at closed position: "
        "base 0.023 kg + 2 fingers 0.055 kg [EP] (total 0.466 kg)",
        "[RSDK] alpha_axis_b: origin xyz (0.02, 0, 0.033), rpy (0, 0, 2.09439), axis (0, 0, -1); the jaw axis_a (prismatic) is frozen closed",
        {
            "volume": "m1 cylinder pi r^2 l (r = 0.02, l = 0.10975, it already covers the jaw base) + two finger boxes 0.012 x 0.03 x 0.09 m [RSDK]; "
            + DERIVED,
            "added_mass": f"strip theory on one cylinder d = 0.04 m from the B joint to the jaw tip, l = {jaw_tip_z:.5g} m along link z, at hydro_origin; "
            + DERIVED,
        },
    )
)


def rate(body: dict, effort: float, velocity: float, src_effort: str, src_velocity: str) -> None:
    """Give a body's joint its actuator's torque limit [N m] and rated speed [rad/s], with their sources."""
    body["joint"].update(effort=effort, velocity=velocity)
    body["sources"].update({"joint.effort": src_effort, "joint.velocity": src_velocity})


# Actuator ratings: [RSDK] alpha_5.urdf.xacro writes <limit effort="9.0" ... velocity="0.5"/> on each of
# alpha_axis_e, d, c, b, and [RKIN]'s alpha_5_robot.urdf (generated from it) the same.
for b, axis in zip(alpha_bodies[1:], "edcb", strict=True):
    rate(
        b,
        9.0,
        0.5,
        f'[RSDK] alpha_axis_{axis}: <limit effort="9.0"> N m; [RKIN] alpha_axis_{axis} gives the same',
        f'[RSDK] alpha_axis_{axis}: <limit velocity="0.5"> rad/s; [RKIN] alpha_axis_{axis} gives the same',
    )

write_model(
    OUT / "bluerov2-heavy-alpha.toml",
    "# bluerov2-heavy-alpha: made by docs/presets/build.py from the sourced inputs; every number's source is in [sources] and docs/presets.md.\n"
    "# The arm's hydrodynamics are derived from cylinders, not identified.",
    "bluerov2-heavy-alpha",
    "BlueROV2 Heavy (von Benzon et al. 2022) with a Reach Alpha 5 arm (joints E, D, C, B; jaws closed), mounted under the front (a choice); arm hydrodynamics derived from cylinders, not identified",
    [VB22, PORT_VNF, BR_T200, REACH, RKIN, KOLANO, PALMER, TUHH],
    BLUE_WATER,
    alpha_bodies,
    [{"name": "end_effector", "body": "m1_link", "xyz": [0, 0, jaw_tip_z], "rpy": [0, 0, 0]}],
    {
        "water.density": "[vB22] simulator: rho = 1000 kg/m^3, as in [P-VNF]",
        "water.gravity": "[vB22] simulator: g = 9.82 m/s^2, as in [P-VNF]",
        "mount": "choice: arm base frame per [TUHH], converted FLU -> FRD: xyz (0.203, 0, 0.1317) m, rpy (0, 0, 0) in the vehicle frame; [TUHH]'s BlueROV2 base frame is taken to coincide with [vB22]'s CG origin (assumption)",
        "frames.end_effector": "jaw tip with the jaws closed: jaws joint z 0.09975 + finger pivot 0.0069 + finger length 0.09 [RSDK] = 0.19665 m along m1_link z",
        **THRUSTER_SOURCES,
    },
    thruster_lines,
)

# ----------------------------------------------------------------------------
# alpha5-fixed: the same Reach Alpha 5 arm on a fixed base, with the MKII datasheet's masses and volumes
# ----------------------------------------------------------------------------

DS = (
    "[DS] Reach Robotics, Reach Alpha MKII Kinematic and Dynamic Properties, Version 7, August 2022, Tables 2 and 3, "
    "as committed in github.com/Robotic-Decision-Making-Lab/reach @ 5e37b9df49fb1a47fb2c0b02ba641ef854d552f9, "
    "datasheets/Reach_Alpha_MK2_Kinematic_and_Dynamic_Properties_V007.pdf (transcribed in shared/reference/published/reach_alpha5_params.json)"
)
# [DS] Table 2 mass [kg] and Table 3 displaced volume [L], per datasheet link 0..4, matched to the [RSDK]
# links as the datasheet's figure and the json's comparison do: 0 base (M3 inline), 1 m2_1_1, 2 m2_joint,
# 3 m2_1_2, 4 m1 + jaws (closed, "includes interlocking jaws").
DS_LINKS = (
    ("base", 0, 0.234, 0.157),
    ("m2_1_1_link", 1, 0.161, 0.032),
    ("m2_joint_link", 2, 0.380, 0.218),
    ("m2_1_2_link", 3, 0.142, 0.032),
    ("m1_link", 4, 0.355, 0.134),
)
# Joint position limits [rad]: [RSDK] alpha_5.urdf.xacro <limit lower upper> on alpha_axis_e, d, c, b
# (the same lines as the ratings above). Other sets exist (the RDML driver's joint_limits.yaml, Kolano's
# trajectory generator); the URDF's are used so that ratings and limits come from one file.
ALPHA_LIMITS = {"e": (0.0, 6.3), "d": (0.0, 3.8), "c": (0.0, 3.5), "b": (0.0, 6.2)}

import copy

fixed_bodies = []
_, _, m_base, v_base_l = DS_LINKS[0]
fixed_bodies.append(
    {
        "name": "base",
        "part": solid_cylinder(m_base, R_ALPHA, inline_len, [-0.075, 0, 0], "x"),
        "volume": v_base_l * 1e-3,
        "cob": [-0.075, 0.0, 0.0],
        "sources": {
            "mass": f"[DS] Table 2 link 0 (base, M3 inline module): {m_base} kg; it is fixed, so it does not enter the dynamics",
            "com": "centre of the [RSDK] M3 inline collision cylinder (r = 0.02 m, l = 0.15 m along x, centre (-0.075, 0, 0)); "
            + DERIVED,
            "inertia": "uniform solid cylinder, the same cylinder; " + DERIVED,
            "volume": f"[DS] Table 3 link 0: {v_base_l} L",
            "cob": "the same cylinder's centre; " + DERIVED,
        },
    }
)
for b, (name, k, m_ds, v_ds_l), axis in zip(alpha_bodies[1:], DS_LINKS[1:], "edcb", strict=True):
    assert b["name"] == name
    nb = copy.deepcopy(b)
    scale = (
        m_ds / b["part"].mass
    )  # the same geometry at the datasheet's mass: uniform density, so I scales with m
    nb["part"] = Part(m_ds, b["part"].com, b["part"].inertia * scale)
    nb["volume"] = v_ds_l * 1e-3
    lo, hi = ALPHA_LIMITS[axis]
    nb["joint"].update(lower=lo, upper=hi)
    src = nb["sources"]
    src["mass"] = (
        f"[DS] Table 2 link {k}: {m_ds} kg"
        + (" (includes the interlocking jaws, closed)" if k == 4 else "")
        + "; spread over the [RSDK] collision geometry as in bluerov2-heavy-alpha"
    )
    src["inertia"] = (
        f"the bluerov2-heavy-alpha link's uniform-density cylinders scaled to the [DS] mass (x {scale:.4g}); "
        "the [DS] Table 2 tensors are in its Fig. 7 DH frames, not used (see docs/presets.md); " + DERIVED
    )
    src["com"] = (
        "as bluerov2-heavy-alpha: centroid of the [RSDK] collision cylinders (uniform density); " + DERIVED
    )
    src["volume"] = f"[DS] Table 3 link {k}: {v_ds_l} L"
    src["cob"] = (
        "centroid of the [RSDK] collision cylinders (the [DS] Table 3 CoB is in its DH frame); " + DERIVED
    )
    src["joint.lower"] = f'[RSDK] alpha_axis_{axis}: <limit lower="{lo:g}"> rad'
    src["joint.upper"] = f'[RSDK] alpha_axis_{axis}: <limit upper="{hi:g}"> rad'
    fixed_bodies.append(nb)
fixed_bodies[1]["parent"] = "base"
fixed_bodies[1]["joint"]["xyz"] = np.array([0.0, 0.0, 0.014])
fixed_bodies[1]["sources"]["joint"] = (
    "[RSDK] alpha_axis_e: origin xyz (0, 0, 0.014) in alpha_m3_inline_link (the fixed base), axis (0, 0, 1)"
)

write_model(
    OUT / "alpha5-fixed.toml",
    "# alpha5-fixed: made by docs/presets/build.py from the sourced inputs; every number's source is in [sources] and docs/presets.md.\n"
    "# The arm's hydrodynamics are derived from cylinders, not identified.",
    "alpha5-fixed",
    "Reach Alpha 5 (joints E, D, C, B; jaws closed) on a fixed base in fresh water, hanging down (base z along gravity): "
    "Reach SDK kinematics, ratings and limits, MKII datasheet masses and volumes; hydrodynamics derived from cylinders, not identified",
    [DS, REACH],
    BLUE_WATER,
    fixed_bodies,
    [{"name": "end_effector", "body": "m1_link", "xyz": [0, 0, jaw_tip_z], "rpy": [0, 0, 0]}],
    {
        "water.density": "fresh water rho = 1000 kg/m^3, as bluerov2-heavy-alpha (a choice, so that the two arms match)",
        "water.gravity": "g = 9.82 m/s^2, as bluerov2-heavy-alpha (a choice, so that the two arms match)",
        "base": "choice: the fixed base is the [RSDK] alpha_m3_inline_link frame, set equal to the earth frame (NED): joint E's axis points down along gravity, as on bluerov2-heavy-alpha's level vehicle",
        "frames.end_effector": "jaw tip with the jaws closed: jaws joint z 0.09975 + finger pivot 0.0069 + finger length 0.09 [RSDK] = 0.19665 m along m1_link z",
    },
    base=("fixed", "base"),
)

# ----------------------------------------------------------------------------
# paper-planar-thrusters: the paper's planar plant with four horizontal thrusters (x, y, yaw)
# ----------------------------------------------------------------------------

SUB = "[S] shared/research/substitute-parameters.md (the substitute set of uvms.UVMSParams.default())"
PP_HULL_R = 0.286  # m, [S] ODIN hull radius
PP_AXIS_THRUST = 150.0  # N per horizontal axis, [S] (UWSim thruster model)
PP_TC = 0.2  # s, [S] thruster time constant
# four thrusters at 45 deg round the hull, vectored as the BlueROV2 Heavy's horizontal four: each pushes at
# 45 deg to the body axes, so all four together give 4 F cos 45 along x or y
PP_F = PP_AXIS_THRUST / (4 * math.cos(PI / 4))
pp_thrusters = []
for i, (sx, sy) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1))):
    pos = PP_HULL_R * np.array([sx, sy, 0.0]) / math.sqrt(2.0)
    d = np.array([1.0, -sx * sy, 0.0]) / math.sqrt(2.0)
    pp_thrusters.append((f"T{i + 1}", pos, d))
# directions: T1 (+,+) and T4 (-,-) push along (1, -1)/sqrt2, T2 (+,-) and T3 (-,+) along (1, 1)/sqrt2:
# x from all four, y from the pairs' difference, yaw from the diagonals' difference
pp_u = np.linspace(-1.0, 1.0, 21)
pp_curve = PP_F * pp_u * np.abs(pp_u)


def write_paper_planar_thrusters() -> None:
    import tomllib

    base_text = (HERE.parents[1] / "src" / "uvms" / "models" / "presets" / "paper-planar.toml").read_text()
    d = tomllib.loads(base_text)
    lines = [
        "# paper-planar-thrusters: made by docs/presets/build.py: the paper-planar preset (scripts/paper_planar_preset.py)",
        "# with four horizontal thrusters added; their layout is a choice, see docs/presets.md.",
        "",
    ]
    body = base_text.split("\n[water]", 1)[1]
    head = [
        "format = 1",
        'name = "paper-planar-thrusters"',
        "description = "
        + fstr(
            "The paper's planar plant (paper-planar) with four horizontal thrusters vectored at 45 deg round the hull (x, y, yaw; allocation rank 3); the layout is a choice"
        ),
        "references = [\n" + "\n".join("  " + fstr(r) + "," for r in d["references"]) + "\n]",
        "",
        "[sources]",
        f'"thrusters.position" = {fstr(f"choice: at the [S] hull radius {PP_HULL_R} m, at 45 deg to the body axes in the horizontal plane (z = 0)")}',
        f'"thrusters.direction" = {fstr("choice: horizontal, at 45 deg to the body axes, the BlueROV2 Heavy pattern (see bluerov2-heavy): T1, T4 along (1, -1)/sqrt2, T2, T3 along (1, 1)/sqrt2")}',
        f'"thrusters.time_constant" = {fstr(f"[S] thruster time constant {PP_TC} s")}',
        f'"curves.uwsim_square" = {fstr(f"[S] UWSim thruster model ctf u|u|: thrust = F u|u| with F = {PP_AXIS_THRUST:g} N / (4 cos 45 deg) = {PP_F:.6g} N, so that the four give the [S] {PP_AXIS_THRUST:g} N per horizontal axis; u normalised to [-1, 1]")}',
        "",
        "[water]",
    ]
    tail = []
    for name, r, e in pp_thrusters:
        tail += [
            "",
            "[[thrusters]]",
            f"name = {fstr(name)}",
            f"position = {fvec(r)}",
            f"direction = {fvec(e)}",
            'curve = "uwsim_square"',
            f"time_constant = {fnum(PP_TC)}",
        ]
    tail += [
        "",
        "[curves.uwsim_square]",
        f"command = {fvec(pp_u)}",
        f"thrust = {fvec(pp_curve)}",
        'command_unit = "normalised (UWSim u / 1500)"',
    ]
    (OUT / "paper-planar-thrusters.toml").write_text(
        "\n".join(lines + head) + body.rstrip() + "\n" + "\n".join(tail) + "\n"
    )


write_paper_planar_thrusters()

# ----------------------------------------------------------------------------
# RexROV (UUV Simulator) + Oberon 7 arm (uuv_manipulators)
# ----------------------------------------------------------------------------

UUV = (
    "[UUV] UUV Simulator, uuv_descriptions/urdf/rexrov_base.xacro and rexrov.gazebo.xacro, robots/rexrov_oberon7.xacro, "
    "github.com/uuvsimulator/uuv_simulator @ bfb40cb153684a0703173117b6bbf4258e8e71c5 (Apache-2.0); "
    "values after Berg 2012 (MSc, NTNU, ROV SF 30k) and Dukan 2014 (PhD, NTNU)"
)
UUV_PLUGIN = (
    "[UUV-HM] UUV Simulator, uuv_gazebo_plugins/src/HydrodynamicModel.cc (same commit): HMFossen::ApplyHydrodynamicForces "
    "maps the link's FLU velocity ToNED (y -> -y, z -> -z) before applying added mass and damping, and D = -linear - quadratic|v|"
)
OBERON = (
    "[O7] UUV Simulator manipulators, oberon7/oberon7_description/urdf/serial_arm.xacro, parallel_gripper.xacro, "
    "parameters/serial_arm.xacro, parameters/parallel_gripper.xacro, github.com/uuvsimulator/uuv_manipulators @ "
    "1c73752f80ee0c4517bff8cb31316c12692775a0 (Apache-2.0)"
)
REX_WATER = {"density": 1028.0, "gravity": 9.81, "drag_points": 4}
rho_r = REX_WATER["density"]

# rigid body: URDF base_link is FLU; FRD = T (.) T with T = diag(1, -1, -1)
T3 = np.diag([1.0, -1.0, -1.0])
I_flu = np.array([[525.39, 1.44, 33.41], [1.44, 794.20, 2.6], [33.41, 2.6, 691.23]])
I_frd = T3 @ I_flu @ T3
rex_part = Part(1862.87, [0, 0, 0], I_frd)

MA_file = np.array(
    [
        [779.79, -6.8773, -103.32, 8.5426, -165.54, -7.8033],
        [-6.8773, 1222, 51.29, 409.44, -5.8488, 62.726],
        [-103.32, 51.29, 3659.9, 6.1112, -386.42, 10.774],
        [8.5426, 409.44, 6.1112, 534.9, -10.027, 21.019],
        [-165.54, -5.8488, -386.42, -10.027, 842.69, -1.1162],
        [-7.8033, 62.726, 10.775, 21.019, -1.1162, 224.32],
    ]
)
MA_rex = 0.5 * (MA_file + MA_file.T)  # (3,6) 10.774 vs (6,3) 10.775 in the file
D_lin_rex = [74.82, 69.48, 728.4, 268.8, 309.77, 105.0]
D_quad_rex = [748.22, 992.53, 1821.01, 672.0, 774.44, 523.27]
rex_vol, rex_cob = 1.83826, np.array([0.0, 0.0, -0.3])

# Oberon 7 parameters (serial_arm.xacro parameters), link bbox dims (width, length, height) and mesh coms
o7 = {
    "base": (0.198133, 0.282087, 0.155615, [-0.101581, -0.001371, -0.009781]),
    "shoulder_link": (0.136368, 0.184936, 0.239627, [0.039670, 0.005441, 0.017383]),
    "upper_arm": (0.141889, 0.616809, 0.127829, [0.312501, 0.017478, -0.000002]),
    "elbow_link": (0.243672, 0.245312, 0.155124, [0.125269, -0.074675, 0.0]),
    "forearm": (0.151455, 0.151505, 0.334827, [0.0, 0.0, 0.5 * 0.31595760629823427]),
    "wrist_link": (0.122758, 0.219204, 0.130374, [0.104016, 0.003308, -0.000027]),
}
grip = {
    "end_effector": (0.117427, 0.074326, 0.114298, [0.024426, 0.0, -0.000014]),
    "finger": (0.052970, 0.098653, 0.048524, [0.025268, -0.001931, -0.000079]),
    "finger_tip": (0.050457, 0.102050, 0.063000, [0.027744, 0.017278, 0.0]),
}
total_mass, total_volume = 54.0, 0.015564


def bbox(d):
    return d[0] * d[1] * d[2]


total_volume_bbox = (
    sum(bbox(v) for v in o7.values())
    + bbox(grip["end_effector"])
    + 2 * bbox(grip["finger"])
    + 2 * bbox(grip["finger_tip"])
)
o7_mass = {k: total_mass * bbox(v) / total_volume_bbox for k, v in o7.items()}
# parallel_gripper.xacro divides by total_volume (not total_volume_bbox): reproduced as written
g_mass = {k: total_mass * bbox(v) / total_volume for k, v in grip.items()}


def o7_part(k):
    w, l, h, c = o7[k]
    return box_inertial(o7_mass[k], w, l, h, c)


def g_part(k):
    w, l, h, c = grip[k]
    return box_inertial(g_mass[k], w, l, h, c)


# base lumped into the vehicle. Anchor: FLU xyz (1.3, -0.5, -0.615) rpy 0 -> FRD p = T p, R = T
anchor_p = T3 @ np.array([1.3, -0.5, -0.615])
anchor_R = T3  # = Rx(pi): rpy (pi, 0, 0)
base_part = o7_part("base").moved(anchor_R, anchor_p)
base_vol = (
    total_volume * bbox(o7["base"]) / total_volume_bbox
)  # the [O7] hydro model's own volume for the base
base_cb = base_part.com
rex_lumped = lump([rex_part, base_part])
rex_vol_l = rex_vol + base_vol
rex_cob_l = (rex_vol * rex_cob + base_vol * base_cb) / rex_vol_l

rex_vehicle = {
    "name": "vehicle",
    "part": rex_lumped,
    "added_mass": MA_rex,
    "linear_damping": D_lin_rex,
    "quadratic_damping": D_quad_rex,
    "volume": rex_vol_l,
    "cob": rex_cob_l,
    "sources": {
        "mass": f"[UUV] rexrov_base.xacro mass 1862.87 kg (Berg 2012 p. 28) + Oberon 7 base link {o7_mass['base']:.4f} kg [O7] (fixed anchor joint), lumped",
        "com": "[UUV] origin (0, 0, 0) for the RexROV + the Oberon 7 base com [O7] at its anchor, lumped",
        "inertia": "[UUV] ixx 525.39, ixy 1.44, ixz 33.41, iyy 794.20, iyz 2.6, izz 691.23 in FLU base_link, converted to FRD (ixy, ixz change sign), + Oberon 7 base box inertia [O7], parallel-axis lumped",
        "added_mass": "[UUV] rexrov.gazebo.xacro added_mass (Berg 2012 p. 28), already in FRD (NED body) axes and positive as [UUV-HM] applies it; no T M T; symmetrised: (3,6) 10.774 / (6,3) 10.775 -> 10.7745",
        "linear_damping": "[UUV] linear_damping -74.82 -69.48 -728.4 -268.8 -309.77 -105 (Berg 2012 p. 31), FRD, sign flipped to magnitudes",
        "quadratic_damping": "[UUV] quadratic_damping -748.22 -992.53 -1821.01 -672 -774.44 -523.27 (Berg 2012 p. 30), FRD, sign flipped to magnitudes",
        "volume": f"[UUV] volume 1.83826 m^3 (Berg 2012 p. 31) + Oberon 7 base {base_vol:.6f} m^3 from the [O7] hydro model (total_volume x bbox share)",
        "cob": "[UUV] center_of_buoyancy (0, 0, 0.3) in FLU -> (0, 0, -0.3) FRD (0.3 m above the CG), volume-weighted with the Oberon 7 base",
    },
}

rex_bodies = [rex_vehicle]


def o7_link(name, parent, parts, cyl, joint, src_joint, extra=None, mass_note=None):
    r, l, c, _ = cyl
    vol = cylinder_volume(r, l)
    part_mass = sum(p.mass for p in parts)
    return arm_link_body(
        name,
        parent,
        parts,
        [(vol, c)],
        cyl,
        joint,
        rho_r,
        mass_note
        or f"[O7] {part_mass:.6g} kg = 54 kg x link bbox volume / sum of bbox volumes (serial_arm.xacro link_box_inertial, as simulated)",
        src_joint,
        dict(
            {
                "com": "[O7] mesh centre of mass (MeshLab, in the xacro parameters)",
                "inertia": "[O7] link_box_inertial: m/12 (w^2 + h^2), m/12 (l^2 + h^2), m/12 (w^2 + l^2) of the mesh bounding box",
            },
            **(extra or {}),
        ),
    )


rex_bodies.append(
    o7_link(
        "shoulder_link",
        "vehicle",
        [o7_part("shoulder_link")],
        (0.5 * 0.136368, 0.239627, o7["shoulder_link"][3], "z"),
        {"type": "revolute", "axis": [0, 0, 1], "xyz": anchor_p, "rpy": [PI, 0, 0], "friction": 100.0},
        "[O7] joint azimuth: base -> shoulder_link, no origin (identity), axis z, damping 100 (friction 150 N m Coulomb omitted); "
        "composed with the anchor [UUV] rexrov_oberon7.xacro origin xyz (1.3, -0.5, -0.615) rpy 0 in FLU -> FRD xyz (1.3, 0.5, 0.615), rpy (pi, 0, 0)",
        {
            "added_mass": "strip theory on the [O7] collision cylinder r = 0.5 x 0.136368, l = 0.239627 along z at the com; derived from cylinders, not identified"
        },
    )
)
rex_bodies.append(
    o7_link(
        "upper_arm",
        "shoulder_link",
        [o7_part("upper_arm")],
        (0.5 * 0.141889, 0.616809, o7["upper_arm"][3], "x"),
        {
            "type": "revolute",
            "axis": [0, 0, 1],
            "xyz": [0.06955, 0.00015, 0.01536],
            "rpy": [0.5 * PI, 0, 0],
            "friction": 50.0,
        },
        "[O7] joint shoulder: origin xyz (0.06955, 0.00015, 0.01536) rpy (pi/2, 0, 0), axis z, damping 50 (Coulomb 150 omitted)",
    )
)
rex_bodies.append(
    o7_link(
        "elbow_link",
        "upper_arm",
        [o7_part("elbow_link")],
        (0.5 * 0.155124, 0.245312, o7["elbow_link"][3], "y"),
        {
            "type": "revolute",
            "axis": [0, 0, 1],
            "xyz": [0.55616, -0.01229, 0],
            "rpy": [0, 0, 0],
            "friction": 50.0,
        },
        "[O7] joint elbow: origin xyz (0.55616, -0.01229, 0) rpy 0, axis z, damping 50 (Coulomb 150 omitted)",
    )
)
rex_bodies.append(
    o7_link(
        "forearm",
        "elbow_link",
        [o7_part("forearm")],
        (0.5 * 0.151455, 0.334827, o7["forearm"][3], "z"),
        {
            "type": "revolute",
            "axis": [0, 0, 1],
            "xyz": [0.1349014, -0.1936267, 0],
            "rpy": [0.5 * PI, 0, 0],
            "friction": 300.0,
        },
        "[O7] joint roll: origin xyz (0.1349014, -0.1936267, 0) rpy (pi/2, 0, 0), axis z, damping 300 (Coulomb 1000 omitted)",
        {
            "com": "[O7] forearm_com (0, 0, 0.5 x 0.31595760629823427) (the forearm mesh volume is -nan in the xacro notes)"
        },
    )
)
rex_bodies.append(
    o7_link(
        "wrist_link",
        "forearm",
        [o7_part("wrist_link")],
        (0.5 * 0.130374, 0.219204, o7["wrist_link"][3], "x"),
        {
            "type": "revolute",
            "axis": [0, 0, 1],
            "xyz": [0, 0, 0.31595760629823427],
            "rpy": [-0.5 * PI, -0.5 * PI, 0],
            "friction": 10.0,
        },
        "[O7] joint pitch: origin xyz (0, 0, 0.31595760629823427) rpy (-pi/2, -pi/2, 0), axis z, damping 10 (Coulomb 10 omitted)",
    )
)

# gripper: end_effector link + two fingers + two finger tips, jaws closed (joint angles 0)
R_tipL = rpy_matrix(PI, 0, 0)
R_fR = rpy_matrix(PI, PI, PI)
fL_p, fR_p, tip_p = (
    np.array([0.0444267, 0.0391376, 0]),
    np.array([0.0444267, -0.0391376, 0]),
    np.array([0.06431, 0, 0]),
)
grip_parts = [
    g_part("end_effector"),
    g_part("finger").moved(np.eye(3), fL_p),
    g_part("finger_tip").moved(R_tipL, tip_p).moved(np.eye(3), fL_p),
    g_part("finger").moved(R_fR, fR_p),
    g_part("finger_tip").moved(np.eye(3), tip_p).moved(R_fR, fR_p),
]
grip_tip_x = (
    0.0444267 + 0.06431 + grip["finger_tip"][1]
)  # finger pivot + tip joint + tip bbox length: 0.21079
g_d, g_l = 0.10, grip_tip_x
rex_bodies.append(
    o7_link(
        "gripper",
        "wrist_link",
        grip_parts,
        (0.5 * g_d, g_l, [0.5 * g_l, 0, 0], "x"),
        {
            "type": "revolute",
            "axis": [1, 0, 0],
            "xyz": [0.19304, 0, 0],
            "rpy": [-0.5 * PI, 0, 0],
            "friction": 10.0,
        },
        "[O7] parallel_gripper.xacro joint wrist: wrist_link -> end_effector, origin xyz (0.19304, 0, 0) rpy (-pi/2, 0, 0), axis x, damping 10 (Coulomb 5 omitted); "
        "the URDF link end_effector is named 'gripper' here so that the frame 'end_effector' can sit at the jaw tip",
        {
            "com": "lumped: [O7] end_effector + 2 fingers + 2 finger tips at closed jaws, their mesh coms and joint origins",
            "inertia": "lumped (parallel axis) from the five [O7] link_box_inertial boxes",
            "added_mass": f"strip theory on a chosen cylinder d = {g_d} m (about the gripper base box 0.117 x 0.114 m), l = {g_l:.5g} m from the wrist joint to the jaw tip along x; derived from cylinders, not identified",
            "volume": f"the same chosen cylinder pi r^2 l (d = {g_d}, l = {g_l:.5g}); derived from cylinders, not identified",
        },
        mass_note=(
            f"[O7] lumped gripper {sum(p.mass for p in grip_parts):.6g} kg: end_effector {g_mass['end_effector']:.4g} + 2 x finger {g_mass['finger']:.4g} "
            f"+ 2 x finger_tip {g_mass['finger_tip']:.4g}; parallel_gripper.xacro computes these as 54 kg x bbox / total_volume "
            "(not total_volume_bbox as the arm links do), reproduced as written"
        ),
    )
)

# Actuator ratings: the active <limit effort velocity> of each joint in [O7] (serial_arm.xacro; the wrist's in
# parallel_gripper.xacro, its velocity ${gripper_velocity} = 0.15 from parameters/parallel_gripper.xacro). The
# commented-out alternative <limit> lines beside them in serial_arm.xacro are not used.
O7_RATINGS = (
    ("azimuth", "serial_arm.xacro", 200.0, 0.17),
    ("shoulder", "serial_arm.xacro", 5000.0, 0.17),
    ("elbow", "serial_arm.xacro", 300.0, 0.15),
    ("roll", "serial_arm.xacro", 1000.0, 0.25),
    ("pitch", "serial_arm.xacro", 50.0, 0.3),
    ("wrist", "parallel_gripper.xacro", 10.0, 0.15),
)
for b, (joint, xacro, effort, velocity) in zip(rex_bodies[1:], O7_RATINGS, strict=True):
    v_text = (
        '<limit velocity="${gripper_velocity}">, 0.15 in parameters/parallel_gripper.xacro,'
        if joint == "wrist"
        else f'<limit velocity="{velocity:g}">'
    )
    rate(
        b,
        effort,
        velocity,
        f'[O7] {xacro} joint {joint}: <limit effort="{effort:g}"> N m',
        f"[O7] {xacro} joint {joint}: {v_text} rad/s",
    )

# thrusters: [UUV] rexrov_actuators.xacro, eight thruster_module_first_order_basic_fcn_macro at
# FLU origins in base_link, each pushing along its own x axis (the snippet's default axis);
# FLU -> FRD: p = T p, d = T R(rpy) x. The lag is the macro's dyn_time_constant = 0.05 s. The
# thrust limit is UUV Simulator's thruster manager's (uuv_thruster_manager/config/rexrov/
# thruster_manager.yaml, max_thrust = 100000 N): in effect none, as in UUV Simulator.
D2R = PI / 180.0
rex_thruster_origins = [
    ((-0.890895, 0.334385, 0.528822), (0.0, -74.53, -53.21)),
    ((-0.890895, -0.334385, 0.528822), (0.0, -74.53, 53.21)),
    ((0.890895, 0.334385, 0.528822), (0.0, -105.47, 53.21)),
    ((0.890895, -0.334385, 0.528822), (0.0, -105.47, -53.21)),
    ((-0.412125, 0.505415, 0.129), (0.0, 0.0, 45.0)),
    ((-0.412125, -0.505415, 0.129), (0.0, 0.0, -45.0)),
    ((0.412125, 0.505415, 0.129), (0.0, 0.0, 135.0)),
    ((0.412125, -0.505415, 0.129), (0.0, 0.0, -135.0)),
]
REX_MAX_THRUST = 100000.0
rex_thruster_lines = []
for i, (xyz, rpy_deg) in enumerate(rex_thruster_origins):
    d = T3 @ rpy_matrix(*(a * D2R for a in rpy_deg)) @ np.array([1.0, 0.0, 0.0])
    rex_thruster_lines += [
        "",
        "[[thrusters]]",
        f"name = {fstr(f'thruster_{i}')}",
        f"position = {fvec(T3 @ np.array(xyz))}",
        f"direction = {fvec(d / np.linalg.norm(d))}",
        'curve = "uuv_max_thrust"',
        f"time_constant = {fnum(0.05)}",
    ]
rex_thruster_lines += [
    "",
    "[curves.uuv_max_thrust]",
    f"command = {fvec([-REX_MAX_THRUST, REX_MAX_THRUST])}",
    f"thrust = {fvec([-REX_MAX_THRUST, REX_MAX_THRUST])}",
    'command_unit = "N (the thruster manager\'s thrust demand)"',
]
REX_THRUSTER_SOURCES = {
    "thrusters.position": "[UUV] rexrov_actuators.xacro thruster_0..7 origin xyz in base_link (FLU), converted to FRD (y -> -y, z -> -z)",
    "thrusters.direction": "[UUV] rexrov_actuators.xacro: each thruster pushes along the x axis of its origin rpy (thruster_snippets.xacro's default axis), R = Rz(y) Ry(p) Rx(r), converted to FRD",
    "thrusters.time_constant": "[UUV] rexrov_actuators.xacro thruster_module_first_order_basic_fcn_macro dyn_time_constant = 0.05 s",
    "curves.uuv_max_thrust": "[UUV] uuv_control/uuv_thruster_manager/config/rexrov/thruster_manager.yaml max_thrust = 100000 N, conversion proportional: thrust equals the demand up to that limit (in effect none, as in UUV Simulator)",
}

write_model(
    OUT / "rexrov.toml",
    "# rexrov: made by docs/presets/build.py from the sourced inputs; every number's source is in [sources] and docs/presets.md.\n"
    "# A scaled design, not validated; the arm's hydrodynamics are derived from cylinders, not identified.",
    "rexrov",
    "RexROV work-class ROV (UUV Simulator description files, Apache-2.0) with the UUV Simulator Oberon 7 arm (azimuth, shoulder, elbow, roll, pitch, wrist; gripper closed); sea water rho = 1028",
    [UUV, UUV_PLUGIN, OBERON],
    REX_WATER,
    rex_bodies,
    [{"name": "end_effector", "body": "gripper", "xyz": [grip_tip_x, 0, 0], "rpy": [0, 0, 0]}],
    {
        "water.density": "[UUV] rexrov_oberon7.xacro / rexrov_default.xacro fluid_density 1028.0",
        "water.gravity": "9.81 m/s^2 (choice: UUV Simulator takes |g| from the Gazebo world, whose default is 9.8)",
        "mount": "[UUV] rexrov_oberon7.xacro: oberon7 anchor origin xyz (1.3, -0.5, -0.615) rpy (0, 0, 0) in rexrov/base_link (FLU); the anchor is a revolute joint with zero limits, treated as fixed",
        "frames.end_effector": f"jaw tip with the jaws closed: finger pivot x 0.0444267 + tip joint 0.06431 + tip bbox length 0.10205 = {grip_tip_x:.5g} m along gripper x, midway between the fingers",
        **REX_THRUSTER_SOURCES,
    },
    rex_thruster_lines,
)

# ----------------------------------------------------------------------------
# a summary for docs/presets.md
# ----------------------------------------------------------------------------
if __name__ == "__main__":
    print("oberon7 masses:", {k: round(v, 5) for k, v in o7_mass.items()})
    print("gripper masses:", {k: round(v, 5) for k, v in g_mass.items()})
    print("total_volume_bbox", total_volume_bbox, "base_vol", base_vol)
    print("rexrov lumped mass", rex_lumped.mass, "com", rex_lumped.com)
    print("rexrov vehicle volume", rex_vol_l, "cob", rex_cob_l)
    print(
        "alpha vehicle mass", veh_plus_inline.mass, "com", veh_plus_inline.com, "vol", veh_vol, "cob", veh_cb
    )
    for b in alpha_bodies[1:] + rex_bodies[1:]:
        print(
            b["name"],
            "m",
            round(b["part"].mass, 5),
            "com",
            np.round(b["part"].com, 5),
            "V",
            f"{b['volume']:.6g}",
            "cob",
            np.round(b["cob"], 5),
        )
        print("   added_mass", [f"{x:.4g}" for x in b["added_mass"]])
    print("MA_rex eig", np.linalg.eigvalsh(MA_rex))
