"""The HTML report: its numbers against the files it reads, its self-containment, and a real browser.

The comparison and the sweep are small real runs (3 s) written by the CLI, so the report is tested
on exactly what ``uvms compare --out`` and ``uvms sweep --out`` + ``uvms plot`` write. The browser
test renders the page in Debian's headless Chromium (``apt-get install chromium``; ``make test``
installs it) and looks at the DOM, the console and the screenshot.
"""

from __future__ import annotations

import base64
import json
import os
import shutil
import subprocess
import tomllib
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from html.parser import HTMLParser
from importlib import resources
from pathlib import Path

import markupsafe
import matplotlib.image
import numpy as np
import pandas as pd
import pytest
import typer
from typer.testing import CliRunner

from uvms.atomic import write_checked, write_json_checked
from uvms.cli import app
from uvms.cli.report import register
from uvms.controllers import GainWarning
from uvms.io import comparison_group, load_comparison, load_info, load_sweep, versions
from uvms.paper import TABLE1
from uvms.plots.fingerprint import RUN_SET_KEY, figure_run_set, read_png, run_set, sweep_run_set
from uvms.report import REPORT_NAME, SCENARIO_UNITS, build_report, find_sweep, left_out, write_report
from uvms.report.page import comparison_run_set, unit_of

runner = CliRunner()
DURATION = "3"
UNCERTAINTY = (0.2, 0.8)
VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "track", "wbr"}


@dataclass
class Cell:
    tag: str
    attrs: dict[str, str]
    text: str = ""


class Page(HTMLParser):
    """The tables (by id: rows of cells), images, ids and nesting errors of an HTML document."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.tables: dict[str, list[list[Cell]]] = {}
        self.images: list[dict[str, str]] = []
        self.ids: list[str] = []
        self.tags: set[str] = set()
        self.errors: list[str] = []
        self.doctype = ""
        self._open: list[str] = []
        self._table: str | None = None
        self._cell: Cell | None = None
        self._children = 0

    def handle_decl(self, decl: str) -> None:
        self.doctype = decl

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = {k: v or "" for k, v in attrs}
        self.tags.add(tag)
        if "id" in a:
            self.ids.append(a["id"])
        if self._open and self._open[-1] == "table":
            if tag == "caption" and self._children:
                self.errors.append("<caption> is not the first child of its <table>")
            self._children += 1
        if tag not in VOID:
            self._open.append(tag)
        if tag == "table":
            self._table = a.get("id", f"table-{len(self.tables)}")
            self._children = 0
            self.tables[self._table] = []
        elif tag == "tr" and self._table is not None:
            self.tables[self._table].append([])
        elif tag in ("td", "th") and self._table is not None:
            self._cell = Cell(tag, a)
            self.tables[self._table][-1].append(self._cell)
        elif tag == "img":
            self.images.append(a)

    def handle_endtag(self, tag: str) -> None:
        if tag in VOID:
            return
        if not self._open or self._open[-1] != tag:
            self.errors.append(f"</{tag}> closes <{self._open[-1] if self._open else None}>")
            return
        self._open.pop()
        if tag in ("td", "th"):
            self._cell = None
        elif tag == "table":
            self._table = None

    def handle_data(self, data: str) -> None:
        if self._cell is not None:
            self._cell.text += data

    def close(self) -> None:
        super().close()
        if self._open:
            self.errors.append(f"unclosed {self._open}")


def parse(text: str) -> Page:
    page = Page()
    page.feed(text)
    page.close()
    return page


def cells(rows: list[list[Cell]], col: str) -> list[Cell]:
    return [c for row in rows for c in row if c.attrs.get("data-col") == col]


def invoke(*args: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)  # the default NFTSMC gains warn, as documented
        result = runner.invoke(app, list(args))
    assert result.exit_code == 0, result.output


@pytest.fixture(scope="module")
def results(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``root/compare`` (the paper's three labels, 3 s) and its sibling ``root/sweep`` (2 × 2 seeds)."""
    root = tmp_path_factory.mktemp("report")
    invoke("compare", "--duration", DURATION, "--out", str(root / "compare"), "--quiet")
    values = ",".join(map(str, UNCERTAINTY))
    sweep = str(root / "sweep")
    invoke("sweep", "--uncertainty", values, "--seeds", "2", "--duration", DURATION, "--out", sweep, "-q")
    invoke("plot", sweep)
    return root


@pytest.fixture(scope="module")
def html_text(results: Path) -> str:
    return build_report(results / "compare", sweep_dir=results / "sweep")


@pytest.fixture(scope="module")
def page(html_text: str) -> Page:
    return parse(html_text)


# --- content ------------------------------------------------------------------------------------


def test_table1_has_the_papers_numbers_ours_and_their_ratio(results: Path, page: Page) -> None:
    data = json.loads((results / "compare" / "table1.json").read_text())
    rows = page.tables["table1"]
    checked = 0
    for row in data["rows"]:
        for axis in ("x", "y"):
            (tr,) = [
                r
                for r in rows
                if any(c.attrs.get("data-col") == "rms" for c in r)
                and _row_key(rows, r) == (row["label"], axis)
            ]
            by_col = {c.attrs["data-col"]: c for c in tr if "data-col" in c.attrs}
            for name in ("rms", "l2"):
                ours, paper = row[f"{name}_{axis}"], row[f"paper_{name}_{axis}"]
                # The published numbers (Londhe et al., AIR '17, Table 1) reach the page unchanged.
                assert paper == TABLE1[row["label"]][f"{name}_{axis}"]
                assert float(by_col[name].attrs["data-value"]) == ours
                assert float(by_col[f"paper_{name}"].attrs["data-value"]) == paper
                ratio = float(by_col[f"ratio_{name}"].attrs["data-value"])
                assert ratio == pytest.approx(ours / paper, rel=1e-12)
                assert by_col[name].text == f"{ours:.4g}"
                assert by_col[f"ratio_{name}"].text == f"{ours / paper:.3g}"
            assert float(by_col["max"].attrs["data-value"]) == row[f"max_{axis}"]
            checked += 1
    assert checked == 6


def _row_key(rows: list[list[Cell]], tr: list[Cell]) -> tuple[str, str]:
    """(label, axis) of a Table 1 body row; the y row's label is the x row's (rowspan)."""
    i = rows.index(tr)
    label_row = tr if tr[0].tag == "th" else rows[i - 1]
    axis = next(c.text for c in tr if c.tag == "td")
    return label_row[0].text.replace(" (diverged)", ""), axis


def test_figures_are_embedded_and_nothing_is_fetched(results: Path, html_text: str, page: Page) -> None:
    figures = {
        "fig3": results / "compare" / "fig3.png",
        "fig4": results / "compare" / "fig4.png",
        "fig5": results / "sweep" / "fig5.png",
        "rms_uncertainty": results / "sweep" / "rms_uncertainty.png",
    }
    sources = [img["src"] for img in page.images]
    assert len(sources) == len(figures)
    for name, path in figures.items():
        assert name in page.ids
        uri = "data:image/png;base64," + base64.b64encode(path.read_bytes()).decode()
        assert uri in sources
    assert 'src="http' not in html_text
    # ':' is not a base64 character, so no embedded image can hide a URL
    for needle in ("http:", "https:", "url(", "@import", "@font-face"):
        assert needle not in html_text
    assert not {"script", "link", "iframe", "object", "embed"} & page.tags


def test_page_is_well_formed_html5(html_text: str, page: Page) -> None:
    assert html_text.startswith("<!DOCTYPE html>\n")
    assert page.doctype == "DOCTYPE html"
    assert page.errors == []
    assert len(page.ids) == len(set(page.ids))
    assert '<html lang="en">' in html_text
    assert '<meta charset="utf-8">' in html_text
    assert {"head", "title", "style", "body", "main"} <= page.tags


def test_runs_scenario_and_versions_are_those_of_the_run_files(results: Path, page: Page) -> None:
    info = json.loads((results / "compare" / "csmc" / "run.json").read_text())
    runs = {row[0].text: row for row in page.tables["runs-table"][1:]}
    assert set(runs) == {"csmc", "ntsmc", "nftsmc+do"}
    assert [c.text for c in runs["csmc"] if c.attrs.get("data-col") == "seed"] == [str(info["seed"])]
    gains = runs["csmc"][-2].text
    for name, value in info["gains"].items():
        assert f"{name} = ({', '.join(f'{v:g}' for v in value)})" in gains
    assert "gamma = 1.4" in runs["nftsmc+do"][-2].text  # the paper's NFTSMC gain
    assert runs["nftsmc+do"][-1].text.startswith("Gamma")  # the observer's gains
    scenario = {row[0].text: row[1].text for row in page.tables["scenario-table"] if len(row) == 3}
    assert scenario["duration"] == DURATION
    assert scenario["uncertainty"] == "0.2"
    # the paper's scenario is its general form on its machine (uvms.scenario.Scenario.to_general)
    assert scenario["current_velocity"] == "(0.1, 0.2, 0)"
    # what it replaces takes no effect and is not shown (uvms.report.page.in_effect)
    assert not {"current_speed", "current_direction", "current_elevation"} & set(scenario)
    assert scenario["model"] == "paper-planar"
    assert scenario["uncertainty_draw"] == "planar"
    units = {row[0].text: row[-1].text for row in page.tables["scenario-table"] if len(row) == 3}
    assert units["current_velocity"] == "m/s"
    assert units["A"] == "m"  # the paper path's parameters (uvms.scenario.paths.PATH_KINDS)
    assert units["period"] == "s"
    assert scenario["period"] == "200"
    version = {row[0].text: row[1].text for row in page.tables["versions-table"][1:]}
    assert version["numpy"] == versions()["numpy"] == info["versions"]["numpy"]
    assert "this report" in page.tables["versions-table"][0][1].text


def summary_cells(page: Page) -> dict[tuple[float, str, str], Cell]:
    """The sweep summary's cells by (swept value, label, column)."""
    out = {}
    for row in page.tables["sweep-summary"]:
        heads = [c for c in row if c.tag == "th" and c.attrs.get("data-field")]
        if not heads or "data-value" not in heads[0].attrs:
            continue
        value = float(heads[0].attrs["data-value"])
        for cell in row:
            if cell.attrs.get("data-label"):
                out[(value, cell.attrs["data-label"], cell.attrs["data-col"])] = cell
    return out


def test_sweep_summary_is_the_median_rms_per_label_and_value(results: Path, page: Page) -> None:
    table = pd.read_parquet(results / "sweep" / "runs.parquet")
    assert table["completed"].all()
    expected = table.groupby(["label", "uncertainty"])[["rms", "rms_x", "rms_y"]].median()
    body = [row for row in page.tables["sweep-summary"] if row[0].attrs.get("data-value")]
    assert [float(row[0].attrs["data-value"]) for row in body] == list(UNCERTAINTY)
    assert [row[0].text for row in body] == ["20", "80"]  # shown as parameter change [%]
    found = summary_cells(page)
    n = 0
    for (value, label, column), cell in found.items():
        if column == "diverged":
            assert cell.text == "0"
            continue
        assert float(cell.attrs["data-value"]) == pytest.approx(expected.loc[(label, value), column])
        n += 1
    assert n == 2 * 3 * 3  # the RMS of the norm and of each axis


DIVERGING = (1.0, 10000.0, 100000.0)
"""Disturbance scales at which, in 3 s, every run completes; some diverge; CSMC's all diverge."""


@pytest.fixture(scope="module")
def diverging(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, object]]:
    """A 3 s sweep with diverged runs, and what ``uvms sweep --json`` printed for it."""
    out = tmp_path_factory.mktemp("diverging") / "sweep"
    grid = ",".join(f"{v:g}" for v in DIVERGING)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)
        args = [
            "sweep",
            "--disturbance-scale",
            grid,
            "--seeds",
            "2",
            "--duration",
            DURATION,
            "--out",
            str(out),
        ]
        result = runner.invoke(app, [*args, "--json", "-q"])
    assert result.exit_code == 0, result.output
    return out, json.loads(result.stdout)


def test_a_sweep_with_diverged_runs_gives_the_same_medians_and_counts_as_the_json(
    results: Path, diverging: tuple[Path, dict[str, object]]
) -> None:
    directory, printed = diverging
    summary = printed["summary"]
    assert isinstance(summary, list)
    assert any(0 < r["diverged"] < r["runs"] for r in summary), "no point with some runs diverged"
    assert any(r["completed"] == 0 for r in summary), "no point where every run diverged"
    found = summary_cells(parse(build_report(results / "compare", sweep_dir=directory)))
    assert len(found) == 4 * len(summary)  # rms, rms_x, rms_y, diverged
    for row in summary:
        key = (row["disturbance_scale"], row["label"])
        diverged = found[(*key, "diverged")]
        assert diverged.attrs["data-value"] == str(row["diverged"])
        assert diverged.text == (f"{row['diverged']} of {row['runs']}" if row["diverged"] else "0")
        for column in ("rms_x", "rms_y"):  # the medians `uvms sweep --json` prints
            cell = found[(*key, column)]
            if row["completed"] == 0:
                assert row[f"{column}_median"] is None
                assert cell.text == "all diverged"
                assert "data-value" not in cell.attrs
            else:
                assert float(cell.attrs["data-value"]) == row[f"{column}_median"]  # the same number, exactly
                assert cell.text.startswith(f"{1e3 * row[f'{column}_median']:.4g} (")  # in millimetres


def test_a_sweep_is_included_only_when_given(results: Path, tmp_path: Path) -> None:
    alone = tmp_path / "alone" / "compare"
    shutil.copytree(results / "compare", alone)
    shutil.copytree(results / "sweep", tmp_path / "alone" / "sweep")  # a finished sibling sweep
    assert find_sweep(alone) == (tmp_path / "alone" / "sweep").resolve()  # it is there to be found...
    assert 'id="sweep"' not in build_report(alone)  # ...and not included unless given
    with_sweep = parse(build_report(alone, sweep_dir=results / "sweep"))
    assert "sweep-summary" in with_sweep.tables
    assert "fig5" in with_sweep.ids
    (tmp_path / "alone" / "unfinished").mkdir()
    (tmp_path / "alone" / "unfinished" / "sweep.json").write_text("{}")
    with pytest.raises(ValueError, match="no finished sweep"):
        build_report(alone, sweep_dir=tmp_path / "alone" / "unfinished")


# --- run-set fingerprints -----------------------------------------------------------------------


def test_every_figure_carries_the_fingerprint_of_its_runs(results: Path) -> None:
    compare = results / "compare"
    comparison = load_comparison(compare)
    expected = comparison_run_set(comparison)
    assert expected == run_set(load_info(run.directory) for run in comparison.runs.values())
    assert expected is not None
    assert expected.startswith("sha256:")
    for name in ("fig3", "fig4"):
        assert figure_run_set(compare / f"{name}.png") == expected
        svg = (compare / f"{name}.svg").read_text(encoding="utf-8")
        assert f"<dc:identifier>{RUN_SET_KEY}:{expected}</dc:identifier>" in svg
    sweep = sweep_run_set(load_sweep(results / "sweep"))
    assert sweep != expected
    for name in ("fig5", "rms_uncertainty"):
        assert read_png(results / "sweep" / f"{name}.png")[RUN_SET_KEY] == sweep
    assert left_out(compare, results / "sweep") == []


def test_the_fingerprint_names_a_set_of_runs_and_changes_with_any_of_them(results: Path) -> None:
    runs = [load_info(p.parent) for p in sorted((results / "compare").glob("*/run.json"))]
    assert run_set(runs) == run_set(runs[::-1])  # a set: the order does not matter
    assert run_set(runs[:2]) != run_set(runs)
    for key, value in (("seed", 99), ("label", "other"), ("scenario", {**runs[0]["scenario"], "dt": 2e-3})):
        assert run_set([{**runs[0], key: value}, *runs[1:]]) != run_set(runs), key
    assert run_set([{**runs[0], "versions": {"numpy": "0"}}, *runs[1:]]) == run_set(runs)


def test_a_figure_from_other_runs_is_left_out_with_both_fingerprints(results: Path, tmp_path: Path) -> None:
    """`uvms simulate --out` into a comparison's folder used to put a one-run Fig. 3 beside Table 1."""
    mixed = tmp_path / "mixed"
    shutil.copytree(results / "compare", mixed)
    one = tmp_path / "one"
    invoke(
        "simulate", "--duration", "1", "--controller", "csmc", "--observer", "none", "--out", str(one), "-q"
    )
    shutil.copy(one / "fig3.png", mixed / "fig3.png")
    table = comparison_run_set(load_comparison(mixed))
    drawn = figure_run_set(mixed / "fig3.png")
    assert drawn is not None
    assert table is not None
    assert drawn != table
    text = build_report(mixed)
    page = parse(text)
    assert "fig3" not in page.ids
    assert "fig4" in page.ids
    assert len(page.images) == 1
    (note,) = left_out(mixed)
    assert note.startswith("fig3.png is left out: ")
    assert drawn in note
    assert table in note
    assert "\n" not in note
    assert f"`uvms compare --out {mixed} --force`" in note
    assert str(markupsafe.escape(note)) in text  # the page says it too


def test_a_figure_without_a_fingerprint_is_left_out(results: Path, tmp_path: Path) -> None:
    bare = tmp_path / "bare"
    shutil.copytree(results / "compare", bare)
    image = matplotlib.image.imread(bare / "fig4.png")
    matplotlib.image.imsave(bare / "fig4.png", image)  # the same pixels, no uvms text chunk
    assert figure_run_set(bare / "fig4.png") is None
    (note,) = left_out(bare)
    assert note.startswith("fig4.png is left out: it carries no run-set fingerprint")
    assert "fig4" not in parse(build_report(bare)).ids


def test_a_sweep_figure_of_another_sweep_is_left_out(
    results: Path, diverging: tuple[Path, dict[str, object]], tmp_path: Path
) -> None:
    sweep = tmp_path / "sweep"
    shutil.copytree(results / "sweep", sweep)
    invoke("plot", str(diverging[0]))
    shutil.copy(diverging[0] / "fig5.png", sweep / "fig5.png")
    (note,) = left_out(results / "compare", sweep)
    assert note.startswith("fig5.png is left out: it was drawn from run set ")
    assert sweep_run_set(load_sweep(sweep)) in note
    assert "`uvms plot " in note


def test_every_scenario_row_has_a_unit(results: Path) -> None:
    info = load_info(results / "compare" / "csmc")
    page = parse(build_report(results / "compare"))
    rows = [row for row in page.tables["scenario-table"] if len(row) == 3]
    assert len(rows) > 40
    without = [row[0].text for row in rows if not row[-1].text]
    assert without == []
    params = [key for key in SCENARIO_UNITS if key.startswith("params.")]
    assert len(params) >= 20
    assert unit_of("params.arm.links[0].joint_friction") == unit_of("params.arm.links[1].joint_friction")
    assert unit_of("trajectory.params.A") == "m"
    assert unit_of("trajectory.params.omega") == "rad/s"
    assert unit_of("path_params.tilt") == "rad"
    assert info["scenario"]["model"] == "paper-planar"


def test_missing_figures_say_which_command_draws_them(results: Path, tmp_path: Path) -> None:
    bare = tmp_path / "bare"
    shutil.copytree(results / "compare", bare)
    (bare / "fig4.png").unlink()
    text = build_report(bare)
    assert "fig4.png is missing: run <code>uvms compare --out" in text
    assert 'id="fig3"' in text


def test_one_simulate_run_is_reported_too(tmp_path: Path) -> None:
    out = tmp_path / "one"
    invoke(
        "simulate", "--duration", "1", "--controller", "csmc", "--observer", "none", "--out", str(out), "-q"
    )
    page = parse(build_report(out))
    assert len(cells(page.tables["table1"], "rms")) == 2
    assert float(cells(page.tables["table1"], "paper_rms")[0].attrs["data-value"]) == TABLE1["csmc"]["rms_x"]


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda d: d, r"holds nothing to report .*run `uvms compare --out .*` first"),
        (lambda d: d / "absent", r"no results directory at .*run `uvms compare --out"),
        (  # a sweep's folder alone is a page of the sweep: this one has not finished
            lambda d: _with(d, "sweep.json", "{}"),
            r"holds no finished sweep \(no runs.parquet yet\): run `uvms sweep ... --out .*` \(or",
        ),
        (lambda d: _with(d, "table1.json", "{not json"), r"cannot read Table 1 .*`uvms compare --out"),
        (lambda d: _with(d, "table1.json", '{"rows": []}'), r"no rows of Table 1"),
    ],
)
def test_nothing_to_report_says_what_to_run_first(
    tmp_path: Path, make: Callable[[Path], Path], message: str
) -> None:
    with pytest.raises(ValueError, match=message):
        build_report(make(tmp_path))


def _with(directory: Path, name: str, text: str) -> Path:
    write_checked(directory / name, lambda tmp: tmp.write_text(text))  # with its record: the content is wrong
    return directory


def test_write_report_writes_atomically_where_told(results: Path, tmp_path: Path) -> None:
    out = tmp_path / "c"
    shutil.copytree(results / "compare", out)
    path = write_report(out)
    assert path == out / REPORT_NAME
    assert path.read_text(encoding="utf-8") == build_report(out)
    assert sorted(p.name for p in out.iterdir() if p.name.startswith(".")) == []  # no temporary left
    elsewhere = write_report(out, path=tmp_path / "pages" / "r.html")
    assert elsewhere.is_file()
    with pytest.raises(ValueError, match="is a directory"):
        write_report(out, path=tmp_path)


def test_text_from_the_files_is_escaped_by_the_template(tmp_path: Path) -> None:
    hostile = '<img src=x onerror="alert(1)">&'
    rows = [{"label": hostile, "rms_x": 0.1, "rms_y": 0.2, "l2_x": 1.0, "l2_y": 2.0}]
    write_json_checked(
        tmp_path / "table1.json", {"rows": rows, "paper": {}}, comparison_group(tmp_path, [hostile])
    )
    text = build_report(tmp_path)
    assert hostile not in text
    assert "&lt;img src=x onerror=&#34;alert(1)&#34;&gt;&amp;" in text
    page = parse(text)
    assert page.errors == []
    assert "img" not in page.tags  # no figure here, and nothing injected
    labels = {c.text for row in page.tables["table1"] for c in row if c.attrs.get("rowspan")}
    assert hostile in labels  # the label reads as itself


def test_the_page_is_rendered_from_the_packaged_template(html_text: str) -> None:
    templates = resources.files("uvms.report") / "templates"
    template = (templates / "report.html.j2").read_text(encoding="utf-8")
    style = (templates / "report.css").read_text(encoding="utf-8")
    assert style.strip() in html_text  # the style sheet inline, as the template includes it
    for landmark in ('<section id="table1-section">', '<table id="runs-table">', '<section id="versions">'):
        assert landmark in template
        assert landmark in html_text
    packaged = tomllib.loads((Path(__file__).parents[2] / "pyproject.toml").read_text())
    data = packaged["tool"]["setuptools"]["package-data"]["uvms"]
    assert {"report/templates/*.j2", "report/templates/*.css"} <= set(data)


# --- command line -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def report_app() -> typer.Typer:
    """An application with only ``uvms report``, as ``register`` adds it to ``uvms.cli.app``."""
    application = typer.Typer(add_completion=False, pretty_exceptions_enable=False)

    @application.callback()
    def _main() -> None:
        """Keep ``report`` a subcommand."""

    register(application)
    return application


def test_cli_writes_the_page_and_prints_its_path(
    results: Path, tmp_path: Path, report_app: typer.Typer
) -> None:
    out = tmp_path / "results" / "compare"
    shutil.copytree(results / "compare", out)
    shutil.copytree(results / "sweep", out.parent / "sweep")
    result = runner.invoke(report_app, ["report", str(out)])
    assert result.exit_code == 0, result.output
    assert result.stdout == f"{out / REPORT_NAME}\n"
    assert result.stderr == ""  # no sweep looked for, none included, every figure checked
    assert 'id="sweep"' not in (out / REPORT_NAME).read_text(encoding="utf-8")
    result = runner.invoke(report_app, ["report", str(out), "--no-sweep"])
    assert result.exit_code == 0, result.output
    assert 'id="sweep"' not in (out / REPORT_NAME).read_text(encoding="utf-8")
    target = tmp_path / "r.html"
    args = ["report", str(out), "--sweep", str(results / "sweep"), "--output", str(target), "--quiet"]
    result = runner.invoke(report_app, args)
    assert result.exit_code == 0, result.output
    assert result.stdout == f"{target}\n"
    assert result.stderr == ""
    assert "sweep-summary" in target.read_text(encoding="utf-8")


def test_cli_refuses_a_sweep_and_no_sweep_together(results: Path, report_app: typer.Typer) -> None:
    args = ["report", str(results / "compare"), "--sweep", str(results / "sweep"), "--no-sweep"]
    result = runner.invoke(report_app, args)
    assert result.exit_code == 2
    said = " ".join(result.stderr.replace("│", " ").split())  # the usage error's box, unwrapped
    assert "--no-sweep contradict each other; give one" in said
    assert result.stdout == ""


def test_cli_warns_of_a_figure_left_out(results: Path, tmp_path: Path, report_app: typer.Typer) -> None:
    out = tmp_path / "c"
    shutil.copytree(results / "compare", out)
    shutil.copy(results / "sweep" / "fig5.png", out / "fig4.png")  # a figure of other runs
    result = runner.invoke(report_app, ["report", str(out)])
    assert result.exit_code == 0, result.output
    (line,) = result.stderr.splitlines()
    assert line.startswith("warning: fig4.png is left out: it was drawn from run set sha256:")


def test_cli_error_is_one_line_and_exit_1(tmp_path: Path, report_app: typer.Typer) -> None:
    deep = tmp_path / ("a-rather-long-folder-name-" * 4) / "empty"
    deep.mkdir(parents=True)
    result = runner.invoke(report_app, ["report", str(deep)])
    assert result.exit_code == 1
    assert result.stdout == ""
    assert result.stderr.count("\n") == 1
    assert result.stderr.startswith("error: ")
    assert f"run `uvms compare --out {deep}` first" in result.stderr
    assert "Traceback" not in result.output


# --- a real browser -----------------------------------------------------------------------------


def _chromium() -> str | None:
    for name in (os.environ.get("CHROMIUM"), "chromium", "chromium-browser"):
        if name and (found := shutil.which(name)):
            return found
    return None


CHROMIUM = _chromium()
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--enable-logging=stderr",
    "--v=0",
    "--window-size=1280,2000",
)


def _browse(profile: Path, *args: str) -> subprocess.CompletedProcess[str]:
    assert CHROMIUM is not None
    command = [CHROMIUM, *CHROMIUM_FLAGS, f"--user-data-dir={profile}", *args]
    done = subprocess.run(command, capture_output=True, text=True, timeout=180, check=False)
    assert done.returncode == 0, done.stderr[-2000:]
    console = [line for line in done.stderr.splitlines() if ":CONSOLE" in line or "Uncaught" in line]
    assert console == [], "the page logged to the console"  # it has no script: any message is a fault
    return done


@pytest.mark.slow
@pytest.mark.skipif(
    CHROMIUM is None, reason="no chromium on PATH: `apt-get install chromium` (make test does)"
)
def test_chromium_renders_the_report(results: Path, tmp_path: Path) -> None:
    report = write_report(results / "compare", results / "sweep", path=tmp_path / REPORT_NAME)
    shot = tmp_path / "report.png"
    _browse(tmp_path / "profile-shot", f"--screenshot={shot}", report.as_uri())
    dom = _browse(tmp_path / "profile-dom", "--dump-dom", report.as_uri()).stdout
    rendered = parse(dom)
    assert rendered.tables["table1"] == parse(report.read_text(encoding="utf-8")).tables["table1"]
    assert len(cells(rendered.tables["table1"], "ratio_rms")) == 6
    assert len(rendered.images) == 4
    image = matplotlib.image.imread(shot)
    assert image.shape[:2] == (2000, 1280)
    grey = image[..., :3].mean(axis=2)
    assert grey.var() > 1e-3  # not a blank page
    assert (grey < 0.5).mean() > 0.005  # dark text and lines
    # the figures were decoded and drawn: NTSMC's reddish purple (#CC79A7, used nowhere else on the
    # page) shows in Fig. 3
    violet = (np.abs(image[..., :3] - np.array([0xCC, 0x79, 0xA7]) / 255) < 0.08).all(axis=2)
    assert violet.sum() > 200
    assert np.isfinite(image).all()


def test_a_tuning_study_adds_its_fair_table_and_pareto_figure(results: Path, tmp_path: Path) -> None:
    study = tmp_path / "tune"
    invoke("tune", "--labels", "csmc,nftsmc+do", "--trials", "2", "--train-seeds", "1", "--test-seeds", "1",
           "--duration", "0.2", "--out", str(study), "-q")  # fmt: skip
    stored = json.loads((study / "tune.json").read_text())
    text = build_report(results / "compare", tune_dir=study)
    found = parse(text)
    assert not found.errors
    assert "tune" in found.ids
    assert "pareto" in found.ids
    rows = found.tables["tune-table"][1:]
    assert [(r[0].text, r[1].text) for r in rows] == [
        ("csmc", "tuned"), ("csmc", "default"), ("nftsmc+do", "tuned"), ("nftsmc+do", "default")
    ]  # fmt: skip
    shown = [float(c.attrs["data-value"]) for c in cells(found.tables["tune-table"], "test_rms")]
    expected = [
        r[k]["test_rms"] if k else r["test_rms"] for r in stored["labels"].values() for k in ("", "default")
    ]
    assert shown == expected
    assert "tune" not in parse(build_report(results / "compare")).ids  # only when given
    # a figure drawn from another study is left out, with a note
    group = json.loads((study / "tune.json.sha256").read_text())[
        "group"
    ]  # of this study: edited, not foreign
    write_json_checked(study / "tune.json", {**stored, "labels": {"csmc": stored["labels"]["csmc"]}}, group)
    assert any("pareto.png is left out" in note for note in left_out(results / "compare", tune_dir=study))


def test_a_study_tuned_on_another_machine_is_refused(results: Path, tmp_path: Path) -> None:
    folder = tmp_path / "general"
    folder.mkdir()
    plant = {"kind": "general", "model": "bluerov2-heavy-alpha", "task_dim": 3}
    write_json_checked(
        folder / "tune.json", {"labels": {}, "budget": {}, "seed": 0, "versions": {}, "plant": plant}
    )
    with pytest.raises(
        ValueError,
        match=r"tuned on bluerov2-heavy-alpha \(general, task_dim 3\), but this run is on paper-planar",
    ):
        build_report(results / "compare", tune_dir=folder)


def test_a_current_given_as_a_velocity_hides_only_what_it_replaces() -> None:
    from uvms.report.page import in_effect
    from uvms.scenario import paper, spatial

    general = paper().to_dict()
    shown = in_effect(general)
    assert set(general) - set(shown) == {"current_speed", "current_direction", "current_elevation"}
    # a current from its speed and direction (the spatial scenario's) shows them all
    assert in_effect(spatial().to_dict()) == spatial().to_dict()
