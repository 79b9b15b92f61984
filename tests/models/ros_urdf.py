"""Write a uvms model as a ROS URDF (FLU, z up) and its hydro file: the test data of the import.

``python tests/models/ros_urdf.py`` writes ``data/bluerov2_alpha_ros.urdf`` and
``data/bluerov2_alpha_ros_hydro.toml`` from the preset ``bluerov2-heavy-alpha``, the way a ROS
package would hold it: the vehicle's link forward-left-up, so its inertia, centre of mass, centre of
buoyancy and the origins of what it carries are mapped by F = diag(1, -1, -1); every arm link in
its own frame, as the preset has it. Importing them (``uvms model import ... --thrusters-from
bluerov2-heavy``) must give the preset's dynamics back (tests/models/test_urdf_frames.py,
tests/cli/test_urdf_import.py); the thrusters are the preset's, copied as they are.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from uvms.fields import format_value
from uvms.models import ModelSpec, preset
from uvms.models.spec import rpy_matrix
from uvms.models.urdf import _rpy

DATA = Path(__file__).parent / "data"
PRESET = "bluerov2-heavy-alpha"
URDF = DATA / "bluerov2_alpha_ros.urdf"
HYDRO = DATA / "bluerov2_alpha_ros_hydro.toml"
F = np.diag([1.0, -1.0, -1.0])


def _n(x: object) -> str:
    return repr(float(x) + 0.0)  # type: ignore[arg-type]  # a plain float, no -0.0


def _v(values: object) -> str:
    return " ".join(_n(x) for x in values)  # type: ignore[attr-defined]


def _origin(xyz: object, R: np.ndarray) -> str:
    return f'<origin xyz="{_v(xyz)}" rpy="{_v(_rpy(R))}"/>'


def texts(spec: ModelSpec | None = None) -> tuple[str, str]:
    """The URDF and the hydro file (FLU) of ``spec`` (the preset by default)."""
    spec = spec or preset(PRESET)
    root = spec.base.body
    lines = [
        '<?xml version="1.0"?>',
        f"<!-- The preset {PRESET} written as a ROS URDF (forward-left-up, z up; REP 103), made by",
        "     tests/models/ros_urdf.py: the test data of `uvms model import`. Not a source of numbers. -->",
        f'<robot name="{spec.name}-ros">',
    ]
    for b in spec.bodies:
        flip = b.name == root
        inertia = b.inertia.matrix()
        com = np.asarray(b.com)
        if flip:
            inertia, com = F @ inertia @ F, F @ com
        lines += [
            f'  <link name="{b.name}">',
            "    <inertial>",
            f'      <origin xyz="{_v(com)}" rpy="0 0 0"/>',
            f'      <mass value="{b.mass!r}"/>',
            f'      <inertia ixx="{_n(inertia[0, 0])}" iyy="{_n(inertia[1, 1])}" izz="{_n(inertia[2, 2])}" '
            f'ixy="{_n(inertia[0, 1])}" ixz="{_n(inertia[0, 2])}" iyz="{_n(inertia[1, 2])}"/>',
            "    </inertial>",
            "  </link>",
        ]
        if b.joint is not None:
            j = b.joint
            R = rpy_matrix(j.rpy)
            xyz = np.asarray(j.xyz)
            if b.parent == root:
                R, xyz = F @ R, F @ xyz
            ranged = j.lower is not None and j.upper is not None
            kind = "prismatic" if j.type == "prismatic" else ("revolute" if ranged else "continuous")
            limit = "".join(
                f' {k}="{v!r}"'
                for k, v in (
                    ("effort", j.effort),
                    ("velocity", j.velocity),
                    ("lower", j.lower),
                    ("upper", j.upper),
                )
                if v is not None
            )
            lines += [
                f'  <joint name="{b.name}_joint" type="{kind}">',
                f'    <parent link="{b.parent}"/>',
                f'    <child link="{b.name}"/>',
                f"    {_origin(xyz, R)}",
                f'    <axis xyz="{_v(j.axis)}"/>',
                *([f"    <limit{limit}/>"] if limit else []),
                *([f'    <dynamics damping="{j.friction!r}"/>'] if j.friction else []),
                "  </joint>",
            ]
    for f in spec.frames:
        R, xyz = rpy_matrix(f.rpy), np.asarray(f.xyz)
        if f.body == root:
            R, xyz = F @ R, F @ xyz
        lines += [
            f'  <link name="{f.name}"/>',
            f'  <joint name="{f.name}_mount" type="fixed">',
            f'    <parent link="{f.body}"/>',
            f'    <child link="{f.name}"/>',
            f"    {_origin(xyz, R)}",
            "  </joint>",
        ]
    lines.append("</robot>")
    hydro = [
        f"# The water terms of {URDF.name} (the preset {PRESET}'s), by link, in each link's URDF frame:",
        "# the vehicle's forward-left-up. Made by tests/models/ros_urdf.py.",
        "[water]",
        *(f"{k} = {format_value(v)}" for k, v in spec.to_dict()["water"].items()),
    ]
    for b in spec.bodies:
        d = dict(spec.to_dict()["bodies"][spec.bodies.index(b)])
        keep = (
            "added_mass",
            "linear_damping",
            "quadratic_damping",
            "volume",
            "cob",
            "hydro_origin",
            "cylinder",
        )
        if b.name == root:
            assert b.hydro_origin is None
            assert b.cylinder is None
            assert np.ndim(b.added_mass) == 1
            d["cob"] = [float(x) + 0.0 for x in F @ np.asarray(b.cob)]
        hydro += ["", f"[links.{b.name}]", *(f"{k} = {format_value(d[k])}" for k in keep if k in d)]
    assert not math.isnan(spec.water.density)
    return "\n".join(lines) + "\n", "\n".join(hydro) + "\n"


if __name__ == "__main__":
    urdf, hydro = texts()
    URDF.write_text(urdf, encoding="utf-8")
    HYDRO.write_text(hydro, encoding="utf-8")
    print(URDF, HYDRO)
