"""``uvms animate``: a run's vehicle and arm following the path, as a GIF or MP4.

Registered on the main app by :func:`register`. Like every command: check the options, one library
call (:func:`uvms.plots.animation.animate`), report. A progress bar goes to standard error (unless
``--quiet``), the written path to standard output, a mistake as one line on standard error with
exit code 1.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, TypeVar

import typer
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

from uvms.cli._common import Quiet, add_commands, check_target, err, fail

T = TypeVar("T")


def with_progress(target: str, quiet: bool, call: Callable[[Callable[[int, int], None]], T]) -> T:
    """``call(advance)`` with a progress bar for rendering ``target`` on standard error.

    ``advance(frame, frames)`` moves the bar; the bar shows only once rendering runs (no bar
    flashes up for a mistake), not at all when ``quiet``, and is gone when ``call`` returns or
    raises.
    """
    progress = Progress(
        TextColumn("rendering {task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeRemainingColumn(),
        console=err,
        transient=True,
        disable=quiet,
    )
    task = progress.add_task(target, total=None)

    def advance(frame: int, frames: int) -> None:
        if not progress.live.is_started:
            progress.start()
        progress.update(task, completed=frame, total=frames)

    try:
        return call(advance)
    finally:
        if progress.live.is_started:
            progress.stop()


def animate(
    run_dir: Annotated[
        Path,
        typer.Argument(
            help="A run directory: `uvms simulate --out DIR`, or a folder of `uvms compare --out`."
        ),
    ],
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            "-o",
            help="The video to write: .gif, or .mp4 (needs ffmpeg).",
            show_default="RUN_DIR/animation.gif",
        ),
    ] = None,
    old_output: Annotated[Path | None, typer.Option("--output", hidden=True)] = None,  # the old spelling
    fps: Annotated[int, typer.Option(help="Frames per second of video.")] = 20,
    speed: Annotated[float, typer.Option(help="Simulated seconds per second of video.")] = 10.0,
    force: Annotated[bool, typer.Option("--force", help="Overwrite the video if it exists.")] = False,
    quiet: Quiet = False,
) -> None:
    """Animate a run: the vehicle and arm following the path (the paper's Fig. 4 in motion).

    A spatial run (a folder of `uvms compare --scenario spatial --out`) is drawn in 3-D, beside
    its views from above and from starboard, with the path, the end-effector's trace and the
    current's arrow.

    Draws the desired path (dashed), the end-effector path up to each instant, the desired point,
    the hull, links and joints, and the time; at most 400 frames (spread out, each shown longer,
    if fps and speed ask for more). Prints the written file.

    Examples
    --------
        uvms simulate --out out/run && uvms animate out/run

        uvms animate out/run --speed 20 --fps 10 --out out/run-fast.gif

        uvms compare --out out && uvms animate out/csmc -o out/csmc.mp4

        uvms compare --scenario spatial --out sp && uvms animate sp/nftsmc_do --speed 5
    """
    from uvms.plots.animation import animate as render

    if fps < 1:
        raise fail(f"--fps = {fps!r}: must be a whole number >= 1")
    if not (math.isfinite(speed) and speed > 0):
        raise fail(f"--speed = {speed!r}: must be a finite number > 0")
    if out is not None and old_output is not None:
        raise fail("--output is the old spelling of --out: give one of them")
    output = out or old_output
    target = output or run_dir / "animation.gif"
    check_target(target, "--out")
    if target.exists() and not force:
        raise fail(f"--out {target}: exists; give --force to overwrite it")
    try:  # a run of either loop: animate() draws the machine's views, 2-D or 3-D by its base
        path = with_progress(
            str(target),
            quiet,
            lambda advance: render(run_dir, output, fps=fps, speed=speed, progress=advance),
        )
    except ValueError as exc:
        raise fail(str(exc)) from None
    except OSError as exc:  # the video's temporary file is the library's business: name the path given
        reason = exc.strerror or str(exc)
        raise fail(f"--out {target}: cannot write it: {reason}" if exc.filename else str(exc)) from None
    sys.stdout.write(f"{path}\n")


def register(app: typer.Typer) -> None:
    """Add ``animate`` to ``app`` as the command ``animate``."""
    add_commands(app, animate)
