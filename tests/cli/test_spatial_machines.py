"""Every machine on the command line: a spatial scenario file names the machine, simulate runs it."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from uvms.cli import app

runner = CliRunner()


@pytest.mark.parametrize(
    ("model", "base", "actuation"),
    [("alpha5-fixed", "fixed", "direct"), ("paper-planar", "planar", "direct")],
)
def test_simulate_runs_a_fixed_or_planar_machine_from_its_file(
    model: str, base: str, actuation: str, tmp_path: Path
) -> None:
    file = tmp_path / "m.toml"
    made = runner.invoke(app, ["scenario", "new", str(file), "--spatial", "--model", model])
    assert made.exit_code == 0, made.output
    text = file.read_text(encoding="utf-8")
    assert f'actuation = "{actuation}"' in text  # the machine's default, written out
    out = tmp_path / "run"
    args = ["simulate", "--scenario", str(file), "--controller", "csmc", "--observer", "none"]
    result = runner.invoke(app, [*args, "--duration", "1", "--out", str(out), "--json", "-q"])
    assert result.exit_code == 0, result.output
    row = json.loads(result.stdout)["metrics"]
    assert row["completed"] is True
    assert "max_roll_pitch_deg" not in row  # no roll or pitch off a free base
    assert "thrust_energy" not in row  # nor thrust without thrusters
    assert {"run.json", "run.parquet", "view.html"} <= {p.name for p in out.iterdir()}
    meta = json.loads((out / "run.json").read_text(encoding="utf-8"))
    assert json.dumps(meta).count(f'"actuation": "{actuation}"') == 1


def test_a_file_that_asks_a_fixed_base_to_move_is_refused_in_one_line(tmp_path: Path) -> None:
    file = tmp_path / "m.toml"
    assert runner.invoke(app, ["scenario", "new", str(file), "--spatial"]).exit_code == 0
    text = file.read_text(encoding="utf-8").replace(
        'model = "bluerov2-heavy-alpha"', 'model = "alpha5-fixed"'
    )
    file.write_text(text.replace('actuation = "thrusters"', 'actuation = "direct"'), encoding="utf-8")
    result = runner.invoke(app, ["simulate", "--scenario", str(file), "--duration", "1"])
    assert result.exit_code == 1
    assert "disturbance = [4.0, 2.0, -1.0, 0.2, 0.2, 0.3]: must be 0 on every row: a fixed base" in " ".join(
        result.output.split()
    )
    assert "Traceback" not in result.output
