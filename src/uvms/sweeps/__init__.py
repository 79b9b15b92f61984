"""Robustness at scale: sweeps and Monte Carlo over scenario and gain fields (the paper's Fig. 5).

    import uvms
    result = uvms.sweep({"uncertainty": "0.2:0.8:7"}, seeds=10, out="sweep-uncertainty")
    result.table.groupby(["label", "uncertainty"])["rms_x"].median()

    spatial = uvms.sweep({"current_direction": "0:315:8"}, scenario="spatial", labels=["nftsmc+do"], seeds=5)
    spatial.table.groupby(["label", "current_direction"])["rms"].median()

See :mod:`uvms.sweeps.spec` (what a sweep is, how runs are numbered and seeded) and
:mod:`uvms.sweeps.runner` (backends) and :mod:`uvms.sweeps.store` (the result store's format).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from uvms.simulation.closed_loop import PAPER_LABELS
from uvms.sweeps.base import built_in_duration
from uvms.sweeps.fields import SWEEP_FIELDS
from uvms.sweeps.runner import Progress, SweepNotice, run_sweep
from uvms.sweeps.spec import FIELDS, SCENARIOS, SPATIAL_FIELDS, SweepSpec, parse_values
from uvms.sweeps.store import SweepError, SweepResult

__all__ = [
    "FIELDS",
    "SCENARIOS",
    "SPATIAL_FIELDS",
    "SWEEP_FIELDS",
    "SweepError",
    "SweepNotice",
    "SweepResult",
    "SweepSpec",
    "parse_values",
    "sweep",
]


def sweep(
    grid: dict[str, Any],
    *,
    labels: tuple[str, ...] | list[str] = PAPER_LABELS,
    seeds: int = 10,
    base_seed: int = 0,
    duration: float | None = None,
    noise: str = "zero-mean",
    trace_period: float = 1.0,
    out: str | Path | None = None,
    backend: str = "local",
    scheduler: str | None = None,
    workers: int | None = None,
    resume: bool = False,
    chunk_size: int = 32,
    progress: Progress | None = None,
    scheduler_timeout: float | None = None,
    worker_timeout: float | None = None,
    allow_version_change: bool = False,
    scenario: str = "paper",
    config: dict[str, Any] | None = None,
) -> SweepResult:
    """Run a sweep: ``grid`` maps fields of :data:`SWEEP_FIELDS` to values (a list, or ``"A:B:N"``).

    Every grid point × label × seed index is one run of the paper's scenario (``noise`` preset;
    ``duration`` default 200 s) with the point's values; see :func:`uvms.sweeps.runner.run_sweep`
    for the rest. ``scenario="spatial"`` sweeps the spatial scenario instead (``duration``
    default 60 s, ``noise`` zero-mean or off; ``config`` = ``{"scenario": GeneralScenario.to_dict()}``
    for another base than :func:`uvms.scenario.spatial`). A field that does not apply to the
    base scenario or the labels (:data:`FIELDS` and :data:`SPATIAL_FIELDS` are the built-in
    scenarios' views of the table) is refused in one line before any work.
    """
    values = {
        name: parse_values(name, v) if isinstance(v, str) else tuple(v) if hasattr(v, "__iter__") else (v,)
        for name, v in grid.items()
    }
    spec = SweepSpec(
        grid=values,
        labels=tuple(labels),
        seeds=seeds,
        base_seed=base_seed,
        duration=built_in_duration(scenario) if duration is None else duration,
        noise=noise,
        trace_period=trace_period,
        config=config,
        scenario=scenario,
    )
    return run_sweep(
        spec,
        out,
        backend=backend,
        scheduler=scheduler,
        workers=workers,
        resume=resume,
        chunk_size=chunk_size,
        progress=progress,
        scheduler_timeout=scheduler_timeout,
        worker_timeout=worker_timeout,
        allow_version_change=allow_version_change,
    )
