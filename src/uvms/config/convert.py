"""A paper-planar scenario file in the general form: :func:`general_of` (``uvms scenario convert``).

:func:`template` is the built-in paper scenario so converted, the file ``uvms scenario new`` writes.

The general form (:class:`~uvms.config.GeneralConfig`, a ``[scenario]`` that names its
``model``) is the one scenario-file format. Today's paper-planar files (a top-level ``[params]``,
:class:`~uvms.config.Config`) keep loading as they are; :func:`general_of` writes one in the
general form, which runs the same closed loop bit for bit (docs/one-loop.md):

- the scenario by :meth:`uvms.scenario.Scenario.to_general` (``paper-planar``, or the file's
  ``[params]`` as ``from_planar_params``; every planar setting maps onto its counterpart);
- every controller's gains by name, a per-axis gain as its (x, y) pair
  (:func:`uvms.controllers.base.by_name`);
- the disturbance observer's Γ per task axis and its form (``[observer.do]``).

What the general form cannot hold is refused in one line naming the field, its value and the rule
(:class:`~uvms.scenario.from_planar.NoCounterpart`): the observer's ``coupling = false`` (the general
file has no coupling setting; the planar file runs it as it is).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from pathlib import Path

from uvms.config.general import GeneralConfig
from uvms.config.loader import Config
from uvms.controllers.base import by_name
from uvms.scenario.from_planar import NoCounterpart

__all__ = ["general_of", "paper_config", "template", "write_general"]


def general_of(config: Config) -> GeneralConfig:
    """The general-form configuration that runs ``config``'s closed loop, run for run.

    Raises
    ------
    NoCounterpart
        A setting the general form has none for, in one line (field, value, rule).
    """
    observer = config.observer
    if not observer.coupling:
        raise NoCounterpart(
            f"observer.do.coupling = {observer.coupling!r}: the general form keeps the observer's "
            "-(ds/de') o s term (eq. 20) always (no counterpart in the general scenario file; the "
            "planar file runs as it is)"
        )
    scenario = config.scenario.to_general()  # NoCounterpart: a scenario setting without one
    return GeneralConfig(
        scenario=scenario,
        gains={key: by_name(gains) for key, gains in config.gains.items()},
        observer_gamma=tuple(observer.Gamma),
        observer_gain=observer.form,
    )


def write_general(config: Config, file: Path, write: Callable[[Path, str], None]) -> Path | None:
    """Write ``config`` in the general form to ``file`` by ``write(path, text)``; its model file, if any.

    A plant that is not a preset (the file's own ``[params]``) goes first to a model file beside
    ``file`` (its name with ``.model.toml``; :func:`uvms.models.files.to_toml` reads back to an
    equal spec, so the planar dynamics backend is chosen as before), named relative to ``file``'s
    folder. Returns that model file's path, or None.
    """
    from uvms.config.template import to_toml
    from uvms.fields import format_value
    from uvms.models.files import to_toml as model_toml
    from uvms.models.spec import ModelSpec

    general = general_of(config)
    spec = general.scenario.model
    if not isinstance(spec, ModelSpec):
        write(file, to_toml(general))
        return None
    model_file = file.with_name(file.name.removesuffix(".toml") + ".model.toml")
    write(model_file, model_toml(spec))
    where = str(model_file.absolute())  # the scenario checks that its model loads
    text = to_toml(dataclasses.replace(general, scenario=general.scenario.replace(model=where)))
    write(file, text.replace(f"model = {format_value(where)}", f"model = {format_value(model_file.name)}", 1))
    return model_file


def paper_config() -> GeneralConfig:
    """The built-in paper configuration in the general form: :func:`general_of` of the default one.

    What ``uvms scenario new`` writes (:func:`template`) and ``uvms scenario show`` prints.
    """
    from uvms.config.loader import default_config

    return general_of(default_config())


def template() -> str:
    """The annotated template that ``uvms scenario new`` writes: the paper's scenario in the general form.

    :func:`paper_config`, annotated: the machine ``paper-planar`` with direct actuation, the
    paper's working condition, path, gains and observer. It runs the built-in ``paper`` scenario's
    closed loop, run for run (docs/one-loop.md). The paper-planar form of the same configuration is
    :func:`~uvms.config.template.planar_template`.
    """
    from uvms.config.template import to_toml

    header = (
        "# A uvms scenario file: every field of the run except the controller choice and the seed.\n"
        "# This is the paper's scenario (Londhe et al., AIR '17) on the machine paper-planar: [scenario]\n"
        "# model names the machine, a preset (uvms model list) or a model file. Units are SI (m, s, kg,\n"
        "# N, rad) and degrees where a key says deg. Every key is required except the commented-out\n"
        "# ones. Check it with `uvms scenario check FILE`; use it with `uvms simulate --scenario FILE`\n"
        "# (options given on the command line override the file). Reference: docs/scenario-files.md.\n"
    )
    return header + to_toml(paper_config(), annotate=True)
