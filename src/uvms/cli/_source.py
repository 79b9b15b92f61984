"""What ``--scenario`` and ``--model`` name: the one place every command chooses its machine and loop.

``--scenario`` takes a built-in name as well as a file (:data:`BUILT_IN`): ``paper`` is the
paper's planar scenario (the default), ``spatial`` the BlueROV2 Heavy with the Alpha-like arm
tracking a helix at depth (:func:`uvms.scenario.spatial`). A file is general (any machine) when
its ``[scenario]`` has a ``model`` key. ``--model NAME|FILE`` picks a machine, a preset or a model
file, with the machine's defaults: the very configuration that ``uvms scenario new FILE --spatial
--model NAME`` writes and ``--scenario FILE`` then reads (:func:`model_config` builds it through
that file's text).

:func:`choose` turns the two options into a :class:`Source`: the general configuration to run,
or ``None`` for the paper's planar loop (its file, if any). Every command that runs a scenario
(``simulate``, ``compare``, ``sweep``, ``tune``, ``benchmark``) asks it, and nothing else.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from uvms.cli._common import UserError, gain_warnings

if TYPE_CHECKING:
    from uvms.config import SpatialConfig

BUILT_IN = ("paper", "spatial")
"""The scenarios ``--scenario`` knows by name."""

PLANAR_MACHINE = "paper-planar"
"""The machine of the paper's planar loop (``--scenario paper`` and planar scenario files)."""

ModelOpt = Annotated[
    str | None,
    typer.Option(
        "--model",
        help="The machine: a preset (uvms model list: paper-planar, bluerov2-heavy-alpha, alpha5-fixed, "
        "...) or a model file, run on the general scenario with the machine's defaults, as `uvms scenario "
        "new FILE --spatial --model NAME` writes it. With a general --scenario FILE it must be the "
        "file's machine.",
        show_default=False,
    ),
]
"""``--model`` of the commands that run a scenario."""


@dataclass(frozen=True)
class Source:
    """The scenario the options name: a general configuration, or the paper's planar loop.

    ``config`` is the general (any machine) configuration, before the run options; ``None`` for
    the paper's planar loop, whose scenario file (``None``: the paper's own scenario) is
    ``planar_file``.
    """

    config: SpatialConfig | None = None
    planar_file: Path | None = None
    built_in: str | None = None
    """``paper`` or ``spatial`` when ``--scenario`` named one (or ``--model`` none and no file)."""

    @property
    def general(self) -> bool:
        """Whether the run is on the general loop (any machine)."""
        return self.config is not None

    @property
    def machine(self) -> str:
        """The machine's name: the general scenario's model, or the paper's planar machine."""
        return PLANAR_MACHINE if self.config is None else self.config.scenario.machine


def built_in(path: Path | None) -> str | None:
    """The built-in scenario ``--scenario`` names, or None for a file (or no option).

    A name that is no file but near a built-in one (``Spatial``, ``spacial``) is a ``UserError``
    that says which was meant, before the loader's "no such file".
    """
    if path is None:
        return None
    text = str(path)
    if text in BUILT_IN:
        return text
    if not path.exists() and path.parent == Path():
        import difflib

        near = difflib.get_close_matches(text.lower(), BUILT_IN, n=1, cutoff=0.6)
        if near:
            raise UserError(
                f"--scenario {text}: no such file, and not a built-in scenario; did you mean {near[0]}? "
                f"(built in: {', '.join(BUILT_IN)})"
            )
    return None


def resolve_model(model: str) -> str:
    """``--model``'s value as the scenario reads it: a preset's name, or a model file's absolute path.

    A ``UserError`` naming the option, the value and what it may be.
    """
    from uvms.models import PRESETS

    if model in PRESETS:
        return model
    if not Path(model).is_file():
        raise UserError(f"--model {model}: neither a preset ({', '.join(PRESETS)}) nor a model file")
    return str(Path(model).absolute())


def model_text(model: str, written: str | None = None) -> str:
    """The annotated general scenario file of ``model`` (resolved): what ``scenario new --model`` writes.

    ``written``: the model as the file names it (a path relative to the file's folder), if not
    ``model``. A ``UserError`` if the machine does not fit the scenario (its frames, its joints).
    """
    import warnings

    from uvms.config import spatial_template
    from uvms.controllers import GainWarning
    from uvms.fields import format_value

    shown = written or model
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        try:
            text = spatial_template(model)
        except ValueError as exc:
            raise UserError(f"--model {shown}: {exc}") from None
    if shown != model:
        text = text.replace(f"model = {format_value(model)}", f"model = {format_value(shown)}", 1)
    return text


def model_config(model: str, quiet: bool = True) -> SpatialConfig:
    """The general configuration of ``--model NAME|FILE``: its scenario file's, read back from its text.

    The same object as ``uvms scenario new F --spatial --model NAME`` then ``--scenario F``: the
    machine's own defaults (task dimension, disturbance, actuation) and its task's default gains.
    """
    from uvms.config import ConfigError, loads_spatial

    resolved = resolve_model(model)
    try:
        with gain_warnings(quiet):
            return loads_spatial(model_text(resolved, model), f"--model {model}", Path.cwd())
    except ConfigError as exc:  # pragma: no cover - the template is built from a valid scenario
        raise UserError(str(exc)) from None


def _same_machine(model: str, named: str) -> bool:
    """Whether ``--model``'s value (resolved) and a scenario's ``model`` name one machine."""
    if model == named:
        return True
    return os.path.isabs(model) and os.path.isabs(named) and Path(model).resolve() == Path(named).resolve()


def choose(scenario_file: Path | None, model: str | None = None, quiet: bool = False) -> Source:
    """The scenario that ``--scenario`` and ``--model`` name, checked; a ``UserError`` in one line if not.

    - neither, or ``--scenario paper``, or a planar file: the paper's planar loop (``--model``
      may only name its machine, ``paper-planar``, and then changes nothing);
    - ``--model NAME|FILE`` alone, or with ``--scenario spatial``: the general scenario on that
      machine, with its defaults (:func:`model_config`);
    - ``--scenario spatial`` or a general file: it, ``--model`` if given naming the same machine.
    """
    from uvms.config import ConfigError, default_spatial_config, load_spatial, scenario_kind

    name = built_in(scenario_file)
    resolved = None if model is None else resolve_model(model)
    general = name == "spatial" or (scenario_file is None and model is not None)
    if scenario_file is not None and name is None:
        try:  # a file that cannot be read or parsed is refused here, by every command alike
            general = scenario_kind(scenario_file) == "spatial"
        except ConfigError as exc:
            raise UserError(str(exc)) from None
    if not general:
        if resolved is not None and resolved != PLANAR_MACHINE:
            what = "the paper's scenario" if name == "paper" else f"the planar scenario file {scenario_file}"
            raise UserError(
                f"--model {model}: --scenario {scenario_file} is {what}, whose machine is {PLANAR_MACHINE}; "
                f"give --model alone to run {model} on the general scenario, or a general scenario file "
                f"(uvms scenario new FILE --spatial --model {model})"
            )
        file = None if name == "paper" else scenario_file
        return Source(planar_file=file, built_in="paper" if file is None else None)
    if name == "spatial" or scenario_file is None:
        assert name == "spatial" or model is not None
        if model is None:
            return Source(config=default_spatial_config(), built_in="spatial")
        return Source(config=model_config(model, quiet))
    try:
        with gain_warnings(quiet):
            config = load_spatial(scenario_file)
    except ConfigError as exc:
        raise UserError(str(exc)) from None
    named = config.scenario.machine
    if resolved is not None and not _same_machine(resolved, named):
        raise UserError(
            f"--model {model}: the scenario file {scenario_file} names model = {named!r}; give one of "
            "them (or edit the file's [scenario] model)"
        )
    return Source(config=config)
