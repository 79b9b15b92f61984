"""The planar run through the one closed loop: a resolved planar run as a general one (:func:`spatial_run`).

The scenario maps by :meth:`uvms.scenario.Scenario.to_spatial`: every planar setting, the start,
the null-space posture, the actuators' limits and lag and the noise per coordinate included
(refused in one line: what has no counterpart yet, :class:`~uvms.scenario.to_spatial.NoCounterpart`);
the controller's gains per task axis (x, y) are the planar ones, the observer the diagonal form
with the planar Γ and coupling (the paper's, :mod:`uvms.observers.do`), the seed the same, all
resolved by the general face (:func:`~uvms.simulation.spatial.resolve_spatial`):
the general kernel (:mod:`uvms.simulation.spatial_kernel`, on the planar backend) then runs the
planar kernel's run bit for bit (docs/one-loop.md). It is the planar face's one path
(:func:`uvms.simulation.closed_loop.run_spec`, and every sweep's and study's run of the paper's
scenario): its result is the one :class:`~uvms.simulation.result.Result`.
"""

from __future__ import annotations

import dataclasses
import warnings
from typing import Any

from uvms.controllers import GainWarning
from uvms.simulation.spatial import SpatialRun, resolve_spatial

__all__ = ["general_arguments", "spatial_run"]


def general_arguments(gains: Any, observer_gains: Any) -> dict[str, Any]:
    """The general face's arguments (:func:`~uvms.simulation.spatial.resolve_spatial`) of planar gains.

    ``gains`` a controller's gains (``CSMCGains``...): every field by name (a per-axis one as its
    x, y pair, :func:`~uvms.controllers.base.pack_axes` packs each axis as the planar type does);
    ``observer_gains`` a :class:`~uvms.observers.DOGains`: its Γ per axis, its coupling and
    the diagonal form (the paper's constant Γ); an :class:`~uvms.observers.ESOGains`: its ω_o per
    axis; or None.
    """
    from uvms.observers import ESOGains

    out: dict[str, Any] = {"gains": {f.name: getattr(gains, f.name) for f in dataclasses.fields(gains)}}
    if isinstance(observer_gains, ESOGains):
        out.update(observer_bandwidth=tuple(observer_gains.omega))
    elif observer_gains is not None:
        out.update(
            observer_gamma=tuple(observer_gains.Gamma),
            observer_coupling=bool(observer_gains.coupling),
            observer_gain="diagonal",
        )
    return out


def spatial_run(run: Any) -> SpatialRun:
    """The general run (:class:`~uvms.simulation.spatial.SpatialRun`) of the resolved planar ``run``.

    ``run`` is a :class:`uvms.simulation.closed_loop.RunSpec` (not imported here: the planar face
    imports this module): its scenario by :meth:`~uvms.scenario.Scenario.to_spatial`, its gains by
    :func:`general_arguments`, resolved by the general face; ``run`` is kept as the general run's
    ``source`` (its result is described by it: the planar scenario, the gains by name). The
    planar gains were checked (and warned of) when they were made, so their re-packing per axis
    says nothing again.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        general = resolve_spatial(
            run.scenario.to_spatial(),
            run.label,
            seed=run.seed,
            **general_arguments(run.gains, run.observer_gains),
        )
    return dataclasses.replace(general, source=run)
