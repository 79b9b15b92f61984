"""``uvms model list|show|new|plot|animate|view``: the machines uvms ships, and your own model files.

A model file describes a vehicle and its arm with their water terms (docs/multibody.md); the
presets are such files, each number with its source (docs/presets.md).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.markup import escape

from uvms.cli._common import Quiet, add_commands, err, fail, new_table, show_table, write_new_file

DEFAULT_TEMPLATE = "bluerov2-heavy-alpha"


def _load(source: str) -> object:
    import difflib

    from uvms.models import PRESETS, ModelError, load_file, preset

    if source not in PRESETS and not Path(source).exists():
        near = difflib.get_close_matches(source, PRESETS, n=1)
        hint = f"did you mean {near[0]!r}? " if near else ""
        raise fail(f"{source}: neither a preset nor a model file; {hint}presets: {', '.join(PRESETS)}")
    try:
        if source in PRESETS and not Path(source).exists():
            return preset(source)
        return load_file(source)
    except ModelError as exc:
        raise fail(str(exc)) from None
    except ValueError as exc:
        raise fail(str(exc)) from None


def list_() -> None:
    """List the shipped models (presets): name, degrees of freedom, description.

    Examples
    --------
        uvms model list
    """
    from uvms.model.multibody import Multibody
    from uvms.models import PRESETS, preset

    table = new_table("The shipped models (uvms.models.PRESETS)")
    for column in ("name", "nq", "nv", "description"):
        table.add_column(column, overflow="fold" if column == "description" else "ellipsis")
    for name in PRESETS:
        spec = preset(name)
        model = Multibody(spec)
        table.add_row(name, str(model.nq), str(model.nv), escape(spec.description))
    show_table(table)


def show(
    source: Annotated[str, typer.Argument(help="A preset name (`uvms model list`) or a model file (TOML).")],
) -> None:
    """Print a model as TOML: a preset, or a file after checking it (every problem at once).

    The output is itself a model file: loading it gives the same model.

    Examples
    --------
        uvms model show bluerov2-heavy-alpha

        uvms model show bluerov2-heavy-alpha > my-vehicle.toml

        uvms model show my-vehicle.toml
    """
    from uvms.models import to_toml

    sys.stdout.write(to_toml(_load(source)))  # type: ignore[arg-type]


def new(
    file: Annotated[Path, typer.Argument(help="The model file to write (TOML).")],
    start: Annotated[
        str, typer.Option("--from", help="The preset to start from (`uvms model list`).")
    ] = DEFAULT_TEMPLATE,
    force: Annotated[bool, typer.Option("--force", help="Overwrite the file if it exists.")] = False,
) -> None:
    """Write a model file to edit: a preset, with its sources, as a start for your own machine.

    Examples
    --------
        uvms model new my-vehicle.toml

        uvms model new my-rov.toml --from rexrov
    """
    from uvms.models import PRESETS, to_toml

    if start not in PRESETS:
        raise fail(f"--from {start!r}: no such preset; presets: {', '.join(PRESETS)}")
    write_new_file(file, to_toml(_load(start)), force)  # type: ignore[arg-type]
    err.print(f"wrote {escape(str(file))} (from the preset {start})", highlight=False)


def plot(
    source: Annotated[str, typer.Argument(help="A preset name (`uvms model list`) or a model file (TOML).")],
    out: Annotated[
        Path, typer.Option("--out", help="Where to write, without suffix: OUT.png and OUT.svg.")
    ] = Path("model"),
    force: Annotated[bool, typer.Option("--force", help="Overwrite the figures if they exist.")] = False,
) -> None:
    """Draw a model at rest: the vehicle, the arm, frames, thrusters, CG and CB (PNG and SVG).

    A 3-D view beside the view from above and the view from port. The vehicle is the uniform box
    of its mass and inertia (the model holds no hull shape).

    Examples
    --------
        uvms model plot bluerov2-heavy-alpha --out alpha

        uvms model plot my-vehicle.toml --out my-vehicle --force
    """
    spec = _load(source)
    _check_out(out, [out.with_name(out.name + suffix) for suffix in (".png", ".svg")], force)
    from uvms.plots.machine import machine_figure
    from uvms.plots.style import save

    try:
        paths = save(machine_figure(spec), out)  # type: ignore[arg-type]
    except OSError as exc:
        raise fail(f"{out}: cannot write the figures: {exc.strerror or exc}") from None
    for path in paths:
        sys.stdout.write(f"{path}\n")


def _check_out(out: Path, files: list[Path], force: bool) -> None:
    """Refuse, in one line, ``files`` that are folders or exist (unless ``force``), or a missing folder."""
    for file in files:
        if file.is_dir():
            raise fail(f"{file}: is a directory")
        if file.exists() and not force:
            raise fail(f"{file}: exists; give --force to overwrite it")
    if not out.parent.is_dir():
        raise fail(f"--out {out}: the directory {out.parent} does not exist")


Seconds = Annotated[float, typer.Option(help="Duration of the motion [s].")]
CurrentX = Annotated[float, typer.Option(help="Ocean current along earth x (north) [m/s].")]
CurrentY = Annotated[float, typer.Option(help="Ocean current along earth y (east) [m/s].")]
CurrentZ = Annotated[float, typer.Option(help="Ocean current along earth z (down) [m/s].")]
Overwrite = Annotated[bool, typer.Option("--force", help="Overwrite the file if it exists.")]


def _released(
    source: str, seconds: float, current: tuple[float, float, float], out: Path, force: bool
) -> Any:
    """Check the options, then the released motion of ``source`` (:func:`uvms.plots.motion.released`)."""
    if not (math.isfinite(seconds) and 0 < seconds <= 600):
        raise fail(f"--seconds = {seconds!r}: must be a number in (0, 600] [s]")
    for axis, value in zip("xyz", current, strict=True):
        if not math.isfinite(value):
            raise fail(f"--current-{axis} = {value!r}: must be a finite number [m/s]")
    _check_out(out, [out], force)
    spec = _load(source)
    from uvms.plots.motion import released

    try:
        return released(spec, seconds, current)  # type: ignore[arg-type]
    except ValueError as exc:
        raise fail(str(exc)) from None


def animate(
    source: Annotated[str, typer.Argument(help="A preset name (`uvms model list`) or a model file (TOML).")],
    out: Annotated[
        Path,
        typer.Option("--out", "-o", help="The file to write: .gif, .mp4 (needs ffmpeg) or .png (a still)."),
    ] = Path("motion.gif"),
    seconds: Seconds = 5.0,
    current_x: CurrentX = 0.3,
    current_y: CurrentY = 0.1,
    current_z: CurrentZ = 0.0,
    fps: Annotated[int, typer.Option(help="Frames per second of video.")] = 20,
    speed: Annotated[float, typer.Option(help="Simulated seconds per second of video.")] = 1.0,
    force: Overwrite = False,
    quiet: Quiet = False,
) -> None:
    """Animate a model in 3-D: the vehicle released at rest in a current, its arm sweeping.

    No force on the vehicle; each joint follows a sine (docs/report.md, "3-D views"). The 3-D
    view (depth drawn downwards) beside the views from above and from starboard: the vehicle's
    box, the arm, the end effector's trace and the current. A .png is the last frame. Prints the
    written file.

    Examples
    --------
        uvms model animate bluerov2-heavy-alpha --out alpha.gif

        uvms model animate rexrov --seconds 10 --current-y 0.5 --out rexrov.png

        uvms model animate my-vehicle.toml --fps 10 --out mine.mp4 --force
    """
    suffix = out.suffix.lower()
    if suffix not in (".gif", ".mp4", ".png"):
        raise fail(f"--out {out}: unknown format {out.suffix!r}; write a .gif, an .mp4 or a .png")
    if fps < 1:
        raise fail(f"--fps = {fps!r}: must be a whole number >= 1")
    if not (math.isfinite(speed) and speed > 0):
        raise fail(f"--speed = {speed!r}: must be a finite number > 0")
    motion = _released(source, seconds, (current_x, current_y, current_z), out, force)
    from uvms.cli.animate import with_progress
    from uvms.plots.spatial import animate_motion, still

    try:
        if suffix == ".png":
            path = still(motion, out)
        else:
            path = with_progress(
                str(out), quiet, lambda advance: animate_motion(motion, out, fps, speed, progress=advance)
            )
    except (ValueError, OSError) as exc:
        raise fail(str(exc)) from None
    sys.stdout.write(f"{path}\n")


def view(
    source: Annotated[str, typer.Argument(help="A preset name (`uvms model list`) or a model file (TOML).")],
    out: Annotated[Path, typer.Option("--out", "-o", help="The page to write (.html).")] = Path("view.html"),
    seconds: Seconds = 5.0,
    current_x: CurrentX = 0.3,
    current_y: CurrentY = 0.1,
    current_z: CurrentZ = 0.0,
    force: Overwrite = False,
) -> None:
    """Write an interactive 3-D view of a model's motion: one self-contained HTML page.

    The motion of `uvms model animate`. Drag to orbit, wheel to zoom, a slider and a play button
    for time; nothing is fetched (the page holds its data and its small script). Prints the
    written file.

    Examples
    --------
        uvms model view bluerov2-heavy-alpha --out alpha.html

        uvms model view rexrov --seconds 2 --current-x 0 --out still.html --force
    """
    if out.suffix.lower() not in (".html", ".htm"):
        raise fail(f"--out {out}: the view is a web page; give a .html file")
    motion = _released(source, seconds, (current_x, current_y, current_z), out, force)
    from uvms.report.view3d import write_view

    try:
        path = write_view(motion, out)
    except (ValueError, OSError) as exc:
        raise fail(str(exc)) from None
    sys.stdout.write(f"{path}\n")


def register(app: typer.Typer) -> None:
    """Add the group ``model`` (``list``, ``show``, ``new``, ``plot``, ``animate``, ``view``) to ``app``."""
    group = typer.Typer(
        help="Model files: the shipped vehicles and arms (presets), and your own.",
        no_args_is_help=True,
        rich_markup_mode=None,
    )
    add_commands(group, list_, show, new, plot, animate, view)
    app.add_typer(group, name="model")
