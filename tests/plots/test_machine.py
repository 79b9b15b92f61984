"""The picture of a machine: the box of its inertia, poses that move with the base, chart-like views."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from uvms.cli import app
from uvms.models import preset
from uvms.plots.machine import box_dimensions, geometry, machine_figure


def test_box_dimensions_invert_the_inertia_of_a_box() -> None:
    m, a, b, c = 13.5, 0.46, 0.58, 0.25
    inertia = np.diag([m * (b * b + c * c), m * (a * a + c * c), m * (a * a + b * b)]) / 12.0
    assert np.allclose(box_dimensions(m, inertia), [a, b, c], rtol=1e-12)


def test_geometry_moves_with_the_base() -> None:
    """A yaw of 90° and a shift: every drawn point is the rest pose turned and shifted."""
    spec = preset("bluerov2-heavy-alpha")
    rest = geometry(spec)
    shift = np.array([1.0, -2.0, 3.0])
    q = np.zeros(7 + 4)
    q[:3] = shift
    q[3], q[6] = math.cos(math.pi / 4), math.sin(math.pi / 4)  # yaw +90°: x → y, y → −x
    Rz = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    moved = geometry(spec, q)
    assert np.allclose(moved.joints, rest.joints @ Rz.T + shift, atol=1e-12)
    assert np.allclose(moved.box, rest.box @ Rz.T + shift, atol=1e-12)
    assert np.allclose(moved.cg, Rz @ rest.cg + shift, atol=1e-12)
    for (_, p0, d0), (_, p1, d1) in zip(rest.thrusters, moved.thrusters, strict=True):
        assert np.allclose(p1, Rz @ p0 + shift, atol=1e-12)
        assert np.allclose(d1, Rz @ d0, atol=1e-12)
    assert np.allclose(moved.frames["end_effector"], Rz @ rest.frames["end_effector"] + shift, atol=1e-12)


def test_rest_geometry_is_the_model_file() -> None:
    spec = preset("bluerov2-heavy")
    g = geometry(spec)
    assert [p.tolist() for _, p, _ in g.thrusters] == [list(t.position) for t in spec.thrusters]
    assert np.allclose(g.cb, spec.bodies[0].cob)  # one body: its own CB
    assert np.allclose(
        g.box.max(axis=0) - g.box.min(axis=0), box_dimensions(13.5, spec.bodies[0].inertia.matrix())
    )


def test_top_view_is_a_chart_and_up_is_up() -> None:
    """From above, east (y) runs right and north (x) up; from port, up (−z) is drawn upwards."""
    spec = preset("bluerov2-heavy-alpha")
    g = geometry(spec)
    fig = machine_figure(spec)
    top, side = fig.axes[1], fig.axes[2]
    arm_top = next(line for line in top.lines if line.get_label() == "arm (joints)")
    assert np.allclose(arm_top.get_xdata(), g.joints[:, 1])
    assert np.allclose(arm_top.get_ydata(), g.joints[:, 0])
    arm_side = next(line for line in side.lines if line.get_label() == "arm (joints)")
    assert np.allclose(arm_side.get_xdata(), g.joints[:, 0])
    assert np.allclose(arm_side.get_ydata(), -g.joints[:, 2])


def test_cli_model_plot(tmp_path: Path) -> None:
    runner = CliRunner()
    out = tmp_path / "heavy"
    done = runner.invoke(app, ["model", "plot", "bluerov2-heavy", "--out", str(out)])
    assert done.exit_code == 0, done.output
    assert (tmp_path / "heavy.png").stat().st_size > 0
    assert (tmp_path / "heavy.svg").stat().st_size > 0
    again = runner.invoke(app, ["model", "plot", "bluerov2-heavy", "--out", str(out)])
    assert again.exit_code == 1
    assert "exists; give --force" in again.output
    assert (
        runner.invoke(app, ["model", "plot", "bluerov2-heavy", "--out", str(out), "--force"]).exit_code == 0
    )
    missing = runner.invoke(app, ["model", "plot", "bluerov2-heavy", "--out", str(tmp_path / "no" / "x")])
    assert missing.exit_code == 1
    assert "does not exist" in missing.output


@pytest.mark.parametrize("name", ["paper-planar", "rexrov"])
def test_every_kind_of_base_draws(name: str) -> None:
    fig = machine_figure(preset(name))
    assert len(fig.axes) == 3
