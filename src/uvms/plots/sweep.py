"""Sweep figures: the paper's Fig. 5 and the RMS error against any swept field, from a sweep directory.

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

import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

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

    From :data:`uvms.sweeps.FIELDS`, the one list of sweep fields (for ``scenario="spatial"``,
    :data:`uvms.sweeps.SPATIAL_FIELDS`).
    """
    from uvms.sweeps.spec import fields_for

    known = fields_for(scenario).get(field)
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


def rms_band(data: SweepData, field: str) -> Figure:
    """Median RMS error of x and y with a 5–95 % band over the completed runs against a swept field.

    Parameters
    ----------
    data
        A finished sweep (:func:`load_sweep`).
    field
        The swept field along the horizontal axis (``uncertainty`` as parameter change [%]).

    Returns
    -------
    Figure
        Two panels sharing their axes: the RMS of the task-space error ``μ̃_x`` and ``μ̃_y`` [m]
        over a run (the table's ``rms_x``, ``rms_y``), per label the median over the completed
        runs at each value (line and dots, the label's colour and line style) and their 5–95 %
        band (shaded): the one summary of :func:`uvms.sweeps.summary.summarise`, as the
        command line's table, its JSON and the report show it. A diverged run's RMS covers only
        the part it ran, so it is left out of the median and the band, and marked instead: a
        cross at the top of the panel at its value, one row of crosses per label, with the count
        ``k/n`` beside it (legend entry "diverged runs"), above the data (the axis leaves room);
        where every run diverged there is no median. Each axis turns logarithmic when its values
        span more than a factor :data:`LOG_SPAN` (and are positive). With several swept fields,
        the median and band at a value are over every completed run there (all seeds and the
        other fields' values; the title says so).

    Raises
    ------
    ValueError
        If ``field`` is not swept (the message lists the swept fields).

    Notes
    -----
    The artists of each panel have ``gid`` ``"median:<label>"``, ``"band:<label>"`` and
    ``"diverged:<label>"`` (the crosses; their x in data units, their y in axes fractions).
    """
    check_field(data, field, "rms_band")
    axis_label, scale = field_axis(field, str(data.spec.get("scenario", "paper")))
    labels = data.labels
    palette, styles = colours(labels), line_styles(labels)
    rows = summarise(data.table, [field], RMS_COLUMNS)
    fig = Figure(figsize=(11.0, 4.6), layout="constrained")
    axes = fig.subplots(1, 2, sharex=True, sharey=True)
    drawn: list[float] = []
    for ax, column, ylabel in zip(axes, RMS_COLUMNS, RMS_LABELS, strict=True):
        for k, label in enumerate(labels):
            mine = sorted((r for r in rows if r["label"] == label), key=lambda r: float(r[field]))
            xs = np.array([float(r[field]) for r in mine]) * scale
            median, low, high = (
                np.array([r[f"{column}_{stat}"] for r in mine], dtype=np.float64)
                for stat in ("median", "p05", "p95")
            )
            drawn += [*median[np.isfinite(median)], *low[np.isfinite(low)], *high[np.isfinite(high)]]
            band_and_median(ax, xs, (low, median, high), label, palette[label], styles[label])
            _mark_diverged(ax, xs, mine, label, palette[label], row=k)
        ax.set_xlabel(axis_label)
        ax.set_ylabel(ylabel)
        ax.grid(visible=True, which="both", alpha=0.3)
    values = np.array([float(r[field]) for r in rows]) * scale
    if _spans(values):
        axes[0].set_xscale("log")
    if _spans(np.array(drawn)):
        for ax in axes:
            ax.set_yscale("log")
    else:
        for ax in axes:
            ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 3), useMathText=True)
    handles, texts = axes[0].get_legend_handles_labels()
    diverged = sum(int(r["diverged"]) for r in rows)
    if diverged:
        _leave_room_on_top(axes[0], DIVERGED_TOP - DIVERGED_ROW * (len(labels) - 0.5))
        handles.append(Line2D([], [], color="black", **DIVERGED_MARKER))
        texts.append("diverged runs (k/n at a value, left out of median and band)")
    fig.legend(handles, texts, loc="outside lower center", ncols=len(texts), frameon=False)
    fig.suptitle(
        _title(
            f"RMS error against {axis_label.rsplit(' [', 1)[0]}: median over the completed runs, band 5–95 %",
            data,
            field,
            pooled=True,
        ),
        fontsize="large",
    )
    return fig


def write_sweep_figures(directory: str | os.PathLike[str]) -> list[Path]:
    """Write every figure of a finished sweep into its directory, as PNG and SVG.

    Parameters
    ----------
    directory
        A finished sweep directory (:func:`load_sweep`).

    Returns
    -------
    list of Path
        ``fig5.png``, ``fig5.svg`` (against ``uncertainty`` if it is swept, else against the
        first swept field), then ``rms_<field>.png``, ``rms_<field>.svg`` for every swept field
        in the grid's order. Each carries the sweep's run-set fingerprint
        (:func:`uvms.plots.fingerprint.sweep_run_set`), which the report checks.


    Raises
    ------
    ValueError
        As :func:`load_sweep`, or for a sweep of the spatial scenario (its figures are
        :func:`uvms.plots.spatial_sweep.write_spatial_figures`').
    """
    path = Path(directory)
    data = load_sweep(path)
    if data.spec.get("scenario", "paper") == "spatial":
        raise ValueError(
            f"{path}: a sweep of the spatial scenario; its figures are "
            "uvms.plots.spatial_sweep.write_spatial_figures' (uvms plot draws them)"
        )
    fingerprint = sweep_run_set(data)
    main = "uncertainty" if "uncertainty" in data.fields else data.fields[0]
    written = save(fig5(data, main), path / "fig5", run_set=fingerprint)
    for field in data.fields:
        written += save(rms_band(data, field), path / f"rms_{field}", run_set=fingerprint)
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
    "SweepData",
    "band_and_median",
    "check_field",
    "drawable",
    "field_axis",
    "fig5",
    "load_sweep",
    "median_line",
    "metric",
    "per_seed",
    "quantile",
    "ranked",
    "rms_band",
    "write_sweep_figures",
]
