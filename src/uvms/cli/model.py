"""``uvms model list|show|new|plot``: the machines uvms ships, and model files of your own.

A model file describes a vehicle and its arm with their water terms (docs/multibody.md); the
presets are such files, each number with its source (docs/presets.md).
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape
from rich.table import Table

from uvms.cli._common import add_commands, err, fail, show_table, write_new_file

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

    table = Table(title="uvms.models.PRESETS")
    for column in ("name", "nq", "nv", "description"):
        table.add_column(column)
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
    files = [out.with_name(out.name + suffix) for suffix in (".png", ".svg")]
    for file in files:
        if file.is_dir():
            raise fail(f"{file}: is a directory")
        if file.exists() and not force:
            raise fail(f"{file}: exists; give --force to overwrite it")
    if not out.parent.is_dir():
        raise fail(f"--out {out}: the directory {out.parent} does not exist")
    from uvms.plots.machine import machine_figure
    from uvms.plots.style import save

    try:
        paths = save(machine_figure(spec), out)  # type: ignore[arg-type]
    except OSError as exc:
        raise fail(f"{out}: cannot write the figures: {exc.strerror or exc}") from None
    for path in paths:
        sys.stdout.write(f"{path}\n")


def register(app: typer.Typer) -> None:
    """Add the group ``model`` (``list``, ``show``, ``new``, ``plot``) to ``app``."""
    group = typer.Typer(
        help="Model files: the shipped vehicles and arms (presets), and your own.",
        no_args_is_help=True,
        rich_markup_mode=None,
    )
    add_commands(group, list_, show, new, plot)
    app.add_typer(group, name="model")
