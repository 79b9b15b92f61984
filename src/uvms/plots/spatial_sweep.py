"""Figures of a spatial sweep: tracking, thrust energy and attitude against a field; RMS by direction.

A spatial sweep (``uvms sweep --scenario spatial``, :mod:`uvms.sweeps.spatial`) has its own
measures: the RMS of the norm of the end-effector error ‖e‖, the thrust energy ∫ΣT² dt and the
largest roll or pitch. :func:`spatial_band` draws them against a swept field with the sweep's one
summary (:func:`uvms.sweeps.summary.spatial_summary`: median and 5–95 % band over the completed
runs, diverged runs marked at the top, as :func:`uvms.plots.sweep.rms_band` does for the planar
sweep). A current direction is an angle: :func:`direction_polar` draws the median RMS against it
on a compass (north up, east to the right, as the NED frame's x and y), one closed line per label.
The error-norm traces are drawn by :func:`uvms.plots.sweep.fig5`, whose figure is the same for
either scenario.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from uvms.io import SweepData, load_sweep
from uvms.plots.fingerprint import sweep_run_set
from uvms.plots.style import colours, line_styles, save
from uvms.plots.sweep import (
    DIVERGED_MARKER,
    DIVERGED_ROW,
    DIVERGED_TOP,
    _leave_room_on_top,
    _mark_diverged,
    _spans,
    _title,
    band_and_median,
    check_field,
    field_axis,
    fig5,
    median_line,
)
from uvms.sweeps.summary import spatial_summary

__all__ = ["PANELS", "direction_polar", "is_spatial", "spatial_band", "write_spatial_figures"]

PANELS = (
    ("rms", r"RMS of $\|e\|$ [mm]", 1e3),
    ("thrust_energy", r"thrust energy $\int \Sigma T_i^2\,dt$ [N² s]", 1.0),
    ("max_roll_pitch_deg", "largest |roll| or |pitch| [°]", 1.0),
)
"""The panels of :func:`spatial_band`: the table's column, the axis label, the display factor."""


def is_spatial(data: SweepData) -> bool:
    """Whether ``data`` is a sweep of the spatial scenario."""
    return bool(data.spec.get("scenario", "paper") == "spatial")


def spatial_band(data: SweepData, field: str) -> Figure:
    """RMS ‖e‖, thrust energy and largest roll/pitch against a swept field, per label.

    Parameters
    ----------
    data
        A finished spatial sweep (:func:`load_sweep`).
    field
        The swept field along the horizontal axes.

    Returns
    -------
    Figure
        Three panels (:data:`PANELS`): per label, the median over the completed runs at each
        value (line and dots, the label's colour and line style) and the 5–95 % band (shaded);
        diverged runs are left out of both and marked by a cross at the top of each panel with
        their count, as in :func:`uvms.plots.sweep.rms_band`. Values spanning more than
        :data:`uvms.plots.sweep.LOG_SPAN` get a logarithmic axis. Artists carry ``gid``
        ``"median:<column>:<label>"`` and ``"band:<column>:<label>"``.

    Raises
    ------
    ValueError
        If ``field`` is not swept (the message lists the swept fields).
    """
    check_field(data, field, "spatial_band")
    axis_label, scale = field_axis(field, "spatial")
    labels = data.labels
    palette, styles = colours(labels), line_styles(labels)
    rows = spatial_summary(data.table, [field])
    fig = Figure(figsize=(14.0, 4.6), layout="constrained")
    axes = fig.subplots(1, len(PANELS), sharex=True)
    for ax, (column, ylabel, factor) in zip(axes, PANELS, strict=True):
        drawn: list[float] = []
        for k, label in enumerate(labels):
            mine = sorted((r for r in rows if r["label"] == label), key=lambda r: float(r[field]))
            xs = np.array([float(r[field]) for r in mine]) * scale
            median, low, high = (
                factor * np.array([r[f"{column}_{stat}"] for r in mine], dtype=np.float64)
                for stat in ("median", "p05", "p95")
            )
            drawn += [float(v) for v in (*median, *low, *high) if math.isfinite(v)]
            band_and_median(ax, xs, (low, median, high), label, palette[label], styles[label], column)
            _mark_diverged(ax, xs, mine, label, palette[label], row=k)
        ax.set_xlabel(axis_label)
        ax.set_ylabel(ylabel)
        ax.grid(visible=True, which="both", alpha=0.3)
        if _spans(np.array(drawn)):
            ax.set_yscale("log")
        if any(r["diverged"] for r in rows):
            _leave_room_on_top(ax, DIVERGED_TOP - DIVERGED_ROW * (len(labels) - 0.5))
    if _spans(np.array([float(r[field]) for r in rows]) * scale):
        axes[0].set_xscale("log")
    handles, texts = axes[0].get_legend_handles_labels()
    if any(r["diverged"] for r in rows):
        handles.append(Line2D([], [], color="black", **DIVERGED_MARKER))
        texts.append("diverged runs (k/n at a value, left out of median and band)")
    fig.legend(handles, texts, loc="outside lower center", ncols=len(texts), frameon=False)
    name = axis_label.rsplit(" [", 1)[0]
    head = f"Spatial sweep against {name}: median over the completed runs, band 5–95 %"
    fig.suptitle(_title(head, data, field, pooled=True), fontsize="large")
    return fig


def direction_polar(data: SweepData, field: str = "current_direction") -> Figure:
    """Median RMS ‖e‖ [mm] against the current's direction, on a compass, one closed line per label.

    Parameters
    ----------
    data
        A finished spatial sweep with ``field`` (an azimuth in degrees, from north towards east) swept.
    field
        The swept direction field.

    Returns
    -------
    Figure
        A polar axis with north (the NED x axis) up and east (y) to the right: the radius is the
        median RMS of ‖e‖ over the completed runs at a direction (pooled over the other swept
        fields, as :func:`spatial_band`), the angle the direction the current flows towards. Each
        label's line closes when its directions go round the circle. A direction where every run
        diverged has no point (a gap). Lines carry ``gid`` ``"polar:<label>"``.

    Raises
    ------
    ValueError
        If ``field`` is not swept.
    """
    check_field(data, field, "direction_polar")
    labels = data.labels
    palette, styles = colours(labels), line_styles(labels)
    rows = spatial_summary(data.table, [field])
    fig = Figure(figsize=(6.4, 6.6), layout="constrained")
    ax: Any = fig.add_subplot(projection="polar")  # a PolarAxes, which matplotlib's stubs do not name
    ax.set_theta_zero_location("N")
    ax.set_theta_direction(-1)
    for label in labels:
        mine = sorted((r for r in rows if r["label"] == label), key=lambda r: float(r[field]) % 360.0)
        angles = np.radians([float(r[field]) for r in mine])
        radius = 1e3 * np.array([r["rms_median"] for r in mine], dtype=np.float64)
        if angles.size > 2 and np.ptp(np.degrees(angles) % 360.0) >= 180.0:
            angles, radius = np.append(angles, angles[0]), np.append(radius, radius[0])  # round the circle
        median_line(ax, angles, radius, label, palette[label], styles[label], f"polar:{label}")
    ax.set_rlabel_position(112.5)
    ax.set_ylim(bottom=0.0)
    ax.set_xticks(np.radians(np.arange(0, 360, 45)), ["N", "NE", "E", "SE", "S", "SW", "W", "NW"])
    ax.grid(visible=True, alpha=0.4)
    handles, texts = ax.get_legend_handles_labels()
    fig.legend(handles, texts, loc="outside lower center", ncols=min(len(texts), 5), frameon=False)
    head = "Median RMS of ‖e‖ [mm] by the direction the current flows towards"
    fig.suptitle(_title(head, data, field, pooled=True), fontsize="medium")
    return fig


def write_spatial_figures(directory: str | os.PathLike[str]) -> list[Path]:
    """Write every figure of a finished spatial sweep into its directory, as PNG and SVG.

    ``error_<first field>`` (:func:`uvms.plots.sweep.fig5`: the error-norm traces against the
    first swept field), ``spatial_<field>`` (:func:`spatial_band`) for every swept field, and
    ``polar_current_direction`` (:func:`direction_polar`) if the direction is swept. Each carries
    the sweep's run-set fingerprint (:func:`uvms.plots.fingerprint.sweep_run_set`). Raises
    ``ValueError`` as :func:`load_sweep`, or for a sweep of the planar scenario.
    """
    path = Path(directory)
    data = load_sweep(path)
    if not is_spatial(data):
        raise ValueError(f"{path}: a sweep of the planar scenario; its figures are uvms.plots.sweep's")
    fingerprint = sweep_run_set(data)
    written = save(fig5(data, data.fields[0]), path / f"error_{data.fields[0]}", run_set=fingerprint)
    for field in data.fields:
        written += save(spatial_band(data, field), path / f"spatial_{field}", run_set=fingerprint)
    if "current_direction" in data.fields:
        written += save(direction_polar(data), path / "polar_current_direction", run_set=fingerprint)
    return written
