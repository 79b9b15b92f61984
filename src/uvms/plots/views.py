"""A machine moving, drawn by its base: 2-D for a planar base, 3-D for the others; a PNG, a GIF or an MP4.

A planar base moves in the horizontal plane, so its motion is drawn from above alone (2-D, x north
up, y east right); a free or fixed base's in 3-D, beside its top and side projections.

``animate_motion(motion, "out/motion.gif")`` draws a :class:`uvms.plots.motion.Motion` (any run
that logs ``q``: a model, times and configurations) frame by frame; ``still(motion, "x.png")``
draws one frame. Each frame shows

- **the vehicle** as a box (:func:`uvms.plots.motion.vehicle_box`: the uniform box of the base's
  mass and inertia, centred on its centre of mass, turning with it), grey;
- **the arm** as a polyline through the joint origins to the end effector, blue, with dots at
  the joints;
- **the desired path** (dashed black, whole), if the motion has one, and **the end effector's
  trace** up to the frame's time (vermillion);
- **the current** as an arrow from the view's north-west-top corner, with its speed;
- the time.

NED is drawn as it is, not as "z up": in 3-D the z axis (down) is inverted so that depth goes
down on the screen, and so is y (east), which keeps the drawn axes a rotation of the real ones
(inverting z alone would show the machine's mirror image). Beside it, the view from above (x
north up, y east right, as on a chart) and from starboard (x north right, z down downwards),
where 3-D alone misleads: depth and distance along the line of sight cannot be told apart in one
projection. The limits cover the whole motion, so the view stays still.

The pieces are separate so that each can be checked: :class:`MotionScene` (the figure and the
artists each frame moves, with :meth:`MotionScene.state` to read them back) and the frame plan of
:func:`uvms.plots.animation.frame_plan`. Object-oriented matplotlib only: no pyplot state.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.text import Text

from uvms.atomic import atomic_write
from uvms.plots.motion import EDGES, Motion, Skeleton, skeleton
from uvms.plots.style import DESIRED_STYLE
from uvms.plots.video import DPI, IntArray, _writer, check_options, frame_plan, write_video

__all__ = ["MotionScene", "animate_motion", "box_edges", "still"]

Array = npt.NDArray[np.float64]

FIGSIZE = (13.0, 5.0)
"""Figure size [in] of the 3-D views; at :data:`uvms.plots.animation.DPI` a frame is 1170 × 450 pixels."""
FIGSIZE_2D = (6.4, 5.6)
"""Figure size [in] of a planar base's view from above."""
MARGIN = 0.08
"""Blank border around everything drawn, as a fraction of the largest extent."""
BOX_COLOUR = "#555555"
ARM_COLOUR = "#0072B2"
TRACE_COLOUR = "#D55E00"
CURRENT_COLOUR = "#009E73"
AXIS_NAMES = {0: "x north [m]", 1: "y east [m]", 2: "z down [m]"}
VIEWS = (("from above (x–y)", 1, 0), ("from starboard (x–z)", 0, 2))
"""The projections: (title, horizontal axis, vertical axis); z (down) is drawn downwards."""
CURRENT_SHARE = 0.25
"""Length of the current's arrow as a share of the view's span (at any speed but 0)."""


def _gaps(segments: Array) -> Array:
    """Segments (s, 2, 3) as one polyline with a NaN row between segments, (3 s, 3)."""
    out = np.full((len(segments), 3, 3), np.nan)
    out[:, :2] = segments
    return out.reshape(-1, 3)


def box_edges(corners: Array) -> Array:
    """The 12 edges (12, 2, 3) of a box given by its 8 corners (:class:`~uvms.plots.motion.Skeleton`)."""
    return np.array([[corners[a], corners[b]] for a, b in EDGES])


class MotionScene:
    """The figure of a motion's views and the artists each frame moves.

    A planar base (``motion.model.base == "planar"``) gets the view from above alone (2-D); a
    free or fixed base the 3-D view beside the views from above and from starboard.

    Built at the first of ``rows``; :meth:`update` moves everything to another row of the
    motion. The limits cover the box, the arm and the paths at every row of ``rows``.

    Parameters
    ----------
    motion
        What to draw.
    rows
        The rows that will be drawn (for the limits); default: all.

    Attributes
    ----------
    fig
        The figure: the 3-D axes :attr:`ax3` (None for a planar base), and :attr:`top` and
        :attr:`side` (None for a planar base) (equal aspect, m).
    box, arm, trace
        The 3-D artists (gids ``"box"``, ``"arm"``, ``"trace"``): the box's edges as one line
        with gaps, the arm's polyline, the end effector's trace up to the current row; for a
        planar base the view from above's.
    flat
        The same three per projection: ``flat[view][name]``, ``view`` in ``("top", "side")``
        (``("top",)`` for a planar base).
    clock
        The time text (gid ``"time"``).
    """

    def __init__(self, motion: Motion, rows: IntArray | None = None) -> None:
        self.motion = motion
        drawn = np.arange(len(motion.t)) if rows is None else np.asarray(rows, dtype=np.intp)
        self.skeleton: Skeleton = skeleton(motion)
        self.flat_only = motion.model.base == "planar"
        self.views = VIEWS[:1] if self.flat_only else VIEWS
        fig = Figure(figsize=FIGSIZE_2D if self.flat_only else FIGSIZE, dpi=DPI, layout="constrained")
        lo, hi = self._extent(drawn)
        mid, span = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo)) * (1 + MARGIN)
        path = motion.path
        self.flat: dict[str, dict[str, Line2D]] = {}
        if self.flat_only:
            self.ax3 = None
            self.top, self.side = fig.add_subplot(), None
            self._flat_views(fig, (self.top,), mid, span)
            lines = self.flat["top"]
            lines["box"].set_label("vehicle")
            lines["arm"].set_label("arm")
            lines["trace"].set_label("end effector")
            self.box: Any = lines["box"]  # a Line3D in the 3-D views
            self.arm: Any = lines["arm"]
            self.trace: Any = lines["trace"]
            self._finish(fig, self.top, drawn)
            return
        grid = fig.add_gridspec(1, 3, width_ratios=(1.25, 1.0, 1.0))
        ax3: Any = fig.add_subplot(grid[0, 0], projection="3d")  # mplot3d has no type stubs
        if path is not None:
            ax3.plot(path[:, 0], path[:, 1], path[:, 2], label="desired path", **DESIRED_STYLE)
        (box,) = ax3.plot([], [], [], color=BOX_COLOUR, linewidth=1.2, gid="box", label="vehicle")
        (arm,) = ax3.plot(
            [], [], [], color=ARM_COLOUR, linewidth=2.2, marker="o", markersize=3, gid="arm", label="arm"
        )
        (trace,) = ax3.plot([], [], [], color=TRACE_COLOUR, linewidth=1.4, gid="trace", label="end effector")
        self.box, self.arm, self.trace = box, arm, trace  # mplot3d Line3D
        for k, name in AXIS_NAMES.items():
            getattr(ax3, f"set_{'xyz'[k]}label")(name)
        ax3.set_xlim(mid[0] - span, mid[0] + span)
        ax3.set_ylim(mid[1] + span, mid[1] - span)  # inverted: with z, a rotation of NED
        ax3.set_zlim(mid[2] + span, mid[2] - span)  # inverted: depth goes down
        ax3.set_box_aspect((1.0, 1.0, 1.0))
        ax3.view_init(elev=25.0, azim=-130.0)
        self.current_arrow = self._current(ax3, mid, span)
        self.top = fig.add_subplot(grid[0, 1])
        self.side = fig.add_subplot(grid[0, 2])
        self.ax3 = ax3
        self._flat_views(fig, (self.top, self.side), mid, span)
        self._finish(fig, ax3, drawn)

    def _flat_views(self, fig: Figure, axes: tuple[Axes, ...], mid: Array, span: float) -> None:
        """The projections of :attr:`views` on ``axes``: the path, the moving lines, the current."""
        path = self.motion.path
        for (title, h, v), ax, key in zip(self.views, axes, ("top", "side"), strict=False):
            if path is not None:
                ax.plot(
                    path[:, h],
                    path[:, v],
                    label="desired path" if self.flat_only else "_path",
                    **DESIRED_STYLE,
                )
            lines = {
                "box": ax.plot([], [], color=BOX_COLOUR, linewidth=1.0)[0],
                "arm": ax.plot([], [], color=ARM_COLOUR, linewidth=2.0, marker="o", markersize=3)[0],
                "trace": ax.plot([], [], color=TRACE_COLOUR, linewidth=1.2)[0],
            }
            self.flat[key] = lines
            ax.set_xlim(mid[h] - span, mid[h] + span)
            ax.set_ylim(mid[v] - span, mid[v] + span)
            if v == 2:
                ax.invert_yaxis()  # depth goes down
            ax.set_aspect("equal", adjustable="box")
            ax.set_title(title, fontsize=9)
            ax.set_xlabel(AXIS_NAMES[h])
            ax.set_ylabel(AXIS_NAMES[v])
            ax.grid(visible=True, alpha=0.3)
            self._current_flat(ax, h, v, mid, span)

    def _finish(self, fig: Figure, main: Any, drawn: IntArray) -> None:
        """The time, the title and the legend (of ``main``'s lines), at the first drawn row."""
        self.clock: Text = fig.text(0.01, 0.98, "", va="top", ha="left", gid="time", fontfamily="monospace")
        fig.suptitle(self.motion.title or "", fontsize=11)
        handles: list[Artist] = [self.box, self.arm, self.trace]
        if self.motion.path is not None:
            handles.insert(0, main.get_lines()[0])
        fig.legend(handles=handles, loc="outside lower center", ncols=len(handles), frameon=False)
        self.update(int(drawn[0]))
        fig.draw_without_rendering()  # lay out once, then keep it: the view must not jitter
        fig.set_layout_engine(None)
        self.fig = fig

    def _extent(self, rows: IntArray) -> tuple[Array, Array]:
        s, m = self.skeleton, self.motion
        parts = [s.box[rows].reshape(-1, 3), s.arm[rows].reshape(-1, 3), m.ee]
        if m.path is not None:
            parts.append(m.path)
        points = np.concatenate(parts)
        return points.min(axis=0), points.max(axis=0)

    def _current(self, ax3: Any, mid: Array, span: float) -> Any:
        vc = np.asarray(self.motion.current)
        speed = float(np.linalg.norm(vc))
        corner = np.array([mid[0] + span, mid[1] - span, mid[2] - span])  # north, west, top
        if speed == 0.0:
            ax3.text(*corner, "no current", color=CURRENT_COLOUR, fontsize=8)
            return None
        d = CURRENT_SHARE * span * vc / speed
        ax3.text(*(corner + d), f" current {speed:.2f} m/s", color=CURRENT_COLOUR, fontsize=8)
        return ax3.quiver(*corner, *d, color=CURRENT_COLOUR, linewidth=1.8, arrow_length_ratio=0.25)

    def _current_flat(self, ax: Axes, h: int, v: int, mid: Array, span: float) -> None:
        vc = np.asarray(self.motion.current)
        speed = float(np.hypot(vc[h], vc[v]))
        if speed == 0.0:
            return
        start = np.array([mid[h] - 0.85 * span, mid[v] - 0.85 * span])  # top left (z inverted)
        d = CURRENT_SHARE * span * np.array([vc[h], vc[v]]) / speed
        ax.annotate(
            "",
            xy=tuple(start + d),
            xytext=tuple(start),
            arrowprops={"arrowstyle": "->", "color": CURRENT_COLOUR, "linewidth": 1.5},
        )

    def update(self, row: int) -> list[Artist]:
        """Move every moving artist to row ``row`` of the motion; return them."""
        s, m = self.skeleton, self.motion
        edges = _gaps(box_edges(s.box[row]))
        arm = s.arm[row]
        trace = m.ee[: row + 1]
        moved: list[Artist] = []
        if self.ax3 is not None:
            self.box.set_data_3d(edges[:, 0], edges[:, 1], edges[:, 2])
            self.arm.set_data_3d(arm[:, 0], arm[:, 1], arm[:, 2])
            self.trace.set_data_3d(trace[:, 0], trace[:, 1], trace[:, 2])
            moved += [self.box, self.arm, self.trace]
        for (_, h, v), key in zip(self.views, ("top", "side"), strict=False):
            lines = self.flat[key]
            for name, points in (("box", edges), ("arm", arm), ("trace", trace)):
                lines[name].set_data(points[:, h], points[:, v])
                moved.append(lines[name])
        self.clock.set_text(f"t = {m.t[row]:7.2f} s")
        moved.append(self.clock)
        return moved

    def state(self) -> dict[str, Any]:
        """What the 3-D artists show now, read back from them: for checks and tests.

        Keys: ``"box"`` (the drawn edges, (12, 2, 3) [m]), ``"arm"`` and ``"trace"`` (points as
        rows [m]), ``"top"`` and ``"side"`` (each ``{name: (n, 2) points}``), ``"time"``; for a
        planar base ``"top"`` and ``"time"`` alone.
        """

        def points(line: Any) -> Array:
            return np.column_stack([np.asarray(c, dtype=np.float64) for c in line.get_data_3d()])

        flat = {
            key: {name: np.asarray(line.get_xydata(), dtype=np.float64) for name, line in lines.items()}
            for key, lines in self.flat.items()
        }
        if self.ax3 is None:
            return {**flat, "time": self.clock.get_text()}
        gapped = points(self.box).reshape(-1, 3, 3)[:, :2]
        return {
            "box": gapped,
            "arm": points(self.arm),
            "trace": points(self.trace),
            **{
                key: {name: np.asarray(line.get_xydata(), dtype=np.float64) for name, line in lines.items()}
                for key, lines in self.flat.items()
            },
            "time": self.clock.get_text(),
        }


def still(motion: Motion, path: str | os.PathLike[str], row: int = -1) -> Path:
    """Write one frame of the motion's views (2-D or 3-D by its base) as a PNG, atomically.

    Parameters
    ----------
    motion
        What to draw.
    path
        The PNG to write (suffix ``.png``); missing folders are made.
    row
        The motion's row to draw; default the last (the whole trace).

    Raises
    ------
    ValueError
        If the suffix is not ``.png`` or ``row`` is not a row of the motion.
    """
    out = Path(path)
    if out.suffix.lower() != ".png":
        raise ValueError(f"{out}: a still is a .png")
    k = len(motion.t)
    if isinstance(row, bool) or not isinstance(row, int | np.integer) or not -k <= row < k:
        raise ValueError(
            f"row = {row!r}: must be a whole number in [{-k}, {k - 1}] (the motion has {k} rows)"
        )
    row = int(row) % k
    scene = MotionScene(motion, np.array([0, row], dtype=np.intp))
    scene.update(row)

    def write(tmp: Path) -> None:
        scene.fig.savefig(tmp, dpi=DPI, format="png")

    atomic_write(out, write)
    return out


def animate_motion(
    motion: Motion,
    path: str | os.PathLike[str],
    fps: int = 20,
    speed: float = 1.0,
    max_frames: int = 400,
    *,
    progress: Callable[[int, int], None] | None = None,
) -> Path:
    """Write a video of a motion: the view from above (a planar base), or 3-D beside the projections.

    Parameters
    ----------
    motion
        What to draw (:class:`uvms.plots.motion.Motion`).
    path
        The video: ``.gif`` (Pillow) or ``.mp4`` (needs ffmpeg). Missing folders are made.
    fps, speed, max_frames
        As :func:`uvms.plots.animation.animate`: frames per second of video, simulated seconds per
        second of video (default 1: real time), most frames.
    progress
        Called as ``progress(frame, frames)`` after each frame (``frame`` from 1).

    Returns
    -------
    Path
        The written file, written to a temporary file beside it and renamed.

    Raises
    ------
    ValueError
        If an option is invalid, the suffix is neither ``.gif`` nor ``.mp4``, or MP4 is asked for
        and ffmpeg is missing.
    """
    check_options(fps, speed, max_frames)
    out = Path(path)
    plan = frame_plan(motion.t, fps, speed, max_frames)
    writer = _writer(out, plan.fps)
    scene = MotionScene(motion, plan.rows)
    return write_video(out, writer, scene.fig, scene.update, plan.rows, progress)
