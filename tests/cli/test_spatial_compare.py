"""``uvms compare --scenario spatial`` through typer's runner, and the rows both comparisons share."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pandas as pd
from PIL import Image
from typer.testing import CliRunner

from uvms.cli import app

runner = CliRunner()
SHORT = ["--duration", "0.5", "--labels", "csmc,nftsmc+do"]


def test_spatial_compare_json_rows_carry_the_issue_keys() -> None:
    result = runner.invoke(app, ["compare", "--scenario", "spatial", *SHORT, "--json", "-q"])
    assert result.exit_code == 0, result.output
    rows = json.loads(result.stdout)["rows"]
    assert [r["label"] for r in rows] == ["csmc", "nftsmc+do"]
    for r in rows:
        assert r["completed"] is True
        assert r["thrust_energy"] > 0.0
        assert 0.0 <= r["max_roll_pitch_deg"] < 5.0
        # the RMS of the norm is the root of the per-axis mean squares, accumulated apart
        axes = [r["rms_x"], r["rms_y"], r["rms_z"]]
        assert math.isclose(r["rms"], math.sqrt(sum(a * a for a in axes)), rel_tol=1e-9)
    assert rows[0]["rms"] != rows[1]["rms"]


def test_spatial_compare_writes_runs_views_and_table(tmp_path: Path) -> None:
    out = tmp_path / "spatial"
    result = runner.invoke(app, ["compare", "--scenario", "spatial", *SHORT, "--out", str(out), "-q"])
    assert result.exit_code == 0, result.output
    table = json.loads((out / "spatial.json").read_text())
    assert [r["label"] for r in table["rows"]] == ["csmc", "nftsmc+do"]
    assert table["scenario"]["model"] == "bluerov2-heavy-alpha"
    assert (out / "spatial.png").stat().st_size > 0
    for folder in ("csmc", "nftsmc_do"):
        log = pd.read_parquet(out / folder / "run.parquet")
        info = json.loads((out / folder / "run.json").read_text())
        assert info["kind"] == "spatial"
        assert info["metrics"]["rms"] == table["rows"][0 if folder == "csmc" else 1]["rms"]
        assert log["t"].iloc[-1] <= 0.5
        assert {"q_3", "mu_z", "thrust_7", "tau_ach_9", "roll"} <= set(log.columns)
        # the logged attitude quaternion stays unit
        quat = log[["q_3", "q_4", "q_5", "q_6"]].to_numpy()
        assert abs((quat**2).sum(axis=1) - 1.0).max() < 1e-9
        page = (out / folder / "view.html").read_text()
        assert "http://" not in page
        assert "https://" not in page
    gif = tmp_path / "sp.gif"
    shown = runner.invoke(
        app, ["animate", str(out / "nftsmc_do"), "-o", str(gif), "--fps", "4", "--speed", "1", "-q"]
    )
    assert shown.exit_code == 0, shown.output
    with Image.open(gif) as image:
        assert image.n_frames >= 2
    broken = runner.invoke(app, ["animate", str(tmp_path), "-q"])  # no run here
    assert broken.exit_code == 1


def test_spatial_compare_refuses_the_planar_noise_preset_in_one_line() -> None:
    result = runner.invoke(app, ["compare", "--scenario", "spatial", "--noise", "paper", "-q"])
    assert result.exit_code == 1
    assert result.output.count("\n") == 1
    assert "--noise" in result.output
    assert "zero-mean" in result.output


def test_simulate_refuses_the_spatial_scenario_in_one_line() -> None:
    result = runner.invoke(app, ["simulate", "--scenario", "spatial", "--duration", "1", "-q"])
    assert result.exit_code == 1
    assert "uvms compare" in result.output


def test_paper_by_name_is_the_default_scenario() -> None:
    args = ["compare", "--duration", "1", "--labels", "csmc", "--json", "-q"]
    plain = runner.invoke(app, args)
    named = runner.invoke(app, [*args, "--scenario", "paper"])
    assert plain.exit_code == 0, plain.output
    assert named.exit_code == 0, named.output
    assert json.loads(plain.stdout) == json.loads(named.stdout)
    row = json.loads(plain.stdout)["rows"][0]
    assert row["completed"] is True
    assert math.isclose(row["rms"], math.hypot(row["rms_x"], row["rms_y"]), rel_tol=1e-15)
