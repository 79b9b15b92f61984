"""What machine a study runs, read from the one loop's scenario: its model, task and actuation.

Every trial runs on the general loop (:mod:`uvms.tune.measure`); :func:`general_scenario` is the
general scenario a study's runs have (the paper's planar scenario's is its
:meth:`~uvms.scenario.Scenario.to_general`, ``paper-planar`` with direct actuation), and the
facts below are read from it alone: the model (preset name or model file), the task's dimension
m (the length of every per-axis gain) and whether the base is driven through thrusters.
"""

from __future__ import annotations

from typing import Any

from uvms.scenario import GeneralScenario, Scenario

__all__ = ["PAPER_MACHINE", "PLANAR_MACHINE", "general_scenario", "has_thrusters", "machine_of"]

PLANAR_MACHINE = {"kind": "planar", "model": "paper-planar", "task_dim": 2}
"""What a ``tune.json`` of the paper's scenario recorded as its machine before the study was one
(and a ``tune.json`` without one was): its gains by name per axis (x, y), the general form's on
``paper-planar`` (:func:`uvms.tune.result.tuned_machine` reads it as that)."""
PAPER_MACHINE = {"kind": "general", "model": "paper-planar", "task_dim": 2}
"""The machine the paper's study runs (:func:`machine_of` of its scenario)."""


def general_scenario(scenario: Scenario | GeneralScenario) -> GeneralScenario:
    """The general scenario a study's runs run (the scenario itself, or the paper's settings' own)."""
    return scenario if isinstance(scenario, GeneralScenario) else scenario.to_general()


def has_thrusters(scenario: Scenario | GeneralScenario) -> bool:
    """Whether the study's machine drives its base through thrusters (else direct actuation)."""
    return general_scenario(scenario).actuation == "thrusters"


def machine_of(scenario: Scenario | GeneralScenario) -> dict[str, Any]:
    """The machine a study runs: ``{"kind", "model", "task_dim"}``.

    ``model`` is the general scenario's preset name or model file, ``task_dim`` its task's
    dimension m, which sets the length of every per-axis gain; ``kind`` the form the study's
    gains take: ``general``, a mapping per task axis, on every machine (an older ``tune.json`` of
    the paper's says ``planar``: :data:`PLANAR_MACHINE`). Tuned gains are valid on the same
    machine and task only.
    """
    general = general_scenario(scenario)
    return {"kind": "general", "model": general.model, "task_dim": general.task_dim}
