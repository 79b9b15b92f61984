"""Frames to video, for every animation: which log rows become frames, and the atomic GIF/MP4 write.

:func:`frame_plan` picks the log rows shown as frames (and the rate that keeps the asked speed),
:func:`check_options` refuses bad options before any work, :func:`write_video` renders a figure's
frames into a file atomically. Shared by the paper's animation (:mod:`uvms.plots.animation`) and
the machine views (:mod:`uvms.plots.views`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt
from matplotlib.animation import AbstractMovieWriter, FFMpegWriter, FuncAnimation, PillowWriter
from matplotlib.artist import Artist
from matplotlib.figure import Figure

from uvms.atomic import atomic_write

Array = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]

DPI = 90
"""Dots per inch of every rendered frame."""


@dataclass(frozen=True)
class FramePlan:
    """The log rows drawn as frames and how long each is shown.

    Attributes
    ----------
    rows
        Log row of each frame, shape (frames,), non-decreasing; the first is row 0.
    fps
        Frames per second of video; below the asked one when ``max_frames`` thinned the frames,
        so that the video still plays at the asked speed.
    """

    rows: IntArray
    fps: float


def check_options(fps: object, speed: object, max_frames: object) -> None:
    """``ValueError`` naming the option, its value and the rule, if an option is invalid.

    ``fps`` and ``max_frames`` must be whole numbers ≥ 1, ``speed`` a finite number > 0.
    """
    for name, value in (("fps", fps), ("max_frames", max_frames)):
        if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
            raise ValueError(f"{name} = {value!r}: must be a whole number >= 1")
    if (
        isinstance(speed, bool)
        or not isinstance(speed, int | float | np.integer | np.floating)
        or not (math.isfinite(speed) and speed > 0)
    ):
        raise ValueError(f"speed = {speed!r}: must be a finite number > 0 (simulated seconds per second)")


def frame_plan(t: Array, fps: int = 20, speed: float = 10.0, max_frames: int = 400) -> FramePlan:
    """Which log rows to draw so that the video plays ``speed`` simulated seconds per second.

    Parameters
    ----------
    t
        Log times [s], increasing.
    fps
        Frames per second of video.
    speed
        Simulated seconds per second of video.
    max_frames
        Most frames to draw.

    Returns
    -------
    FramePlan
        Frames every ``speed / fps`` simulated seconds from ``t[0]`` (each the nearest log row),
        shown at ``fps``. If that gives more than ``max_frames`` frames, ``max_frames`` frames
        spread evenly from ``t[0]`` to ``t[-1]`` instead, shown at the lower rate that keeps the
        speed.

    Raises
    ------
    ValueError
        If an option is invalid (:func:`check_options`).

    Notes
    -----
    If ``speed / fps`` is shorter than the log step (10 ms), consecutive frames repeat a row; a
    GIF encoder merges such identical frames into one shown longer, so the speed holds.
    """
    check_options(fps, speed, max_frames)
    span = float(t[-1] - t[0])
    step = speed / fps
    count = math.floor(span / step * (1 + 1e-12)) + 1
    if count <= max_frames:
        times, rate = t[0] + step * np.arange(count), float(fps)
    else:
        times = np.linspace(t[0], t[-1], max_frames)
        rate = (max_frames - 1) * speed / span
    after = np.searchsorted(t, times).clip(0, len(t) - 1)
    before = (after - 1).clip(0)
    rows = np.where(np.abs(t[before] - times) <= np.abs(t[after] - times), before, after)
    return FramePlan(rows=rows.astype(np.intp), fps=rate)


def _writer(path: Path, fps: float) -> AbstractMovieWriter:
    """A GIF writer for ``.gif``, an ffmpeg writer for ``.mp4``; ``ValueError`` otherwise."""
    # The stubs say the rate is an int; both writers take any positive one (Pillow turns it into
    # a frame duration in ms, ffmpeg into its -r argument), and a thinned plan needs a fraction.
    suffix = path.suffix.lower()
    if suffix == ".gif":
        return PillowWriter(fps=fps)  # type: ignore[arg-type]
    if suffix == ".mp4":
        if not FFMpegWriter.isAvailable():
            raise ValueError(
                f"{path}: writing MP4 needs ffmpeg, which was not found (looked for "
                "matplotlib's rcParams['animation.ffmpeg_path']); install ffmpeg or write a .gif"
            )
        return FFMpegWriter(fps=fps, codec="h264", extra_args=["-pix_fmt", "yuv420p"])  # type: ignore[arg-type]
    raise ValueError(f"{path}: unknown video format {path.suffix!r}; write a .gif or an .mp4")


def write_video(
    out: Path,
    writer: AbstractMovieWriter,
    fig: Figure,
    update: Callable[[int], list[Artist]],
    rows: IntArray,
    progress: Callable[[int, int], None] | None = None,
) -> Path:
    """Render ``update(row)`` for each of ``rows`` on ``fig`` into ``out`` with ``writer``, atomically.

    The video is written to a temporary file in the same folder and then renamed
    (:func:`uvms.atomic.atomic_write`); ``progress(frame, frames)`` is called after each frame
    (``frame`` from 1). Shared by the planar and the spatial animations.
    """

    def draw(row: int) -> list[Artist]:
        return update(int(row))

    def report(frame: int, frames: int) -> None:
        if progress is not None:
            progress(frame + 1, frames)

    def write(tmp: Path) -> None:
        animation = FuncAnimation(
            fig,
            draw,
            frames=[int(row) for row in rows],
            repeat=False,
            cache_frame_data=False,
        )
        animation.save(tmp, writer=writer, dpi=DPI, progress_callback=report)

    atomic_write(out, write)
    return out
