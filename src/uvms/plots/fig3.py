"""The paper's Fig. 3: task-space positions and their errors against time, one line per run."""

from __future__ import annotations

from collections.abc import Sequence

from matplotlib.axes import Axes
from matplotlib.figure import Figure

from uvms.plots.style import DESIRED_STYLE, PaperRun, check_results, colours, legend_labels, longest

POSITION_LABELS = (r"$x_t$ [m]", r"$y_t$ [m]")
ERROR_LABELS = (r"$\tilde{\mu}_x$ [m]", r"$\tilde{\mu}_y$ [m]")
TIME_LABEL = "t [s]"


def fig3(results: Sequence[PaperRun]) -> Figure:
    """Task-space positions and errors against time (the paper's Fig. 3).

    Parameters
    ----------
    results
        The runs to compare, e.g. ``csmc``, ``ntsmc``, ``nftsmc+do``; at least one.

    Returns
    -------
    Figure
        A 2 × 2 grid. Left column: ``x_t(t)`` and ``y_t(t)`` [m] of every run (true end-effector
        position ``μ``) and, once, the desired path ``μ_d`` (dashed black, "desired", taken from
        the run with the most log rows). Right column: the errors ``μ̃_x(t)``, ``μ̃_y(t)`` [m]
        (``μ_d − μ``) of every run. One legend above the grid; a colour per label
        (:func:`uvms.plots.style.colours`). Time ``t`` in s.

    Raises
    ------
    ValueError
        If ``results`` is empty or holds something other than a ``Result``.
    """
    runs = check_results(results, "fig3")
    fig = Figure(figsize=(10.0, 6.0), layout="constrained")
    axes = fig.subplots(2, 2, sharex=True)
    desired = longest(runs)
    palette = colours([run.label for run in runs])
    names = legend_labels([run.label for run in runs])
    for i in range(2):
        position, error = axes[i, 0], axes[i, 1]
        position.plot(desired.t, desired.mu_d[:, i], label="desired", zorder=3, **DESIRED_STYLE)
        for run, name in zip(runs, names, strict=True):
            position.plot(run.t, run.mu[:, i], color=palette[run.label], label=name, linewidth=1.4)
            error.plot(run.t, run.error[:, i], color=palette[run.label], label=name, linewidth=1.0)
        _decorate(position, POSITION_LABELS[i], last_row=i == 1)
        _decorate(error, ERROR_LABELS[i], last_row=i == 1)
    handles, texts = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, texts, loc="outside upper center", ncols=len(texts), frameon=False)
    return fig


def _decorate(ax: Axes, ylabel: str, *, last_row: bool) -> None:
    """Label, grid and a time axis that starts at the first sample."""
    ax.set_ylabel(ylabel)
    ax.grid(visible=True, alpha=0.3)
    ax.margins(x=0.0)
    if last_row:
        ax.set_xlabel(TIME_LABEL)
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 3), useMathText=True)
