"""The figures hold the results' own arrays, draw the UVMS where the model puts it, and save atomically."""

from __future__ import annotations

import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import same_color, to_rgb
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle

from uvms import PlanarUVMS
from uvms.controllers import GainWarning
from uvms.plots import fig3, fig4, save
from uvms.plots.style import PAPER_COLOURS, SPARE_COLOURS, colours, line_styles
from uvms.scenario import planar_paper
from uvms.simulation.closed_loop import PAPER_LABELS, Result, simulate
from uvms.simulation.general import simulate_general

DURATION = 4.0  # s: long enough for a path, short enough to run in a blink once compiled


@pytest.fixture(scope="module")
def results() -> list[Result]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)  # the default NFTSMC gains warn, as documented
        return [simulate(planar_paper(duration=DURATION), label, seed=0) for label in PAPER_LABELS]


def main_axes(fig: Figure) -> Axes:
    (ax,) = [ax for ax in fig.axes if ax.get_gid() in ("paths", None)]
    return ax


def fig4_part(fig: Figure, gid: str) -> Axes | None:
    """Fig. 4's axes ``gid`` (``"paths"``, ``"key"``, ``"inset"``), or None."""
    found = [ax for ax in fig.axes if ax.get_gid() == gid]
    return found[0] if found else None


def fig4_legend(fig: Figure) -> list[str]:
    key = fig4_part(fig, "key")
    assert key is not None
    legend = key.get_legend()
    assert legend is not None
    return [text.get_text() for text in legend.get_texts()]


def by_gid(ax: Axes, gid: str) -> list[Line2D]:
    return [line for line in ax.get_lines() if line.get_gid() == gid]


# --- fig3 -----------------------------------------------------------------------------------


def test_fig3_has_four_panels_with_one_line_per_run_and_the_desired_path_on_the_left(
    results: list[Result],
) -> None:
    fig = fig3(results)
    assert len(fig.axes) == 4
    (x_ax, ex_ax), (y_ax, ey_ax) = fig.axes[:2], fig.axes[2:]
    for i, (position, error) in enumerate([(x_ax, ex_ax), (y_ax, ey_ax)]):
        desired, *paths = position.get_lines()
        assert len(paths) == len(results)
        assert len(error.get_lines()) == len(results)
        np.testing.assert_array_equal(desired.get_xdata(), results[0].t)
        np.testing.assert_array_equal(desired.get_ydata(), results[0].mu_d[:, i])
        assert desired.get_linestyle() == "--"
        assert same_color(desired.get_color(), "black")
        for run, path, err in zip(results, paths, error.get_lines(), strict=True):
            np.testing.assert_array_equal(path.get_xdata(), run.t)
            np.testing.assert_array_equal(path.get_ydata(), run.mu[:, i])
            np.testing.assert_array_equal(err.get_xdata(), run.t)
            np.testing.assert_array_equal(err.get_ydata(), run.error[:, i])


def test_fig3_labels_carry_units_and_the_time_axis_is_labelled_below(results: list[Result]) -> None:
    axes = fig3(results).axes
    ylabels = [ax.get_ylabel() for ax in axes]
    assert "x_t" in ylabels[0]
    assert "mu}_x" in ylabels[1]
    assert "y_t" in ylabels[2]
    assert "mu}_y" in ylabels[3]
    assert all(label.endswith("[m]") for label in ylabels)
    assert [ax.get_xlabel() for ax in axes] == ["", "", "t [s]", "t [s]"]


def test_fig3_has_one_legend_and_the_papers_colours(results: list[Result]) -> None:
    fig = fig3(results)
    (legend,) = fig.legends
    assert [text.get_text() for text in legend.get_texts()] == ["desired", "CSMC", "NTSMC", "NFTSMC+DO"]
    assert all(ax.get_legend() is None for ax in fig.axes)
    expected = [PAPER_COLOURS["csmc"], PAPER_COLOURS["ntsmc"], PAPER_COLOURS["nftsmc"]]
    for ax in fig.axes:
        paths = ax.get_lines()[-len(results) :]
        assert [same_color(p.get_color(), c) for p, c in zip(paths, expected, strict=True)] == [True] * 3


def test_the_paper_colours_are_red_violet_blue_from_okabe_ito() -> None:
    """The caption of the paper's Fig. 5 (CSMC red, NTSMC violet, NFTSMC blue), as Okabe-Ito colours."""
    okabe_ito = {"#E69F00", "#56B4E9", "#009E73", "#F0E442", "#0072B2", "#D55E00", "#CC79A7", "#000000"}
    assert set(PAPER_COLOURS.values()) <= okabe_ito
    assert set(SPARE_COLOURS) - {"#7F7F7F"} <= okabe_ito
    (r1, g1, b1), (r2, g2, b2), (r3, g3, b3) = (
        to_rgb(PAPER_COLOURS[key]) for key in ("csmc", "ntsmc", "nftsmc")
    )
    assert r1 > 2 * max(g1, b1)  # vermillion
    assert min(r2, b2) > g2  # reddish purple
    assert b3 > 1.5 * max(r3, g3)  # blue


# Machado, Oliveira & Fernandes (2009), "A physiologically-based model for simulation of color vision
# deficiency", IEEE TVCG 15(6): severity 1.0, applied to linear RGB.
CVD = {
    "normal": np.eye(3),
    "protanopia": np.array(
        [[0.152286, 1.052583, -0.204868], [0.114503, 0.786281, 0.099216], [-0.003882, -0.048116, 1.051998]]
    ),
    "deuteranopia": np.array(
        [[0.367322, 0.860646, -0.227968], [0.280085, 0.672501, 0.047413], [-0.011820, 0.042940, 0.968881]]
    ),
    "tritanopia": np.array(
        [[1.255528, -0.076749, -0.178779], [-0.078411, 0.930809, 0.147602], [0.004733, 0.691367, 0.303900]]
    ),
}


def _lab(colour: str, vision: str) -> np.ndarray:
    """CIELAB (D65) of ``colour`` as seen with ``vision``."""
    srgb = np.array(to_rgb(colour))
    linear = np.where(srgb <= 0.04045, srgb / 12.92, ((srgb + 0.055) / 1.055) ** 2.4)
    seen = np.clip(CVD[vision] @ linear, 0.0, 1.0)
    xyz = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]]) @ seen
    t = xyz / np.array([0.95047, 1.0, 1.08883])
    f = np.where(t > (6 / 29) ** 3, np.cbrt(t), t / (3 * (6 / 29) ** 2) + 4 / 29)
    return np.array([116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])])


@pytest.mark.parametrize("vision", list(CVD))
def test_the_paper_colours_stay_apart_for_colour_blind_eyes(vision: str) -> None:
    """ΔE*ab > 20 between every two of the three, also under simulated dichromacy.

    The paper's own violet (#8c2bd6) and blue (#1f5fd6) are 3.5 apart for a deuteranope.
    """
    labs = [_lab(PAPER_COLOURS[key], vision) for key in ("csmc", "ntsmc", "nftsmc")]
    distances = [float(np.linalg.norm(a - b)) for i, a in enumerate(labs) for b in labs[i + 1 :]]
    assert min(distances) > 20.0, distances


def test_line_styles_are_distinct_per_label_and_stable() -> None:
    labels = ["csmc", "ntsmc", "nftsmc+do", "csmc", "x", "y", "z"]
    styles = line_styles(labels)
    assert list(styles) == ["csmc", "ntsmc", "nftsmc+do", "x", "y", "z"]
    assert len({str(v) for v in styles.values()}) == 6
    assert styles["csmc"] == "-"
    assert line_styles(labels) == styles


def test_colours_are_distinct_per_label_and_stable() -> None:
    labels = ["nftsmc", "nftsmc+do", "csmc", "mystery", "csmc"]
    palette = colours(labels)
    assert palette["nftsmc"] == PAPER_COLOURS["nftsmc"]
    assert palette["nftsmc+do"] == SPARE_COLOURS[0]  # blue is taken: the next free colour
    assert palette["mystery"] == SPARE_COLOURS[1]
    assert len(set(palette.values())) == len(palette) == 4
    assert colours(labels) == palette


# --- fig4 -----------------------------------------------------------------------------------


def test_fig4_draws_the_desired_path_and_every_end_effector_path(results: list[Result]) -> None:
    ax = main_axes(fig4(results))
    desired, *paths = ax.get_lines()[: 1 + len(results)]
    np.testing.assert_array_equal(desired.get_xydata(), results[0].mu_d[:, :2])  # the plane of the path
    for run, path in zip(results, paths, strict=True):
        np.testing.assert_array_equal(path.get_xydata(), run.mu[:, :2])
    assert ax.get_aspect() == 1.0
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("x [m]", "y [m]")


def test_fig4_legend_names_like_the_paper_and_whose_vehicle_is_drawn(results: list[Result]) -> None:
    fig = fig4(results)
    assert fig.legends == []
    assert fig4_legend(fig) == [
        "desired",
        "CSMC",
        "NTSMC",
        "NFTSMC+DO",
        "UVMS of NFTSMC+DO",
        "links",
        "joints",
    ]
    assert main_axes(fig).get_title().startswith("the NFTSMC+DO vehicle and arm drawn at t = 0, ")
    assert fig4_legend(fig4(results[::-1]))[4] == "UVMS of CSMC"


def test_fig4_writes_each_poses_time_below_its_vehicle(results: list[Result]) -> None:
    shown = results[-1]
    ax = main_axes(fig4(results, instants=[0.0, 1.5, 3.0]))
    texts = [t for t in ax.texts if t.get_gid() == "time"]
    hulls = [p for p in ax.patches if isinstance(p, Circle)]
    assert [t.get_text() for t in texts] == ["t = 0 s", "t = 1.5 s", "t = 3 s"]
    for text, hull, time in zip(texts, hulls, (0.0, 1.5, 3.0), strict=True):
        row = int(np.argmin(np.abs(shown.t - time)))
        x, y = text.xy  # type: ignore[attr-defined]
        np.testing.assert_allclose((x, y), (shown.q[row, 0], shown.q[row, 1] - hull.get_radius()), atol=1e-12)
    assert "drawn at t = 0, 1.5, 3 s" in ax.get_title()


@pytest.mark.parametrize("instants", [None, [0.0, 1.5, 3.0], []])
def test_fig4_draws_one_vehicle_per_instant_where_the_model_puts_it(
    results: list[Result], instants: list[float] | None
) -> None:
    shown = results[-1]
    # the default: 5 instants spread over the logged span, t = 0 and the last row included
    expected_times = np.linspace(shown.t[0], shown.t[-1], 5) if instants is None else instants
    params = shown.scenario.params
    model = PlanarUVMS(params)
    ax = main_axes(fig4(results, instants=instants))
    hulls = [p for p in ax.patches if isinstance(p, Circle)]
    links = by_gid(ax, "links")
    assert len(hulls) == len(links) == len(expected_times)
    for hull, arm, time in zip(hulls, links, expected_times, strict=True):
        row = int(np.argmin(np.abs(shown.t - time)))
        q = shown.q[row]
        np.testing.assert_allclose(hull.get_center(), q[:2], atol=1e-12)
        assert hull.get_radius() == params.vehicle.hull_radius
        base, elbow, tip = arm.get_xydata()
        np.testing.assert_allclose(tip, model.end_effector(q), atol=1e-12)
        np.testing.assert_allclose(tip, shown.mu[row, :2], atol=1e-9)
        lengths = [np.hypot(*(elbow - base)), np.hypot(*(tip - elbow))]
        np.testing.assert_allclose(lengths, [link.length for link in params.arm.links], atol=1e-12)
        # the base at R(ψ)·base_offset from the vehicle origin; links along ψ + θ1 and ψ + θ1 + θ2 (eq. 2)
        c, s = np.cos(q[2]), np.sin(q[2])
        bx, by = params.arm.base_offset
        np.testing.assert_allclose(base, q[:2] + np.array([c * bx - s * by, s * bx + c * by]), atol=1e-12)
        for (a, b), angle in (((base, elbow), q[2] + q[3]), ((elbow, tip), q[2] + q[3] + q[4])):
            np.testing.assert_allclose(
                (b - a) / np.hypot(*(b - a)), [np.cos(angle), np.sin(angle)], atol=1e-12
            )


def test_fig4_draws_the_uvms_of_the_last_result_only(results: list[Result]) -> None:
    first = main_axes(fig4(results[::-1], instants=[2.0]))
    last = main_axes(fig4(results, instants=[2.0]))
    row = int(np.argmin(np.abs(results[0].t - 2.0)))
    assert np.abs(results[0].mu[row] - results[-1].mu[row]).max() > 1e-6  # the runs can be told apart
    np.testing.assert_allclose(by_gid(first, "links")[0].get_xydata()[-1], results[0].mu[row, :2], atol=1e-9)
    np.testing.assert_allclose(by_gid(last, "links")[0].get_xydata()[-1], results[-1].mu[row, :2], atol=1e-9)


def test_fig4_inset_zooms_on_the_desired_point_when_inside_the_run(results: list[Result]) -> None:
    inset = fig4_part(fig4(results, inset_time=2.0), "inset")
    assert inset is not None
    row = int(np.argmin(np.abs(results[-1].t - 2.0)))
    point = results[-1].mu_d[row, :2]
    (x0, x1), (y0, y1) = inset.get_xlim(), inset.get_ylim()
    np.testing.assert_allclose([(x0 + x1) / 2, (y0 + y1) / 2], point, atol=1e-12)
    assert 0.005 < x1 - x0 < 0.1  # a few centimetres
    crosses = [line for line in inset.get_lines() if line.get_marker() == "x"]
    assert len(crosses) == 1
    np.testing.assert_allclose(crosses[0].get_xydata()[0], point, atol=1e-12)
    paths = [line for line in inset.get_lines() if len(line.get_xdata()) > 1]
    assert len(paths) == 1 + len(results)


@pytest.mark.parametrize("inset_time", [DURATION + 1.0, -1.0, None, float("nan")])
def test_fig4_has_no_inset_when_the_time_is_outside_the_run(
    results: list[Result], inset_time: float | None
) -> None:
    fig = fig4(results, inset_time=inset_time)
    assert fig4_part(fig, "inset") is None
    assert main_axes(fig).child_axes == []
    assert not any("zoom" in text for text in fig4_legend(fig))


def test_fig4_inset_covers_no_data_and_its_markers_are_in_the_legend(results: list[Result]) -> None:
    fig = fig4(results, inset_time=2.0)
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    ax, inset = main_axes(fig), fig4_part(fig, "inset")
    assert inset is not None
    assert ax.child_axes == []  # not drawn over the main axes...
    main_box = ax.get_tightbbox(renderer)
    inset_box = inset.get_tightbbox(renderer)  # its tick labels and title included
    assert main_box is not None
    assert inset_box is not None
    assert not main_box.overlaps(inset_box)  # ...nor next to them over their labels
    texts = fig4_legend(fig)
    assert texts[-2:] == ["desired at t = 2 s (zoom)", "end effectors at t = 2 s (zoom)"]
    key = fig4_part(fig, "key")
    assert key is not None
    legend = key.get_legend()
    assert legend is not None
    handles = legend.legend_handles
    assert [h.get_marker() for h in handles[-2:]] == ["x", "o"]  # type: ignore[union-attr]


def test_fig4_rejects_instants_outside_the_run(results: list[Result]) -> None:
    with pytest.raises(ValueError, match="outside the run"):
        fig4(results, instants=[0.0, DURATION + 1.0])


# --- bad input ------------------------------------------------------------------------------


@pytest.mark.parametrize("figure", [fig3, fig4])
def test_an_empty_list_asks_for_a_result(figure: Callable[[list[Result]], Figure]) -> None:
    with pytest.raises(ValueError, match="at least one result"):
        figure([])


@pytest.mark.parametrize("figure", [fig3, fig4])
def test_something_else_than_a_result_is_refused(
    figure: Callable[[list[Result]], Figure], results: list[Result]
) -> None:
    with pytest.raises(ValueError, match=r"is not a run's result \(uvms\.simulate's\)"):
        figure([results[0], "csmc"])  # type: ignore[list-item]


# --- save -----------------------------------------------------------------------------------


PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def test_save_writes_png_and_svg(results: list[Result], tmp_path: Path) -> None:
    fig = fig4(results)
    paths = save(fig, tmp_path / "figures" / "fig4")
    assert paths == [tmp_path / "figures" / "fig4.png", tmp_path / "figures" / "fig4.svg"]
    png, svg = (path.read_bytes() for path in paths)
    assert png.startswith(PNG_MAGIC)
    assert svg.startswith(b"<?xml")
    assert b"<svg" in svg[:1000]
    assert sorted(p.name for p in (tmp_path / "figures").iterdir()) == ["fig4.png", "fig4.svg"]


def test_save_keeps_a_dot_in_the_name(results: list[Result], tmp_path: Path) -> None:
    paths = save(fig3(results), str(tmp_path / "fig3.v2"))
    assert [p.name for p in paths] == ["fig3.v2.png", "fig3.v2.svg"]


def test_a_failed_save_leaves_the_previous_file_intact(
    results: list[Result], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    fig = fig3(results)
    png, _ = save(fig, tmp_path / "fig3")
    before = png.read_bytes()

    def half_written(target: Path, **_: object) -> None:
        Path(target).write_bytes(b"half a figure")
        raise OSError("disk full")

    monkeypatch.setattr(fig, "savefig", half_written)
    with pytest.raises(OSError, match="disk full"):
        save(fig, tmp_path / "fig3")
    assert png.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig3.png", "fig3.svg"]


def test_the_figures_of_the_general_faces_runs_on_the_paper_are_the_planar_faces(
    results: list[Result],
) -> None:
    """Fig. 3 and 4 draw a general result on ``paper-planar`` (q = x, y, ψ, θ1, θ2) as the planar one.

    The general face runs the planar face's run bit for bit there (its machine's defaults), so
    every line of both figures, the vehicle and arm drawn at an instant and the inset included,
    holds the same points.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        general = [
            simulate_general(planar_paper(duration=DURATION).to_general(), label) for label in PAPER_LABELS
        ]
    for draw in (lambda runs: fig3(runs), lambda runs: fig4(runs, instants=[2.0], inset_time=2.0)):
        planar_fig, general_fig = draw(results), draw(general)
        planar_axes, general_axes = planar_fig.axes, general_fig.axes
        drawn = 0
        for a, b in zip(planar_axes, general_axes, strict=True):  # the legend's panel has none
            assert a.get_title() == b.get_title()
            for la, lb in zip(a.get_lines(), b.get_lines(), strict=True):
                np.testing.assert_array_equal(la.get_xydata(), lb.get_xydata())
                drawn += 1
        assert drawn >= 2 * len(PAPER_LABELS)
