"""The paper's Fig. 4 in motion: the vehicle and arm following the path, as a GIF or MP4.

``animate("out/run")`` reads a run directory (``run.parquet`` and ``run.json``, written by
``uvms simulate --out`` or :func:`uvms.io.save_run`) and writes ``out/run/animation.gif``. Each
frame shows the desired path (dashed black, whole), the end-effector path ``μ`` up to the frame's
time (in the run's colour, :func:`uvms.plots.style.colours`), the desired point ``μ_d`` at that time
(black cross), the UVMS drawn as in :func:`uvms.plots.fig4.draw_uvms` (hull circle with heading
tick, links, joints) and the time.

The pieces are separate so that each can be checked: :func:`load_run` (the log and the parameters),
:func:`frame_plan` (which log rows become frames, and for how long each is shown) and
:class:`Scene` (the figure and the artists that each frame moves). Object-oriented matplotlib
only: no pyplot state, nothing shown.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
from matplotlib.artist import Artist
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle
from matplotlib.text import Text

from uvms.io import RUN_INFO, RUN_LOG, load_log, read_run
from uvms.params import UVMSParams
from uvms.plots.fig4 import arm_points, draw_uvms
from uvms.plots.style import DESIRED_STYLE, colours, display_name
from uvms.plots.video import DPI, FramePlan, IntArray, _writer, check_options, frame_plan, write_video
from uvms.simulation.log import columns_of

Array = npt.NDArray[np.float64]

DEFAULT_NAME = "animation.gif"
"""File written into the run directory when no path is given."""
FIGSIZE = (7.0, 5.6)
"""Figure size [in]; at :data:`DPI` a frame is 630 × 504 pixels."""
MARGIN = 0.05
"""Blank border around everything the animation draws, as a fraction of the larger extent."""
RUN_FILES = (RUN_LOG, RUN_INFO)
PATH_COLUMNS = ("mu_x", "mu_y", "mu_d_x", "mu_d_y")
"""Log columns of the end-effector position ``μ`` and its desired value ``μ_d`` [m]."""


@dataclass(frozen=True)
class RunLog:
    """What the animation needs of a run: its label, the plant's parameters, and the log.

    Attributes
    ----------
    label
        The run's label, e.g. ``"nftsmc+do"``.
    params
        The plant's parameters (hull radius, arm base offset and link lengths are drawn).
    t
        Log times [s], shape (n,), increasing.
    q
        Generalised positions ``(x, y, ψ, θ1, θ2)`` [m, m, rad, rad, rad], shape (n, 5).
    mu, mu_d
        End-effector position and its desired value [m], each shape (n, 2).
    """

    label: str
    params: UVMSParams
    t: Array
    q: Array
    mu: Array
    mu_d: Array


def load_run(run_dir: str | os.PathLike[str]) -> RunLog:
    """Read the log and the plant's parameters of a run directory.

    Parameters
    ----------
    run_dir
        A directory holding ``run.parquet`` and ``run.json`` (``uvms simulate --out DIR``).

    Returns
    -------
    RunLog
        The rows whose time, pose and end-effector positions are all finite (an interrupted run
        keeps the rows up to its end).

    Raises
    ------
    ValueError
        If a file is missing or unreadable, lacks a column or the parameters, or has no finite row.
    """
    folder = Path(run_dir)
    missing = [name for name in RUN_FILES if not (folder / name).is_file()]
    if missing:
        raise ValueError(
            f"{folder}: no {' or '.join(missing)} here; run `uvms simulate --out DIR` first, then animate DIR"
        )
    record = read_run(folder)
    params = record.params
    try:
        log = load_log(folder)  # its ValueError names the file already
    except OSError as exc:
        raise ValueError(f"{folder / RUN_LOG}: cannot be read ({exc})") from None
    pose = columns_of(log.columns, "q")[:5]  # x, y [m], ψ, θ1, θ2 [rad]: the joints by their body's name
    columns = ["t", *pose, *PATH_COLUMNS]
    absent = [c for c in columns if c not in log.columns]
    if absent or len(pose) < 5:
        raise ValueError(f"{folder / RUN_LOG}: no column {', '.join(absent or ['q_* (5)'])}")
    values = log[columns].to_numpy(dtype=np.float64)
    values = values[np.all(np.isfinite(values), axis=1)]
    if len(values) == 0:
        raise ValueError(f"{folder / RUN_LOG}: no finite log row to draw")
    return RunLog(
        label=record.label,
        params=params,
        t=values[:, 0].copy(),
        q=values[:, 1:6].copy(),
        mu=values[:, 6:8].copy(),
        mu_d=values[:, 8:10].copy(),
    )


class Scene:
    """The figure of the animation and the artists each frame moves.

    Built at the first of ``rows``; :meth:`update` moves everything to another log row.
    The axes limits cover the whole run (paths, hull and arm at every planned frame), so the view
    stays still.

    Parameters
    ----------
    run
        The run to draw.
    rows
        The log rows that will be drawn (for the axes limits); default: all.

    Attributes
    ----------
    fig
        The figure: one axes with equal aspect, x and y in m, and a legend below it.
    hull, heading, links, joints
        The UVMS as :func:`uvms.plots.fig4.draw_uvms` draws it (gids ``"vehicle"``, ``"heading"``,
        ``"links"``, ``"joints"``); ``links`` runs from the base joint through the elbow to the
        end effector.
    path
        The end-effector path ``μ`` from the start to the current row (gid ``"path"``).
    target
        The desired point ``μ_d`` at the current row (gid ``"target"``).
    clock
        The time text (gid ``"time"``).
    """

    def __init__(self, run: RunLog, rows: IntArray | None = None) -> None:
        self.run = run
        drawn = np.arange(len(run.t)) if rows is None else np.asarray(rows)
        fig = Figure(figsize=FIGSIZE, dpi=DPI, layout="constrained")
        ax = fig.add_subplot()
        colour = colours([run.label])[run.label]
        (desired,) = ax.plot(run.mu_d[:, 0], run.mu_d[:, 1], label="desired", zorder=3, **DESIRED_STYLE)
        (self.path,) = ax.plot([], [], color=colour, linewidth=1.6, label=display_name(run.label), gid="path")
        hull, links, joints = draw_uvms(ax, run.params, run.q[drawn[0]])
        assert isinstance(hull, Circle)
        assert isinstance(links, Line2D)
        assert isinstance(joints, Line2D)
        self.hull, self.links, self.joints = hull, links, joints
        (self.heading,) = (line for line in ax.get_lines() if line.get_gid() == "heading")
        (self.target,) = ax.plot(
            [],
            [],
            "x",
            color="black",
            markersize=8,
            markeredgewidth=2,
            zorder=7,
            gid="target",
            label="desired point",
        )
        self.clock: Text = ax.text(
            0.02, 0.97, "", transform=ax.transAxes, va="top", ha="left", gid="time", fontfamily="monospace"
        )
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title(display_name(run.label))
        ax.grid(visible=True, alpha=0.3)
        lo, hi = _extent(run, drawn)
        pad = MARGIN * float(np.max(hi - lo))
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(lo[1] - pad, hi[1] + pad)
        handles: list[Artist] = [desired, self.path, self.target, hull, links, joints]
        fig.legend(handles=handles, loc="outside lower center", ncols=3, frameon=False)
        self.update(int(drawn[0]))
        fig.draw_without_rendering()  # lay out once, then keep it: the view must not jitter
        fig.set_layout_engine(None)  # not "none": its placeholder engine makes savefig draw twice
        self.fig = fig
        self.ax = ax

    def update(self, row: int) -> list[Artist]:
        """Move every moving artist to log row ``row``; return them."""
        run = self.run
        q = run.q[row]
        x, y, psi = (float(v) for v in q[:3])
        r = run.params.vehicle.hull_radius
        self.hull.set_center((x, y))
        self.heading.set_data([x, x + r * np.cos(psi)], [y, y + r * np.sin(psi)])
        points = arm_points(run.params, q)
        self.links.set_data(points[:, 0], points[:, 1])
        self.joints.set_data(points[:2, 0], points[:2, 1])
        self.path.set_data(run.mu[: row + 1, 0], run.mu[: row + 1, 1])
        self.target.set_data([run.mu_d[row, 0]], [run.mu_d[row, 1]])
        self.clock.set_text(f"t = {run.t[row]:7.2f} s")
        return [self.hull, self.heading, self.links, self.joints, self.path, self.target, self.clock]

    def state(self) -> dict[str, Any]:
        """What the artists show now, read back from them: for checks and tests.

        Keys: ``"hull"`` (centre [m]), ``"heading"``, ``"links"``, ``"joints"``, ``"path"``
        (points [m] as rows), ``"target"`` (point [m]) and ``"time"`` (the text).
        """
        return {
            "hull": np.asarray(self.hull.get_center(), float),
            "heading": np.asarray(self.heading.get_xydata(), float),
            "links": np.asarray(self.links.get_xydata(), float),
            "joints": np.asarray(self.joints.get_xydata(), float),
            "path": np.asarray(self.path.get_xydata(), float),
            "target": np.asarray(self.target.get_xydata(), float)[0],
            "time": self.clock.get_text(),
        }


def _extent(run: RunLog, rows: IntArray) -> tuple[Array, Array]:
    """Lower-left and upper-right corners [m] of the paths, and of the hull and arm at ``rows``."""
    r = run.params.vehicle.hull_radius
    arms = np.concatenate([arm_points(run.params, run.q[row]) for row in rows])
    hulls = run.q[rows, :2]
    points = np.concatenate([run.mu, run.mu_d, arms, hulls - r, hulls + r])
    lo: Array = points.min(axis=0)
    hi: Array = points.max(axis=0)
    return lo, hi


def _frames(
    run: RunLog, fps: int = 20, speed: float = 10.0, max_frames: int = 400
) -> tuple[Scene, FramePlan, list[dict[str, Any]]]:
    """The scene, the plan and what the artists show at each frame (:meth:`Scene.state`).

    The same scene and updates as :func:`animate` renders; the scene is left at the last frame.
    """
    plan = frame_plan(run.t, fps, speed, max_frames)
    scene = Scene(run, plan.rows)
    states = []
    for row in plan.rows:
        scene.update(int(row))
        states.append(scene.state())
    return scene, plan, states


def animate(
    run_dir: str | os.PathLike[str],
    path: str | os.PathLike[str] | None = None,
    fps: int = 20,
    speed: float = 10.0,
    max_frames: int = 400,
    *,
    progress: Callable[[int, int], None] | None = None,
) -> Path:
    """Write a video of the vehicle and arm following the path (the paper's Fig. 4 in motion).

    Parameters
    ----------
    run_dir
        A run directory: ``run.parquet`` and ``run.json`` (``uvms simulate --out DIR``, or each
        folder of ``uvms compare --out DIR``). A run of the general loop (``uvms compare
        --scenario spatial --out DIR``) is drawn by its machine's views
        (:func:`uvms.plots.views.animate_motion`: from above for a planar base, 3-D otherwise).
    path
        The video to write: ``.gif`` (Pillow) or ``.mp4`` (needs ffmpeg); default
        ``run_dir/animation.gif``. Missing folders are made.
    fps
        Frames per second of video, a whole number ≥ 1.
    speed
        Simulated seconds per second of video, > 0: at 10, a 200 s run plays in 20 s.
    max_frames
        Most frames to draw, ≥ 1; with fewer frames than ``fps`` and ``speed`` ask for, each is
        shown longer and the speed holds (:func:`frame_plan`).
    progress
        Called as ``progress(frame, frames)`` after each frame is drawn (``frame`` from 1).

    Returns
    -------
    Path
        The written file.

    Raises
    ------
    ValueError
        If an option is invalid, the directory holds no run, the suffix is neither ``.gif`` nor
        ``.mp4``, or an MP4 is asked for and ffmpeg is missing.

    Notes
    -----
    The video is written to a temporary file in the same folder and then renamed: a reader never
    sees half a video, and a failed write leaves an earlier file intact.
    """
    check_options(fps, speed, max_frames)
    out = Path(run_dir) / DEFAULT_NAME if path is None else Path(path)
    if out.suffix.lower() not in (".gif", ".mp4"):
        raise ValueError(f"{out}: unknown video format {out.suffix!r}; write a .gif or an .mp4")
    from uvms.io import is_general_run

    if is_general_run(run_dir):  # a general-loop run: its machine's views, 2-D or 3-D by its base
        from uvms.plots.motion import motion_of_folder
        from uvms.plots.views import animate_motion

        return animate_motion(motion_of_folder(run_dir), out, fps, speed, max_frames, progress=progress)
    run = load_run(run_dir)
    plan = frame_plan(run.t, fps, speed, max_frames)
    writer = _writer(out, plan.fps)
    scene = Scene(run, plan.rows)
    return write_video(out, writer, scene.fig, scene.update, plan.rows, progress)
