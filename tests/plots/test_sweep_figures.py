"""The sweep figures draw the medians and bands that pandas computes from the sweep's own parquet files."""

from __future__ import annotations

import dataclasses
import json
import shutil
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib.axes import Axes
from matplotlib.collections import Collection
from matplotlib.colors import same_color
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

import uvms
from uvms.controllers import GainWarning
from uvms.plots import SweepData, fig5, load_sweep, rms_band, write_sweep_figures
from uvms.plots.fingerprint import RUN_SET_KEY, read_png, sweep_run_set
from uvms.plots.style import PAPER_COLOURS
from uvms.plots.sweep import field_axis, quantile
from uvms.sweeps import FIELDS, SweepResult
from uvms.sweeps.summary import summarise

UNCERTAINTY = (0.2, 0.5, 0.8)
K_VALUES = (1.5, 2.5)
SEEDS = 3
DURATION = 5.0  # s: five trace samples, a few seconds of compiled runs
KEYS = ["label", "uncertainty", "K", "seed_index"]


@pytest.fixture(scope="module")
def swept(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, SweepResult]:
    """A sweep over two fields (uncertainty × K), 3 labels, 3 seeds: 54 runs of 5 s."""
    out = tmp_path_factory.mktemp("sweep") / "s"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)  # the default NFTSMC gains warn, as documented
        result = uvms.sweep(
            {"uncertainty": list(UNCERTAINTY), "K": list(K_VALUES)}, seeds=SEEDS, duration=DURATION, out=out
        )
    return out, result


@pytest.fixture(scope="module")
def two_fields(swept: tuple[Path, SweepResult]) -> SweepData:
    return load_sweep(swept[0])


@pytest.fixture(scope="module")
def one_field(two_fields: SweepData) -> SweepData:
    """The runs at K = 1.5 only, as if uncertainty alone had been swept."""
    keep = (two_fields.table["K"] == K_VALUES[0]).to_numpy()
    spec = {**two_fields.spec, "grid": {"uncertainty": list(UNCERTAINTY)}}
    table = two_fields.table[keep].drop(columns="K").reset_index(drop=True)
    return SweepData(spec=spec, table=table, traces=two_fields.traces[keep], times=two_fields.times)


# --- what pandas says, from the parquet files alone ------------------------------------------


def frames(directory: Path) -> tuple[pd.DataFrame, list[str]]:
    """Runs joined with their traces, and the trace columns (times [s] as strings)."""
    runs = pd.read_parquet(directory / "runs.parquet")
    traces = pd.read_parquet(directory / "traces.parquet")
    assert runs["completed"].all(), "a diverged run would make pandas' NaN-skipping medians differ"
    times = [c for c in traces.columns if c != "run"]
    return runs.merge(traces, on="run"), times


def over_seeds(frame: pd.DataFrame, field: str, columns: list[str], other: str | None) -> pd.DataFrame:
    """Median over seeds at each (label, field value); first over ``other``'s values per seed."""
    if other is not None:
        frame = frame.groupby(["label", field, "seed_index"])[columns].median().reset_index()
    return frame.groupby(["label", field])[columns].median()


def lines_by_gid(ax: Axes, prefix: str) -> dict[str, Line2D]:
    return {str(line.get_gid()): line for line in ax.get_lines() if str(line.get_gid()).startswith(prefix)}


def band_of(ax: Axes, label: str) -> Collection:
    (band,) = [c for c in ax.collections if c.get_gid() == f"band:{label}"]
    return band


def band_limits(band: Collection, x: float) -> tuple[float, float]:
    """Lowest and highest y of the shaded band at ``x``."""
    vertices = np.concatenate([path.vertices for path in band.get_paths()])
    at_x = vertices[np.isclose(vertices[:, 0], x), 1]
    return float(at_x.min()), float(at_x.max())


def panels(fig: Figure) -> tuple[Axes, Axes]:
    three_d, flat = fig.axes
    return three_d, flat


# --- load_sweep ------------------------------------------------------------------------------


def test_load_sweep_aligns_traces_with_the_table_and_reads_the_times(
    swept: tuple[Path, SweepResult], two_fields: SweepData
) -> None:
    directory, result = swept
    assert two_fields.fields == ("uncertainty", "K")
    assert two_fields.labels == tuple(result.spec.labels)
    np.testing.assert_array_equal(two_fields.times, np.arange(DURATION))
    np.testing.assert_array_equal(two_fields.table["run"], np.arange(len(two_fields.table)))
    traces = pd.read_parquet(directory / "traces.parquet").set_index("run")
    for i in (0, 17, len(two_fields.table) - 1):
        np.testing.assert_array_equal(two_fields.traces[i], traces.loc[two_fields.table["run"][i]].to_numpy())
    from_memory = SweepData.from_result(result)
    np.testing.assert_array_equal(from_memory.traces, two_fields.traces)
    assert from_memory.spec == two_fields.spec


def test_load_sweep_asks_to_run_the_sweep_first_in_an_empty_directory(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"no finished sweep.*run `uvms sweep \.\.\. --out .*` first"):
        load_sweep(tmp_path)


def test_load_sweep_suggests_resume_for_a_started_sweep(tmp_path: Path) -> None:
    (tmp_path / "sweep.json").write_text(json.dumps({"spec": {"grid": {"uncertainty": [0.2]}}}))
    with pytest.raises(ValueError, match=r"no runs\.parquet yet.*--out .*\(or `--resume`\) first"):
        load_sweep(tmp_path)


def test_load_sweep_refuses_a_missing_directory(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"no sweep directory at .*nowhere.*first"):
        load_sweep(tmp_path / "nowhere")


def test_sweep_data_refuses_traces_that_do_not_match_the_table(one_field: SweepData) -> None:
    with pytest.raises(ValueError, match="runs × times"):
        dataclasses.replace(one_field, traces=one_field.traces[:-1])


def test_every_sweep_field_has_an_axis_label_with_a_unit() -> None:
    for name in FIELDS:
        label, factor = field_axis(name)
        assert label == f"{FIELDS[name].label} [{FIELDS[name].unit}]"
        assert label.endswith("]")
        assert factor == (100.0 if name == "uncertainty" else 1.0)


# --- statistics ------------------------------------------------------------------------------


def test_quantile_is_numpys_for_finite_values_and_counts_nan_as_larger_than_any() -> None:
    values = np.random.default_rng(1).normal(size=(7, 4))
    for q in (0.0, 0.05, 0.5, 0.95, 1.0):
        np.testing.assert_allclose(quantile(values, q), np.quantile(values, q, axis=0), rtol=1e-14)
    diverged = np.array([1.0, np.nan, 2.0])
    assert quantile(diverged, 0.5) == 2.0  # not nanmedian's 1.5: the diverged run ranks last
    assert quantile(diverged, 0.0) == 1.0
    assert np.isposinf(quantile(diverged, 0.95))
    assert quantile(np.array([1.0, 3.0, np.nan, np.nan]), 0.25) == pytest.approx(2.5)  # 1 + 0.75 · (3 − 1)


# --- fig5 ------------------------------------------------------------------------------------


@pytest.mark.parametrize("data_name", ["one_field", "two_fields"])
def test_fig5_3d_lines_are_the_median_traces_over_seeds(
    swept: tuple[Path, SweepResult], data_name: str, request: pytest.FixtureRequest
) -> None:
    data: SweepData = request.getfixturevalue(data_name)
    frame, times = frames(swept[0])
    other = "K" if data_name == "two_fields" else None
    if other is None:
        frame = frame[frame["K"] == K_VALUES[0]]
    expected = over_seeds(frame, "uncertainty", times, other)
    three_d, _ = panels(fig5(data))
    lines = lines_by_gid(three_d, "trace:")
    assert len(lines) == len(data.labels) * len(UNCERTAINTY)
    palette = {
        "csmc": PAPER_COLOURS["csmc"],
        "ntsmc": PAPER_COLOURS["ntsmc"],
        "nftsmc+do": PAPER_COLOURS["nftsmc"],
    }
    for (label, u), row in expected.iterrows():
        line = lines[f"trace:{label}:{u:g}"]
        t, percent, error = line.get_data_3d()  # type: ignore[attr-defined]
        np.testing.assert_array_equal(t, [float(c) for c in times])
        np.testing.assert_array_equal(percent, np.full(len(times), 100.0 * u))
        np.testing.assert_allclose(error, row.to_numpy(), rtol=1e-12, atol=0.0)
        assert same_color(line.get_color(), palette[label])
    assert three_d.get_ylabel() == "parameter change [%]"  # type: ignore[attr-defined]


@pytest.mark.parametrize("data_name", ["one_field", "two_fields"])
def test_fig5_band_panel_shows_the_median_over_time_with_its_spread_over_seeds(
    swept: tuple[Path, SweepResult], data_name: str, request: pytest.FixtureRequest
) -> None:
    data: SweepData = request.getfixturevalue(data_name)
    frame, times = frames(swept[0])
    other = "K" if data_name == "two_fields" else None
    if other is None:
        frame = frame[frame["K"] == K_VALUES[0]]
    frame = frame.assign(typical=frame[times].median(axis=1))  # each run's median over time
    if other is not None:
        frame = frame.groupby(["label", "uncertainty", "seed_index"])["typical"].median().reset_index()
    grouped = frame.groupby(["label", "uncertainty"])["typical"]
    median, low, high = grouped.median(), grouped.quantile(0.05), grouped.quantile(0.95)
    _, flat = panels(fig5(data))
    assert flat.get_xlabel() == "parameter change [%]"
    for label in data.labels:
        line = lines_by_gid(flat, f"median:{label}")[f"median:{label}"]
        np.testing.assert_allclose(line.get_xdata(), 100.0 * np.array(UNCERTAINTY), rtol=1e-15)
        np.testing.assert_allclose(line.get_ydata(), median[label].to_numpy(), rtol=1e-12)
        band = band_of(flat, label)
        for u in UNCERTAINTY:
            np.testing.assert_allclose(
                band_limits(band, 100.0 * u), (low[label][u], high[label][u]), rtol=1e-12
            )


def test_fig5_against_another_field_labels_it_with_its_unit_and_values(two_fields: SweepData) -> None:
    fig = fig5(two_fields, "K")
    three_d, flat = panels(fig)
    assert three_d.get_ylabel() == flat.get_xlabel() == "switching gain K [m/s²]"  # type: ignore[attr-defined]
    lines = lines_by_gid(three_d, "trace:")
    assert {gid.rsplit(":", 1)[1] for gid in lines} == {f"{k:g}" for k in K_VALUES}
    for line in lines.values():
        _, k, _ = line.get_data_3d()  # type: ignore[attr-defined]
        assert set(k) == {float(line.get_gid().rsplit(":", 1)[1])}  # type: ignore[union-attr]
    assert "median over uncertainty at each value" in fig.get_suptitle()


@pytest.mark.parametrize("figure", [fig5, rms_band])
def test_a_field_that_was_not_swept_is_refused_with_the_swept_ones(
    figure: object, two_fields: SweepData
) -> None:
    with pytest.raises(ValueError, match=r"'Gamma' is not swept.*uncertainty, K"):
        figure(two_fields, "Gamma")  # type: ignore[operator]


# --- rms_band --------------------------------------------------------------------------------


@pytest.mark.parametrize(("field", "other"), [("uncertainty", "K"), ("K", "uncertainty")])
def test_rms_band_lines_are_the_medians_over_seeds_per_value(
    swept: tuple[Path, SweepResult], two_fields: SweepData, field: str, other: str
) -> None:
    frame, _ = frames(swept[0])
    columns = ["rms_x", "rms_y"]
    grouped = frame.groupby(["label", field])  # every completed run at a value: seeds and other's values
    fig = rms_band(two_fields, field)
    assert f"pooled over {other} at each value" in fig.get_suptitle()
    scale = 100.0 if field == "uncertainty" else 1.0
    values = np.array(UNCERTAINTY if field == "uncertainty" else K_VALUES)
    for ax, column in zip(fig.axes, columns, strict=True):
        for label in two_fields.labels:
            line = lines_by_gid(ax, f"median:{label}")[f"median:{label}"]
            np.testing.assert_allclose(line.get_xdata(), scale * values, rtol=1e-15)
            np.testing.assert_allclose(
                line.get_ydata(), grouped[column].median()[label].to_numpy(), rtol=1e-12
            )
            band = band_of(ax, label)
            low, high = grouped[column].quantile(0.05)[label], grouped[column].quantile(0.95)[label]
            for v in values:
                np.testing.assert_allclose(band_limits(band, scale * v), (low[v], high[v]), rtol=1e-12)


def test_rms_band_with_one_field_is_the_plain_median_over_seeds(one_field: SweepData) -> None:
    expected = one_field.table.groupby(["label", "uncertainty"])["rms_y"].median()
    fig = rms_band(one_field, "uncertainty")
    assert "at each value" not in fig.get_suptitle()
    for label in one_field.labels:
        line = lines_by_gid(fig.axes[1], f"median:{label}")[f"median:{label}"]
        np.testing.assert_allclose(line.get_ydata(), expected[label].to_numpy(), rtol=1e-12)


def with_rms(data: SweepData, rms: np.ndarray) -> SweepData:
    return dataclasses.replace(data, table=data.table.assign(rms_x=rms, rms_y=rms))


def test_rms_band_turns_logarithmic_only_beyond_a_factor_20(one_field: SweepData) -> None:
    seed = one_field.table["seed_index"].to_numpy()
    narrow = 1e-3 * (1.0 + 0.1 * seed)  # spans 1.2×
    assert rms_band(with_rms(one_field, narrow), "uncertainty").axes[0].get_yscale() == "linear"
    wide = narrow * np.where(one_field.table["label"] == "csmc", 30.0, 1.0)  # spans 36×
    assert rms_band(with_rms(one_field, wide), "uncertainty").axes[0].get_yscale() == "log"


def diverge(
    data: SweepData, label: str, value: float, seeds: tuple[int, ...]
) -> tuple[SweepData, np.ndarray]:
    """``data`` with some runs diverged at t = 2 s, and the rows of ``label`` at ``value``.

    The runs of ``label`` at uncertainty ``value`` and the seed indices ``seeds`` diverge; their RMS
    is set to a short run's: small, but not to be believed.
    """
    table = data.table.copy()
    here = ((table["label"] == label) & (table["uncertainty"] == value)).to_numpy()
    rows = np.flatnonzero(here & table["seed_index"].isin(seeds).to_numpy())
    table.loc[rows, "completed"] = False
    table.loc[rows, ["rms_x", "rms_y"]] = 1e-9
    traces = data.traces.copy()
    traces[rows, 2:] = np.nan
    return dataclasses.replace(data, table=table, traces=traces), here


def test_fig5_counts_a_diverged_run_as_larger_than_any(one_field: SweepData) -> None:
    data, here = diverge(one_field, "csmc", UNCERTAINTY[0], (0,))
    table, traces = data.table, data.traces
    three_d, _ = panels(fig5(data))
    (trace,) = lines_by_gid(three_d, f"trace:csmc:{UNCERTAINTY[0]:g}").values()
    _, _, error = trace.get_data_3d()  # type: ignore[attr-defined]
    rows = traces[here & (table["seed_index"] != 0).to_numpy()]
    np.testing.assert_array_equal(error[2:], rows[:, 2:].max(axis=0))
    np.testing.assert_array_equal(error[:2], np.median(traces[here][:, :2], axis=0))
    assert "1 of 27 runs diverged" in fig5(data).get_suptitle()


def test_rms_band_leaves_a_diverged_run_out_of_the_median_and_marks_it(one_field: SweepData) -> None:
    data, here = diverge(one_field, "csmc", UNCERTAINTY[0], (0,))
    completed = here & data.table["completed"].to_numpy()
    fig = rms_band(data, "uncertainty")
    for ax, column in zip(fig.axes, ("rms_x", "rms_y"), strict=True):
        line = lines_by_gid(ax, "median:csmc")["median:csmc"]
        kept = data.table.loc[completed, column].to_numpy()
        assert line.get_ydata()[0] == np.median(kept)  # the two that completed, not the 1e-9 of the third
        (marks,) = lines_by_gid(ax, "diverged:csmc").values()
        np.testing.assert_array_equal(marks.get_xdata(), [100.0 * UNCERTAINTY[0]])
        assert marks.get_marker() == "X"
        assert marks.get_transform() == ax.get_xaxis_transform()  # at the top, whatever the data
        assert [t.get_text() for t in ax.texts] == ["1/3"]
        assert lines_by_gid(ax, "diverged:ntsmc") == {}
        assert marks.get_ydata()[0] > 0.8  # type: ignore[operator]
        highest = max(  # the highest median and band, in axes fractions: below the crosses
            float(ax.transAxes.inverted().transform(ax.transData.transform(xy))[1])
            for gid in ("median", "band")
            for label in data.labels
            for xy in (
                lines_by_gid(ax, f"median:{label}")[f"median:{label}"].get_xydata()
                if gid == "median"
                else np.concatenate([p.vertices for p in band_of(ax, label).get_paths()])
            )
        )
        assert highest < min(
            line.get_ydata()[0] for line in ax.get_lines() if str(line.get_gid()).startswith("diverged")
        )
    texts = [t.get_text() for t in fig.legends[0].get_texts()]
    assert texts[-1].startswith("diverged runs")
    assert "1 of 27 runs diverged (left out, marked ×)" in fig.get_suptitle()


def test_rms_band_where_every_run_diverged_has_no_median_but_a_mark(one_field: SweepData) -> None:
    data, _ = diverge(one_field, "ntsmc", UNCERTAINTY[1], (0, 1, 2))
    ax = rms_band(data, "uncertainty").axes[0]
    line = lines_by_gid(ax, "median:ntsmc")["median:ntsmc"]
    y = np.asarray(line.get_ydata(), dtype=float)
    assert np.isnan(y[1])
    assert np.isfinite(y[[0, 2]]).all()
    (marks,) = lines_by_gid(ax, "diverged:ntsmc").values()
    np.testing.assert_array_equal(marks.get_xdata(), [100.0 * UNCERTAINTY[1]])
    assert [t.get_text() for t in ax.texts] == ["3/3"]


def test_rms_band_draws_the_one_summary(two_fields: SweepData) -> None:
    """The figure's medians and bands are :func:`uvms.sweeps.summary.summarise`'s, to the last bit."""
    data, _ = diverge(two_fields, "csmc", UNCERTAINTY[2], (1,))
    fig = rms_band(data, "uncertainty")
    for row in summarise(data.table, ["uncertainty"]):
        i = UNCERTAINTY.index(row["uncertainty"])
        for ax, column in zip(fig.axes, ("rms_x", "rms_y"), strict=True):
            label = row["label"]
            assert (
                lines_by_gid(ax, f"median:{label}")[f"median:{label}"].get_ydata()[i]
                == row[f"{column}_median"]
            )
            low, high = band_limits(band_of(ax, label), 100.0 * row["uncertainty"])
            assert (low, high) == pytest.approx((row[f"{column}_p05"], row[f"{column}_p95"]), rel=1e-12)


def test_rms_band_turns_its_field_axis_logarithmic_when_the_values_span_decades(one_field: SweepData) -> None:
    assert rms_band(one_field, "uncertainty").axes[0].get_xscale() == "linear"  # 20 … 80 %
    scales = {0.2: 1.0, 0.5: 100.0, 0.8: 10000.0}  # as `--disturbance-scale 1,100,10000`
    table = one_field.table.assign(disturbance_scale=one_field.table["uncertainty"].map(scales))
    spec = {**one_field.spec, "grid": {"disturbance_scale": list(scales.values())}}
    wide = dataclasses.replace(one_field, spec=spec, table=table.drop(columns="uncertainty"))
    fig = rms_band(wide, "disturbance_scale")
    assert [ax.get_xscale() for ax in fig.axes] == ["log", "log"]
    assert fig5(wide, "disturbance_scale").axes[1].get_xscale() == "log"


# --- write_sweep_figures ---------------------------------------------------------------------


@pytest.mark.slow
def test_write_sweep_figures_writes_fig5_and_one_rms_figure_per_field(
    swept: tuple[Path, SweepResult], tmp_path: Path
) -> None:
    directory = tmp_path / "copy"
    shutil.copytree(swept[0], directory)
    paths = write_sweep_figures(directory)
    names = ["fig5", "rms_uncertainty", "rms_K"]
    assert paths == [directory / f"{name}.{suffix}" for name in names for suffix in ("png", "svg")]
    fingerprint = sweep_run_set(load_sweep(directory))
    for path in paths:
        data = path.read_bytes()
        assert f"{RUN_SET_KEY}:{fingerprint}".encode() in data or read_png(path)[RUN_SET_KEY] == fingerprint
        assert len(data) > 1000
        if path.suffix == ".png":
            assert data.startswith(b"\x89PNG\r\n\x1a\n")
        else:
            assert b"<svg" in data[:1000]


@pytest.mark.parametrize("figure", [fig5, rms_band])
def test_each_label_has_its_own_line_style(figure: object, one_field: SweepData) -> None:
    """Colour alone must not tell the labels apart where their lines overlap."""
    fig = figure(one_field, "uncertainty")  # type: ignore[operator]
    ax = fig.axes[-1] if figure is fig5 else fig.axes[0]
    styles = [
        lines_by_gid(ax, f"median:{label}")[f"median:{label}"].get_linestyle() for label in one_field.labels
    ]
    assert len(set(styles)) == len(one_field.labels) == 3
    if figure is fig5:
        three_d = fig.axes[0]
        for label in one_field.labels:
            traces = {line.get_linestyle() for line in lines_by_gid(three_d, f"trace:{label}:").values()}
            assert traces == {styles[one_field.labels.index(label)]}


# --- the figures read the measures the sweep has ----------------------------------------------


def test_a_sweep_with_the_general_measures_gets_their_panels(one_field: SweepData) -> None:
    """The same rms_band draws a 3-D task's RMS ‖e‖ [mm], thrust energy and roll/pitch."""
    from uvms.plots.sweep import MEASURE_PANELS, TRACKING_PANELS, panels

    assert panels(one_field) is TRACKING_PANELS
    table = one_field.table.copy()
    table["rms"] = np.hypot(table["rms_x"], table["rms_y"])
    table["thrust_energy"] = 1e3 * table["rms_x"]
    table["max_roll_pitch_deg"] = 2.0 + table["seed_index"]
    unchanged = SweepData(spec=one_field.spec, table=table, traces=one_field.traces, times=one_field.times)
    assert panels(unchanged) is TRACKING_PANELS  # every row has every column: the task decides
    table["rms_z"] = 0.5 * table["rms_x"]  # a task with a z axis
    general = SweepData(spec=one_field.spec, table=table, traces=one_field.traces, times=one_field.times)
    assert panels(general) == MEASURE_PANELS
    fig = rms_band(general, "uncertainty")
    assert len(fig.axes) == len(MEASURE_PANELS)
    rows = summarise(table, ["uncertainty"], [p.column for p in MEASURE_PANELS])
    for ax, panel in zip(fig.axes, MEASURE_PANELS, strict=True):
        for label in general.labels:
            gid = f"median:{panel.column}:{label}"
            line = lines_by_gid(ax, gid)[gid]
            want = [panel.factor * r[f"{panel.column}_median"] for r in rows if r["label"] == label]
            np.testing.assert_allclose(line.get_ydata(), want, rtol=1e-12)
    assert fig.axes[0].get_ylabel().endswith("[mm]")
