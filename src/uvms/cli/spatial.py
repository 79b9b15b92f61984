"""The run options on a general scenario (any machine): ``--duration``, ``--noise`` ... over its file's.

Which scenario runs is :func:`uvms.cli._source.choose`'s (``--scenario spatial``, a general
scenario file, ``--model NAME|FILE``): it gives the scenario, the gains and the observer's gain
and its form, and the run options given override it (:func:`spatial_config`). The commands'
bodies are one for every machine (:mod:`uvms.cli.runs`).

Of the run options, ``--seed``, ``--uncertainty``, ``--uncertainty-model``, ``--duration``,
``--dt``, ``--control-period`` and ``--noise off|zero-mean`` apply to the spatial scenario
(``zero-mean`` is its documented sensor levels, :class:`uvms.scenario.SensorNoise`; ``paper`` is
the planar paper's and is refused).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from uvms.cli._common import (
    UserError,
    warn,
)

if TYPE_CHECKING:
    from uvms.config import SpatialConfig
    from uvms.scenario import SpatialScenario


def spatial_config(config: SpatialConfig, settings: dict[str, Any], quiet: bool = False) -> SpatialConfig:
    """The general configuration :func:`uvms.cli._source.choose` gave, with the run options given.

    A ``UserError`` naming the option.
    """
    from uvms.config.overrides import timing_notes

    scenario = with_run_options(config.scenario, settings)
    warn(timing_notes(config.scenario, scenario), quiet)
    return config.replace(scenario=scenario)


def with_run_options(base: SpatialScenario, settings: dict[str, Any]) -> SpatialScenario:
    """``base`` with the run options the user gave (``--duration`` ...); a ``UserError`` naming the option."""
    from uvms.config.overrides import step_changes
    from uvms.scenario import SensorNoise

    changes: dict[str, Any] = {}
    for name in ("uncertainty", "duration"):
        if name in settings:
            changes[name] = settings[name]
    if settings.get("uncertainty_model") is not None:
        changes["uncertainty_model"] = settings["uncertainty_model"]
    if "noise" in settings:
        noise = settings["noise"]
        if noise == "off":
            changes["noise"] = SensorNoise(**dict.fromkeys(SensorNoise.__dataclass_fields__, 0.0))
        elif noise != "zero-mean":
            raise UserError(
                f"--noise = {noise!r}: the spatial scenario takes zero-mean (its sensors' documented "
                "levels) or off; paper is the planar paper's noise"
            )
    changes.update(step_changes(base, settings))
    try:
        return base.replace(**changes)
    except ValueError as exc:
        raise UserError(str(exc).replace("SpatialScenario.", "--").replace("_", "-")) from None
