"""``--out`` is checked before any work: not a file, writable, and free of earlier results unless --force."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from uvms.cli import app
from uvms.cli._output import Output

runner = CliRunner()
RUN = ["simulate", "--controller", "csmc", "--observer", "none", "--duration", "0.5", "--quiet"]


def test_a_folder_with_results_is_refused_and_left_untouched(tmp_path: Path) -> None:
    (tmp_path / "table1.json").write_text("{}")
    (tmp_path / "csmc").mkdir()
    (tmp_path / "csmc" / "run.json").write_text("{}")
    result = runner.invoke(app, [*RUN, "--out", str(tmp_path)])
    assert result.exit_code == 1
    assert "already holds results (table1.json, csmc/run.json)" in result.output
    assert "--force" in result.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["csmc", "table1.json"]


def test_force_replaces_the_old_results_whole(tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "run.json").write_text('{"seed": 99}')
    (out / "stale-figure.png").write_text("old")
    result = runner.invoke(app, [*RUN, "--seed", "3", "--out", str(out), "--force"])
    assert result.exit_code == 0, result.output
    assert json.loads((out / "run.json").read_text())["seed"] == 3
    assert not (out / "stale-figure.png").exists()  # nothing of the old run is mixed in
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no staging folder left behind


@pytest.mark.parametrize("command", [RUN, ["compare", "--duration", "0.5", "--quiet"]])
def test_an_out_under_a_file_is_refused_before_computing(tmp_path: Path, command: list[str]) -> None:
    (tmp_path / "file").write_text("x")
    result = runner.invoke(app, [*command, "--out", str(tmp_path / "file" / "run")])
    assert result.exit_code == 1
    assert "cannot write there" in result.output
    assert "Traceback" not in result.output


def test_force_on_a_path_that_is_a_file_is_refused(tmp_path: Path) -> None:
    (tmp_path / "file").write_text("x")
    result = runner.invoke(app, [*RUN, "--out", str(tmp_path / "file"), "--force"])
    assert result.exit_code == 1
    assert "exists and is not a directory" in result.output
    assert (tmp_path / "file").read_text() == "x"


def test_a_folder_made_for_a_run_that_failed_before_writing_is_removed(tmp_path: Path) -> None:
    seen: list[bool] = []

    def fails_after_writing() -> None:
        with Output(tmp_path / "new") as output:
            seen.append(output.folder == tmp_path / "new")
            seen.append((tmp_path / "new" / ".uvms.lock").exists())  # locked while it works
            (tmp_path / "new" / "run.parquet").write_bytes(b"half")
            raise RuntimeError("the run failed")

    with pytest.raises(RuntimeError, match="the run failed"):
        fails_after_writing()
    assert seen == [True, True]
    assert not (tmp_path / "new").exists()
