"""The command line's help for the options that set a described setting, and its generated module.

:func:`run_help`, :func:`sweep_help`, :func:`choices_help` (the registries) and
:func:`defaults_help` read the single description; ``python -m
uvms.config.help_text`` writes them into :mod:`uvms.cli._settings`, a plain module that the CLI
imports without loading the library (so that ``uvms --help`` starts at once).
``tests/cli/test_settings.py`` fails when that module differs from what this gives, so an edit of
a setting's text, unit or the sweep fields shows in ``--help`` once it is regenerated.
"""

from __future__ import annotations

from pathlib import Path

RUN_SETTINGS = ("uncertainty", "uncertainty_model", "duration", "dt", "control_period")
"""The run options that set a :class:`~uvms.scenario.Scenario` field of the same name."""

PATH = Path(__file__).parent.parent / "cli" / "_settings.py"


def run_help() -> dict[str, str]:
    """The help of each run option, from its ``Scenario`` field's description."""
    from uvms.fields import doc_text
    from uvms.scenario import Scenario

    return {name: doc_text(Scenario, name) for name in RUN_SETTINGS}


def sweep_help() -> dict[str, str]:
    """The help of each sweep field that is an option of ``uvms sweep``, in ``SWEEP_FIELDS`` order."""
    from uvms.sweeps.fields import SWEEP_FIELDS

    return {name: f"{field.help}: A:B:N or a,b,c." for name, field in SWEEP_FIELDS.items() if field.shortcut}


def choices_help() -> dict[str, tuple[str, ...]]:
    """The registered controllers and observers (``uvms.controllers.REGISTRY``, ``uvms.observers``)."""
    from uvms.controllers import REGISTRY
    from uvms.observers import REGISTRY as OBSERVERS

    return {"controller": tuple(REGISTRY), "observer": tuple(OBSERVERS)}


def defaults_help() -> dict[str, float]:
    """Defaults that depend on the scenario: the simulated time of the paper's and the spatial one [s]."""
    from uvms.scenario import paper
    from uvms.scenario.general import spatial

    return {"paper_duration": paper().duration, "spatial_duration": spatial().duration}


def source() -> str:
    """The text of :mod:`uvms.cli._settings`."""
    run, sweep, choices, defaults = run_help(), sweep_help(), choices_help(), defaults_help()
    lines = [
        '"""The help of every option that sets a described setting. Generated: do not edit.',
        "",
        "Written by ``python -m uvms.config.help_text`` from the single description (``uvms.fields`` over",
        "``uvms.scenario.Scenario``, and the sweep fields ``uvms.sweeps.SWEEP_FIELDS``). A plain module, so",
        "that ``uvms --help`` does not import the library; a test regenerates it and fails if it differs.",
        '"""',
        "",
        "RUN: dict[str, str] = {",
        *(f"    {name!r}: {text!r}," for name, text in run.items()),
        "}",
        '"""Help of the run options (``simulate``, ``compare``), by ``Scenario`` field."""',
        "",
        "SWEEP: dict[str, str] = {",
        *(f"    {name!r}: {text!r}," for name, text in sweep.items()),
        "}",
        '"""Help of the sweep fields that are options of ``uvms sweep`` (the shortcuts of ``--grid``)."""',
        "",
        "CHOICES: dict[str, tuple[str, ...]] = {",
        *(f"    {name!r}: {names!r}," for name, names in choices.items()),
        "}",
        '"""The registered controllers (``uvms.controllers.REGISTRY``) and observers (uvms.observers)."""',
        "",
        "DEFAULTS: dict[str, float] = {",
        *(f"    {name!r}: {value!r}," for name, value in defaults.items()),
        "}",
        '"""Defaults that depend on the scenario: the paper\'s and the spatial scenario\'s duration [s]."""',
        "",
    ]
    return "\n".join(lines)


def main() -> None:
    """Regenerate :mod:`uvms.cli._settings`."""
    PATH.write_text(source(), encoding="utf-8")
    print(PATH)


if __name__ == "__main__":
    main()
