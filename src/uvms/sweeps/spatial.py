"""Sweeps of the spatial scenario: its fields, its grid points' scenarios, and its chunks of runs.

A sweep made with ``scenario="spatial"`` (:class:`~uvms.sweeps.spec.SweepSpec`) starts every grid
point from :func:`uvms.scenario.spatial` (or from the plain form of a :class:`SpatialScenario`
given as ``config = {"scenario": {...}}``) and varies the fields of :data:`SPATIAL_FIELDS`.
Its runs are those of :func:`~uvms.simulation.spatial.resolve_spatial`, a chunk of them in one
call of the general loop's batch (:func:`uvms.sweeps.spatial_runs.run_spatial_chunk`,
:mod:`uvms.simulation.batch`: ``prange`` over the runs, every core, locally and on each Dask
worker). Each row is the very result ``simulate_spatial`` gives for the same settings: the
scenario's ``log_period`` is set to the trace period, which changes what is logged and nothing
that is simulated or measured.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import fields as dataclass_fields
from typing import Any

from uvms import fields
from uvms.controllers import REGISTRY, GainWarning
from uvms.scenario import SensorNoise, SpatialScenario, spatial
from uvms.simulation.closed_loop import parse_label
from uvms.simulation.spatial import SpatialResult, default_observer_gain, resolve_spatial
from uvms.sweeps.fields import SweepField, sweep_field

__all__ = [
    "SPATIAL_FIELDS",
    "SPATIAL_NOISE",
    "check_point",
    "spatial_base",
    "spatial_gains",
    "spatial_gamma",
    "spatial_observer_gain",
    "spatial_plain_config",
    "spatial_row",
    "spatial_scenario_at",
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
        if not isinstance(config, Mapping) or "scenario" not in config or not set(config) <= CONFIG_KEYS:
            raise ValueError(
                "config: give {'scenario': the plain form of a SpatialScenario (SpatialScenario.to_dict())}, "
                "and optionally 'gains' (controller → {gain: value}), 'observer_gamma' (Γ per axis) and "
                "'observer_gain' (Γ's form)"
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


def spatial_plain_config(config: Mapping[str, Any], base: SpatialScenario) -> dict[str, Any]:
    """A spatial sweep's ``config`` in its plain form, as ``sweep.json`` keeps it (a resume sees no change).

    ``base`` is the scenario :func:`spatial_base` built from it; a scenario file's gains (a number
    or a list per gain), Γ and Γ's form are kept as given. A config with Γ but no form (a store
    made before the form was a file's setting) records the form that Γ ran with then: the task's
    default (:func:`~uvms.simulation.spatial.default_observer_gain`), except on a pose task, where
    Γ needs its form named and :func:`check_point` refuses it.
    """
    plain: dict[str, Any] = {"scenario": base.to_dict()}
    if config.get("gains"):
        plain["gains"] = {key: _plain_gains(gains) for key, gains in config["gains"].items()}
    if config.get("observer_gamma") is not None:
        plain["observer_gamma"] = [float(x) for x in config["observer_gamma"]]
    form = config.get("observer_gain")
    if form is None and "observer_gamma" in plain and base.task_dim != 6:
        form = default_observer_gain(base.task_dim)
    if form is not None:
        plain["observer_gain"] = form
    return plain


def _plain_gains(gains: Any) -> dict[str, Any]:
    """A controller's gains as JSON keeps them: a number, or a list of numbers (one per axis)."""
    if not isinstance(gains, Mapping):
        raise ValueError(f"config.gains: {gains!r} must be a mapping of gain names to values")
    return {name: list(value) if isinstance(value, list | tuple) else value for name, value in gains.items()}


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
        d = base.joint_disturbance
        changes["joint_disturbance"] = tuple(k * v for v in d) if isinstance(d, tuple) else k * d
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


CONFIG_KEYS = frozenset({"scenario", "gains", "observer_gamma", "observer_gain"})
"""The keys of a spatial sweep's ``config``: the scenario, and a scenario file's gains, Γ and Γ's form."""


def spatial_gains(
    point: Mapping[str, float], label: str, config: Mapping[str, Any] | None = None
) -> dict[str, Any]:
    """The gains of ``label``'s controller at a grid point: ``config``'s (a file's), then the point's.

    The gains neither names are the controller's spatial defaults
    (:func:`~uvms.simulation.spatial.resolve_spatial`).
    """
    controller, _ = parse_label(label)
    has = {f.name for f in dataclass_fields(REGISTRY[controller].gains)}
    for name in ("K", "Phi"):
        if name in point and name not in has:
            raise ValueError(
                f"sweep field {name!r}: label {label!r} has no gain {name} "
                f"(its gains: {', '.join(sorted(has))}); sweep it with other labels"
            )
    gains = dict((config or {}).get("gains", {}).get(controller, {}))
    gains.update({name: point[name] for name in ("K", "Phi") if name in point})
    return gains


def spatial_gamma(label: str, config: Mapping[str, Any] | None = None) -> Any:
    """Γ of ``label``'s observer from ``config`` (a scenario file's), or None: the default, or no observer."""
    _, observer = parse_label(label)
    gamma = (config or {}).get("observer_gamma")
    return None if observer != "do" or gamma is None else gamma


def spatial_observer_gain(config: Mapping[str, Any] | None = None) -> Any:
    """The form of the observer's gain from ``config`` (a scenario file's), or None: the task's default."""
    return (config or {}).get("observer_gain")


def check_point(
    scenario: SpatialScenario, point: Mapping[str, float], label: str, config: Mapping[str, Any] | None = None
) -> None:
    """Resolve ``label`` at a grid point: its gains (``config``'s, then the point's) must suit the task."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", GainWarning)
            gains = spatial_gains(point, label, config)
            resolve_spatial(
                scenario,
                label,
                gains=gains,
                observer_gamma=spatial_gamma(label, config),
                observer_gain=spatial_observer_gain(config),
            )
    except ValueError as exc:
        raise ValueError(f"grid point {dict(point)}, label {label}: {exc}") from None


def spatial_row(result: SpatialResult) -> dict[str, Any]:
    """The measures of a spatial run as columns of a sweep's table (``rms_x``, ``rms_y``, ...)."""
    row = result.metrics.to_dict()
    axes = row.pop("rms_axes")
    row.update({f"rms_{a}": float(v) for a, v in zip("xyz", axes, strict=False)})
    row["status"] = result.status
    row["t_end"] = result.t_end
    return row
