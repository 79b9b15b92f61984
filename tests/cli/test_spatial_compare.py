"""``uvms compare --scenario spatial`` through typer's runner, and the rows both comparisons share."""

from __future__ import annotations

import json
import math
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest
from PIL import Image
from typer.testing import CliRunner

from uvms.atomic import json_safe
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
        assert {"q_qw", "nu_r", "mu_z", "tau_cmd_u", "tau_u", "roll_deg"} <= set(log.columns)  # docs/logs.md
        assert len([c for c in log.columns if c.startswith("thrust_") and "cmd" not in c]) == 8
        # the logged attitude quaternion stays unit
        quat = log[["q_qw", "q_qx", "q_qy", "q_qz"]].to_numpy()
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


def _spatial_file(tmp_path: Path, *changes: tuple[str, str]) -> Path:
    """The spatial template, with each ``(old, new)`` line replaced."""
    path = tmp_path / f"spatial-{len(list(tmp_path.glob('spatial-*.toml')))}.toml"
    assert runner.invoke(app, ["scenario", "new", str(path), "--spatial"]).exit_code == 0
    text = path.read_text(encoding="utf-8")
    for old, new in changes:
        assert old in text, old
        text = text.replace(old, new)
    path.write_text(text, encoding="utf-8")
    return path


def _rows(args: list[str]) -> list[dict[str, object]]:
    result = runner.invoke(app, ["compare", *SHORT, "--json", "-q", *args])
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)["rows"]  # type: ignore[no-any-return]


def test_compare_on_a_spatial_file_is_the_built_in_one_with_the_files_gains(tmp_path: Path) -> None:
    template = _spatial_file(tmp_path)
    built_in = _rows(["--scenario", "spatial"])
    assert _rows(["--scenario", str(template)]) == built_in  # bit for bit
    # the file's gains reach the run: a csmc gain changes csmc's row and not the observer label's
    lam = _spatial_file(tmp_path, ("# lam = 2.0", "lam = [4.0, 2.0, 1.0]"))  # at its default: commented
    changed = _rows(["--scenario", str(lam)])
    assert changed[0]["rms"] != built_in[0]["rms"]
    assert changed[1] == built_in[1]
    gamma = _spatial_file(tmp_path, ("# Gamma = [1.0, 15.0, 25.0]", "Gamma = 40.0"))
    observed = _rows(["--scenario", str(gamma)])
    assert observed[0] == built_in[0]
    assert observed[1]["rms"] != built_in[1]["rms"]
    # the run options given on the command line override the file
    slow = _spatial_file(tmp_path, ("current_speed = 0.3", "current_speed = 0.5"))
    assert _rows(["--scenario", str(slow)]) != built_in
    off = _rows(["--scenario", str(slow), "--noise", "off", "--uncertainty", "0"])
    assert off != _rows(["--scenario", str(slow)])
    zero_noise = _spatial_file(
        tmp_path,
        ("current_speed = 0.3", "current_speed = 0.5"),
        ("uncertainty = 0.2", "uncertainty = 0.0"),
        *((f"{k} = {v}", f"{k} = 0.0") for k, v in _NOISE.items()),
    )
    assert _rows(["--scenario", str(zero_noise)]) == off


_NOISE = {
    "position": 0.01,
    "depth": 0.002,
    "roll_pitch": 0.2,
    "yaw": 0.5,
    "dvl": 0.003,
    "gyro": 0.002,
    "joint": 0.00044,
    "joint_rate": 0.01,
}


def test_simulate_runs_one_spatial_run_and_writes_a_folder_animate_reads(tmp_path: Path) -> None:
    out = tmp_path / "one"
    args = ["simulate", "--scenario", "spatial", "--controller", "nftsmc", "--duration", "0.5", "-q"]
    result = runner.invoke(app, [*args, "--json", "--out", str(out)])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["label"] == "nftsmc+do"
    (row,) = [r for r in _rows(["--scenario", "spatial"]) if r["label"] == "nftsmc+do"]
    assert data["metrics"] == row  # the compare row's keys and values, bit for bit
    info = json.loads((out / "run.json").read_text())
    assert info["kind"] == "spatial"
    assert info["metrics"]["rms"] == row["rms"]
    assert pd.read_parquet(out / "run.parquet")["t"].iloc[-1] <= 0.5
    assert "https://" not in (out / "view.html").read_text()
    gif = tmp_path / "one.gif"
    shown = runner.invoke(app, ["animate", str(out), "-o", str(gif), "--fps", "4", "--speed", "1", "-q"])
    assert shown.exit_code == 0, shown.output
    with Image.open(gif) as image:
        assert image.n_frames >= 2
    table = runner.invoke(app, args)  # without --json: the comparison's table of one row
    assert table.exit_code == 0, table.output
    assert "nftsmc+do" in table.stdout
    assert "RMS" in table.stdout


def test_simulate_on_a_spatial_file_with_its_gains(tmp_path: Path) -> None:
    path = _spatial_file(tmp_path, ("# kp = 36.0", "kp = 9.0"))
    args = ["simulate", "--controller", "ctc", "--observer", "none", "--duration", "0.5", "--json", "-q"]
    from_file = runner.invoke(app, [*args, "--scenario", str(path)])
    built_in = runner.invoke(app, [*args, "--scenario", "spatial"])
    assert from_file.exit_code == 0, from_file.output
    assert json.loads(from_file.stdout)["metrics"]["rms"] != json.loads(built_in.stdout)["metrics"]["rms"]


POSE = (("task_dim = 3", "task_dim = 6"), ("joint_disturbance = 0.05", "joint_disturbance = 0.0"))
"""The template as a pose task (without the joint disturbance, which every label but ctc loses to
within 0.5 s on the pose task, docs/spatial.md)."""


@pytest.mark.filterwarnings("ignore::uvms.controllers.GainWarning")  # the paper's γ = 1.4, run from Python
def test_compare_and_simulate_on_a_pose_file_run_the_python_pose_task(tmp_path: Path) -> None:
    from uvms.comparison import compare_spatial
    from uvms.scenario import spatial
    from uvms.simulation.general import simulate_general

    scenario = spatial(task_dim=6, joint_disturbance=0.0, duration=0.5)
    rows = _rows(["--scenario", str(_spatial_file(tmp_path, *POSE))])
    python = json.loads(
        json.dumps(json_safe(compare_spatial(scenario, ("csmc", "nftsmc+do")).rows()))
    )  # NaN: null
    assert rows == python  # bit for bit: the pose task's default gains and its scheduled observer
    assert all(r["rms_orientation_deg"] > 0.0 for r in rows)
    rate = _spatial_file(
        tmp_path,
        *POSE,
        ('# form = "diagonal"', 'form = "rate"'),
        ("# Gamma = [1.0, 15.0, 25.0]", "Gamma = 3.0"),
    )
    args = [
        "simulate",
        "--controller",
        "nftsmc",
        "--duration",
        "0.2",
        "--json",
        "-q",
        "--scenario",
        str(rate),
    ]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    alone = simulate_general(
        scenario.replace(duration=0.2), "nftsmc+do", observer_gain="rate", observer_gamma=3.0
    )
    assert json.loads(result.stdout)["metrics"]["rms"] == alone.metrics.rms
    scheduled = simulate_general(scenario.replace(duration=0.2), "nftsmc+do")
    assert alone.metrics.rms != scheduled.metrics.rms
    # Γ without its form on a pose task: exit 1, naming the missing key
    bad = _spatial_file(tmp_path, *POSE, ("# Gamma = [1.0, 15.0, 25.0]", "Gamma = 3.0"))
    result = runner.invoke(app, [*args[:-1], str(bad)])
    assert result.exit_code == 1
    assert (
        f"error: {bad}: observer.do.form is missing: give one of 'diagonal', 'rate', 'scheduled'"
        in result.stderr
    )


def test_a_diverging_spatial_run_keeps_what_was_computed_in_one_line(tmp_path: Path) -> None:
    # 3 kN on the vehicle, 60 times what its thrusters push: it leaves |v| <= 5 m/s within 0.1 s
    path = _spatial_file(
        tmp_path,
        ("disturbance = [4.0, 2.0, -1.0, 0.2, 0.2, 0.3]", "disturbance = [3000.0, 0.0, 0.0, 0.0, 0.0, 0.0]"),
        ("divergence_bound = 1000.0", "divergence_bound = 5.0"),
        ("log_period = 0.05", "log_period = 0.01"),
    )
    out = tmp_path / "blowup"
    args = ["simulate", "--scenario", str(path), "--controller", "csmc", "--observer", "none", "-q"]
    result = runner.invoke(app, [*args, "--duration", "5", "--out", str(out)])
    assert result.exit_code == 1
    assert "Traceback" not in result.output
    assert result.stderr.count("\n") == 1, result.stderr
    text = " ".join(result.stderr.split())
    assert "diverged at t =" in text
    assert f"written to {out}" in text
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "diverged"
    assert 0 < info["t_end"] < 0.1
    assert len(pd.read_parquet(out / "run.parquet")) > 0
    assert (out / "view.html").is_file()
    assert (
        runner.invoke(app, [*args, "--duration", "5"])
        .stderr.rstrip()
        .endswith("nothing is written without --out")
    )


def test_ctrl_c_keeps_the_spatial_run_up_to_then(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import uvms.simulation.general as spatial_module

    original = spatial_module.call_interruptibly

    def interrupted(kernel: Any, stop: np.ndarray, *args: Any) -> Any:
        log = args[-3]  # the kernel's arguments end with log, out and the last period k1

        def press() -> None:  # Ctrl-C once the run has logged three rows, as the main thread does
            while log["t"][2] == 0.0:
                time.sleep(0.001)
            stop[0] = 1

        threading.Thread(target=press, daemon=True).start()
        return original(kernel, stop, *args)

    monkeypatch.setattr(spatial_module, "call_interruptibly", interrupted)
    out = tmp_path / "stopped"
    result = runner.invoke(
        app, ["simulate", "--scenario", "spatial", "--duration", "60", "--out", str(out), "-q"]
    )
    assert result.exit_code == 130, result.output
    assert result.stderr.count("\n") == 1, result.stderr
    text = " ".join(result.stderr.split())
    assert text.startswith("error: interrupted at t =")
    assert f"the run up to then is written to {out}" in text
    assert "view.html is left out to stop at once" in text  # seconds of work after a Ctrl-C
    assert not (out / "view.html").exists()
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "interrupted"
    assert 0 < info["t_end"] < 60
    assert len(pd.read_parquet(out / "run.parquet")) >= 3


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


def test_the_default_labels_are_the_registered_controllers_on_a_general_scenario(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import uvms.comparison as comparison
    from uvms.controllers import REGISTRY
    from uvms.scenario import paper, spatial

    # a general scenario: every controller alone and the paper's nftsmc+do; the paper's: Table 1's
    spatial_default = ("csmc", "ntsmc", "nftsmc", "nftsmc+do", "ctc", "stsmc", "pid")
    assert comparison.default_labels("spatial") == spatial_default == comparison.SPATIAL_LABELS
    assert comparison.loop_of(spatial(duration=1.0)).labels == spatial_default
    assert (
        comparison.default_labels("paper")
        == comparison.loop_of(paper()).labels
        == ("csmc", "ntsmc", "nftsmc+do")
    )
    with pytest.raises(ValueError, match="kind = 'planar'"):
        comparison.default_labels("planar")
    # read from the registry when asked: a controller registered since is in (compare, sweep)
    monkeypatch.setitem(REGISTRY, "mine", REGISTRY["csmc"])
    assert comparison.SPATIAL_LABELS[-1] == "mine"
    assert comparison.loop_of(spatial(duration=1.0)).labels[-1] == "mine"
    from uvms.cli._common import PAPER_LABELS_TEXT
    from uvms.cli._source import choose

    assert choose(Path("spatial")).labels("csmc", given=False)[-1] == "mine"
    assert choose(Path("spatial")).labels("pid,csmc", given=True) == ["pid", "csmc"]
    # the paper's: the option's default is Table 1's labels, the rule's value there
    assert PAPER_LABELS_TEXT.split(",") == choose(None).labels(PAPER_LABELS_TEXT, given=False)
    assert choose(None).labels(PAPER_LABELS_TEXT, given=False) == list(comparison.default_labels("paper"))
