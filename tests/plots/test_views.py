"""The motion views: what they draw is where the model puts it, 2-D or 3-D by the base; bad input refused.

The arm ends where the model puts the end effector, the box turns with the vehicle, depth goes
down, the frames of a video differ, the demo motion is physical, bad input is refused before any
work.
"""

from __future__ import annotations

import itertools
import math
import re
from pathlib import Path

import numpy as np
import pytest
import typer
from mpl_toolkits.mplot3d import proj3d
from PIL import Image
from typer.testing import CliRunner

from uvms.cli.model import register
from uvms.model.multibody import Multibody
from uvms.models import preset
from uvms.plots.motion import EDGES, Motion, released, skeleton, vehicle_box
from uvms.plots.views import MotionScene, animate_motion, box_edges, still

PRESET = "bluerov2-heavy-alpha"


@pytest.fixture(scope="module")
def motion() -> Motion:
    return released(preset(PRESET), seconds=1.0, dt=0.05)


def yawed(yaw: float, position: tuple[float, float, float] = (1.0, -2.0, 3.0)) -> np.ndarray:
    """A free-base configuration of the preset: at ``position``, turned by ``yaw`` about down."""
    q = Multibody(preset(PRESET)).neutral()
    q[:3] = position
    q[3:7] = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
    q[7:] = (0.3, -0.4, 0.5, 0.2)
    return q


# --- what is drawn ----------------------------------------------------------------------------


def test_the_drawn_arm_ends_at_the_end_effector_frame(motion: Motion) -> None:
    model = Multibody(motion.spec)
    scene = MotionScene(motion)
    lengths = []
    for row in (0, len(motion.t) // 2, len(motion.t) - 1):
        scene.update(row)
        drawn = scene.state()
        arm = drawn["arm"]
        np.testing.assert_allclose(arm[-1], model.frame_position(motion.q[row], "end_effector"), atol=1e-12)
        np.testing.assert_allclose(arm[0], model.frame_position(motion.q[row], "m2_1_1_link"), atol=1e-12)
        np.testing.assert_allclose(drawn["trace"][-1], arm[-1], atol=1e-12)  # the trace ends at the tip
        assert len(drawn["trace"]) == row + 1
        np.testing.assert_allclose(drawn["top"]["arm"], arm[:, [1, 0]])  # east right, north up
        np.testing.assert_allclose(drawn["side"]["arm"], arm[:, [0, 2]])  # north right, z down
        lengths.append(np.linalg.norm(np.diff(arm, axis=0), axis=1))
        assert drawn["time"] == f"t = {motion.t[row]:7.2f} s"
    # the links are rigid: the segments keep their lengths while the arm moves
    np.testing.assert_allclose(lengths[1], lengths[0], atol=1e-9)
    np.testing.assert_allclose(lengths[2], lengths[0], atol=1e-9)
    assert not np.allclose(skeleton(motion, [0]).arm, skeleton(motion, [len(motion.t) - 1]).arm)


def test_the_box_is_where_the_vehicle_is_and_turns_with_it() -> None:
    spec = preset(PRESET)
    sides = (0.6, 0.3, 0.2)
    turn = Motion(spec, [0.0, 1.0], [yawed(0.0), yawed(math.pi / 2)], box=sides)
    scene = MotionScene(turn)
    com = np.asarray(spec.bodies[0].com)
    along: dict[int, list[np.ndarray]] = {}
    for row, (R_com) in enumerate((com, np.array([-com[1], com[0], com[2]]))):
        scene.update(row)
        edges = scene.state()["box"]
        assert edges.shape == (12, 2, 3)
        corners = np.unique(edges.reshape(-1, 3).round(12), axis=0)
        np.testing.assert_allclose(corners.mean(axis=0), np.array([1.0, -2.0, 3.0]) + R_com, atol=1e-12)
        for (a, b), edge in zip(EDGES, edges, strict=True):
            along.setdefault(a ^ b, []).append(edge[1] - edge[0])
    # corner bits 4, 2, 1 are the body axes forward, right, down (sides 0.6, 0.3, 0.2 m)
    for bit, side in ((4, 0.6), (2, 0.3), (1, 0.2)):
        for e in along[bit][:4]:
            np.testing.assert_allclose(np.abs(e), side * np.eye(3)[[4, 2, 1].index(bit)], atol=1e-12)
    # yawed 90° (right-handed about down): forward now points east, right points south
    for e in along[4][4:]:
        np.testing.assert_allclose(e, [0.0, 0.6, 0.0], atol=1e-12)
    for e in along[2][4:]:
        np.testing.assert_allclose(e, [-0.3, 0.0, 0.0], atol=1e-12)
    for e in along[1][4:]:
        np.testing.assert_allclose(e, [0.0, 0.0, 0.2], atol=1e-12)
    # seen from above the box is 0.6 wide (east) after the turn, 0.3 before
    scene.update(0)
    wide0 = np.ptp(scene.state()["top"]["box"][:, 0][~np.isnan(scene.state()["top"]["box"][:, 0])])
    scene.update(1)
    wide1 = np.ptp(scene.state()["top"]["box"][:, 0][~np.isnan(scene.state()["top"]["box"][:, 0])])
    assert (wide0, wide1) == pytest.approx((0.3, 0.6))


def test_box_edges_join_corners_one_axis_apart() -> None:
    corners = np.array([[(i >> 2) & 1, (i >> 1) & 1, i & 1] for i in range(8)], dtype=float)
    edges = box_edges(corners)
    assert len(edges) == 12
    np.testing.assert_allclose(np.abs(edges[:, 1] - edges[:, 0]).sum(axis=1), 1.0)
    assert len({tuple(sorted(map(tuple, e))) for e in edges}) == 12


def test_the_default_box_is_the_inertia_box_of_the_vehicle() -> None:
    spec = preset("bluerov2-heavy")
    a, b, c = vehicle_box(spec)
    base = spec.bodies[0]
    m = base.mass
    # the uniform box's moments about its axes, I_xx = m (b² + c²) / 12 and so on
    np.testing.assert_allclose(
        np.diag(base.inertia.matrix()),
        [m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12],
    )


def test_depth_goes_down_and_the_view_is_not_mirrored(motion: Motion) -> None:
    scene = MotionScene(motion)
    ax3 = scene.ax3
    x, y, z = (float(v) for v in motion.ee[0])
    ax3.get_figure().canvas.draw()
    proj = ax3.get_proj()
    _, shallow, _ = proj3d.proj_transform(x, y, z, proj)
    _, deep, _ = proj3d.proj_transform(x, y, z + 0.5, proj)
    assert deep < shallow  # further down in NED is lower on the screen
    # an odd number of inverted axes would show the machine's mirror image
    signs = [np.sign(np.diff(lim)[0]) for lim in (ax3.get_xlim(), ax3.get_ylim(), ax3.get_zlim())]
    assert signs[2] < 0
    assert np.prod(signs) > 0
    side = scene.side
    assert side.yaxis_inverted()
    assert side.transData.transform((x, z + 0.5))[1] < side.transData.transform((x, z))[1]
    top = scene.top
    assert top.transData.transform((y, x + 0.5))[1] > top.transData.transform((y, x))[1]  # north is up
    assert top.transData.transform((y + 0.5, x))[0] > top.transData.transform((y, x))[0]  # east right
    assert ax3.get_zlabel() == "z down [m]"


# --- files --------------------------------------------------------------------------------------


def gif_frames(path: Path) -> list[np.ndarray]:
    with Image.open(path) as im:
        out = []
        for k in range(im.n_frames):
            im.seek(k)
            out.append(np.asarray(im.convert("RGB"), dtype=float))
        return out


def test_the_animation_writes_frames_that_differ(motion: Motion, tmp_path: Path) -> None:
    calls: list[tuple[int, int]] = []
    out = animate_motion(
        motion, tmp_path / "deep" / "m.gif", fps=4, speed=1.0, progress=lambda k, n: calls.append((k, n))
    )
    assert out == tmp_path / "deep" / "m.gif"
    frames = gif_frames(out)
    assert len(frames) == 5  # t = 0, 0.25, ..., 1 s
    assert calls[-1] == (5, 5)
    assert frames[0].shape == (450, 1170, 3)
    for a, b in itertools.pairwise(frames):
        assert np.abs(a - b).mean() > 0.01  # the machine moved between every two frames
    assert sorted(p.name for p in out.parent.iterdir()) == ["m.gif"]  # no temporary file left


def test_a_still_is_a_png_of_the_frame(motion: Motion, tmp_path: Path) -> None:
    first = np.asarray(Image.open(still(motion, tmp_path / "a.png", row=0)).convert("RGB"), dtype=float)
    last = np.asarray(Image.open(still(motion, tmp_path / "b.png")).convert("RGB"), dtype=float)
    assert first.shape == last.shape == (450, 1170, 3)
    assert np.abs(first - last).mean() > 0.01
    assert (first.mean(axis=2) < 128).mean() > 0.005  # lines and text were drawn


# --- the demo motion ----------------------------------------------------------------------------


def test_the_released_joints_follow_their_sine_and_the_current_carries_the_vehicle(motion: Motion) -> None:
    t = motion.t
    phase = 0.5 * math.pi * np.arange(4)
    expected = 0.6 * np.sin(2 * math.pi * t[:, None] / 4.0 + phase)
    np.testing.assert_allclose(motion.q[:, 7:], expected, atol=1e-4)
    np.testing.assert_allclose(np.linalg.norm(motion.q[:, 3:7], axis=1), 1.0, atol=1e-12)
    calm = released(preset(PRESET), seconds=1.0, dt=0.05, current=(0.0, 0.0, 0.0))
    drift = motion.q[-1, :2] - calm.q[-1, :2]
    assert drift[0] > 0.01  # the 0.3 m/s north current carries the vehicle north
    assert drift[1] > 0.0  # and the 0.1 m/s east current east
    assert drift[0] > drift[1]


# --- bad input ----------------------------------------------------------------------------------


def good() -> dict[str, object]:
    model = Multibody(preset(PRESET))
    return {"spec": preset(PRESET), "t": [0.0, 1.0], "q": np.tile(model.neutral(), (2, 1))}


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"spec": "bluerov2"}, "spec = 'bluerov2': must be a uvms.models.ModelSpec"),
        ({"t": ["a", "b"]}, "t = ['a', 'b']: must be numbers, shape (k,)"),
        ({"t": [[0.0, 1.0]]}, "t: shape (1, 2), must be (k,)"),
        ({"t": [1.0, 0.0]}, "t: must be finite and non-decreasing"),
        ({"q": np.zeros((2, 5))}, "q: shape (2, 5), must be (2, 11)"),
        ({"q": np.full((2, 11), np.nan)}, "q: has a non-finite value at row 0"),
        ({"q": np.zeros((2, 11))}, "q[0, 3:7]: the base quaternion has zero norm"),
        ({"path": [[0.0, 1.0]]}, "path: shape (1, 2), must be (k, 3)"),
        ({"ee": np.zeros((3, 3))}, "ee: shape (3, 3), must be (2, 3)"),
        ({"current": (1.0,)}, "current"),
        ({"end_effector": "hand"}, "end_effector = 'hand': no such frame; frames: vehicle,"),
        ({"box": (0.1, 0.0, 0.1)}, "box = (0.1, 0.0, 0.1): must be 3 finite sides > 0"),
    ],
)
def test_a_bad_motion_is_refused_naming_the_field(change: dict[str, object], message: str) -> None:
    with pytest.raises(ValueError, match="^" + re.escape(message)):
        Motion(**{**good(), **change})  # type: ignore[arg-type]


def test_bad_options_are_refused_before_any_work(motion: Motion, tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"unknown video format '\.avi'"):
        animate_motion(motion, tmp_path / "m.avi")
    with pytest.raises(ValueError, match="fps = 0: must be a whole number >= 1"):
        animate_motion(motion, tmp_path / "m.gif", fps=0)
    with pytest.raises(ValueError, match=r"a still is a \.png"):
        still(motion, tmp_path / "m.jpg")
    with pytest.raises(ValueError, match=r"row = 21: must be a whole number in \[-21, 20\]"):
        still(motion, tmp_path / "m.png", row=21)
    with pytest.raises(ValueError, match="seconds = 0: must be a finite number > 0"):
        released(preset(PRESET), seconds=0)
    assert list(tmp_path.iterdir()) == []


# --- the command --------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def model_app() -> typer.Typer:
    app = typer.Typer()
    register(app)
    return app


def test_model_animate_writes_the_video_and_prints_its_path(model_app: typer.Typer, tmp_path: Path) -> None:
    out = tmp_path / "m.gif"
    result = CliRunner().invoke(
        model_app, ["model", "animate", PRESET, "--seconds", "0.2", "--fps", "10", "--out", str(out), "-q"]
    )
    assert result.exit_code == 0, result.output
    assert result.stdout == f"{out}\n"
    assert len(gif_frames(out)) == 3
    again = CliRunner().invoke(model_app, ["model", "animate", PRESET, "--out", str(out)])
    assert again.exit_code == 1
    assert "exists; give --force" in again.stderr


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["nope"], "nope: neither a preset nor a model file"),
        ([PRESET, "--seconds", "0"], "--seconds = 0.0: must be a number in (0, 600]"),
        ([PRESET, "--current-y", "nan"], "--current-y = nan: must be a finite number"),
        ([PRESET, "--fps", "0"], "--fps = 0: must be a whole number >= 1"),
        ([PRESET, "--out", "m.avi"], "--out m.avi: unknown format '.avi'"),
    ],
)
def test_model_animate_refuses_bad_input_in_one_line(
    model_app: typer.Typer, args: list[str], message: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(model_app, ["model", "animate", *args])
    assert result.exit_code == 1
    assert result.stderr.startswith("error: ")
    assert message in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


# --- 2-D or 3-D by the machine's base -------------------------------------------------------


def test_a_planar_base_is_drawn_from_above_alone_and_the_others_in_3d(motion: Motion) -> None:
    flat = released(preset("paper-planar"), seconds=1.0, dt=0.05)
    scene = MotionScene(flat)
    assert scene.ax3 is None
    assert len(scene.fig.axes) == 1
    assert scene.fig.axes[0].name == "rectilinear"
    assert set(scene.state()) == {"top", "time"}
    # the view from above shows the arm's tip where the model puts the end effector: (y, x)
    scene.update(len(flat.t) - 1)
    tip = scene.state()["top"]["arm"][-1]
    ee = flat.model.frame_position(flat.q[-1], str(flat.end_effector))
    np.testing.assert_allclose(tip, (ee[1], ee[0]), atol=1e-12)
    labels = [t.get_text() for t in scene.fig.legends[0].get_texts()]
    assert labels == ["vehicle", "arm", "end effector"]  # no path on a released motion
    spatial = MotionScene(motion)
    assert spatial.ax3 is not None
    assert spatial.ax3.name == "3d"
    assert {"top", "side", "box", "arm", "trace"} <= set(spatial.state())


def test_the_old_import_path_is_the_same_figure() -> None:
    from uvms.plots import spatial, views

    assert spatial.SpatialScene is views.MotionScene
    assert spatial.animate_motion is views.animate_motion
    assert spatial.still is views.still
