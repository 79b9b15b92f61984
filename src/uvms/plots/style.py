"""What the figures share: a colour, a line style and a display name per run label, ``save``.

Colours are Okabe and Ito's colour-blind-safe palette (Okabe & Ito 2008, "Color Universal Design"),
chosen to keep the names of the paper's Fig. 5 caption: CSMC red (vermillion), NTSMC violet
(reddish purple), NFTSMC blue (with or without the disturbance observer). The paper's red and violet
are hard to tell apart, for anyone where lines overlap and for deuteranopes everywhere; these differ
in hue and in lightness. Any other label, or a second label that would reuse a taken colour, gets
the next free colour of :data:`SPARE_COLOURS`, so every label of a figure has its own colour and the
same labels in the same order always get the same colours. Figures where lines cross and overlap
(Fig. 5, the RMS plots) also give each label its own line style (:func:`line_styles`).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from uvms.atomic import atomic_write
from uvms.model.multibody.backend import planar_record
from uvms.models.planar import planar_params
from uvms.params import UVMSParams
from uvms.plots.fingerprint import RUN_SET_KEY
from uvms.simulation.result import Result

DESIRED_STYLE: dict[str, Any] = {"color": "black", "linestyle": "--", "linewidth": 1.2}
"""How the desired path is drawn in every figure."""
PAPER_COLOURS = {"csmc": "#D55E00", "ntsmc": "#CC79A7", "nftsmc": "#0072B2"}
"""Colour per controller: the paper's Fig. 5 red, violet and blue, as Okabe-Ito vermillion,
reddish purple and blue."""
SPARE_COLOURS = ("#009E73", "#E69F00", "#56B4E9", "#000000", "#F0E442", "#7F7F7F")
"""The rest of the Okabe-Ito palette (bluish green, orange, sky blue, black, yellow) and grey, for
labels the paper does not have, in order of first use."""
LINE_STYLES: tuple[str | tuple[float, tuple[float, ...]], ...] = (
    "-",
    "--",
    ":",
    "-.",
    (0.0, (3.0, 1.0, 1.0, 1.0, 1.0, 1.0)),
    (0.0, (10.0, 3.0)),
)
"""Line styles of the labels of a figure, in the order of their first appearance: solid, dashed,
dotted, dash-dot, dash-dot-dot, long dashes."""
PNG_DPI = 150


PaperRun = Result
"""A run the paper's figures draw: one on the paper's planar machine (the planar face's or the general's)."""


def check_results(results: Sequence[PaperRun], figure: str) -> tuple[PaperRun, ...]:
    """``results`` as a tuple; ``ValueError`` if it is empty or holds something else.

    A result (:class:`~uvms.simulation.result.Result`) is drawn where its machine is the paper's
    planar plant (the planar dynamics backend takes it,
    :func:`~uvms.model.multibody.backend.planar_record`): its ``q`` is then ``(x, y, ψ, θ1, θ2)``.
    """
    runs = tuple(results)
    if not runs:
        raise ValueError(f"{figure} needs at least one result; got none")
    for run in runs:
        if not isinstance(run, PaperRun):
            raise ValueError(f"{figure}: {run!r} is not a run's result (uvms.simulate's)")
        if planar_record(run.spec)[0] is None:
            raise ValueError(
                f"{figure}: the {run.label} run is on {run.spec.name!r}, not the paper's planar machine "
                f"({planar_record(run.spec)[2]}); its figures are the machine's views (uvms plot)"
            )
    return runs


def plant_params(run: PaperRun) -> UVMSParams:
    """The planar parameters of the plant ``run`` ran on (the paper's figures draw it by them)."""
    return planar_params(run.spec)


def display_name(label: str) -> str:
    """The legend text of a run label, as in the paper: ``"nftsmc+do"`` → ``"NFTSMC+DO"``."""
    return label.upper()


def colours(labels: Sequence[str]) -> dict[str, str]:
    """A distinct colour per distinct label: the paper's colour of its controller if still free."""
    out: dict[str, str] = {}
    spare = iter(SPARE_COLOURS * (1 + len(labels) // len(SPARE_COLOURS)))
    for label in labels:
        if label in out:
            continue
        preferred = PAPER_COLOURS.get(label.partition("+")[0])
        out[label] = preferred if preferred and preferred not in out.values() else next(spare)
    return out


def line_styles(labels: Sequence[str]) -> dict[str, Any]:
    """A line style per distinct label, in order of first appearance (:data:`LINE_STYLES`, cycled)."""
    distinct = list(dict.fromkeys(labels))
    return {label: LINE_STYLES[i % len(LINE_STYLES)] for i, label in enumerate(distinct)}


def legend_labels(labels: Sequence[str]) -> list[str]:
    """Legend text per run: its display name the first time a label appears, hidden after that."""
    seen: set[str] = set()
    out = []
    for label in labels:
        out.append("_nolegend_" if label in seen else display_name(label))
        seen.add(label)
    return out


def longest(runs: Sequence[PaperRun]) -> PaperRun:
    """The run with the most log rows (the first of those): the one that shows the whole path."""
    return max(runs, key=lambda run: run.t.size)


def save(fig: Figure, path_without_suffix: str | os.PathLike[str], run_set: str | None = None) -> list[Path]:
    """Write ``fig`` as PNG (150 dpi) and SVG beside each other; return the two paths.

    Parameters
    ----------
    fig
        The figure; it is left open (closing it is the caller's choice).
    path_without_suffix
        Where to write, without suffix: ``"out/fig3"`` writes ``out/fig3.png`` and
        ``out/fig3.svg`` (a dot in the name is kept: ``"fig.v2"`` → ``fig.v2.png``). Missing
        folders are made.
    run_set
        The fingerprint of the runs drawn (:mod:`uvms.plots.fingerprint`), written into both
        files: the PNG text chunk ``uvms-run-set`` and the SVG's ``dc:identifier``
        ``uvms-run-set:<fingerprint>``. None writes none.

    Returns
    -------
    list of Path
        ``[png, svg]``.

    Notes
    -----
    Each file is written to a temporary name in the same folder and then renamed
    (:func:`uvms.io.atomic_write`): a reader never sees half a figure. The SVG carries no date,
    so the same figure gives the same file.
    """
    base = Path(path_without_suffix)
    png = base.with_name(base.name + ".png")
    svg = base.with_name(base.name + ".svg")
    png_meta: dict[str, str] = {} if run_set is None else {RUN_SET_KEY: run_set}
    svg_meta: dict[str, Any] = {"Date": None}
    if run_set is not None:
        svg_meta["Identifier"] = f"{RUN_SET_KEY}:{run_set}"
    atomic_write(png, lambda tmp: fig.savefig(tmp, format="png", dpi=PNG_DPI, metadata=png_meta))
    atomic_write(svg, lambda tmp: fig.savefig(tmp, format="svg", metadata=svg_meta))
    return [png, svg]
