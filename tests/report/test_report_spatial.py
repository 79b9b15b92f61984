"""The report of the spatial scenario: a comparison folder and a sweep store, as the CLI writes them.

The comparison (two labels, 1 s) and the sweep (two directions, 1 s) are real runs written by
``uvms compare --scenario spatial --out`` and ``uvms sweep --scenario spatial --out`` + ``uvms plot``.
The page's numbers are checked against ``spatial.json`` and ``runs.parquet``, its saturation flag on a
run that does saturate, its self-containment in the text, and its drawing in headless Chromium.
"""

from __future__ import annotations

import json
import re
import warnings
from pathlib import Path

import matplotlib.image
import pandas as pd
import pytest
from typer.testing import CliRunner

from tests.report.test_report import CHROMIUM, _browse, cells, parse
from tests.report.test_view3d import tags
from uvms.cli import app
from uvms.comparison import compare_spatial
from uvms.controllers import GainWarning
from uvms.io import save_spatial_comparison
from uvms.report.spatial import build_spatial_report, write_spatial_report
from uvms.scenario import ThrusterSettings, spatial

runner = CliRunner()
LABELS = "csmc,nftsmc+do"


def invoke(*args: str) -> str:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        result = runner.invoke(app, list(args))
    assert result.exit_code == 0, result.output
    return result.stdout


@pytest.fixture(scope="module")
def folders(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """``compare`` (two labels, 1 s) and ``sweep`` (two current directions, 1 s), with its figures."""
    root = tmp_path_factory.mktemp("spatial-report")
    compare, sweep = root / "compare", root / "sweep"
    invoke(
        "compare", "--scenario", "spatial", "--labels", LABELS, "--duration", "1", "--out", str(compare), "-q"
    )
    invoke(
        "sweep", "--scenario", "spatial", "--grid", "current_direction=0,180", "--labels", LABELS,
        "--seeds", "1", "--duration", "1", "--out", str(sweep), "-q",
    )  # fmt: skip
    invoke("plot", str(sweep))
    return compare, sweep


def test_the_page_shows_the_comparisons_rows_figure_and_views(folders: tuple[Path, Path]) -> None:
    compare, sweep = folders
    text = build_spatial_report(compare, sweep)
    page = parse(text)
    assert not page.errors
    assert page.doctype.lower() == "doctype html"
    rows = json.loads((compare / "spatial.json").read_text())["rows"]
    table = page.tables["spatial-table"]
    assert [r[0].text for r in table[1:]] == LABELS.split(",")
    for column in ("rms", "thrust_energy", "max_roll_pitch_deg", "saturation_share"):
        shown = cells(table, column)
        assert [float(c.attrs["data-value"]) for c in shown] == [r[column] for r in rows], column
    rms = cells(table, "rms")
    assert [c.text for c in rms] == [f"{1e3 * r['rms']:.4g}" for r in rows]  # in millimetres
    assert {
        "spatial-section",
        "figures",
        "view3d-section",
        "view3d-1",
        "view3d-2",
        "sweep",
        "versions",
    } <= set(page.ids)
    # the figure of the comparison and the three of the sweep, embedded
    assert len(page.images) == 4
    assert all(img["src"].startswith("data:image/png;base64,") for img in page.images)
    # two views, each its data and its renderer, and nothing loaded from outside
    assert [a.get("type") for t, a in tags(text).tags if t == "script"] == ["application/json", None] * 2
    for needle in ("http:", "https:", "//cdn", 'src="/', "url("):
        assert needle not in text


def test_the_sweep_summary_is_the_stores(folders: tuple[Path, Path]) -> None:
    compare, sweep = folders
    page = parse(build_spatial_report(compare, sweep))
    table = pd.read_parquet(sweep / "runs.parquet")
    summary = page.tables["sweep-summary"]
    body = summary[2:]
    assert [r[0].attrs["data-value"] for r in body] == ["0.0", "180.0"]
    shown = cells(body, "rms")
    expected = [
        table[(table.current_direction == d) & (table.label == lab)]["rms"].item()
        for d in (0.0, 180.0)
        for lab in LABELS.split(",")
    ]
    assert [float(c.attrs["data-value"]) for c in shown] == expected
    assert all(c.text == "0" for c in cells(body, "diverged"))


def test_a_saturated_run_says_so(tmp_path: Path) -> None:
    scenario = spatial(duration=0.5, thrusters=ThrusterSettings(thrust_fraction=0.02))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        comparison = compare_spatial(scenario, ["csmc"])
    (result,) = comparison.results
    assert result.metrics.saturated  # 2 % of the thrust the current needs: at the limit all the time
    save_spatial_comparison(comparison, tmp_path)
    page = parse(build_spatial_report(tmp_path))
    (cell,) = cells(page.tables["spatial-table"], "saturation_share")
    assert cell.text == f"{100 * result.metrics.saturation_share:.3g} (saturated)"
    assert "worse" in cell.attrs["class"]


def test_the_command_line_picks_the_spatial_page_and_refuses_a_mix(
    folders: tuple[Path, Path], tmp_path: Path
) -> None:
    compare, sweep = folders
    out = tmp_path / "r.html"
    assert invoke("report", str(compare), "--sweep", str(sweep), "--output", str(out)) == f"{out}\n"
    assert "spatial-table" in out.read_text(encoding="utf-8")
    alone = tmp_path / "sweep.html"
    invoke("report", str(sweep), "--output", str(alone))
    page = parse(alone.read_text(encoding="utf-8"))
    assert "sweep-summary" in page.tables
    assert "spatial-table" not in page.tables
    planar = tmp_path / "planar"
    invoke(
        "sweep",
        "--uncertainty",
        "0.2",
        "--labels",
        "csmc",
        "--seeds",
        "1",
        "--duration",
        "1",
        "--out",
        str(planar),
        "-q",
    )
    mixed = runner.invoke(app, ["report", str(compare), "--sweep", str(planar)])
    assert mixed.exit_code == 1
    assert "not a finished sweep of the spatial scenario" in mixed.stderr
    with pytest.raises(ValueError, match="a sweep of the planar scenario"):
        write_spatial_report(compare, planar)


@pytest.mark.slow
@pytest.mark.skipif(
    CHROMIUM is None, reason="no chromium on PATH: `apt-get install chromium` (make test does)"
)
def test_chromium_draws_the_page_and_its_3d_model(folders: tuple[Path, Path], tmp_path: Path) -> None:
    compare, sweep = folders
    report = write_spatial_report(compare, sweep, tmp_path / "report.html")
    shot = tmp_path / "report.png"
    _browse(tmp_path / "profile-shot", f"--screenshot={shot}", report.as_uri())  # no console message
    dom = _browse(tmp_path / "profile-dom", "--dump-dom", report.as_uri()).stdout
    figures = re.findall(r'<figure class="view3d"[^>]*>', dom)
    assert len(figures) == 2
    for figure in figures:
        drawn = dict(re.findall(r'(data-[a-z]+)="([^"]*)"', figure))
        assert drawn["data-frame"] == str(int(drawn["data-frames"]) - 1)  # its script ran to the last frame
        frames = int(drawn["data-frames"])
        # at least the floor grid 18, triad 3, current 1, the trace so far, the box 12 and the arm's 4
        assert int(drawn["data-segments"]) >= 18 + 3 + 1 + (frames - 1) + 12 + 4
    rendered = parse(dom)
    assert (
        rendered.tables["spatial-table"] == parse(report.read_text(encoding="utf-8")).tables["spatial-table"]
    )
    grey = matplotlib.image.imread(shot)[..., :3].mean(axis=2)
    assert grey.var() > 1e-3  # not a blank page
