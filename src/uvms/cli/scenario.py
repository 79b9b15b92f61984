"""``uvms scenario show``, ``check``, ``new`` and ``convert``: scenario files from the command line.

Each command loads and validates (the built-in configuration or a file), makes one library call
and writes its output: the TOML on standard output, or the template file. A bad file exits with
code 1 and one line per problem on standard error, never a traceback.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.markup import escape

from uvms.cli._common import add_commands, err, fail, stdout, write_new_file
from uvms.cli._source import ModelOpt

if TYPE_CHECKING:
    from collections.abc import Callable

    from uvms.config import Config, GeneralConfig

BUILTIN = "paper"


def load(source: str | Path) -> Config | GeneralConfig:
    """The configuration named ``source``: ``paper`` or ``spatial`` (built in), or a file's path.

    ``paper`` is the paper's scenario in the general form (:func:`uvms.config.convert.paper_config`),
    as ``uvms scenario new`` writes it. A file of either form, read
    by the one loader (:func:`uvms.config.load`). The paper's γ = 1.4 ≤ p/q ``GainWarning`` is not
    repeated here: it is the documented default.
    """
    from uvms.config import default_general_config
    from uvms.config import load as load_file
    from uvms.config.convert import paper_config
    from uvms.controllers import quiet_gains

    built_in: dict[str, Callable[[], Config | GeneralConfig]] = {
        "paper": paper_config,
        "spatial": default_general_config,
    }
    with quiet_gains():
        if str(source) in built_in and not Path(source).exists():
            return built_in[str(source)]()
        return load_file(source)


def show(
    source: Annotated[
        str,
        typer.Argument(help="`paper` or `spatial` (the built-in scenarios) or a scenario file (TOML)."),
    ] = BUILTIN,
    model: ModelOpt = None,
) -> None:
    """Print a scenario as TOML: a built-in one, or a file (of either form) after checking it.

    The output is itself a scenario file: `uvms scenario show` of it gives the same text. The
    built-in `paper` prints in the general form, the one every machine shares (machine
    paper-planar); a paper-planar file prints in its own form. A file
    with mistakes prints every one of them (file, field, value, what is allowed) and exits with 1.
    With --model NAME|FILE (and no SOURCE, or spatial), the general scenario on that machine:
    what `uvms simulate --model NAME` runs.

    Examples
    --------
        uvms scenario show

        uvms scenario show my-scenario.toml

        uvms scenario show spatial > spatial.toml

        uvms scenario show --model alpha5-fixed

        uvms scenario show > base.toml
    """
    from uvms.cli._common import UserError
    from uvms.cli._source import model_config
    from uvms.config import ConfigError, to_toml

    try:
        if model is not None and source not in (BUILTIN, "spatial"):
            raise UserError(
                f"--model {model}: goes with no SOURCE (or spatial); {source} names its own machine"
            )
        config = load(source) if model is None else model_config(model)
    except (ConfigError, UserError) as exc:
        raise fail(str(exc)) from None
    sys.stdout.write(to_toml(config))


def check(
    source: Annotated[str, typer.Argument(help="A scenario file (TOML), planar or spatial.")],
) -> None:
    """Check a scenario file: one line saying what it holds, or every mistake (exit code 1).

    The line goes to standard output; the mistakes, one per line, to standard error.

    Examples
    --------
        uvms scenario check my-scenario.toml
    """
    from uvms.config import ConfigError

    try:
        config = load(source)
    except ConfigError as exc:
        raise fail(str(exc)) from None
    what = config.summary()
    stdout.print(f"{escape(str(source))}: {escape(what)}", highlight=False, soft_wrap=True)


def new(
    file: Annotated[Path, typer.Argument(help="The scenario file to write (TOML).")],
    spatial: Annotated[
        bool,
        typer.Option(
            "--spatial", help="Write the spatial scenario (a BlueROV2 Heavy with an arm, docs/spatial.md)."
        ),
    ] = False,
    force: Annotated[bool, typer.Option("--force", help="Overwrite the file if it exists.")] = False,
    model: Annotated[
        str | None,
        typer.Option(
            "--model",
            help="The machine, a preset or a model file (e.g. from `uvms model import`), at its own "
            "defaults, checked against the scenario before the file is written.",
        ),
    ] = None,
    planar: Annotated[
        bool,
        typer.Option(
            "--planar",
            help="Write the paper's scenario in the older paper-planar form (a top-level [params]), "
            "which loads as before; the default writes it in the general form.",
        ),
    ] = False,
) -> None:
    """Write an annotated scenario file: a built-in scenario, each field with its unit and source.

    The paper's scenario in the general form (the machine paper-planar), with --spatial the
    spatial one, with --model NAME|FILE that machine at its defaults. Edit it, check it with
    `uvms scenario check FILE` and run it with `uvms simulate --scenario FILE`.

    Examples
    --------
        uvms scenario new my-scenario.toml

        uvms scenario new my-spatial.toml --spatial

        uvms scenario new my-rov.toml --model my-rov.model.toml

        uvms scenario new my-scenario.toml --force
    """
    from uvms.cli._common import UserError
    from uvms.config import ConfigError
    from uvms.controllers import quiet_gains

    if planar and (spatial or model is not None):
        given = "--spatial" if spatial else f"--model {model}"
        raise fail(
            f"--planar: goes with neither --spatial nor --model (given {given}); the paper-planar "
            "form holds the paper's plant only"
        )
    try:
        with quiet_gains():  # the defaults' warnings are documented
            text = _text(file, spatial, model, planar)
    except UserError as exc:
        raise fail(str(exc)) from None
    except ConfigError as exc:  # pragma: no cover - the template is built from a valid scenario
        raise fail(str(exc)) from None
    write_new_file(file, text, force)
    err.print(f"wrote {escape(str(file))}", highlight=False)


def _text(file: Path, spatial: bool, model: str | None, planar: bool) -> str:
    """The template ``new`` writes to ``file``: the paper's (either form), spatial, or ``model``'s."""
    import os

    from uvms.cli._source import model_text, resolve_model
    from uvms.config import general_template, loads_general, planar_template, template

    if model is None:
        return general_template() if spatial else planar_template() if planar else template()
    resolved = resolve_model(model)  # what the scenario checks now, from here
    written = (  # the file's, from its folder
        resolved if resolved == model else Path(os.path.relpath(resolved, file.absolute().parent)).as_posix()
    )
    text = model_text(resolved, written)
    loads_general(text, str(file), file.absolute().parent)
    return text


def convert(
    source: Annotated[
        Path, typer.Argument(help="A paper-planar scenario file (TOML, a top-level [params]).")
    ],
    file: Annotated[Path, typer.Argument(help="The general-form scenario file to write (TOML).")],
    force: Annotated[bool, typer.Option("--force", help="Overwrite the files if they exist.")] = False,
) -> None:
    """Write a paper-planar scenario file in the general form, the one scenario-file format.

    The general file (its [scenario] names the machine, `model = ...`) runs the same closed loop as
    the planar file, run for run: the scenario on `paper-planar`, or with the file's [params] on a
    model file written beside FILE (FILE's name with `.model.toml`); every controller's gains and
    the observer's Γ as the file gives them. Both files are read back and checked before the
    command says it wrote them. Planar files keep loading as they are.

    Examples
    --------
        uvms scenario convert my-planar.toml my-scenario.toml

        uvms simulate --scenario my-scenario.toml
    """
    from uvms.config import ConfigError, load
    from uvms.config.convert import write_general
    from uvms.config.general import GeneralConfig, load_general
    from uvms.controllers import quiet_gains
    from uvms.scenario.from_planar import NoCounterpart

    with quiet_gains():  # the file's gains run as they are
        try:
            config = load(source)
            if isinstance(config, GeneralConfig):
                raise fail(f"{source}: is a general scenario file already (its [scenario] names its model)")
            model_file = write_general(config, file, lambda path, text: write_new_file(path, text, force))
            load_general(file)  # read back: what the command wrote runs
        except ConfigError as exc:
            raise fail(str(exc)) from None
        except NoCounterpart as exc:
            raise fail(f"{source}: {exc}") from None
    wrote = f"{file}" + ("" if model_file is None else f" and its model {model_file}")
    err.print(f"wrote {escape(wrote)}", highlight=False)


def register(app: typer.Typer) -> None:
    """Add the group ``scenario`` (``show``, ``check``, ``new``, ``convert``) to ``app``."""
    group = typer.Typer(
        help="Scenario files: print a built-in one or a file as TOML, check a file, write an "
        "annotated template (the paper's, the spatial one, or a machine's), or convert a "
        "paper-planar file to the general form.",
        no_args_is_help=True,
        rich_markup_mode=None,
    )
    add_commands(group, show, check, new, convert)
    app.add_typer(group, name="scenario")
