"""The one report page on a comparison and a sweep of the general loop, as the CLI writes them.

The comparison (two labels, 1 s) and the sweep (two directions, 1 s) are real runs written by
``uvms compare --scenario spatial --out`` and ``uvms sweep --scenario spatial --out`` + ``uvms plot``.
The page's numbers are checked against ``spatial.json`` and ``runs.parquet``, its saturation flag on a
run that does saturate, its self-containment in the text, and its drawing in headless Chromium. The
same page of a comparison of the paper's loop has the sections and columns its rows hold.
"""

from __future__ import annotations

import json
import re
import shutil
import warnings
from collections.abc import Callable
from pathlib import Path

import markupsafe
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
from uvms.report import build_report, write_report
from uvms.report.columns import COLUMNS, TABLE1_KEYS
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
    text = build_report(compare, sweep)
    assert build_spatial_report(compare, sweep) == text  # the old name is the one page
    page = parse(text)
    assert not page.errors
    assert page.doctype.lower() == "doctype html"
    assert len(page.ids) == len(set(page.ids))
    rows = json.loads((compare / "spatial.json").read_text())["rows"]
    for table, columns in (
        ("tracking-table", ("rms", "rms_x", "rms_z", "e_max")),
        ("effort-table", ("thrust_energy", "max_roll_pitch_deg", "saturation_share")),
    ):
        assert [r[0].text for r in page.tables[table][1:]] == LABELS.split(",")
        for column in columns:
            shown = cells(page.tables[table], column)
            assert [float(c.attrs["data-value"]) for c in shown] == [r[column] for r in rows], column
    rms = cells(page.tables["tracking-table"], "rms")
    assert [c.text for c in rms] == [f"{1e3 * r['rms']:.4g}" for r in rows]  # in millimetres
    assert {
        "tracking",
        "effort",
        "figures",
        "view3d-section",
        "view3d-1",
        "view3d-2",
        "sweep",
        "versions",
    } <= set(page.ids)
    assert "table1" not in page.tables  # no paper numbers: no Table 1
    # the figure of the comparison and the three of the sweep, embedded
    assert len(page.images) == 4
    assert all(img["src"].startswith("data:image/png;base64,") for img in page.images)
    # two views, each its data and its renderer, and nothing loaded from outside
    assert [a.get("type") for t, a in tags(text).tags if t == "script"] == ["application/json", None] * 2
    for needle in ("http:", "https:", "//cdn", 'src="/', "url("):
        assert needle not in text


def test_the_sweep_summary_is_the_stores(folders: tuple[Path, Path]) -> None:
    compare, sweep = folders
    page = parse(build_report(compare, sweep))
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
    assert [int(c.attrs["data-value"]) for c in cells(body, "saturated")] == [
        int(table[(table.current_direction == d) & (table.label == lab)]["saturated"].item())
        for d in (0.0, 180.0)
        for lab in LABELS.split(",")
    ]
    effort = page.tables["sweep-effort"]
    assert "TV [N/s]" in [c.text for c in effort[1]]  # chattering per second on every machine


def test_a_saturated_run_says_so(tmp_path: Path) -> None:
    scenario = spatial(duration=0.5, thrusters=ThrusterSettings(thrust_fraction=0.02))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        comparison = compare_spatial(scenario, ["csmc"])
    (result,) = comparison.results
    assert result.metrics.saturated  # 2 % of the thrust the current needs: at the limit all the time
    save_spatial_comparison(comparison, tmp_path)
    page = parse(build_report(tmp_path))
    (cell,) = cells(page.tables["effort-table"], "saturation_share")
    assert cell.text == f"{100 * result.metrics.saturation_share:.3g} (saturated)"
    assert "worse" in cell.attrs["class"]


def test_the_command_line_writes_the_one_page_and_warns_of_a_sweep_of_another_machine(
    folders: tuple[Path, Path], tmp_path: Path
) -> None:
    compare, sweep = folders
    out = tmp_path / "r.html"
    assert invoke("report", str(compare), "--sweep", str(sweep), "--output", str(out)) == f"{out}\n"
    assert "effort-table" in out.read_text(encoding="utf-8")
    alone = tmp_path / "sweep.html"
    invoke("report", str(sweep), "--output", str(alone))
    page = parse(alone.read_text(encoding="utf-8"))
    assert "sweep-summary" in page.tables
    assert not {"tracking-table", "effort-table", "runs-table"} & set(page.tables)
    assert write_spatial_report(None, sweep, tmp_path / "old.html").read_text(
        encoding="utf-8"
    ) == alone.read_text(encoding="utf-8").replace(
        str(alone), str(tmp_path / "old.html")
    )  # the old name, a sweep alone
    planar = tmp_path / "planar"
    invoke(
        "sweep", "--uncertainty", "0.2", "--labels", "csmc", "--seeds", "1", "--duration", "1",
        "--out", str(planar), "-q",
    )  # fmt: skip
    mixed = runner.invoke(
        app, ["report", str(compare), "--sweep", str(planar), "--out", str(tmp_path / "m.html")]
    )
    assert mixed.exit_code == 0, mixed.output
    (line,) = mixed.stderr.splitlines()
    assert line.startswith(
        f"warning: --sweep {planar} is a sweep of paper-planar, but the runs of the page are "
    )
    assert "bluerov2-heavy-alpha" in line
    shown = (tmp_path / "m.html").read_text(encoding="utf-8")
    assert {"effort-table", "sweep-summary"} <= set(parse(shown).tables)  # one page shows both as they are
    assert str(markupsafe.escape(line.removeprefix("warning: "))) in shown  # and says so too
    refused = runner.invoke(app, ["report", str(sweep), "--sweep", str(planar)])
    assert refused.exit_code == 1
    assert refused.stderr == f"error: {sweep} is a sweep; give a comparison's folder with --sweep {planar}\n"


def _shown(page_tables: dict[str, list[list[object]]], table: str) -> list[str]:
    """The metric keys of a runs' table, in column order (its first body row's cells)."""
    return [c.attrs["data-col"] for c in page_tables[table][1] if "data-col" in c.attrs]  # type: ignore[attr-defined]


def _expected(rows: list[dict[str, object]], group: str) -> list[str]:
    """The columns of :data:`COLUMNS` of ``group`` that any row has a number of, in order."""
    return [
        c.key
        for c in COLUMNS
        if c.group == group
        and any(isinstance(r.get(c.key), int | float) and not isinstance(r.get(c.key), bool) for r in rows)
    ]


def test_one_page_for_either_loop_shows_the_sections_and_columns_its_rows_hold(
    folders: tuple[Path, Path], tmp_path: Path
) -> None:
    general, _ = folders
    paper = tmp_path / "paper"
    invoke("compare", "--labels", "csmc,nftsmc+do", "--duration", "1", "--out", str(paper), "-q")
    pages = {"paper": parse(build_report(paper)), "general": parse(build_report(general))}
    rows = {
        "paper": json.loads((paper / "table1.json").read_text())["rows"],
        "general": json.loads((general / "spatial.json").read_text())["rows"],
    }
    for name, page in pages.items():
        assert not page.errors, name
        assert len(page.ids) == len(set(page.ids)), name
        for group in ("tracking", "effort"):
            assert _shown(page.tables, f"{group}-table") == _expected(rows[name], group), (name, group)
        # every number of a row is on the page: in a column of its own or in Table 1
        on_page = {c.attrs.get("data-col") for table in page.tables.values() for r in table for c in r}
        for row in rows[name]:
            for key, value in row.items():
                if isinstance(value, int | float) and not isinstance(value, bool) and key != "seed":
                    assert key.removesuffix("_x").removesuffix("_y") in on_page or key in on_page, (name, key)
    paper_page, general_page = pages["paper"], pages["general"]
    # the paper's runs: Table 1, IAE, reaching and settling times, τ̃; a planar base: 2-D figures, no script
    assert {"table1-section", "tracking", "effort", "figures", "runs", "scenario", "versions"} <= set(
        paper_page.ids
    )
    assert {"iae_x", "reach_time_x", "settle_time_y", "observer_rms_x"} <= set(
        _shown(paper_page.tables, "tracking-table")
    )
    assert not {"thrust_energy", "saturation_share"} & set(_shown(paper_page.tables, "effort-table"))
    assert {"fig3", "fig4"} <= set(paper_page.ids)
    assert "view3d-section" not in paper_page.ids
    assert "script" not in paper_page.tags
    assert all(any(r.get(k) is not None for k in TABLE1_KEYS) for r in rows["paper"])
    # the general loop's: thrust, attitude, posture and joint speeds; a free base: a 3-D view per run
    assert "table1-section" not in general_page.ids
    assert {"thrust_energy", "saturation_share", "max_roll_pitch_deg", "max_joint_speed_ratio"} <= set(
        _shown(general_page.tables, "effort-table")
    )
    assert {"spatial", "view3d-1", "view3d-2"} <= set(general_page.ids)
    machines = {p: [r[1].text for r in pg.tables["runs-table"][1:]] for p, pg in pages.items()}
    assert machines == {"paper": ["paper-planar"] * 2, "general": ["bluerov2-heavy-alpha"] * 2}
    # both scenarios with their units, from the one description of each setting
    units = {r[0].text: r[-1].text for r in general_page.tables["scenario-table"] if len(r) == 3}
    assert units["duration"] == "s"
    assert write_report(general, path=tmp_path / "g.html").read_text(encoding="utf-8") == build_report(
        general
    )


def test_a_3d_view_for_each_run_of_a_free_or_fixed_base_and_none_for_a_planar_one(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from uvms import plots
    from uvms.io import ComparisonRecord, RunRecord
    from uvms.models import preset
    from uvms.plots.motion import released
    from uvms.report.page import context

    machines = {"free": "bluerov2-heavy-alpha", "fixed": "alpha5-fixed", "planar": "paper-planar"}
    motions = {
        name: released(preset(model), seconds=0.1, current=(0.0, 0.0, 0.0))
        for name, model in machines.items()
    }
    assert {name: m.spec.base.joint for name, m in motions.items()} == {n: n for n in machines}
    runs = {}
    for name, model in machines.items():
        (tmp_path / name).mkdir()
        (tmp_path / name / "run.parquet").write_bytes(b"")  # the log is there: the motion is drawn from it
        runs[name] = RunRecord.from_dict({"label": name, "scenario": {"model": model}}, tmp_path / name)
    monkeypatch.setattr(plots.motion, "motion_of_folder", lambda folder: motions[Path(folder).name])
    rows = [{"label": name, "rms": 0.01} for name in machines]
    page = context(ComparisonRecord(tmp_path, rows, {}, runs, single=False), None)
    views = page["comparison"].views
    assert len(views) == 2  # the free and the fixed base; the planar base has its 2-D figures
    for k, (view, name) in enumerate(zip(views, ("free", "fixed"), strict=True), 1):
        assert f'id="view3d-{k}"' in str(view)
        assert f"{machines[name]}: released in a current" in str(view)  # its motion's title
    assert "view3d-section" in [anchor for anchor, _ in page["toc"]]


def test_one_run_of_the_general_loop_gets_the_page_of_what_its_folder_has(tmp_path: Path) -> None:
    one = tmp_path / "one"
    invoke("simulate", "--scenario", "spatial", "--controller", "ctc", "--observer", "none",
           "--duration", "0.5", "--out", str(one), "-q")  # fmt: skip
    text = build_report(one)
    page = parse(text)
    assert not page.errors
    info = json.loads((one / "run.json").read_text())
    (rms,) = cells(page.tables["tracking-table"], "rms")
    assert float(rms.attrs["data-value"]) == info["metrics"]["rms"]
    headers = [c.text for c in page.tables["effort-table"][0]]
    assert "TV [N/s]" in headers  # the chattering per second, as a planar run's
    assert "is missing" not in text  # simulate draws no figure: none is asked for
    assert "No figures in this folder: the 3-D views below show the run." in text
    assert "view3d-1" in page.ids
    assert "table1" not in page.tables


def _append(path: Path) -> None:
    with path.open("ab") as file:
        file.write(b"x")


@pytest.mark.parametrize(
    ("damage", "named"),
    [
        (lambda d: (d / "spatial.json").write_text((d / "spatial.json").read_text() + " "), "spatial.json"),
        (lambda d: _append(d / "nftsmc_do" / "run.parquet"), "run.parquet"),
        (lambda d: (d / "csmc" / "run.json.sha256").unlink(), "run.json: no checksum record"),
    ],
)
def test_a_damaged_general_comparison_gets_one_line_naming_the_file(
    folders: tuple[Path, Path], tmp_path: Path, damage: Callable[[Path], object], named: str
) -> None:
    damaged = tmp_path / "damaged"
    shutil.copytree(folders[0], damaged)
    damage(damaged)
    result = runner.invoke(app, ["report", str(damaged)])
    assert result.exit_code == 1
    assert result.stdout == ""
    (line,) = result.stderr.splitlines()
    assert line.startswith(f"error: {damaged}")
    assert named in line
    assert "uvms compare --scenario spatial --out" in line
    assert not (damaged / "report.html").exists()  # no page of a folder that cannot be trusted


@pytest.mark.slow
@pytest.mark.skipif(
    CHROMIUM is None, reason="no chromium on PATH: `apt-get install chromium` (make test does)"
)
def test_chromium_draws_the_page_and_its_3d_model(folders: tuple[Path, Path], tmp_path: Path) -> None:
    compare, sweep = folders
    report = write_report(compare, sweep, tmp_path / "report.html")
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
    assert rendered.tables["effort-table"] == parse(report.read_text(encoding="utf-8")).tables["effort-table"]
    grey = matplotlib.image.imread(shot)[..., :3].mean(axis=2)
    assert grey.var() > 1e-3  # not a blank page
