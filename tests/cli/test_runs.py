"""``uvms simulate`` and ``uvms compare`` through typer's runner."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from uvms.cli import app

runner = CliRunner()


def test_simulate_json_prints_only_json() -> None:
    result = runner.invoke(app, ["simulate", "--duration", "2", "--json", "--noise", "off"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["label"] == "nftsmc+do"
    assert data["metrics"]["completed"] is True
    assert data["metrics"]["rms_x"] < 1e-3


def test_simulate_writes_a_self_describing_run(tmp_path: Path) -> None:
    out = tmp_path / "run"
    result = runner.invoke(
        app, ["simulate", "--controller", "csmc", "--observer", "none", "--duration", "3", "--out", str(out)]
    )
    assert result.exit_code == 0, result.output
    frame = pd.read_parquet(out / "run.parquet")
    assert {"t", "mu_x", "e_x", "tau_cmd_x", "V"} <= set(frame.columns)
    assert len(frame) == 300
    info = json.loads((out / "run.json").read_text())
    assert info["label"] == "csmc"
    assert info["seed"] == 0
    assert info["metrics"]["rms_x"] > 0
    for name in ("fig3.png", "fig3.svg", "fig4.png", "fig4.svg"):
        assert (out / name).stat().st_size > 1000


def test_compare_json_has_table_1_rows_under_their_names() -> None:
    result = runner.invoke(app, ["compare", "--duration", "3", "--json"])
    assert result.exit_code == 0, result.output
    rows = json.loads(result.stdout)["rows"]
    assert [r["label"] for r in rows] == ["csmc", "ntsmc", "nftsmc+do"]
    assert [(r["controller"], r["observer"]) for r in rows] == [
        ("csmc", "none"),
        ("ntsmc", "none"),
        ("nftsmc", "do"),
    ]
    for r in rows:
        for key in ("rms_x", "rms_y", "l2_x", "l2_y"):
            assert r[key] > 0
        assert r["l2_x"] / r["rms_x"] == pytest.approx(3**0.5)
    assert rows[0]["paper_rms_x"] == 0.0321


def test_compare_prints_table_1_and_writes_figures(tmp_path: Path) -> None:
    result = runner.invoke(
        app, ["compare", "--duration", "3", "--labels", "csmc,nftsmc+do", "--out", str(tmp_path)]
    )
    assert result.exit_code == 0, result.output
    assert "Table 1" in result.stdout
    assert "0.0321" in result.stdout  # the paper's CSMC x RMS beside ours
    assert (tmp_path / "table1.json").exists()
    assert (tmp_path / "nftsmc_do" / "run.parquet").exists()
    assert (tmp_path / "fig4.svg").exists()


@pytest.mark.parametrize(
    ("args", "code", "message"),
    [
        (["simulate", "--controller", "lqr"], 2, "unknown controller 'lqr'; known: csmc, ntsmc, nftsmc"),
        (["simulate", "--observer", "ekf"], 2, "unknown observer 'ekf'; known: none, do, eso"),
        (["compare", "--labels", "csmc,lqr"], 2, "unknown controller 'lqr'"),
        (["simulate", "--noise", "loud"], 2, "--noise"),
        (["simulate", "--dt", "0"], 1, "--dt = 0.0"),
        (["simulate", "--dt", "1e-3", "--control-period", "1.5e-3"], 1, "must be a whole multiple of dt"),
        (["simulate", "--uncertainty", "1.2"], 1, "uncertainty"),
        (["compare", "--duration", "-5"], 1, "--duration"),
        (["simulate", "--seed", "-1"], 2, "--seed"),
    ],
)
def test_bad_options_get_one_line_and_the_right_exit_code(args: list[str], code: int, message: str) -> None:
    result = runner.invoke(app, args)
    assert result.exit_code == code, result.output
    assert message in " ".join(result.output.replace("│", " ").split())
    assert "Traceback" not in result.output


def test_diverging_run_writes_the_partial_result_and_says_so(tmp_path: Path) -> None:
    out = tmp_path / "blowup"
    args = [
        "simulate",
        "--controller",
        "csmc",
        "--observer",
        "none",
        "--dt",
        "0.2",
        "--control-period",
        "0.2",
    ]
    result = runner.invoke(app, [*args, "--duration", "50", "--out", str(out)])
    assert result.exit_code == 1
    text = " ".join(result.output.split())
    assert "diverged at t =" in text
    assert f"written to {out}" in text
    assert "Traceback" not in result.output
    info = json.loads((out / "run.json").read_text())
    assert info["completed"] is False
    assert 0 < info["t_end"] < 50
    assert len(pd.read_parquet(out / "run.parquet")) > 0


def test_the_papers_gamma_warns_once_on_stderr() -> None:
    result = runner.invoke(app, ["simulate", "--duration", "1", "--json"])
    assert result.exit_code == 0
    assert result.output.count("warning:") == 1
    assert "gamma = 1.4 <= p/q" in result.output
    json.loads(result.stdout)  # the warning did not reach standard output


def test_a_ctrl_c_after_the_runs_keeps_them_and_says_so(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Issue 25: a Ctrl-C while the figures are drawn is not "nothing was computed": runs and table stay."""
    import uvms.cli.runs as runs_module
    from uvms.io import load_comparison

    def interrupted(self: object, comparison: object) -> list[str]:
        raise KeyboardInterrupt

    monkeypatch.setattr(runs_module.Runs, "save", interrupted)
    out = tmp_path / "c"
    args = ["compare", "--duration", "0.5", "--labels", "csmc,ntsmc", "--out", str(out), "-q"]
    result = runner.invoke(app, args)
    assert result.exit_code == 130, result.output
    text = " ".join(result.stderr.split())
    assert "nothing was computed" not in text
    assert text.startswith(f"error: interrupted after the runs finished; they are written to {out}"), text
    record = load_comparison(out)  # each run's folder and the table of both, checksums and all
    assert [r["label"] for r in record.rows] == ["csmc", "ntsmc"]
    assert set(record.runs) == {"csmc", "ntsmc"}


def test_each_run_is_written_as_it_finishes(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Issue 25: a Ctrl-C in the second run finds the first one's folder written, and its table."""
    import uvms.simulation.general as spatial_module
    from uvms.io import load_comparison

    original = spatial_module.run_general
    ran: list[object] = []

    def second_interrupted(spec: object) -> object:
        if ran:
            raise KeyboardInterrupt
        ran.append(spec)
        return original(spec)

    monkeypatch.setattr(spatial_module, "run_general", second_interrupted)
    out = tmp_path / "c"
    args = ["compare", "--duration", "0.5", "--labels", "csmc,ntsmc", "--out", str(out), "-q"]
    result = runner.invoke(app, args)
    assert result.exit_code == 130, result.output
    assert f"the runs up to then are written to {out}" in " ".join(result.stderr.split())
    record = load_comparison(out)
    assert [r["label"] for r in record.rows] == ["csmc"]
    assert set(record.runs) == {"csmc"}
    assert not (out / "ntsmc").exists()
