"""Tables fit 80 columns (a pipe's width, a CI log's): numbers and labels are never cut."""

from __future__ import annotations

import io
import json

from rich.console import Console
from rich.markup import escape
from rich.table import Table
from typer.testing import CliRunner

from uvms.cli import app
from uvms.cli._common import show_table

ARGS = ["compare", "--duration", "1", "--quiet", "--noise", "off"]


def test_table1_at_80_columns_shows_every_number_and_label_whole() -> None:
    runner = CliRunner()
    shown = runner.invoke(app, ARGS, env={"COLUMNS": "80"})
    assert shown.exit_code == 0, shown.output
    assert "…" not in shown.stdout
    assert max(len(line) for line in shown.stdout.splitlines()) <= 80
    rows = json.loads(runner.invoke(app, [*ARGS, "--json"]).stdout)["rows"]
    for row in rows:
        assert row["label"] in shown.stdout
        for key in ("rms_x", "rms_y", "l2_x", "l2_y", "max_x", "max_y", "paper_rms_x", "paper_rms_y"):
            assert f"{row[key]:.3g}" in shown.stdout, key
        for key in ("control_energy", "peak_tau", "hf_share", "chattering", "iae_x", "iae_y"):
            assert f"{row[key]:.3g}" in shown.stdout, key  # the effort table


def test_a_table_too_wide_for_the_terminal_is_stacked_not_cut() -> None:
    table = Table(title="wide")
    for name in ("label", *(f"column number {i} [unit]" for i in range(8))):
        table.add_column(escape(name), no_wrap=True)
    table.add_row("nftsmc+do", *(f"{1.234567e-5 * (i + 1):.6g}" for i in range(8)))
    table.add_row("", *(f"{7.654321 * (i + 1):.6g}" for i in range(8)))
    buffer = io.StringIO()
    show_table(table, Console(file=buffer, width=80))
    text = buffer.getvalue()
    assert "…" not in text
    lines = text.splitlines()
    assert lines[0] == "wide"
    assert lines[1].startswith("label = nftsmc+do, column number 0 [unit] = 1.23457e-05")
    assert lines[2].startswith("label = nftsmc+do, column number 0 [unit] = 7.65432")  # the blank repeats
    assert "column number 7 [unit] = 61.2346" in lines[2]


def test_a_table_that_fits_is_printed_as_a_table() -> None:
    table = Table(title="narrow")
    table.add_column("metric")
    table.add_column("value")
    table.add_row("rms_x", "2.73e-05")
    buffer = io.StringIO()
    show_table(table, Console(file=buffer, width=80))
    assert "┃ metric" in buffer.getvalue()
