"""Sweep figures of either loop: Fig. 5 and the sweep's measures against any swept field.

A sweep of the planar paper loop and one of the general loop (``uvms sweep --scenario spatial``)
have each their measures; the figures read the measures the sweep has (:func:`panels`): the RMS
error per axis, or the RMS of ‖e‖, the thrust energy and the largest roll/pitch. The error-norm
traces (:func:`fig5`) are the same figure for either; a swept current direction is drawn on a
compass (:func:`direction_polar`: north up, east to the right, one closed line per label).

``load_sweep("sweep-uncertainty")`` (:func:`uvms.io.load_sweep`) reads a finished sweep into a
:class:`~uvms.io.SweepData`; ``fig5(data)`` and ``rms_band(data, field)`` draw it; ``write_sweep_figures``
writes every figure of a sweep beside its data.

Statistics
----------
The RMS figures (:func:`rms_band`) show the sweep's one summary
(:func:`uvms.sweeps.summary.summarise`), as the command line's table, its JSON and the report do:
the median and 5–95 % band over the completed runs at a value, the diverged runs left out of both
and marked at the top of the panel with their count.

Fig. 5 (:func:`fig5`) shows whole traces, and a diverged trace is NaN only from its divergence on.
Over the seeds of a label at a value of the plotted field: the median and a 5–95 % band, both by
linear interpolation between order statistics (numpy's and pandas' default). A run that diverged
(``completed`` false; its trace NaN from the divergence on) counts as larger than any finite value,
so it pulls the median up instead of silently dropping out of it; where it decides a statistic, the
statistic is infinite and not drawn (the line or band has a gap there). When several fields are
swept, each seed's values are first reduced to their median over the other fields' values at each
value of the plotted field (the figure's title says so).
"""

from __future__ import annotations

import functools
import math
import operator
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from uvms.io import SweepData, load_sweep
from uvms.plots.fingerprint import sweep_run_set
from uvms.plots.style import colours, display_name, line_styles, save
from uvms.sweeps.summary import summarise

Array = npt.NDArray[np.float64]

BAND = (0.05, 0.95)
"""Quantiles of the shaded band over seeds."""
LOG_SPAN = 20.0
"""An axis turns logarithmic when its values (all positive) span more than this factor: more than a
decade, so ``1, 100, 10000`` or ``1e-4 … 1e2`` are logarithmic and ``0.2 … 0.8`` is not."""
DIVERGED_MARKER: dict[str, Any] = {
    "marker": "X",
    "markersize": 7.0,
    "markeredgecolor": "black",
    "markeredgewidth": 0.6,
    "linestyle": "none",
}
"""How a value with diverged runs is marked at the top of an RMS panel."""
DIVERGED_TOP = 0.95
DIVERGED_ROW = 0.06
"""Height of the first label's row of crosses and the step between labels' rows [axes fraction]."""
BAND_ALPHA = 0.18
ERROR_NORM_LABEL = r"$\|e\|$ [m]"
RMS_LABELS = (r"RMS of $\tilde{\mu}_x$ [m]", r"RMS of $\tilde{\mu}_y$ [m]")
RMS_COLUMNS = ("rms_x", "rms_y")
TIME_LABEL = "t [s]"
TITLE_WIDTH = 110
"""Characters of a one-line figure title; a longer one is broken before its bracket."""


# --- statistics ---------------------------------------------------------------------------------


def ranked(values: npt.ArrayLike) -> Array:
    """``values`` as floats with NaN (a diverged run) as +inf: larger than any finite value."""
    arr = np.asarray(values, dtype=np.float64)
    return np.where(np.isnan(arr), np.inf, arr)


def quantile(values: npt.ArrayLike, q: float) -> Array:
    """The ``q`` quantile along axis 0, NaN counted as +inf; linear between order statistics.

    The same as ``numpy.quantile(values, q, axis=0)`` for finite values. Where the interpolation
    would reach an infinite order statistic the result is +inf (a statistic decided by a diverged
    run), but an exact order statistic (weight 0 on the next one) stays finite.
    """
    s = np.sort(ranked(values), axis=0)
    n = s.shape[0]
    if n == 0:
        raise ValueError("a quantile needs at least one value")
    position = (n - 1) * q
    low = min(math.floor(position), n - 1)
    weight = position - low
    a = np.asarray(s[low], dtype=np.float64)
    if weight == 0.0 or low + 1 >= n:
        return a
    b = np.asarray(s[low + 1], dtype=np.float64)
    out = np.full(np.shape(a), np.inf)
    finite = np.isfinite(b)  # then a ≤ b is finite too
    out[finite] = a[finite] + weight * (b[finite] - a[finite])
    return out


def drawable(values: Array) -> Array:
    """``values`` with ±inf as NaN: a gap in the line instead of a point off the axes."""
    return np.where(np.isfinite(values), values, np.nan)


def per_seed(data: SweepData, field: str, values: Array) -> dict[tuple[str, float], Array]:
    """Rows of ``values`` (one per run) grouped by (label, value of ``field``), one row per seed.

    Returns, for every label and every value of ``field``, an array ``seeds × ...`` whose row ``j``
    is the median (NaN as +inf) of ``values`` over the runs of seed index ``j`` at that label and
    value: just that run's row when ``field`` is the only swept field, else the median over the
    other fields' values.
    """
    table = data.table
    label_of = table["label"].to_numpy()
    value_of = table[field].to_numpy(dtype=np.float64)
    seed_of = table["seed_index"].to_numpy()
    out: dict[tuple[str, float], Array] = {}
    for label in data.labels:
        for value in np.unique(value_of[label_of == label]):
            here = (label_of == label) & (value_of == value)
            rows = [quantile(values[here & (seed_of == j)], 0.5) for j in np.unique(seed_of[here])]
            out[(label, float(value))] = np.stack(rows)
    return out


def metric(data: SweepData, column: str) -> Array:
    """Column ``column`` of the table, +inf for a run that did not complete (it diverged)."""
    values = ranked(data.table[column].to_numpy(dtype=np.float64))
    return np.where(data.table["completed"].to_numpy(dtype=bool), values, np.inf)


# --- figures ------------------------------------------------------------------------------------


def field_axis(field: str, scenario: str = "paper") -> tuple[str, float]:
    """Axis label (with unit) and display factor of a sweep field (``uncertainty`` → %).

    From :data:`uvms.sweeps.SWEEP_FIELDS`, the one table of sweep fields (``scenario``, the
    sweep's built-in scenario, is kept for callers: a field means the same on every one).
    """
    from uvms.sweeps.fields import SWEEP_FIELDS

    known = SWEEP_FIELDS.get(field)
    return (known.axis, known.scale) if known else (field, 1.0)


def check_field(data: SweepData, field: str, figure: str) -> None:
    """``ValueError`` listing the swept fields if ``field`` is not one of them."""
    if field not in data.fields:
        raise ValueError(
            f"{figure}: {field!r} is not swept in this sweep; swept field(s): {', '.join(data.fields)}"
        )


def fig5(data: SweepData, field: str = "uncertainty") -> Figure:
    """Error norm over time against the parameter change, per controller (the paper's Fig. 5).

    Parameters
    ----------
    data
        A finished sweep (:func:`load_sweep`).
    field
        The swept field along the second axis; ``uncertainty`` (the paper's) is shown as the
        parameter change ``100 × uncertainty`` [%].

    Returns
    -------
    Figure
        Left, a 3-D plot of ‖e‖ [m] against time ``t`` [s] and the field's value: one line per
        label and value, the median over seeds of the traces (the paper's colours, NFTSMC blue,
        NTSMC violet, CSMC red, from the colour-blind-safe Okabe-Ito palette, and a line style
        per label: :mod:`uvms.plots.style`). Right, the same finding without rotating anything: per label,
        each run's median of ‖e‖ over time, its median over seeds (line and dots) and the
        5–95 % band over seeds (shaded) against the field's value; a logarithmic ‖e‖ axis, and
        field axis, when its values span more than a factor :data:`LOG_SPAN`. One legend above both. With
        several swept fields, each seed is first reduced to its median over the other fields.

    Raises
    ------
    ValueError
        If ``field`` is not swept (the message lists the swept fields).

    Notes
    -----
    The lines' artists have ``gid`` ``"trace:<label>:<value>"`` (3-D), ``"median:<label>"`` and
    ``"band:<label>"`` (right panel), for tests and for anyone restyling the figure.
    """
    check_field(data, field, "fig5")
    kind = str(data.spec.get("scenario", "paper"))
    axis_label, scale = field_axis(field, kind)
    labels = data.labels
    palette, styles = colours(labels), line_styles(labels)
    traces = per_seed(data, field, data.traces)
    summary = per_seed(data, field, quantile(data.traces.T, 0.5))  # each run's median over time

    fig = Figure(figsize=(13.0, 5.6), layout="constrained")
    grid = fig.add_gridspec(1, 2, width_ratios=(1.45, 1.0))
    # An mplot3d Axes3D; mpl_toolkits ships no type information, so it is typed as Any here.
    ax3: Any = fig.add_subplot(grid[0], projection="3d")
    ax2 = fig.add_subplot(grid[1])

    for label in labels:
        colour = palette[label]
        keys = sorted(value for lab, value in traces if lab == label)
        for value in keys:
            median = drawable(quantile(traces[(label, value)], 0.5))
            ax3.plot(
                data.times,
                np.full(data.times.shape, value * scale),
                median,
                color=colour,
                linestyle=styles[label],
                linewidth=1.1,
                gid=f"trace:{label}:{value:g}",
            )
        xs = np.array(keys) * scale
        per_value = [summary[(label, value)] for value in keys]
        _median_and_band(ax2, xs, per_value, label, colour, styles[label])

    ax3.set_xlabel(TIME_LABEL)
    ax3.set_ylabel(axis_label)
    ax3.set_zlabel(ERROR_NORM_LABEL)
    if data.times[-1] > data.times[0]:  # a run shorter than the trace period has one point
        ax3.set_xlim(float(data.times[0]), float(data.times[-1]))
    ax3.set_zlim(bottom=0.0)
    ax3.view_init(elev=24.0, azim=-58.0)
    ax3.set_box_aspect((1.5, 1.0, 0.8), zoom=1.12)
    ax3.ticklabel_format(axis="z", style="sci", scilimits=(-2, 3), useMathText=True)
    ax3.set_title("median ‖e‖ over seeds", fontsize="medium")

    ax2.set_xlabel(axis_label)
    ax2.set_ylabel(r"median of $\|e\|$ over t [m]")
    ax2.set_title("median over seeds, band 5–95 %", fontsize="medium")
    _value_scale(ax2)
    if _spans(np.array(sorted({value for _, value in summary})) * scale):
        ax2.set_xscale("log")
    ax2.grid(visible=True, which="both", alpha=0.3)

    handles, texts = ax2.get_legend_handles_labels()
    fig.legend(handles, texts, loc="outside lower center", ncols=len(texts), frameon=False)
    head = "Fig. 5: error norm" if kind == "paper" else "End-effector error norm"
    fig.suptitle(_title(f"{head} against {axis_label.rsplit(' [', 1)[0]}", data, field), fontsize="large")
    return fig


class Panel(NamedTuple):
    """One panel of :func:`rms_band`: the sweep table's column, its axis label, a display factor."""

    column: str
    label: str
    factor: float = 1.0
    key: str = ""
    """The artists' gid key (``median:<key>:<label>``); empty: ``median:<label>``."""


TRACKING_PANELS = (Panel("rms_x", RMS_LABELS[0]), Panel("rms_y", RMS_LABELS[1]))
"""The measures of a sweep of the planar paper loop: the RMS error per task axis [m], one unit."""
MEASURE_PANELS = (
    Panel("rms", r"RMS of $\|e\|$ [mm]", 1e3, "rms"),
    Panel("thrust_energy", r"thrust energy $\int \Sigma T_i^2\,dt$ [N² s]", 1.0, "thrust_energy"),
    Panel("max_roll_pitch_deg", "largest |roll| or |pitch| [°]", 1.0, "max_roll_pitch_deg"),
)
"""The measures of a sweep of the general loop: RMS ‖e‖, thrust energy and the largest roll/pitch."""


def panels(data: SweepData) -> tuple[Panel, ...]:
    """The panels the sweep's machine and task give, from what its runs measured.

    :data:`TRACKING_PANELS` (the RMS per axis, x and y) for a planar task (the paper's, m = 2:
    its rows have no ``rms_z``), else those of :data:`MEASURE_PANELS` the machine has (the RMS of
    ‖e‖ of a 3-D task; the thrust energy with thrusters, the tilt on a free base:
    :func:`uvms.sweeps.loops.result_row`).
    """
    table = data.table
    if "rms_z" not in table.columns or not table["rms_z"].notna().any():
        return TRACKING_PANELS
    return tuple(p for p in MEASURE_PANELS if p.column in table.columns)


def rms_band(data: SweepData, field: str) -> Figure:
    """The sweep's measures against a swept field: per label a median and a 5–95 % band.

    Parameters
    ----------
    data
        A finished sweep (:func:`load_sweep`), of either loop.
    field
        The swept field along the horizontal axis (``uncertainty`` as parameter change [%]).

    Returns
    -------
    Figure
        One panel per measure the sweep has (:func:`panels`): a sweep of the planar loop the RMS
        of the task-space error ``μ̃_x`` and ``μ̃_y`` [m] (the table's ``rms_x``, ``rms_y``; the
        panels share their axes), one of the general loop the RMS of ‖e‖ [mm], the thrust energy
        and the largest roll or pitch. Per label the median over the completed runs at each
        value (line and dots, the label's colour and line style) and their 5–95 % band
        (shaded): the one summary of :func:`uvms.sweeps.summary.summarise`, as the command
        line's table, its JSON and the report show it. A diverged run's measures cover only the
        part it ran, so it is left out of the median and the band, and marked instead: a cross
        at the top of the panel at its value, one row of crosses per label, with the count
        ``k/n`` beside it (legend entry "diverged runs"), above the data (the axis leaves room);
        where every run diverged there is no median. An axis turns logarithmic when its values
        span more than a factor :data:`LOG_SPAN` (and are positive; shared panels together).
        With several swept fields, the median and band at a value are over every completed run
        there (all seeds and the other fields' values; the title says so).

    Raises
    ------
    ValueError
        If ``field`` is not swept (the message lists the swept fields).

    Notes
    -----
    The artists of each panel have ``gid`` ``"median:<label>"``, ``"band:<label>"`` and
    ``"diverged:<label>"`` (the crosses; their x in data units, their y in axes fractions); on a
    general sweep's panels ``"median:<column>:<label>"`` and ``"band:<column>:<label>"``.
    """
    check_field(data, field, "rms_band")
    axis_label, scale = field_axis(field, str(data.spec.get("scenario", "paper")))
    labels = data.labels
    palette, styles = colours(labels), line_styles(labels)
    chosen = panels(data)
    shared = chosen is TRACKING_PANELS  # one measure per task axis: one scale
    rows = summarise(data.table, [field], [p.column for p in chosen])
    fig = Figure(figsize=(3.0 + 3.7 * len(chosen), 4.6), layout="constrained")
    axes = fig.subplots(1, len(chosen), sharex=True, sharey=shared, squeeze=False)[0]
    drawn: list[list[float]] = []
    for ax, panel in zip(axes, chosen, strict=True):
        mine_drawn: list[float] = []
        for k, label in enumerate(labels):
            mine = sorted((r for r in rows if r["label"] == label), key=lambda r: float(r[field]))
            xs = np.array([float(r[field]) for r in mine]) * scale
            median, low, high = (
                panel.factor * np.array([r[f"{panel.column}_{stat}"] for r in mine], dtype=np.float64)
                for stat in ("median", "p05", "p95")
            )
            mine_drawn += [float(v) for v in (*median, *low, *high) if math.isfinite(v)]
            band_and_median(ax, xs, (low, median, high), label, palette[label], styles[label], panel.key)
            _mark_diverged(ax, xs, mine, label, palette[label], row=k)
        ax.set_xlabel(axis_label)
        ax.set_ylabel(panel.label)
        ax.grid(visible=True, which="both", alpha=0.3)
        drawn.append(mine_drawn)
    values = np.array([float(r[field]) for r in rows]) * scale
    if _spans(values):
        axes[0].set_xscale("log")
    groups = (
        [(list(axes), functools.reduce(operator.iadd, drawn, []))]
        if shared
        else [([a], d) for a, d in zip(axes, drawn, strict=True)]
    )
    for group, points in groups:
        for ax in group:
            if _spans(np.array(points)):
                ax.set_yscale("log")
            else:
                ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 3), useMathText=True)
    handles, texts = axes[0].get_legend_handles_labels()
    if any(int(r["diverged"]) for r in rows):
        for ax in axes[:1] if shared else axes:
            _leave_room_on_top(ax, DIVERGED_TOP - DIVERGED_ROW * (len(labels) - 0.5))
        handles.append(Line2D([], [], color="black", **DIVERGED_MARKER))
        texts.append("diverged runs (k/n at a value, left out of median and band)")
    fig.legend(handles, texts, loc="outside lower center", ncols=len(texts), frameon=False)
    what = "RMS error" if shared else "Tracking, thrust energy and attitude"
    head = f"{what} against {axis_label.rsplit(' [', 1)[0]}: median over the completed runs, band 5–95 %"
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
        fields, as :func:`rms_band`), the angle the direction the current flows towards. Each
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
    rows = summarise(data.table, [field], ["rms"])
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


def write_sweep_figures(directory: str | os.PathLike[str]) -> list[Path]:
    """Write every figure of a finished sweep into its directory, as PNG and SVG, by its measures.

    Parameters
    ----------
    directory
        A finished sweep directory (:func:`load_sweep`), of either loop.

    Returns
    -------
    list of Path
        A sweep of the planar loop: ``fig5.png``, ``fig5.svg`` (against ``uncertainty`` if it is
        swept, else against the first swept field), then ``rms_<field>`` for every swept field
        in the grid's order. One of the general loop (its measures, :func:`panels`):
        ``error_<first field>`` (:func:`fig5`), ``spatial_<field>`` (:func:`rms_band`) for every
        swept field, and ``polar_current_direction`` (:func:`direction_polar`) if the direction
        is swept. Each carries the sweep's run-set fingerprint
        (:func:`uvms.plots.fingerprint.sweep_run_set`), which the report checks.

    Raises
    ------
    ValueError
        As :func:`load_sweep`.
    """
    path = Path(directory)
    data = load_sweep(path)
    fingerprint = sweep_run_set(data)
    general = panels(data) is not TRACKING_PANELS
    main = "uncertainty" if "uncertainty" in data.fields and not general else data.fields[0]
    written = save(fig5(data, main), path / (f"error_{main}" if general else "fig5"), run_set=fingerprint)
    for field in data.fields:
        name = f"spatial_{field}" if general else f"rms_{field}"
        written += save(rms_band(data, field), path / name, run_set=fingerprint)
    if general and "current_direction" in data.fields:
        written += save(direction_polar(data), path / "polar_current_direction", run_set=fingerprint)
    return written


# --- helpers ------------------------------------------------------------------------------------


def _median_and_band(
    ax: Axes, xs: Array, per_value: Sequence[Array], label: str, colour: str, style: Any = "-"
) -> None:
    """Median over seeds as a line with dots and the 5–95 % band over seeds, per value ``xs``."""
    median = drawable(np.array([quantile(v, 0.5) for v in per_value]))
    low = drawable(np.array([quantile(v, BAND[0]) for v in per_value]))
    high = drawable(np.array([quantile(v, BAND[1]) for v in per_value]))
    band_and_median(ax, xs, (low, median, high), label, colour, style)


def median_line(ax: Axes, xs: Array, median: Array, label: str, colour: str, style: Any, gid: str) -> None:
    """A label's median as a line with dots, in its colour and line style, with its legend text."""
    ax.plot(
        xs,
        median,
        color=colour,
        linestyle=style,
        marker="o",
        markersize=4.0,
        linewidth=1.5,
        label=display_name(label),
        gid=gid,
    )


def band_and_median(
    ax: Axes,
    xs: Array,
    stats: tuple[Array, Array, Array],
    label: str,
    colour: str,
    style: Any = "-",
    key: str = "",
) -> None:
    """``stats`` = (low, median, high) at ``xs``: the band shaded, the median as :func:`median_line`.

    The artists' ``gid`` are ``band:<label>`` and ``median:<label>``, or ``band:<key>:<label>``
    and ``median:<key>:<label>`` with a ``key`` (a panel's metric).
    """
    low, median, high = stats
    tag = f"{key}:{label}" if key else label
    ax.fill_between(xs, low, high, color=colour, alpha=BAND_ALPHA, linewidth=0.0, gid=f"band:{tag}")
    median_line(ax, xs, median, label, colour, style, f"median:{tag}")


def _mark_diverged(
    ax: Axes, xs: Array, rows: Sequence[dict[str, Any]], label: str, colour: str, row: int
) -> None:
    """Crosses at the top of ``ax`` where runs of ``label`` diverged, with ``k/n`` beside each."""
    hit = [i for i, r in enumerate(rows) if r["diverged"]]
    if not hit:
        return
    y = DIVERGED_TOP - DIVERGED_ROW * row
    where = ax.get_xaxis_transform()  # x in data units, y in axes fractions
    ax.plot(
        xs[hit],
        np.full(len(hit), y),
        color=colour,
        transform=where,
        clip_on=False,
        gid=f"diverged:{label}",
        **DIVERGED_MARKER,
    )
    for i in hit:
        ax.annotate(
            f"{rows[i]['diverged']}/{rows[i]['runs']}",
            (float(xs[i]), y),
            xycoords=where,
            xytext=(-6, 0),
            textcoords="offset points",
            ha="right",
            va="center",
            fontsize=7,
            color=colour,
        )


def _leave_room_on_top(ax: Axes, fraction: float) -> None:
    """Raise the top of ``ax``'s y axis so that the data fill only the lower ``fraction`` of it."""
    ax.autoscale_view()
    bottom, top = ax.get_ylim()
    if ax.get_yscale() == "log":
        ax.set_ylim(bottom, bottom * (top / bottom) ** (1.0 / fraction))
    else:
        ax.set_ylim(bottom, bottom + (top - bottom) / fraction)


def _spans(values: Array) -> bool:
    """Whether ``values`` are all positive and finite and span more than :data:`LOG_SPAN`."""
    finite = values[np.isfinite(values)]
    return bool(finite.size and finite.min() > 0.0 and finite.max() > LOG_SPAN * finite.min())


def _value_scale(*axes: Axes) -> None:
    """Logarithmic y if the finite positive values drawn on ``axes`` span more than LOG_SPAN."""
    drawn: list[Array] = []
    for ax in axes:
        drawn += [np.asarray(line.get_ydata(), dtype=np.float64) for line in ax.get_lines()]
        drawn += [
            np.asarray(path.vertices, dtype=np.float64)[:, 1]
            for c in ax.collections
            for path in c.get_paths()
        ]
    values = np.concatenate(drawn) if drawn else np.empty(0)
    positive = values[np.isfinite(values) & (values > 0.0)]
    if positive.size and positive.max() > LOG_SPAN * positive.min():
        for ax in axes:
            ax.set_yscale("log")
    else:
        for ax in axes:
            ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 3), useMathText=True)


def _title(head: str, data: SweepData, field: str, pooled: bool = False) -> str:
    """``head`` and, in brackets, seeds, duration, the other swept fields' reduction, divergences.

    ``pooled``: the statistics are over the completed runs at a value (:func:`rms_band`), not
    ranked per seed with a diverged run as the largest (:func:`fig5`).

    The bracket goes on a second line when the title would be longer than :data:`TITLE_WIDTH`.
    """
    seeds = int(data.table["seed_index"].nunique())
    parts = [f"{seeds} seed{'s' if seeds != 1 else ''}"]
    duration = data.spec.get("duration")
    if isinstance(duration, int | float):
        parts.append(f"{duration:g} s runs")
    others = [f for f in data.fields if f != field]
    if others:
        over = "pooled over" if pooled else "median over"
        parts.append(f"{over} {', '.join(others)} at each value")
    diverged = data.diverged
    if diverged:
        how = "left out, marked ×" if pooled else "counted as larger than any error"
        parts.append(f"{diverged} of {len(data.table)} runs diverged ({how})")
    tail = "(" + "; ".join(parts) + ")"
    separator = " " if len(head) + 1 + len(tail) <= TITLE_WIDTH else "\n"
    return head + separator + tail


__all__ = [
    "MEASURE_PANELS",
    "TRACKING_PANELS",
    "Panel",
    "SweepData",
    "band_and_median",
    "check_field",
    "direction_polar",
    "drawable",
    "field_axis",
    "fig5",
    "load_sweep",
    "median_line",
    "metric",
    "panels",
    "per_seed",
    "quantile",
    "ranked",
    "rms_band",
    "write_sweep_figures",
]
