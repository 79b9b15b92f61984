"""Tables fit 80 columns (a pipe's width, a CI log's), or stack: no line is wider than the terminal.

Every command that prints a table runs here at ``COLUMNS=80`` and ``COLUMNS=60`` (short runs, one
seed or two), and every line it writes, to standard output and to standard error, is measured. At
80 columns every table shows as a table; narrower, a table that does not fit is stacked into one
``header: value`` line per field, and no number is cut (``…``).
"""

from __future__ import annotations

import io
import json
import re
from pathlib import Path

import pytest
from rich.cells import cell_len
from rich.console import Console
from rich.table import Table
from typer.testing import CliRunner

from uvms.cli import app
from uvms.cli._common import metric_cell, new_table, show_table
from uvms.cli.sweep import _band

ARGS = ["compare", "--duration", "1", "--quiet", "--noise", "off"]

STACKED = re.compile(r"^  [^ ][^:]*: ")
"""A stacked table's field line (``  RMS [m]: 2.7e-05``)."""

runner = CliRunner()


def _widths(text: str) -> list[int]:
    return [cell_len(line) for line in text.splitlines()]


def test_table1_at_80_columns_shows_every_number_and_label_whole() -> None:
    shown = runner.invoke(app, ARGS, env={"COLUMNS": "80"})
    assert shown.exit_code == 0, shown.output
    assert "…" not in shown.stdout
    assert max(_widths(shown.stdout)) <= 80
    assert not any(STACKED.match(line) for line in shown.stdout.splitlines())  # tables, not stacked
    rows = json.loads(runner.invoke(app, [*ARGS, "--json"]).stdout)["rows"]
    narrow = runner.invoke(app, ARGS, env={"COLUMNS": "60"}).stdout
    for text in (shown.stdout, narrow):
        for row in rows:
            assert row["label"] in text
            for key in ("rms_x", "rms_y", "l2_x", "l2_y", "max_x", "max_y", "paper_rms_x", "paper_rms_y"):
                assert metric_cell(row[key]) in text, key
            for key in ("control_energy", "peak_tau", "hf_share", "chattering", "iae_x", "iae_y"):
                assert metric_cell(row[key]) in text, key  # the effort table
    assert "…" not in narrow
    assert any(STACKED.match(line) for line in narrow.splitlines())  # Table 1 does not fit 60: stacked


def test_a_metric_cell_has_three_significant_digits_and_no_exponent_below_1e5() -> None:
    assert metric_cell(19534.0) == "19500"  # the chattering per second of a paper run
    assert metric_cell(1460.2) == "1460"
    assert metric_cell(123456.0) == "1.23e+05"
    assert metric_cell(0.000123456) == "0.000123"
    assert metric_cell(float("nan")) == "-"


def test_a_table_too_wide_for_the_terminal_is_stacked_one_field_a_line() -> None:
    table = Table(title="wide")
    for name in ("label", *(f"column number {i} [unit]" for i in range(8))):
        table.add_column(name.replace("[", r"\["))
    table.add_row("nftsmc+do", *(f"{1.234567e-5 * (i + 1):.6g}" for i in range(8)))
    table.add_row("", *(f"{7.654321 * (i + 1):.6g}" for i in range(8)))
    buffer = io.StringIO()
    show_table(table, Console(file=buffer, width=80))
    lines = buffer.getvalue().splitlines()
    assert lines[0] == "wide"
    assert lines[1] == "label: nftsmc+do"
    assert lines[2] == "  column number 0 [unit]: 1.23457e-05"
    assert lines[10] == "label: nftsmc+do"  # the blank first cell repeats the one above
    assert lines[18] == "  column number 7 [unit]: 61.2346"
    assert len(lines) == 1 + 2 * 9


def test_a_table_that_fits_is_printed_as_a_table() -> None:
    table = new_table("narrow [m]")
    table.add_column("metric")
    table.add_column("value")
    table.add_row("rms_x", "2.73e-05")
    buffer = io.StringIO()
    show_table(table, Console(file=buffer, width=80))
    text = buffer.getvalue()
    assert text.splitlines()[0].rstrip() == "narrow [m]"  # a title's unit is not read as markup
    assert "metric" in text
    assert "rms_x" in text
    assert not any(STACKED.match(line) for line in text.splitlines())


def test_free_text_folds_inside_the_table_and_a_stacked_field_folds_to_the_width() -> None:
    words = "a description of a model, long enough to need three lines of any terminal " * 2
    table = new_table("models")
    table.add_column("name")
    table.add_column("nq")
    table.add_column("description", overflow="fold")
    table.add_row("bluerov2-heavy-alpha", "11", words)
    for width, stacked in ((80, False), (20, True)):
        buffer = io.StringIO()
        show_table(table, Console(file=buffer, width=width))
        text = buffer.getvalue()
        assert max(_widths(text)) <= width
        assert " ".join(text.split()).count("three lines of any terminal") == 2
        assert any(STACKED.match(line) for line in text.splitlines()) is stacked


def test_a_number_that_would_be_cut_stacks_the_table_instead() -> None:
    table = new_table("t")
    for i in range(6):
        table.add_column(f"c{i}")
    table.add_row(*(f"{1.2345678e-5 * (i + 1):.8g}" for i in range(6)))  # 6 x 14 wide: 94 > 80
    buffer = io.StringIO()
    show_table(table, Console(file=buffer, width=80))
    text = buffer.getvalue()
    assert "…" not in text
    assert "  c5: 7.4074068e-05" in text.splitlines()


@pytest.mark.parametrize(
    ("median", "low", "high", "shown"),
    [
        (260.4, 206.1, 313.2, "260 (206-313)"),  # fixed point, not 2.1e+02
        (11.52, 6.71, 16.2, "11.5 (6.7-16)"),
        (11.31, 11.02, 11.48, "11.3 (11.0-11.5)"),  # 2 digits would print (11-11)
        (4.3215, 4.3201, 4.3229, "4.322 (4.320-4.323)"),  # as many as it takes to tell them apart
        (5.0, 5.0, 5.0, "5.00 (5.0-5.0)"),  # equal values may print alike
    ],
)
def test_a_sweep_band_keeps_the_digits_that_tell_its_ends_apart(
    median: float, low: float, high: float, shown: str
) -> None:
    row = {"completed": 2, "x_median": median, "x_p05": low, "x_p95": high}
    assert _band(row, "x") == shown


@pytest.fixture(scope="module")
def outputs(tmp_path_factory: pytest.TempPathFactory) -> dict[tuple[str, int], tuple[int, str, str]]:
    """Every table command at 80 and 60 columns: its exit code, standard output and error."""
    tmp = tmp_path_factory.mktemp("tables")
    found = {}
    for columns in (80, 60):
        sweep, tune, bench = (tmp / f"{name}-{columns}" for name in ("sweep", "tune", "bench"))
        cases = {
            name: text.split()
            for name, text in {
                "release": "release --duration 1",
                "simulate": "simulate --duration 1 --noise off",
                "compare": "compare --duration 1 --noise off",
                "compare-spatial": "compare --scenario spatial --duration 0.2 --labels csmc,nftsmc+do",
                "simulate-spatial": "simulate --scenario spatial --duration 0.2 --controller ctc "
                "--observer none",
                "sweep": f"sweep --uncertainty 0.2,0.8 --seeds 2 --duration 1 --labels csmc,nftsmc+do "
                f"--out {sweep}",
                "sweep-spatial": "sweep --scenario spatial --grid current_direction=0,180 --seeds 2 "
                "--duration 0.2 --labels csmc",
                "plot": f"plot {sweep}",
                "tune": f"tune --labels csmc,nftsmc+do --trials 2 --train-seeds 1 --test-seeds 1 "
                f"--duration 1 --out {tune}",
                "benchmark": f"benchmark --quick --labels csmc --out {bench}",
                "model-list": "model list",
                "scenario-show": "scenario show",
            }.items()
        }
        for name, args in cases.items():
            result = runner.invoke(app, args, env={"COLUMNS": str(columns)})
            found[name, columns] = (result.exit_code, result.stdout, result.stderr)
    return found


TABLES = {
    "release": 1,
    "simulate": 3,
    "compare": 2,
    "compare-spatial": 3,  # tracking per axis, the machine's (thrust, attitude), effort
    "simulate-spatial": 4,  # and the measured error, times and observer, as the planar simulate
    "sweep": 1,
    "sweep-spatial": 1,
    "tune": 3,
    "benchmark": 1,
    "model-list": 1,
}
"""The tables each command prints (each with one rule ``───`` under its header)."""


@pytest.mark.parametrize(
    ("name", "columns"),
    [
        *((name, columns) for name in [*TABLES, "plot"] for columns in (80, 60)),
        ("scenario-show", 80),  # a file (TOML): at 60 its float arrays are 64 wide, and stay whole
    ],
)
def test_every_line_of_every_command_fits_the_terminal(
    outputs: dict[tuple[str, int], tuple[int, str, str]], name: str, columns: int
) -> None:
    code, out, err = outputs[name, columns]
    assert code == 0, err
    assert out.strip(), "printed nothing"
    for stream, text in (("stdout", out), ("stderr", err)):
        paths = [line for line in text.splitlines() if Path(line).is_file()]  # whole, for scripts
        wide = [line for line in text.splitlines() if cell_len(line) > columns and line not in paths]
        assert not wide, f"{stream}: {len(wide)} lines wider than {columns}: {wide[0]!r}"
    assert "…" not in out
    if columns == 80 and name in TABLES:  # at 80, every table shows as a table
        assert not [line for line in out.splitlines() if STACKED.match(line)], out
        assert sum(line.startswith("───") for line in out.splitlines()) == TABLES[name], out


def test_every_table_title_names_the_model(outputs: dict[tuple[str, int], tuple[int, str, str]]) -> None:
    for name, tables in TABLES.items():
        _, out, _ = outputs[name, 80]
        model = (
            "uvms.models"
            if name == "model-list"
            else "bluerov2-heavy-alpha"
            if "spatial" in name
            else "paper-planar"
        )
        # between two header rules: the rows of one table, then the title and header of the next
        above = re.split(r"^─+ *$", out, flags=re.MULTILINE)[:-1]
        assert len(above) == tables, name
        for text in above:
            assert model in text, name


def test_warnings_that_do_not_change_are_said_once_in_one_line(
    outputs: dict[tuple[str, int], tuple[int, str, str]],
) -> None:
    _, _, err = outputs["compare", 80]
    gamma = [line for line in err.splitlines() if "gamma" in line]
    assert len(gamma) == 1, err
    assert gamma[0].startswith("warning: NFTSMC gamma = 1.4 <= p/q = 5/3")
    _, _, err = outputs["compare-spatial", 80]
    speed = [line for line in err.splitlines() if "rated speed" in line]
    assert speed == [speed[0]], err  # one summary line for both runs, not one a label
    assert re.fullmatch(
        r"warning: a joint above its rated speed in 2 of 2 runs, up to [\d.]+x \(\S+\)", speed[0]
    )


def test_simulate_prints_its_metrics_with_units_grouped_as_compare_does(
    outputs: dict[tuple[str, int], tuple[int, str, str]],
) -> None:
    _, out, _ = outputs["simulate", 80]
    for header in (
        "RMS [m]",
        "L2 [m·√s]",
        "energy [N²s]",
        "peak ‖τ‖ [N]",
        "RMS measured [m]",
        "settling [s]",
    ):
        assert header in out, header
    assert "rms_meas_x" not in out  # names with units, not the keys of run.json
    metrics = json.loads(
        runner.invoke(app, ["simulate", "--duration", "1", "--noise", "off", "--json"]).stdout
    )
    for key in ("rms_x", "control_energy", "rms_meas_y", "observer_rms_x", "chattering"):
        assert metric_cell(metrics["metrics"][key]) in out, key
