"""A picture of a machine at one configuration: the vehicle, the arm, frames and thrusters.

:func:`geometry` computes what is drawn, in the earth frame (NED, metres), from the model's own
kinematics (:class:`~uvms.model.multibody.Multibody`); :func:`machine_figure` draws it in 3-D
beside its top and side projections, with "up" drawn upwards (−z, NED).

- **The vehicle** is drawn as the box of uniform density with its mass and its principal
  moments of inertia about its body axes (``a² = 6 (I_yy + I_zz − I_xx) / m`` and so on, at the
  centre of mass): the spec holds no hull shape, and this box has the vehicle's
  size where its inertia came from a real hull (BlueROV2 Heavy: 0.39 × 0.42 × 0.23 m against
  0.46 × 0.58 × 0.25 m measured over its frame).
- **The arm**: a segment from each joint to the next (the body origins), and each link's drag
  cylinder, if it has one, as a thick segment along its axis.
- **Frames**: every named frame (the end-effector among them) as a dot with its name.
- **Thrusters**: an arrow per thruster along its thrust direction.
- **CG and CB** of the whole machine: the centre of mass and the centre of buoyancy.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
from matplotlib.figure import Figure

from uvms.model.multibody import Multibody
from uvms.models import ModelSpec

__all__ = ["Geometry", "box_dimensions", "geometry", "machine_figure"]

Array = npt.NDArray[np.float64]
ARROW = 0.1
"""Length of a thruster's arrow [m] at the size of a BlueROV2; scaled with the vehicle's box."""


def box_dimensions(mass: float, inertia: Array) -> Array:
    """The sides [m] along the body axes of the uniform box with this mass and these moments.

    ``a² = 6 (I_yy + I_zz − I_xx) / m`` and so on, from the diagonal of the inertia about the
    centre of mass (products of inertia are left out: the box stays aligned with the body). A side
    that would be imaginary (a body far from box-like) is 0.
    """
    d = np.diag(np.asarray(inertia, dtype=np.float64))
    squares = 6.0 * (d.sum() - 2.0 * d) / mass
    return np.asarray(np.sqrt(np.clip(squares, 0.0, None)))


@dataclass(frozen=True)
class Geometry:
    """What :func:`machine_figure` draws, in the earth frame [m]."""

    box: Array
    """The vehicle's box: its 8 corners (8 × 3)."""
    joints: Array
    """Body origins from the base to the tip (bodies × 3): the arm's skeleton."""
    cylinders: list[tuple[str, Array, Array]]
    """(body, start, end) of each drag cylinder."""
    frames: dict[str, Array]
    """Named frames (not the bodies) → origin."""
    thrusters: list[tuple[str, Array, Array]]
    """(name, position, direction) of each thruster."""
    cg: Array
    cb: Array | None
    """Centre of buoyancy, or None if nothing displaces water."""


def geometry(spec: ModelSpec, q: Any = None) -> Geometry:
    """The drawn geometry of ``spec`` at ``q`` (default: the neutral configuration)."""
    model = Multibody(spec)
    q = model.neutral() if q is None else model.check_q(q)
    poses = {b.name: model.frame_pose(q, b.name) for b in spec.bodies}
    base = spec.bodies[0]
    R0, p0 = poses[base.name]
    sides = box_dimensions(base.mass, base.inertia.matrix())
    centre = p0 + R0 @ np.asarray(base.com)
    corners = [
        centre + R0 @ (0.5 * sides * np.array(signs)) for signs in itertools.product((-1.0, 1.0), repeat=3)
    ]
    cylinders = []
    for b in spec.bodies:
        if b.cylinder is not None:
            R, p = poses[b.name]
            start = p + R @ np.asarray(b.cylinder.start)
            cylinders.append((b.name, start, start + b.cylinder.length * (R @ np.asarray(b.cylinder.axis))))
    masses = np.array([b.mass for b in spec.bodies])
    cgs = np.array([poses[b.name][1] + poses[b.name][0] @ np.asarray(b.com) for b in spec.bodies])
    volumes = np.array([b.volume for b in spec.bodies])
    cbs = np.array([poses[b.name][1] + poses[b.name][0] @ np.asarray(b.cob) for b in spec.bodies])
    return Geometry(
        box=np.array(corners),
        joints=np.array([poses[b.name][1] for b in spec.bodies]),
        cylinders=cylinders,
        frames={f.name: model.frame_position(q, f.name) for f in spec.frames},
        thrusters=[
            (t.name, p0 + R0 @ np.asarray(t.position), R0 @ np.asarray(t.direction)) for t in spec.thrusters
        ],
        cg=masses @ cgs / masses.sum(),
        cb=volumes @ cbs / volumes.sum() if volumes.sum() > 0.0 else None,
    )


_EDGES = [(a, b) for a in range(8) for b in range(a + 1, 8) if bin(a ^ b).count("1") == 1]
"""The 12 edges of a box whose corners are numbered by their (x, y, z) sign bits."""
_VIEWS = (("top: seen from above", 1, 0), ("side: seen from port", 0, 2))
"""The projections: (title, horizontal axis, vertical axis). From above, north (x) points up
and east (y) right, as on a chart."""
_NAMES = {0: "x (north) [m]", 1: "y (east) [m]", 2: "up (−z) [m]"}


def _draw(ax: Any, g: Geometry, dims: tuple[int, ...], scale: float) -> None:
    def pts(a: Array) -> list[Array]:
        a = np.atleast_2d(a)
        return [a[:, d] if d != 2 else -a[:, d] for d in dims]  # up (−z) drawn upwards

    for a, b in _EDGES:
        ax.plot(*pts(g.box[[a, b]]), color="#7F7F7F", linewidth=1.0)
    ax.plot(*pts(g.joints), color="#0072B2", linewidth=1.5, marker="o", markersize=3, label="arm (joints)")
    for i, (_, s, e) in enumerate(g.cylinders):
        ax.plot(
            *pts(np.array([s, e])),
            color="#0072B2",
            linewidth=4,
            alpha=0.5,
            label="link cylinders" if i == 0 else None,
        )
    for i, (_, p, d) in enumerate(g.thrusters):
        ax.plot(
            *pts(np.array([p, p + scale * d])),
            color="#D55E00",
            linewidth=1.5,
            label="thrusters" if i == 0 else None,
        )
        ax.plot(*pts(p), color="#D55E00", marker=".", markersize=4)
    for name, p in g.frames.items():
        ax.plot(*pts(p), color="#009E73", marker="*", markersize=8, linestyle="none")
        ax.text(*[float(c[0]) for c in pts(p)], f" {name}", fontsize=7, color="#009E73")
    ax.plot(*pts(g.cg), color="black", marker="x", markersize=6, linestyle="none", label="CG")
    if g.cb is not None:
        ax.plot(*pts(g.cb), color="black", marker="+", markersize=8, linestyle="none", label="CB")


def machine_figure(spec: ModelSpec, q: Any = None) -> Figure:
    """The machine at ``q`` in 3-D, with its top and side projections (earth frame, up is up)."""
    g = geometry(spec, q)
    scale = ARROW * max(1.0, float(np.ptp(g.box, axis=0).max()) / 0.4)
    fig = Figure(figsize=(14.0, 4.8), layout="constrained")
    grid = fig.add_gridspec(1, 4, width_ratios=(1.25, 0.12, 1.0, 1.0))  # a gap for the 3-D labels
    ax3 = fig.add_subplot(grid[0, 0], projection="3d")
    _draw(ax3, g, (0, 1, 2), scale)
    ax3.set_xlabel(_NAMES[0])
    ax3.set_ylabel(_NAMES[1])
    ax3.set_zlabel(_NAMES[2])
    ax3.set_box_aspect(None)
    everything = np.vstack([g.box, g.joints, *[np.array([s, e]) for _, s, e in g.cylinders]])
    span = float(np.ptp(everything, axis=0).max()) / 2 + 0.05
    mid = 0.5 * (everything.max(axis=0) + everything.min(axis=0))
    ax3.set_xlim(mid[0] - span, mid[0] + span)
    ax3.set_ylim(mid[1] - span, mid[1] + span)
    ax3.set_zlim(-mid[2] - span, -mid[2] + span)
    ax3.set_title(spec.name)
    for k, (title, a, b) in enumerate(_VIEWS):
        ax = fig.add_subplot(grid[0, k + 2])
        _draw(ax, g, (a, b), scale)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_title(title)
        ax.set_xlabel(_NAMES[a])
        ax.set_ylabel(_NAMES[b])
        ax.grid(True, linewidth=0.3)
    fig.axes[1].legend(fontsize=7, loc="best")
    return fig
