"""``--debug`` (or ``UVMS_DEBUG=1``) shows the traceback behind a one-line error; without it, one line."""

from __future__ import annotations

import logging
import os
from collections.abc import Iterator
from pathlib import Path

import pytest
from typer.testing import CliRunner

from tests.faults.framework import flip
from uvms.cli import app
from uvms.cli._common import DEBUG

runner = CliRunner()
SWEEP = ["sweep", "--uncertainty", "0.2", "--seeds", "2", "--labels", "csmc", "--duration", "1", "--quiet"]


@pytest.fixture
def damaged(tmp_path: Path) -> Iterator[Path]:
    out = tmp_path / "s"
    assert runner.invoke(app, [*SWEEP, "--out", str(out)]).exit_code == 0
    flip(out / "runs.parquet")
    saved = os.environ.pop(DEBUG, None)
    level = logging.root.manager.disable
    yield out
    os.environ.pop(DEBUG, None)
    if saved is not None:
        os.environ[DEBUG] = saved
    logging.disable(level)


def test_a_damaged_summary_is_one_line_and_debug_shows_why(damaged: Path) -> None:
    plain = runner.invoke(app, ["plot", str(damaged)])
    assert plain.exit_code == 1
    assert plain.output.splitlines() == [
        f"error: {damaged / 'runs.parquet'}: its content does not match its checksum (a damaged file); "
        f"`uvms sweep ... --out {damaged} --resume` rebuilds it from the chunks"
    ]
    debug = runner.invoke(app, ["--debug", "plot", str(damaged)])
    assert debug.exit_code == 1
    assert "Traceback (most recent call last)" in debug.output
    assert "StoredFileError" in debug.output  # the exception behind the line, for a bug report
    assert debug.output.rstrip().splitlines()[-1] == plain.output.rstrip()


def test_the_environment_variable_is_the_flag(damaged: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(DEBUG, "1")
    assert "Traceback" in runner.invoke(app, ["plot", str(damaged)]).output
    monkeypatch.setenv(DEBUG, "0")
    assert "Traceback" not in runner.invoke(app, ["plot", str(damaged)]).output


def test_the_libraries_log_only_critical_records_unless_debugging(damaged: Path) -> None:
    logging.disable(logging.NOTSET)
    runner.invoke(app, ["--debug", "plot", str(damaged)])
    assert logging.root.manager.disable == logging.NOTSET  # --debug: the libraries log as they do
    os.environ.pop(DEBUG, None)
    runner.invoke(app, ["plot", str(damaged)])
    assert not logging.getLogger("distributed.client").isEnabledFor(logging.ERROR)
    assert logging.getLogger("distributed.client").isEnabledFor(logging.CRITICAL)
