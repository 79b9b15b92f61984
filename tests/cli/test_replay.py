"""``uvms replay``: one real log replayed end to end, and every bad input refused in one line."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from uvms.cli import app
from uvms.models import preset, to_toml

runner = CliRunner()

LOG = (
    Path(__file__).resolve().parents[3]
    / "shared"
    / "reference"
    / "hinsdale-2023"
    / "trials"
    / "traj_alt_009-0.csv"
)
ALPHA = {
    "m2_1_1_link": "axis_e_rad",
    "m2_joint_link": "axis_d_rad",
    "m2_1_2_link": "axis_c_rad",
    "m1_link": "axis_b_rad",
}
JOINTS = [a for j, c in ALPHA.items() for a in ("--joint", f"{j}={c}")]
OFFSET = ["--offset", "m2_1_1_link=-3.07"]  # the pack's axis E is the model's + 3.07 rad

needs_log = pytest.mark.skipif(not LOG.is_file(), reason=f"{LOG} is absent (the shared Hinsdale pack)")


def invoke(*args: str) -> object:
    return runner.invoke(app, ["replay", *args], env={"COLUMNS": "200"})


def one_line_error(result: object, *needles: str) -> None:
    assert result.exit_code == 1, result.output  # type: ignore[attr-defined]
    lines = [line for line in result.stderr.splitlines() if line.strip()]  # type: ignore[attr-defined]
    assert len(lines) == 1, result.stderr  # type: ignore[attr-defined]
    assert "Traceback" not in result.output  # type: ignore[attr-defined]
    for needle in needles:
        assert needle in lines[0], lines[0]


@needs_log
def test_a_hinsdale_log_replays_through_the_cli(tmp_path: Path) -> None:
    out = tmp_path / "rep"
    result = invoke(
        "bluerov2-heavy-alpha", str(LOG), *JOINTS, *OFFSET, "--settle", "2", "--json", "--out", str(out)
    )
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout)
    assert summary["status"] == "completed"
    assert summary["t_end"] == pytest.approx(27.08)
    # the pack's arm is faster than the Alpha's rated 0.5 rad/s: warned, not refused
    # one summary line for every joint above its rating, each named with its ratio, folded to 80
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert sum("above the rated speed" in line for line in lines) == 1
    assert re.search(r"m2_joint_link \d+\.\d\dx", " ".join(result.stderr.split()))
    assert {p.name for p in out.iterdir()} >= {
        "run.parquet",
        "run.json",
        "replay.png",
        "replay.svg",
        "view.html",
    }
    run = pd.read_parquet(out / "run.parquet")
    log = pd.read_csv(LOG)
    # the replayed joints are the log's angles through the smoothing spline, offset applied: the
    # driver's jitter on D and B (about 3 mrad RMS) is what the GCV spline leaves out
    at = run[run["t"] >= log["t"].iloc[0]]
    for joint, column in ALPHA.items():
        logged = np.interp(at["t"], log["t"], log[column]) + (-3.07 if joint == "m2_1_1_link" else 0.0)
        gap = np.abs(at[f"q_{joint}"] - logged)
        assert np.sqrt(np.mean(gap**2)) < 5e-3, joint
        assert gap.max() < 0.05, joint
        assert np.isfinite(run[f"tau_{joint}"]).all()
    assert run["t"].iloc[0] == pytest.approx(log["t"].iloc[0] - 2.0)
    info = json.loads((out / "run.json").read_text())
    assert info["kind"] == "replay"
    assert info["settings"]["settle"] == 2.0
    assert info["source"]["offset"] == {"m2_1_1_link": -3.07}
    assert "numpy" in info["versions"]
    # the vehicle moved: the arm's swing tilts it
    assert np.ptp(run["pitch_deg"]) > 1.0


def _csv(tmp_path: Path, t: list[float], q: list[float]) -> Path:
    path = tmp_path / "log.csv"
    pd.DataFrame({"t": t, "a": q}).to_csv(path, index=False)
    return path


T = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5]


def test_a_missing_column_is_named_with_the_columns_there(tmp_path: Path) -> None:
    path = _csv(tmp_path, T, [0.0] * 6)
    one_line_error(
        invoke("bluerov2-heavy-alpha", str(path), "--joint", "m1_link=b"),
        str(path),
        "no column 'b'",
        "columns: t, a",
    )
    one_line_error(
        invoke("bluerov2-heavy-alpha", str(path), "--joint", "m1_link=a", "--time", "time"),
        "no column 'time'",
    )


def test_time_that_does_not_increase_is_refused(tmp_path: Path) -> None:
    path = _csv(tmp_path, [0.0, 0.1, 0.1, 0.3, 0.4, 0.5], [0.0] * 6)
    one_line_error(
        invoke("bluerov2-heavy-alpha", str(path), "--joint", "m1_link=a"),
        str(path),
        "column 't'",
        "does not increase at row 2",
    )


def test_missing_angles_are_counted_and_placed(tmp_path: Path) -> None:
    path = _csv(tmp_path, T, [0.0, float("nan"), float("nan"), 0.0, 0.0, float("nan")])
    one_line_error(
        invoke("bluerov2-heavy-alpha", str(path), "--joint", "m1_link=a"),
        str(path),
        "column 'a' (joint 'm1_link'): 3 missing",
        "rows 1-2, 5",
    )


def test_an_angle_beyond_the_joints_limits_is_refused(tmp_path: Path) -> None:
    text = to_toml(preset("bluerov2-heavy-alpha"))
    old = "effort = 9.0, velocity = 0.5}"
    assert old in text
    model = tmp_path / "m.toml"
    model.write_text(text.replace(old, "effort = 9.0, velocity = 0.5, lower = -1.0, upper = 1.0}", 1))
    path = _csv(tmp_path, T, [0.0, 0.5, 1.0, 1.5, 1.0, 0.5])
    one_line_error(
        invoke(str(model), str(path), "--joint", "m2_1_1_link=a"),
        "joint 'm2_1_1_link': 1.5 at t = 0.3 s is above its upper limit 1",
    )


@pytest.mark.parametrize(
    ("args", "needles"),
    [
        (
            ["--joint", "elbow=a"],
            ["--joint elbow: the model 'bluerov2-heavy-alpha' has no such joint; joints: "],
        ),
        (["--joint", "m1_link"], ["--joint 'm1_link': must be NAME=VALUE"]),
        (["--joint", "m1_link=a", "--joint", "m1_link=b"], ["--joint: joint 'm1_link' given twice"]),
        (["--joint", "m1_link=a", "--offset", "m1_link=x"], ["--offset 'm1_link=x': 'x' is not a number"]),
        (["--joint", "m1_link=a", "--hold", "z"], ["hold: 'z' is not a coordinate of the free base"]),
        (
            ["--joint", "m1_link=a", "--smoothing", "spline"],
            ["smoothing = 'spline': must be one of smooth, cubic"],
        ),
    ],
)
def test_bad_options_are_refused_in_one_line(tmp_path: Path, args: list[str], needles: list[str]) -> None:
    path = _csv(tmp_path, T, [0.0, 0.01, 0.02, 0.03, 0.04, 0.05])
    one_line_error(invoke("bluerov2-heavy-alpha", str(path), *args), *needles)


def _bag(folder: Path, topic: str = "/alpha/joint_states") -> Path:
    """A ROS 2 bag of sensor_msgs/JointState, written with rosbags (no ROS install)."""
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    JointState = ts.types["sensor_msgs/msg/JointState"]
    Header = ts.types["std_msgs/msg/Header"]
    Time = ts.types["builtin_interfaces/msg/Time"]
    path = folder / "bag"
    try:
        writer = Writer(path, version=9)
    except TypeError:  # rosbags before 0.11 takes no version
        writer = Writer(path)  # type: ignore[call-arg]
    with writer:
        conn = writer.add_connection(topic, JointState.__msgtype__, typestore=ts)
        for k in range(60):
            t = 100.0 + 0.05 * k
            msg = JointState(
                header=Header(stamp=Time(sec=int(t), nanosec=round((t % 1) * 1e9)), frame_id=""),
                name=["axis_b", "axis_c"],
                position=np.array([0.2 * np.sin(t - 100.0), 1.0]),
                velocity=np.array([], dtype=np.float64),
                effort=np.array([], dtype=np.float64),
            )
            writer.write(conn, round(t * 1e9), ts.serialize_cdr(msg, JointState.__msgtype__))
    return path


def test_a_ros2_bag_replays_and_one_without_the_topic_is_refused(tmp_path: Path) -> None:
    bag = _bag(tmp_path)
    result = invoke("bluerov2-heavy-alpha", str(bag), "--joint", "m1_link=axis_b", "--json", "--dt", "0.01")
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout)
    assert summary["t_start"] == pytest.approx(100.0)
    assert summary["t_end"] == pytest.approx(102.95)
    assert summary["joints"][0]["column"] == "axis_b"
    one_line_error(
        invoke("bluerov2-heavy-alpha", str(bag), "--joint", "m1_link=axis_b", "--topic", "/joint_states"),
        str(bag),
        "no sensor_msgs/msg/JointState topic '/joint_states'; "
        "topics: /alpha/joint_states (sensor_msgs/msg/JointState)",
    )
    one_line_error(
        invoke("bluerov2-heavy-alpha", str(bag), "--joint", "m1_link=axis_a"),
        "no joint 'axis_a' in its messages; joints: axis_b, axis_c",
    )
