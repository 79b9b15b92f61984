"""``uvms model list|show|check|new|import|plot|animate|view``: the shipped machines, your model files, URDFs.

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


Source = Annotated[
    str,
    typer.Argument(help="A preset name (`uvms model list`), a model file (TOML) or a URDF (.urdf)."),
]
HydroOption = Annotated[
    Path | None,
    typer.Option(
        "--hydro",
        help="With a URDF: the water terms by link (TOML, docs/model-files.md); none = in vacuum.",
    ),
]


def _load(source: str, hydro: Path | None = None) -> object:
    import difflib

    from uvms.models import PRESETS, ModelError, load_file, preset

    if hydro is not None and not source.lower().endswith(".urdf"):
        raise fail(f"--hydro {hydro}: goes with a URDF (.urdf); {source} holds its own water terms")
    if source not in PRESETS and not Path(source).exists():
        if Path(source).suffix.lower() in (".urdf", ".toml"):
            raise fail(f"{source}: no such file")
        near = difflib.get_close_matches(source, PRESETS, n=1)
        hint = f"did you mean {near[0]!r}? " if near else ""
        raise fail(
            f"{source}: neither a preset nor a model file (TOML) or a URDF; {hint}"
            f"presets: {', '.join(PRESETS)}"
        )
    try:
        if source in PRESETS and not Path(source).exists():
            return preset(source)
        return load_file(source, hydro)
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


def show(source: Source, hydro: HydroOption = None) -> None:
    """Print a model as TOML: a preset, or a file after checking it (every problem at once).

    The output is itself a model file: loading it gives the same model. A URDF is read as ROS's
    forward-left-up and turned to forward-right-down unless it says `<uvms frame="frd"/>`
    (docs/model-files.md); `uvms model import` chooses the frame and adds thrusters.

    Examples
    --------
        uvms model show bluerov2-heavy-alpha

        uvms model show bluerov2-heavy-alpha > my-vehicle.toml

        uvms model show my-vehicle.toml

        uvms model show robot.urdf --hydro robot-hydro.toml
    """
    from uvms.models import to_toml

    sys.stdout.write(to_toml(_load(source, hydro)))  # type: ignore[arg-type]


def check(source: Source, hydro: HydroOption = None) -> None:
    """Check a model (every problem at once, exit 1) and say what it is: bodies, joints, thrusters.

    Examples
    --------
        uvms model check my-vehicle.toml

        uvms model check robot.urdf --hydro robot-hydro.toml
    """
    from uvms.model.multibody import Multibody
    from uvms.models import ModelSpec

    spec = _load(source, hydro)
    assert isinstance(spec, ModelSpec)
    model = Multibody(spec)
    thrusters = f"{len(spec.thrusters)} thrusters" if spec.thrusters else "no thrusters"
    err.print(
        f"{escape(source)}: ok: {escape(spec.name)}, a {spec.base.joint} base and "
        f"{len(spec.bodies) - 1} joints (nq = {model.nq}, nv = {model.nv}), {thrusters}, "
        f"water density {spec.water.density:g} kg/m³",
        highlight=False,
    )
    if not spec.thrusters and spec.base.joint != "fixed":
        err.print(
            "note: no thrusters: a scenario runs it with direct actuation (a force on every "
            "coordinate); for thrusters, uvms model import FILE --thrusters-from PRESET",
            highlight=False,
        )


def import_(
    urdf: Annotated[Path, typer.Argument(help="The URDF to read.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="The model file to write (TOML).")],
    hydro: HydroOption = None,
    thrusters: Annotated[
        Path | None,
        typer.Option(
            "--thrusters",
            help="A TOML file of [[thrusters]], [curves.NAME] and thruster_dofs, "
            "in the URDF root link's frame.",
        ),
    ] = None,
    thrusters_from: Annotated[
        str | None,
        typer.Option(
            "--thrusters-from", help="Copy the thrusters of this preset (`uvms model list`) as they are."
        ),
    ] = None,
    frame: Annotated[
        str | None,
        typer.Option(
            "--frame",
            help="The URDF's convention: flu (ROS; turned to FRD at the root) or frd; default: what the "
            "file says (<uvms frame=.../>), else flu.",
        ),
    ] = None,
    base: Annotated[
        str, typer.Option("--base", help="How the root link moves: free, planar or fixed.")
    ] = "free",
    force: Annotated[bool, typer.Option("--force", help="Overwrite the file if it exists.")] = False,
) -> None:
    """Write the model file of a URDF: kinematics and inertia, water terms, thrusters, in FRD.

    The file loads back to the same model (checked before it is written). The thrusters come
    from the hydro file, a thrusters file, or a preset (its T200s, for a BlueROV2-sized vehicle:
    positions in that vehicle's body frame). A ROS URDF (FLU, z up) is turned by 180° about x at
    its root, so the arm hangs under gravity as in ROS's z-up world (docs/model-files.md).

    Examples
    --------
        uvms model import robot.urdf --thrusters-from bluerov2-heavy --out robot.toml

        uvms model import robot.urdf --hydro robot-hydro.toml --thrusters thrusters.toml --out robot.toml

        uvms model import arm.urdf --frame frd --base fixed --out arm.toml --force
    """
    from uvms.models import ModelError, from_urdf, loads, to_toml

    if frame is not None and frame not in ("flu", "frd"):
        raise fail(f"--frame {frame!r}: must be flu (ROS, z up) or frd")
    if base not in ("free", "planar", "fixed"):
        raise fail(f"--base {base!r}: must be free, planar or fixed")
    if thrusters is not None and thrusters_from is not None:
        raise fail("--thrusters and --thrusters-from: give one source of thrusters, not both")
    if out.suffix.lower() != ".toml":
        raise fail(f"--out {out}: a model file is TOML; give a .toml file")
    if out.exists() and not force:
        raise fail(f"{out}: exists; give --force to overwrite it")
    try:
        spec = from_urdf(urdf, hydro, base, frame, thrusters, thrusters_from)
    except ModelError as exc:
        raise fail(str(exc)) from None
    text = to_toml(spec)
    if loads(text, str(out)) != spec:  # pragma: no cover - to_toml's contract, tested on every URDF
        raise fail(f"{out}: the model file would not load back to the same model; nothing written")
    write_new_file(out, text, force)
    err.print(
        f"wrote {escape(str(out))}: {escape(spec.description)}; {len(spec.bodies) - 1} joints, "
        f"{len(spec.thrusters)} thrusters",
        highlight=False,
    )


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
    source: Source,
    out: Annotated[
        Path, typer.Option("--out", help="Where to write, without suffix: OUT.png and OUT.svg.")
    ] = Path("model"),
    force: Annotated[bool, typer.Option("--force", help="Overwrite the figures if they exist.")] = False,
    hydro: HydroOption = None,
) -> None:
    """Draw a model at rest: the vehicle, the arm, frames, thrusters, CG and CB (PNG and SVG).

    A 3-D view beside the view from above and the view from port. The vehicle is the uniform box
    of its mass and inertia (the model holds no hull shape).

    Examples
    --------
        uvms model plot bluerov2-heavy-alpha --out alpha

        uvms model plot my-vehicle.toml --out my-vehicle --force

        uvms model plot robot.urdf --hydro robot-hydro.toml --out robot
    """
    spec = _load(source, hydro)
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
    source: str,
    seconds: float,
    current: tuple[float, float, float],
    out: Path,
    force: bool,
    hydro: Path | None = None,
) -> Any:
    """Check the options, then the released motion of ``source`` (:func:`uvms.plots.motion.released`)."""
    if not (math.isfinite(seconds) and 0 < seconds <= 600):
        raise fail(f"--seconds = {seconds!r}: must be a number in (0, 600] [s]")
    for axis, value in zip("xyz", current, strict=True):
        if not math.isfinite(value):
            raise fail(f"--current-{axis} = {value!r}: must be a finite number [m/s]")
    _check_out(out, [out], force)
    spec = _load(source, hydro)
    from uvms.plots.motion import released

    try:
        return released(spec, seconds, current)  # type: ignore[arg-type]
    except ValueError as exc:
        raise fail(str(exc)) from None


def animate(
    source: Source,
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
    hydro: HydroOption = None,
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
    motion = _released(source, seconds, (current_x, current_y, current_z), out, force, hydro)
    from uvms.cli.animate import with_progress
    from uvms.plots.views import animate_motion, still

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
    source: Source,
    out: Annotated[Path, typer.Option("--out", "-o", help="The page to write (.html).")] = Path("view.html"),
    seconds: Seconds = 5.0,
    current_x: CurrentX = 0.3,
    current_y: CurrentY = 0.1,
    current_z: CurrentZ = 0.0,
    force: Overwrite = False,
    hydro: HydroOption = None,
) -> None:
    """Write an interactive 3-D view of a model's motion: one self-contained HTML page.

    The motion of `uvms model animate`. Drag to orbit, wheel to zoom, a slider and a play button
    for time; nothing is fetched (the page holds its data and its small script). Prints the
    written file.

    Examples
    --------
        uvms model view bluerov2-heavy-alpha --out alpha.html

        uvms model view rexrov --seconds 2 --current-x 0 --out still.html --force

        uvms model view robot.urdf --hydro robot-hydro.toml --out robot.html
    """
    if out.suffix.lower() not in (".html", ".htm"):
        raise fail(f"--out {out}: the view is a web page; give a .html file")
    motion = _released(source, seconds, (current_x, current_y, current_z), out, force, hydro)
    from uvms.report.view3d import write_view

    try:
        path = write_view(motion, out)
    except (ValueError, OSError) as exc:
        raise fail(str(exc)) from None
    sys.stdout.write(f"{path}\n")


def register(app: typer.Typer) -> None:
    """Add the group ``model`` (list, show, check, new, import, plot, animate, view) to ``app``."""
    group = typer.Typer(
        help="Model files: the shipped vehicles and arms (presets), and your own.",
        no_args_is_help=True,
        rich_markup_mode=None,
    )
    add_commands(group, list_, show, check, new, import_, plot, animate, view)
    app.add_typer(group, name="model")
