"""The issue's "Bad input" list where the other tests do not reach it: one line naming it, exit code 1."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from uvms.cli import app
from uvms.sweeps.store import FORMAT

runner = CliRunner()
SWEEP = ["sweep", "--uncertainty", "0.2", "--seeds", "2", "--labels", "csmc", "--duration", "2", "--quiet"]


def test_plotting_a_store_of_a_newer_format_is_one_line(tmp_path: Path) -> None:
    out = tmp_path / "s"
    assert runner.invoke(app, [*SWEEP, "--out", str(out)]).exit_code == 0
    meta = json.loads((out / "sweep.json").read_text())
    meta["format"] = 99
    (out / "sweep.json").write_text(json.dumps(meta))
    before = sorted(p.name for p in out.iterdir())
    result = runner.invoke(app, ["plot", str(out)])
    assert result.exit_code == 1, result.output
    assert "Traceback" not in result.output
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert lines == [
        f"error: {out / 'sweep.json'} is a store of format 99, from a newer uvms (this one reads format "
        f"{FORMAT}); use that version"
    ]
    assert sorted(p.name for p in out.iterdir()) == before  # no figure drawn from it
