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
import re
from collections.abc import Collection
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Literal, overload

import typer

from uvms.cli._common import UserError, gain_warnings, unique_labels, warn

if TYPE_CHECKING:
    from uvms.config import Config, GeneralConfig
    from uvms.config.overrides import AnyScenario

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

    config: GeneralConfig | None = None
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

    @property
    def kind(self) -> str:
        """The loop's kind as a sweep names it (:data:`uvms.sweeps.spec.SCENARIOS`)."""
        return "paper" if self.config is None else "spatial"

    def labels(self, text: str, given: bool) -> list[str]:
        """The labels to run: the option's ``text`` if ``given``, else this loop's default.

        The default is :func:`uvms.comparison.default_labels` of the loop's :attr:`kind`: on the
        general loop that function's value (every registered controller and ``nftsmc+do``); on the
        paper's, ``text`` still, the option's own default being that function's value there
        (Table 1's labels, :data:`uvms.cli._common.PAPER_LABELS_TEXT`), and a caller's text kept.
        """
        if given or self.config is None:
            return unique_labels(text)
        from uvms.comparison import default_labels

        return list(default_labels(self.kind))

    def base(
        self, settings: dict[str, Any], defaults: dict[str, Any] | None = None, quiet: bool = True
    ) -> dict[str, Any]:
        """The scenario, gains and observer every run starts from, with the run options ``settings``.

        ``settings`` are the run options given on the command line (``Scenario`` field names;
        ``noise`` a preset name); the paper's built-in scenario takes ``defaults`` (``duration``
        and ``noise``: their options' defaults are its run's) under them. The one place that reads either
        configuration: ``{"scenario", "gains", "observer"}`` and, on the general loop,
        ``observer_gain`` (Γ's form) and ``observer_settings`` (the other observers' tables), as
        :class:`uvms.tune.TuneSpec` takes them.
        """
        if self.config is not None:
            general = configured(self.config, settings, quiet=quiet)
            return {
                "scenario": general.scenario,
                "gains": {key: dict(g) for key, g in general.gains.items()},
                "observer": general.observer_gamma,
                "observer_gain": general.observer_gain,
                "observer_settings": {key: dict(s) for key, s in general.observer_gains.items()},
            }
        from uvms.observers import DOGains
        from uvms.scenario import planar_paper

        if self.planar_file is None:
            settings = {**(defaults or {}), **settings}
            start, gains, observer = planar_paper(), {}, DOGains()
        else:  # the search starts from the file's gains: their warnings are not news to its runs
            loaded = loaded_file(self.planar_file, "paper-planar")
            start, gains, observer = loaded.scenario, dict(loaded.gains), loaded.observer
        scenario = with_run_options(start, settings, quiet)
        return {"scenario": scenario, "gains": gains, "observer": observer}

    def sweep_base(
        self, duration: float, noise: str, given: Collection[str], uncertainty_model: str | None
    ) -> tuple[dict[str, Any] | None, float, str | None]:
        """A sweep's ``config``, ``duration`` and ``noise`` (:class:`uvms.sweeps.SweepSpec`'s).

        The file's or the machine's configuration, of the run options only those ``given``
        (``--duration`` and ``--noise`` are the paper's built-in scenario's always), and
        ``uncertainty_model`` if not None. ``config`` is None for the paper's built-in scenario
        with its own uncertainty model. A ``ValueError`` or ``UserError`` names the option.
        """
        from uvms.config import default_config, to_dict
        from uvms.params import UNCERTAINTY_MODELS

        if uncertainty_model is not None and uncertainty_model not in UNCERTAINTY_MODELS:
            known = ", ".join(UNCERTAINTY_MODELS)
            raise ValueError(f"--uncertainty-model = {uncertainty_model!r}: must be one of {known}")
        if self.config is not None:  # the options go into the base scenario
            chosen = {"duration": duration, "noise": noise}
            settings: dict[str, Any] = {k: v for k, v in chosen.items() if k in given}
            if uncertainty_model is not None:
                settings["uncertainty_model"] = uncertainty_model
            base = self.base(settings, quiet=False)
            config: dict[str, Any] = {"scenario": base["scenario"].to_dict()}
            if self.built_in is None:  # a file's or a machine's: its gains and Γ
                config["gains"] = base["gains"]
                config["observer_gamma"] = list(base["observer"])
                config["observer_gain"] = base["observer_gain"]
                if base["observer_settings"]:  # another observer's [observer.KEY] table
                    config["observer_gains"] = base["observer_settings"]
            return config, base["scenario"].duration, None
        plain = None
        preset: str | None = noise
        if self.planar_file is not None:  # the file's scenario, the options given over it
            loaded = loaded_file(self.planar_file, "paper-planar")
            plain = to_dict(loaded)
            duration = duration if "duration" in given else loaded.scenario.duration
            preset = noise if "noise" in given else None
        if uncertainty_model is not None:
            plain = plain or to_dict(_quiet_default(default_config))
            plain["scenario"]["uncertainty_model"] = uncertainty_model
        return plain, duration, preset


def with_run_options(base: AnyScenario, settings: dict[str, Any], quiet: bool = False) -> AnyScenario:
    """``base`` (any scenario) with the run options given: :func:`~uvms.config.overrides.with_options`.

    What the options changed unasked (the log period, the end time) is said unless ``quiet``; a
    ``UserError`` names the option (``--duration`` for the scenario's ``duration``).
    """
    from uvms.config.overrides import timing_notes, with_options

    try:
        scenario = with_options(base, settings)
    except ValueError as exc:
        raise UserError(re.sub(r"\b\w*Scenario\.", "--", str(exc)).replace("_", "-")) from None
    warn(timing_notes(base, scenario), quiet)
    return scenario


def configured(config: GeneralConfig, settings: dict[str, Any], quiet: bool = False) -> GeneralConfig:
    """The general configuration :func:`choose` gave, its scenario with the run options given."""
    return config.replace(scenario=with_run_options(config.scenario, settings, quiet))


@overload
def loaded_file(path: Path, form: Literal["paper-planar"], quiet: bool = True) -> Config: ...
@overload
def loaded_file(path: Path, form: Literal["general"], quiet: bool = True) -> GeneralConfig: ...
def loaded_file(
    path: Path, form: Literal["paper-planar", "general"], quiet: bool = True
) -> Config | GeneralConfig:
    """The scenario file ``path`` of ``form``, checked (:func:`uvms.config.load`'s one path).

    A ``UserError`` with every problem, one per line; the gains' warnings said unless ``quiet``
    (a file's gains are the user's: their warnings are not news to its runs).
    """
    from uvms.config import ConfigError
    from uvms.config.entry import load_text
    from uvms.config.files import read_text

    try:
        with gain_warnings(quiet):
            return load_text(read_text(path), str(path), path.parent, form)
    except ConfigError as exc:
        raise UserError(str(exc)) from None


def _quiet_default(make: Any) -> Any:
    """``make()`` without the documented defaults' gain warnings (the paper's γ = 1.4 <= p/q)."""
    from uvms.controllers import quiet_gains

    with quiet_gains():
        return make()


STEP_SECONDS = (1e-6 / 3, 1e-6 / 15)
"""An ETA's cost of one closed-loop step, ``a + b nv²`` [s] on a laptop core, by the machine's
velocity coordinates nv: 2 µs at nv = 5 (``paper-planar``, :data:`uvms.cli._common.STEP_COST`)
and 7 µs at nv = 10 (the BlueROV2 with its arm), as ``benchmarks/closed_loop.py`` measured them
(docs/spatial.md, speed)."""


def machine_size(scenario: Any) -> int:
    """The velocity coordinates nv of a scenario's machine (base rows and joints): 5 on the paper's."""
    from uvms.scenario.general import velocity_count

    return velocity_count(scenario.spec())


def spread(scenario: Any) -> int:
    """The cores a study of ``scenario`` spreads its runs over: every core, for every machine.

    A study's runs go in one call of the one loop's batch (:func:`uvms.simulation.batch.simulate_batch`,
    through :mod:`uvms.sweeps.spatial_runs`), ``prange`` over the runs, whatever the machine.
    """
    from uvms.cli._common import cores

    return cores()


def machine_name(scenario: Any) -> str:
    """The name of a scenario's machine: its ``model``, or the paper's planar machine."""
    return str(getattr(scenario, "model", PLANAR_MACHINE))


def step_cost(scenario: Any) -> float:
    """About what one closed-loop step of ``scenario`` costs [s], from its machine's size (for ETAs)."""
    a, b = STEP_SECONDS
    return a + b * machine_size(scenario) ** 2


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
    from uvms.config import general_template
    from uvms.controllers import quiet_gains
    from uvms.fields import format_value

    shown = written or model
    with quiet_gains():
        try:
            text = general_template(model)
        except ValueError as exc:
            raise UserError(f"--model {shown}: {exc}") from None
    if shown != model:
        text = text.replace(f"model = {format_value(model)}", f"model = {format_value(shown)}", 1)
    return text


def model_config(model: str, quiet: bool = True) -> GeneralConfig:
    """The general configuration of ``--model NAME|FILE``: its scenario file's, read back from its text.

    The same object as ``uvms scenario new F --spatial --model NAME`` then ``--scenario F``: the
    machine's own defaults (task dimension, disturbance, actuation) and its task's default gains.
    """
    from uvms.config import ConfigError, loads_general

    resolved = resolve_model(model)
    try:
        with gain_warnings(quiet):
            return loads_general(model_text(resolved, model), f"--model {model}", Path.cwd())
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
    from uvms.config import ConfigError, default_general_config, scenario_kind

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
            return Source(config=default_general_config(), built_in="spatial")
        return Source(config=model_config(model, quiet))
    config = loaded_file(scenario_file, "general", quiet)
    named = config.scenario.machine
    if resolved is not None and not _same_machine(resolved, named):
        raise UserError(
            f"--model {model}: the scenario file {scenario_file} names model = {named!r}; give one of "
            "them (or edit the file's [scenario] model)"
        )
    return Source(config=config)
