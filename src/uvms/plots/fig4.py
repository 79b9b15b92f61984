"""The paper's Fig. 4: the end-effector paths in the x–y plane, the UVMS drawn at a few instants.

The vehicle is a circle of the hull radius with a tick towards its heading ψ, the arm its two links
(thick lines from the base joint through the elbow to the end effector) with the joints as dots.
The points drawn come from the model's one forward kinematics (:mod:`uvms.model.kinematics`), so
the drawing is where the simulation puts the arm.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle

from uvms.model.kinematics import end_effector, frames
from uvms.model.plant import pack
from uvms.params import UVMSParams
from uvms.plots.style import (
    DESIRED_STYLE,
    PaperRun,
    check_results,
    colours,
    display_name,
    legend_labels,
    longest,
    plant_params,
)

Array = npt.NDArray[np.float64]

DEFAULT_INSTANTS = 5
"""Instants at which the UVMS is drawn when none are given: evenly spread, first and last included."""
INSET_WIDTH = 0.04
"""Side of the zoomed window around the end effector [m]."""
VEHICLE_STYLE: dict[str, Any] = {"facecolor": "#d9dee3", "edgecolor": "#39424a", "linewidth": 1.2}
LINK_STYLE: dict[str, Any] = {"color": "#6b7780", "linewidth": 4.0, "solid_capstyle": "round"}
JOINT_STYLE: dict[str, Any] = {"color": "black", "marker": "o", "markersize": 5.0, "linestyle": "none"}


def arm_points(params: UVMSParams, q: Array) -> Array:
    """Base joint, elbow and end effector [m] in the earth frame at ``q``, as rows of a 3 × 2 array.

    From the model's forward kinematics (eq. 2): :func:`uvms.model.kinematics.frames` gives the
    base and the elbow relative to the vehicle origin ``(x, y)``,
    :func:`~uvms.model.kinematics.end_effector` the end effector.
    """
    P = pack(params)
    state = np.ascontiguousarray(q, dtype=np.float64)
    *_angles, rbx, rby, rjx, rjy = frames(P, state)
    x, y = float(state[0]), float(state[1])
    return np.array([[x + rbx, y + rby], [x + rjx, y + rjy], list(end_effector(P, state))])


def instant_rows(t: Array, instants: Sequence[float] | None) -> list[int]:
    """Log rows nearest to ``instants`` [s] (default: :data:`DEFAULT_INSTANTS` spread over ``t``).

    ``ValueError`` if an instant is not finite or lies outside ``[t[0], t[-1]]``.
    """
    times = np.linspace(t[0], t[-1], DEFAULT_INSTANTS) if instants is None else np.asarray(instants, float)
    if times.ndim != 1 or not np.all(np.isfinite(times)):
        raise ValueError(f"instants = {instants!r}: must be finite times [s]")
    outside = times[(times < t[0]) | (times > t[-1])]
    if outside.size:
        raise ValueError(f"instants {outside.tolist()} [s] lie outside the run [{t[0]}, {t[-1]}] s")
    return [int(np.argmin(np.abs(t - ti))) for ti in times]


def fig4(
    results: Sequence[PaperRun],
    instants: Sequence[float] | None = None,
    inset_time: float | None = 30.0,
) -> Figure:
    """End-effector paths in the x–y plane with the UVMS drawn at a few instants (the paper's Fig. 4).

    Parameters
    ----------
    results
        The runs to compare; at least one. The UVMS is drawn for the last one (normally the
        proposed controller, ``nftsmc+do``), with its parameters; the title and the legend name it.
    instants
        Times [s] at which to draw the UVMS, each snapped to the nearest log row of the last run
        and written beside its vehicle (``t = 10 s``); default: 5 instants evenly spread over that
        run, ``t = 0`` and the end included. An empty sequence draws none.
    inset_time
        Time [s] of the zoomed inset: a window of :data:`INSET_WIDTH` (4 cm) around the desired
        end-effector position at that time, showing every path there, the desired point (black
        cross) and each run's end effector at that time (dots); the window is outlined on the
        main axes. If ``None`` or outside the last run's time span, the figure has no inset.

    Returns
    -------
    Figure
        The main axes (``gid`` ``"paths"``, equal aspect, x and y in m): the desired path (dashed
        black, "desired", from the run with the most log rows), each run's end-effector path
        ``μ`` in its colour (:func:`uvms.plots.style.colours`) and the UVMS drawings. Beside it,
        in a column of their own so that neither covers a path: the legend on top (axes ``gid``
        ``"key"``: "desired", each label, "UVMS of <label>", "links", "joints" and, with the inset,
        its cross and dots) and the inset below it (``gid`` ``"inset"``).

    Raises
    ------
    ValueError
        If ``results`` is empty or holds something other than a ``Result``, or if an instant lies
        outside the last run.
    """
    runs = check_results(results, "fig4")
    shown = runs[-1]
    rows = instant_rows(shown.t, instants)
    with_inset = inset_time is not None and bool(shown.t[0] <= inset_time <= shown.t[-1])
    fig = Figure(figsize=(10.5, 6.5), layout="constrained")
    grid = fig.add_gridspec(2, 2, width_ratios=(2.6, 1.0), height_ratios=(1.0, 1.0))
    ax = fig.add_subplot(grid[:, 0], gid="paths")
    key = fig.add_subplot(grid[0, 1] if with_inset else grid[:, 1], gid="key")
    key.set_axis_off()
    palette = colours([run.label for run in runs])
    desired = longest(runs)
    handles: list[Artist] = [
        *ax.plot(desired.mu_d[:, 0], desired.mu_d[:, 1], label="desired", zorder=3, **DESIRED_STYLE)
    ]
    for run, name in zip(runs, legend_labels([run.label for run in runs]), strict=True):
        line = ax.plot(run.mu[:, 0], run.mu[:, 1], color=palette[run.label], label=name, linewidth=1.4)
        handles += [] if name.startswith("_") else line
    whose = display_name(shown.label)
    for k, row in enumerate(rows):
        drawn = draw_uvms(ax, plant_params(shown), shown.q[row], time=float(shown.t[row]))
        if k == 0:
            drawn[0].set_label(f"UVMS of {whose}")
            handles += drawn
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(visible=True, alpha=0.3)
    if rows:
        times = ", ".join(f"{shown.t[row]:.3g}" for row in rows)
        ax.set_title(f"the {whose} vehicle and arm drawn at t = {times} s", fontsize="medium")
    if with_inset:
        assert inset_time is not None
        inset = fig.add_subplot(grid[1, 1], gid="inset")
        handles += draw_inset(ax, inset, runs, palette, float(inset_time))
    key.legend(handles=handles, loc="upper left", frameon=False)
    return fig


def draw_uvms(ax: Axes, params: UVMSParams, q: Array, time: float | None = None) -> list[Artist]:
    """Draw the vehicle, its heading and the arm at ``q``; return [vehicle, links, joints].

    With ``time`` [s], ``t = <time> s`` is written below the vehicle. The artists carry ``gid``
    ``"vehicle"``, ``"heading"``, ``"links"``, ``"joints"`` and ``"time"``.
    """
    x, y, psi = (float(v) for v in q[:3])
    r = params.vehicle.hull_radius
    hull = Circle((x, y), r, gid="vehicle", label="UVMS", zorder=4, **VEHICLE_STYLE)
    ax.add_patch(hull)
    heading = (x, x + r * np.cos(psi)), (y, y + r * np.sin(psi))
    ax.plot(*heading, color=VEHICLE_STYLE["edgecolor"], linewidth=1.5, zorder=4, gid="heading")
    points = arm_points(params, q)
    (links,) = ax.plot(points[:, 0], points[:, 1], gid="links", label="links", zorder=5, **LINK_STYLE)
    (joints,) = ax.plot(points[:2, 0], points[:2, 1], gid="joints", label="joints", zorder=6, **JOINT_STYLE)
    if time is not None:
        ax.annotate(
            f"t = {time:.3g} s",
            (x, y - r),
            xytext=(0, -3),
            textcoords="offset points",
            ha="center",
            va="top",
            fontsize=8,
            color=VEHICLE_STYLE["edgecolor"],
            zorder=7,
            gid="time",
        )
    return [hull, links, joints]


def draw_inset(
    ax: Axes, inset: Axes, runs: Sequence[PaperRun], palette: dict[str, str], time: float
) -> list[Artist]:
    """Draw in ``inset`` the zoomed view around the desired end-effector position at ``time`` [s].

    The window is outlined on ``ax``. Returns the legend's entries of the inset's markers: the
    desired point (cross) and the end effectors at ``time`` (dots, each in its run's colour).
    """
    centre = _at(runs[-1], runs[-1].mu_d, time)
    half = INSET_WIDTH / 2
    inset.set_xlim(centre[0] - half, centre[0] + half)
    inset.set_ylim(centre[1] - half, centre[1] + half)
    desired = longest(runs)
    inset.plot(desired.mu_d[:, 0], desired.mu_d[:, 1], zorder=3, **DESIRED_STYLE)
    dots: list[Artist] = []
    for run in runs:
        inset.plot(run.mu[:, 0], run.mu[:, 1], color=palette[run.label], linewidth=1.4)
        if run.t[0] <= time <= run.t[-1]:
            dots += inset.plot(*_at(run, run.mu, time)[:2], "o", color=palette[run.label], markersize=5)
    (_cross,) = inset.plot(*centre[:2], "x", color="black", markersize=8, markeredgewidth=2, zorder=5)
    inset.set_aspect("equal")
    inset.tick_params(labelsize=7)
    inset.set_xlabel("x [m]", fontsize=8)
    inset.set_ylabel("y [m]", fontsize=8)
    inset.grid(visible=True, alpha=0.3)
    inset.set_title(f"zoom: the {100 * INSET_WIDTH:g} cm square at t = {time:g} s", fontsize=8)
    ax.indicate_inset((centre[0] - half, centre[1] - half, INSET_WIDTH, INSET_WIDTH), edgecolor="black")
    key_cross = Line2D([], [], color="black", marker="x", markersize=8, markeredgewidth=2, linestyle="none")
    key_dot = Line2D([], [], color="#7f7f7f", marker="o", markersize=5, linestyle="none")
    key_cross.set_label(f"desired at t = {time:g} s (zoom)")
    key_dot.set_label(f"end effectors at t = {time:g} s (zoom)")
    return [key_cross, key_dot] if dots else [key_cross]


def _at(run: PaperRun, values: Array, time: float) -> Array:
    """``values`` at the log row of ``run`` nearest to ``time`` [s]."""
    row: Array = values[int(np.argmin(np.abs(run.t - time)))]
    return row
