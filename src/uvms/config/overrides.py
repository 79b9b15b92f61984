"""Options given explicitly beat the file: a scenario with a command's run options applied.

One rule for every command that runs a scenario (``simulate``, ``compare``, ``tune``), of any
machine: start from a base scenario (a scenario file's, :func:`uvms.scenario.paper`'s or
:func:`uvms.scenario.spatial`'s) and replace only the settings the user gave. The run options are
``noise`` (a preset name of the scenario's machine: :meth:`uvms.scenario.Noise.preset`,
:meth:`uvms.scenario.SensorNoise.preset`), ``uncertainty``,
``uncertainty_model``, ``duration``, ``dt`` and ``control_period``. A new ``dt`` or
``control_period`` keeps the controller at least as slow as the integrator (``control_period =
max(base.control_period, dt)`` unless given) and keeps the log near the base's period (a whole
number of control periods).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, TypeVar

from uvms.scenario import GeneralScenario, Scenario

__all__ = ["RUN_OPTIONS", "step_changes", "timing_notes", "with_options"]

RUN_OPTIONS = ("noise", "uncertainty", "uncertainty_model", "duration", "dt", "control_period")
"""The settings a command may override, by their ``Scenario`` field names."""

AnyScenario = TypeVar("AnyScenario", Scenario, GeneralScenario)


def with_options(base: AnyScenario, options: Mapping[str, Any]) -> AnyScenario:
    """``base`` (any machine's scenario) with ``options`` (of :data:`RUN_OPTIONS`) applied, checked again.

    ``noise`` names a preset of the base's machine (``base.noise_preset``: the paper's on a planar
    base, the documented sensor levels on the others).

    Raises
    ------
    ValueError
        An unknown option, or a value the scenario refuses (the message names the field).
    """
    unknown = sorted(set(options) - set(RUN_OPTIONS))
    if unknown:
        raise ValueError(f"unknown run option(s) {unknown}; known: {', '.join(RUN_OPTIONS)}")
    changes: dict[str, Any] = {}
    if "noise" in options:
        try:
            changes["noise"] = base.noise_preset(options["noise"])
        except ValueError as exc:  # the preset's rule, named as the scenario's other fields are
            raise ValueError(f"{type(base).__name__}.{exc}") from None
    for name in ("uncertainty", "uncertainty_model", "duration"):
        if name in options:
            changes[name] = options[name]
    changes.update(step_changes(base, options))
    return base.replace(**changes)


def step_changes(base: Any, options: Mapping[str, Any]) -> dict[str, Any]:
    """``dt``, ``control_period`` and ``log_period`` of ``base`` after the options of those names.

    ``base`` is any scenario with those three fields (planar or spatial). A control period left
    out becomes the larger of the base's and the step; the log period stays the whole multiple of
    the control period nearest the base's (at least one). Nothing changes when neither is given.
    """
    if options.get("dt") is None and options.get("control_period") is None:
        return {}
    step = options["dt"] if options.get("dt") is not None else base.dt
    period = options.get("control_period")
    if period is None:
        period = max(base.control_period, step)
    changes: dict[str, Any] = {"dt": step, "control_period": period}
    if math.isfinite(period) and period > 0:
        changes["log_period"] = period * max(1, round(base.log_period / period))
    return changes


def timing_notes(base: Any, run: Any) -> list[str]:
    """What the run options changed that the user did not ask for, one sentence each (for a warning).

    ``base`` is the scenario before the options, ``run`` after (planar or spatial). Said: a log
    period other than the base's (:func:`step_changes` keeps it a whole number of control
    periods, so a step that does not divide it moves it), and an end time other than the duration
    (the run stops at the last whole control period, :meth:`~uvms.scenario.Scenario.control_samples`).
    """
    notes = []
    if not math.isclose(run.log_period, base.log_period, rel_tol=1e-9):
        notes.append(
            f"the log period is {run.log_period:g} s, not {base.log_period:g} s: the nearest whole "
            f"number of control periods of {run.control_period:g} s"
        )
    end = run.control_samples() * run.control_period
    if not math.isclose(end, run.duration, rel_tol=1e-9, abs_tol=1e-12):
        notes.append(
            f"the run ends at {end:.6g} s, not {run.duration:g} s: the last whole control period of "
            f"{run.control_period:g} s (give a duration that is a multiple of it)"
        )
    return notes
