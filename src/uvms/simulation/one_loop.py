"""The planar run in the one closed loop: a resolved planar run as a general one (:func:`general_run_of`).

The scenario maps by :meth:`uvms.scenario.Scenario.to_general`: every planar setting, the start,
the null-space posture, the actuators' limits and lag and the noise per coordinate included
(refused in one line: what has no counterpart yet, :class:`~uvms.scenario.from_planar.NoCounterpart`);
the controller's gains per task axis (x, y) are the planar ones, the observer the diagonal form
with the planar Γ and coupling (the paper's, :mod:`uvms.observers.do`), the seed the same, all
resolved by the general face (:func:`~uvms.simulation.general.resolve_general`):
the general kernel (:mod:`uvms.simulation.kernel`, on the planar backend) then runs the
planar kernel's run bit for bit (docs/one-loop.md). It is the planar face's one path
(:func:`uvms.simulation.closed_loop.run_spec`, and every sweep's and study's run of the paper's
scenario): its result is the one :class:`~uvms.simulation.result.Result`.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from uvms.controllers import quiet_gains
from uvms.controllers.base import by_name
from uvms.simulation.general import GeneralRun, resolve_general

__all__ = ["general_arguments", "general_run_of", "spatial_run"]


def general_arguments(gains: Any, observer_gains: Any) -> dict[str, Any]:
    """The general face's arguments (:func:`~uvms.simulation.general.resolve_general`) of planar gains.

    ``gains`` a controller's gains (``CSMCGains``...) and ``observer_gains`` an observer's
    (``DOGains``, ``ESOGains``...; or None): every field by name, a per-axis one as its x, y pair
    (:func:`~uvms.controllers.base.pack_axes` packs each axis as the planar type does; ``DOGains``'
    form is the diagonal, the paper's constant Γ, unless it names another).
    """
    out: dict[str, Any] = {"gains": by_name(gains)}
    if observer_gains is not None:
        out["observer_gains"] = by_name(observer_gains)
    return out


def general_run_of(run: Any) -> GeneralRun:
    """The general run (:class:`~uvms.simulation.general.GeneralRun`) of the resolved planar ``run``.

    ``run`` is a :class:`uvms.simulation.closed_loop.RunSpec` (not imported here: the planar face
    imports this module): its scenario by :meth:`~uvms.scenario.Scenario.to_general`, its gains by
    :func:`general_arguments`, resolved by the general face; ``run`` is kept as the general run's
    ``source`` (its result is described by it: the planar scenario, the gains by name). The
    planar gains were checked (and warned of) when they were made, so their re-packing per axis
    says nothing again.
    """
    with quiet_gains():
        general = resolve_general(
            run.scenario.to_general(),
            run.label,
            seed=run.seed,
            **general_arguments(run.gains, run.observer_gains),
        )
    return dataclasses.replace(general, source=run)


spatial_run = general_run_of
"""The old name of :func:`general_run_of`."""
