"""Sweeps of the spatial scenario: its fields, its grid points' scenarios, and its chunks of runs.

A sweep made with ``scenario="spatial"`` (:class:`~uvms.sweeps.spec.SweepSpec`) starts every grid
point from :func:`uvms.scenario.spatial` (or from the plain form of a :class:`SpatialScenario`
given as ``config = {"scenario": {...}}``) and varies the fields of :data:`SPATIAL_FIELDS`.
Its runs are :func:`uvms.simulation.spatial.run_spatial` of
:func:`~uvms.simulation.spatial.resolve_spatial`, one after the other (:func:`run_spatial_chunk`):
a spatial run of 60 s takes about 0.7 s on one core, of which the packing in Python (two models
compiled to tables, the controller's perturbed) is a few per cent, so a batch kernel would not buy
much and would need the tables of every run stacked; on the Dask backend, chunks run on every
worker at once. Each row is the very result ``simulate_spatial`` gives for the same settings: the
scenario's ``log_period`` is set to the trace period, which changes what is logged and nothing
that is simulated or measured.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import fields as dataclass_fields
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from uvms import fields
from uvms.controllers import REGISTRY, GainWarning
from uvms.errors import SimulationDiverged, SimulationInterrupted
from uvms.scenario import SensorNoise, SpatialScenario, spatial
from uvms.simulation.closed_loop import parse_label
from uvms.simulation.spatial import SpatialResult, resolve_spatial, run_spatial
from uvms.simulation.spatial_kernel import STATUS
from uvms.sweeps.fields import SweepField, sweep_field

if TYPE_CHECKING:
    import pandas as pd

    from uvms.sweeps.spec import SweepSpec

__all__ = [
    "SPATIAL_FIELDS",
    "SPATIAL_NOISE",
    "run_spatial_chunk",
    "spatial_base",
    "spatial_gains",
    "spatial_scenario_at",
    "spatial_trace_every",
]

SPATIAL_NOISE = ("zero-mean", "off")
"""The sensor-noise presets of a spatial sweep: its sensors' documented levels, or none."""

_RADIUS = {"helix": "r"}
"""The path parameter that ``path_radius`` sets, per path kind (a lemniscate has none)."""


SPATIAL_FIELDS: dict[str, SweepField] = {
    f.name: f
    for f in (
        sweep_field("uncertainty", SpatialScenario, "uncertainty", "parameter change", unit="%", scale=100.0),
        sweep_field("current_speed", SpatialScenario, "current_speed", "current speed"),
        sweep_field(
            "current_direction", SpatialScenario, "current_direction", "current direction", shortcut=False
        ),
        sweep_field(
            "current_elevation", SpatialScenario, "current_elevation", "current elevation", shortcut=False
        ),
        SweepField(
            "disturbance_scale",
            "Disturbance scale: a factor on the base scenario's disturbance (vehicle and joints) [-]",
            "disturbance scale",
            "× the scenario's",
        ),
        SweepField(
            "path_period",
            "Period of the path: one lap of the helix or of the lemniscate [s]",
            "path period",
            "s",
            shortcut=False,
        ),
        SweepField(
            "path_radius", "Radius r of the helix [m]", "helix radius", "cm", scale=100.0, shortcut=False
        ),
        sweep_field("duration", SpatialScenario, "duration", "duration", shortcut=False),
        SweepField(
            "K", "Switching gain K of every controller, on every task axis [m/s²]", "switching gain K", "m/s²"
        ),
        SweepField(
            "Phi", "Boundary layer Φ of every controller, on every task axis", "boundary layer Φ", "unit of s"
        ),
    )
}
"""The one list of the fields a spatial sweep can vary (name → :class:`~uvms.sweeps.fields.SweepField`)."""


def spatial_base(config: Mapping[str, Any] | None, duration: float, noise: str | None) -> SpatialScenario:
    """The scenario every grid point starts from: ``config``'s (or :func:`spatial`), for ``duration``.

    ``noise`` (a preset of :data:`SPATIAL_NOISE`) replaces the base's sensor noise unless None.
    """
    if config is None:
        base = spatial()
    else:
        if not isinstance(config, Mapping) or set(config) != {"scenario"}:
            raise ValueError(
                "config: give {'scenario': the plain form of a SpatialScenario (SpatialScenario.to_dict())}"
            )
        base = fields.from_dict(SpatialScenario, config["scenario"], "config.scenario")
    changes: dict[str, Any] = {"duration": duration}
    if noise is not None:
        if noise not in SPATIAL_NOISE:
            raise ValueError(
                f"noise = {noise!r}: the spatial scenario takes {' or '.join(SPATIAL_NOISE)} "
                "(paper is the planar paper's noise)"
            )
        changes["noise"] = SensorNoise() if noise == "zero-mean" else SensorNoise.off()
    return base.replace(**changes)


def spatial_scenario_at(base: SpatialScenario, point: Mapping[str, float]) -> SpatialScenario:
    """The scenario of a grid point: ``base`` with the point's values."""
    changes: dict[str, Any] = {
        name: point[name]
        for name in ("uncertainty", "current_speed", "current_direction", "current_elevation", "duration")
        if name in point
    }
    if "disturbance_scale" in point:
        k = point["disturbance_scale"]
        changes["disturbance"] = tuple(k * v for v in base.disturbance)
        changes["joint_disturbance"] = k * base.joint_disturbance
    params = dict(base.path_params)
    if "path_period" in point:
        params["period"] = point["path_period"]
    if "path_radius" in point:
        name = _RADIUS.get(base.path)
        if name is None:
            raise ValueError(
                f"sweep field 'path_radius' = {point['path_radius']!r}: a {base.path} has no radius; "
                f"paths with one: {', '.join(_RADIUS)}"
            )
        params[name] = point["path_radius"]
    if params != dict(base.path_params):
        changes["path_params"] = params
    try:
        return base.replace(**changes)
    except ValueError as exc:
        raise ValueError(f"grid point {dict(point)}: {exc}") from None


def spatial_gains(point: Mapping[str, float], label: str) -> dict[str, float]:
    """The gains a grid point sets for ``label``'s controller (the rest are its spatial defaults)."""
    controller, _ = parse_label(label)
    has = {f.name for f in dataclass_fields(REGISTRY[controller].gains)}
    for name in ("K", "Phi"):
        if name in point and name not in has:
            raise ValueError(
                f"sweep field {name!r}: label {label!r} has no gain {name} "
                f"(its gains: {', '.join(sorted(has))}); sweep it with other labels"
            )
    return {name: point[name] for name in ("K", "Phi") if name in point}


def check_point(scenario: SpatialScenario, point: Mapping[str, float], label: str) -> None:
    """Resolve ``label`` at a grid point: its gains must be valid for the scenario's task."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", GainWarning)
            resolve_spatial(scenario, label, gains=spatial_gains(point, label))
    except ValueError as exc:
        raise ValueError(f"grid point {dict(point)}, label {label}: {exc}") from None


def spatial_trace_every(spec: SweepSpec) -> int:
    """Control periods between two points of the error-norm trace (at most a run's length)."""
    scenarios = [spec.scenario_at(p) for p in spec.points()]
    period = scenarios[0].control_period
    shortest = min(s.control_samples() for s in scenarios)
    return max(1, min(round(spec.trace_period / period), shortest))


def spatial_trace_points(spec: SweepSpec) -> int:
    """Points of each run's trace: those of the longest run (shorter runs are NaN after their end)."""
    every = spatial_trace_every(spec)
    samples: list[int] = [spec.scenario_at(p).control_samples() for p in spec.points()]
    return max(math.ceil(n / every) for n in samples)


def spatial_row(result: SpatialResult) -> dict[str, Any]:
    """The measures of a spatial run as columns of a sweep's table (``rms_x``, ``rms_y``, ...)."""
    row = result.metrics.to_dict()
    axes = row.pop("rms_axes")
    row.update({f"rms_{a}": float(v) for a, v in zip("xyz", axes, strict=False)})
    row["status"] = result.status
    row["t_end"] = result.t_end
    return row


def run_spatial_chunk(
    spec: SweepSpec, start: int, stop: int
) -> tuple[pd.DataFrame, np.ndarray, npt.NDArray[np.int64]]:
    """Runs ``start`` to ``stop − 1`` of a spatial sweep: their rows, traces and statuses.

    Each run is :func:`~uvms.simulation.spatial.run_spatial` in this thread. Ctrl-C stops the
    running run: it and the runs after it get the status ``interrupted`` and no row (the table
    holds the rows of the runs before it only).
    """
    import pandas as pd

    points = spec.points()
    every = spatial_trace_every(spec)
    traces = np.full((stop - start, spatial_trace_points(spec)), np.nan)
    status = np.full(stop - start, STATUS["interrupted"], dtype=np.int64)
    rows: list[dict[str, Any]] = []
    for i, run in enumerate(range(start, stop)):
        p, lab, j = spec.locate(run)
        point = points[p]
        label = spec.labels[lab]
        seed = spec.run_seed(j)
        try:
            scenario = spec.scenario_at(point)
            scenario = scenario.replace(log_period=every * scenario.control_period)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", GainWarning)
                resolved = resolve_spatial(scenario, label, seed=seed, gains=spatial_gains(point, label))
            result = run_spatial(resolved)
        except SimulationDiverged as exc:
            result = exc.result
        except (SimulationInterrupted, KeyboardInterrupt):
            break
        status[i] = STATUS[result.status]
        rows.append(
            {
                "run": run,
                "point": p,
                **point,
                "label": label,
                "controller": resolved.controller,
                "observer": resolved.observer,
                "seed_index": j,
                "seed": seed,
                **spatial_row(result),
            }
        )
        norm = np.sqrt((result.error**2).sum(axis=1))
        traces[i, : norm.size] = norm
    return pd.DataFrame(rows), traces, status
