"""The animation: a frame per planned log row, the arm where the log puts it, atomic writes, errors."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import typer
from matplotlib.animation import FFMpegWriter, PillowWriter
from PIL import Image
from typer.testing import CliRunner

from uvms.cli.animate import register
from uvms.controllers import GainWarning
from uvms.io import save_run
from uvms.plots.animation import _frames, animate, frame_plan, load_run
from uvms.scenario import planar_paper
from uvms.simulation.closed_loop import simulate

DURATION = 3.0  # s: a path long enough to move along, short enough to render in a second or two
FPS, SPEED = 10, 1.0  # 0.1 s of simulation per frame: rows 0, 10, ..., 290 of the 100 Hz log


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("run")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GainWarning)  # the default NFTSMC gains warn, as documented
        result = simulate(planar_paper(duration=DURATION), "nftsmc+do", seed=0)
    save_run(result, folder)
    return folder


def n_frames(path: Path) -> int:
    with Image.open(path) as im:
        return int(im.n_frames)


def gif_frames(path: Path) -> list[np.ndarray]:
    with Image.open(path) as im:
        out = []
        for k in range(im.n_frames):
            im.seek(k)
            out.append(np.asarray(im.convert("RGB")))
        return out


# --- the frames ------------------------------------------------------------------------------


def test_frame_plan_takes_a_row_every_speed_over_fps_seconds() -> None:
    t = np.arange(20_000) * 0.01  # a 200 s log at 100 Hz
    plan = frame_plan(t, fps=20, speed=10.0, max_frames=400)
    np.testing.assert_array_equal(plan.rows, 50 * np.arange(400))  # every 0.5 s, 199.5 s the last
    assert plan.fps == 20


def test_frame_plan_thins_to_max_frames_and_keeps_the_speed() -> None:
    t = np.arange(20_000) * 0.01
    plan = frame_plan(t, fps=20, speed=10.0, max_frames=100)
    assert len(plan.rows) == 100
    assert (plan.rows[0], plan.rows[-1]) == (0, len(t) - 1)
    assert np.all(np.diff(plan.rows) > 0)
    video_seconds = (len(plan.rows) - 1) / plan.fps
    assert video_seconds == pytest.approx((t[-1] - t[0]) / 10.0)  # still 10 simulated s per s


def test_the_last_frame_draws_the_arm_tip_at_the_logged_end_effector(run_dir: Path) -> None:
    log = pd.read_parquet(run_dir / "run.parquet")
    _, plan, states = _frames(load_run(run_dir), FPS, SPEED)
    np.testing.assert_array_equal(plan.rows, 10 * np.arange(30))
    row, last = int(plan.rows[-1]), states[-1]
    mu = log.loc[row, ["mu_x", "mu_y"]].to_numpy(float)
    # The compiled kernel logged μ; the drawing computes the arm from q: the two must meet.
    np.testing.assert_allclose(last["links"][-1], mu, rtol=0, atol=1e-9)
    np.testing.assert_allclose(last["hull"], log.loc[row, ["q_x", "q_y"]].to_numpy(float), rtol=0, atol=0)
    np.testing.assert_array_equal(last["joints"], last["links"][:2])
    np.testing.assert_array_equal(last["target"], log.loc[row, ["mu_d_x", "mu_d_y"]].to_numpy(float))
    np.testing.assert_array_equal(last["path"], log.loc[:row, ["mu_x", "mu_y"]].to_numpy(float))
    assert last["time"] == f"t = {log.loc[row, 't']:7.2f} s"
    l1, l2 = np.linalg.norm(np.diff(last["links"], axis=0), axis=1)
    params = load_run(run_dir).params
    assert [l1, l2] == pytest.approx([link.length for link in params.arm.links], abs=1e-12)
    assert not np.allclose(states[0]["links"], last["links"])  # the arm moved


@pytest.mark.slow
def test_the_gif_has_one_frame_per_planned_row_and_moves(run_dir: Path, tmp_path: Path) -> None:
    path = animate(run_dir, tmp_path / "a.gif", fps=FPS, speed=SPEED)
    assert path == tmp_path / "a.gif"
    frames = gif_frames(path)
    assert len(frames) == math.floor((DURATION - 0.01) / (SPEED / FPS)) + 1 == 30
    with Image.open(path) as im:
        assert im.info["duration"] == 1000 / FPS  # ms per frame
    assert frames[0].shape == frames[-1].shape
    assert np.count_nonzero(np.any(frames[0] != frames[-1], axis=2)) > 100  # pixels, not noise


def test_the_default_output_is_the_run_directory_and_no_temporary_file_remains(
    run_dir: Path, tmp_path: Path
) -> None:
    folder = tmp_path / "run"
    folder.mkdir()
    for name in ("run.parquet", "run.json", "run.parquet.sha256", "run.json.sha256"):
        (folder / name).write_bytes((run_dir / name).read_bytes())
    path = animate(folder, fps=2, speed=1.0)
    assert path == folder / "animation.gif"
    assert n_frames(path) == 6
    assert sorted(p.name for p in folder.iterdir()) == [
        "animation.gif",
        "run.json",
        "run.json.sha256",
        "run.parquet",
        "run.parquet.sha256",
    ]


def test_a_failed_write_leaves_the_earlier_file(
    run_dir: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "a.gif"
    path.write_bytes(b"earlier")

    def broken(self: PillowWriter) -> None:
        raise OSError("disk full")

    monkeypatch.setattr(PillowWriter, "finish", broken)
    with pytest.raises(OSError, match="disk full"):
        animate(run_dir, path, fps=2, speed=1.0)
    assert path.read_bytes() == b"earlier"
    assert [p.name for p in tmp_path.iterdir()] == ["a.gif"]


# --- errors ----------------------------------------------------------------------------------


def test_a_directory_without_a_run_says_how_to_make_one(tmp_path: Path) -> None:
    with pytest.raises(
        ValueError, match=r"no run\.parquet or run\.json.*run `uvms simulate --out DIR` first"
    ):
        animate(tmp_path)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"fps": 0}, "fps = 0: must be a whole number >= 1"),
        ({"fps": 2.5}, "fps = 2.5: must be a whole number >= 1"),
        ({"fps": True}, "fps = True: must be a whole number >= 1"),
        ({"speed": 0.0}, "speed = 0.0: must be a finite number > 0"),
        ({"speed": -1}, "speed = -1: must be a finite number > 0"),
        ({"speed": math.nan}, "speed = nan: must be a finite number > 0"),
        ({"speed": math.inf}, "speed = inf: must be a finite number > 0"),
        ({"max_frames": 0}, "max_frames = 0: must be a whole number >= 1"),
    ],
)
def test_bad_options_name_the_option_the_value_and_the_rule(
    run_dir: Path, tmp_path: Path, options: dict[str, float], message: str
) -> None:
    with pytest.raises(ValueError, match=message):
        animate(run_dir, tmp_path / "a.gif", **options)  # type: ignore[arg-type]
    assert list(tmp_path.iterdir()) == []


def test_an_unknown_format_or_mp4_without_ffmpeg_is_refused(
    run_dir: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    with pytest.raises(ValueError, match=r"unknown video format '\.avi'"):
        animate(run_dir, tmp_path / "a.avi")
    monkeypatch.setattr(FFMpegWriter, "isAvailable", classmethod(lambda cls: False))
    with pytest.raises(ValueError, match="MP4 needs ffmpeg"):
        animate(run_dir, tmp_path / "a.mp4")
    assert list(tmp_path.iterdir()) == []


# --- the command -----------------------------------------------------------------------------


@pytest.fixture
def app() -> typer.Typer:
    app = typer.Typer(pretty_exceptions_enable=False)

    @app.callback()
    def _main() -> None:
        """Test app."""

    register(app)
    return app


def test_the_command_prints_the_written_path_only(app: typer.Typer, run_dir: Path, tmp_path: Path) -> None:
    out = tmp_path / "b.gif"
    result = CliRunner().invoke(
        app, ["animate", str(run_dir), "--out", str(out), "--fps", "4", "--speed", "1", "--quiet"]
    )
    assert result.exit_code == 0, result.output
    assert result.stdout == f"{out}\n"
    assert result.stderr == ""
    assert n_frames(out) == 12
    before = out.read_bytes()
    again = [
        "animate",
        str(run_dir),
        "--output",
        str(out),
        "--fps",
        "2",
        "--speed",
        "1",
        "--quiet",
    ]  # old name
    refused = CliRunner().invoke(app, again)
    assert refused.exit_code == 1
    assert refused.stderr == f"error: --out {out}: exists; give --force to overwrite it\n"
    assert out.read_bytes() == before  # not overwritten
    forced = CliRunner().invoke(app, [*again, "--force"])
    assert forced.exit_code == 0, forced.output
    assert n_frames(out) == 6


@pytest.mark.parametrize(
    ("args", "code", "message"),
    [
        (["--fps", "0"], 1, "--fps = 0: must be a whole number >= 1"),
        (["--speed", "nan"], 1, "--speed = nan: must be a finite number > 0"),
        (["--output", "x.avi"], 1, "unknown video format '.avi'"),
        (["--fps", "fast"], 2, "--fps"),
    ],
)
def test_the_command_reports_a_mistake_in_one_line(
    app: typer.Typer, run_dir: Path, args: list[str], code: int, message: str
) -> None:
    result = CliRunner().invoke(app, ["animate", str(run_dir), *args])
    assert result.exit_code == code
    assert message in result.stderr
    assert result.stdout == ""
    assert "Traceback" not in result.output
    if code == 1:
        assert result.stderr.count("\n") == 1


def test_the_command_on_a_directory_without_a_run(app: typer.Typer, tmp_path: Path) -> None:
    result = CliRunner().invoke(app, ["animate", str(tmp_path)])
    assert result.exit_code == 1
    assert result.stderr.startswith("error: ")
    assert "run `uvms simulate --out DIR` first" in result.stderr
    assert result.stderr.count("\n") == 1
