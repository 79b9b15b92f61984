"""Joint speeds against their ratings (``Joint.velocity``): measured at every RK4 step, reported, flagged."""

from __future__ import annotations

import dataclasses
import json
import warnings
from pathlib import Path

import numpy as np
import pytest

from uvms.controllers import GainWarning
from uvms.models import preset
from uvms.models.files import to_toml
from uvms.scenario import spatial
from uvms.simulation.general import simulate_general

RATED = 0.5
"""A rating [rad/s] the default scenario's arm exceeds (the Alpha's, docs/presets.md)."""


@pytest.fixture(autouse=True)
def _no_gain_warning() -> None:
    warnings.simplefilter("ignore", GainWarning)


def _rated_model(folder: Path, speeds: tuple[float | None, ...]) -> str:
    """The bluerov2-heavy-alpha preset with the joints' rated speeds ``speeds``, as a model file."""
    spec = preset("bluerov2-heavy-alpha")
    bodies = [spec.bodies[0]]
    for b, v in zip(spec.bodies[1:], speeds, strict=True):
        assert b.joint is not None
        bodies.append(dataclasses.replace(b, joint=dataclasses.replace(b.joint, velocity=v)))
    path = folder / "rated.toml"
    path.write_text(to_toml(dataclasses.replace(spec, bodies=tuple(bodies), name="rated")), encoding="utf-8")
    return str(path)


def _every_step(model: str) -> object:
    """A 1 s run whose log holds every RK4 step (dt = control period = log period)."""
    return spatial(model=model, duration=1.0, dt=2e-3, control_period=2e-3, log_period=2e-3)


def test_speeds_are_those_of_every_step(tmp_path: Path) -> None:
    """With every step logged, the peak ratio and the time over the rating are the log's, exactly."""
    speeds = (RATED, None, RATED, RATED)  # joint D unrated: it must not count
    r = simulate_general(_every_step(_rated_model(tmp_path, speeds)), "csmc", seed=0)  # type: ignore[arg-type]
    v = np.vstack([r.log["v"][:, 6:10], r.v_end[6:10]])  # each step's state, and the final one
    inv = np.array([1 / RATED, 0.0, 1 / RATED, 1 / RATED])
    ratio = np.abs(v) * inv
    m = r.metrics
    assert m.max_joint_speed_ratio == pytest.approx(ratio.max(), rel=1e-15)
    names = [b.name for b in preset("bluerov2-heavy-alpha").bodies[1:]]
    assert m.fastest_joint == names[int(np.argmax(ratio.max(axis=0)))]
    steps_over = int((ratio[:-1] > 1.0).any(axis=1).sum())  # the final state adds no time
    assert m.overspeed_share == pytest.approx(steps_over * 2e-3 / r.t_end, rel=1e-12)
    assert 0 < steps_over < len(r.log)  # the check can fail both ways: some steps over, some not
    assert m.overspeed


def test_a_rating_above_every_speed_is_not_exceeded(tmp_path: Path) -> None:
    """Ratings 100x the peak: a ratio below 1 and no time over."""
    r = simulate_general(_every_step(_rated_model(tmp_path, (1e3,) * 4)), "csmc", seed=0)  # type: ignore[arg-type]
    assert r.metrics.max_joint_speed_ratio is not None
    assert 0.0 < r.metrics.max_joint_speed_ratio < 1.0
    assert r.metrics.overspeed_share == 0.0
    assert not r.metrics.overspeed


def test_without_ratings_the_metrics_are_absent(tmp_path: Path) -> None:
    """A model with no rated joint: the fields are None and out of the row, which is unchanged."""
    sc = spatial(duration=0.2)
    if any(b.joint is not None and b.joint.velocity is not None for b in sc.spec().bodies):
        sc = spatial(duration=0.2, model=_rated_model(tmp_path, (None,) * 4))
    m = simulate_general(sc, "csmc").metrics
    assert (m.max_joint_speed_ratio, m.overspeed_share, m.fastest_joint) == (None, None, None)
    assert not {"max_joint_speed_ratio", "overspeed_share", "fastest_joint"} & set(m.to_dict())


def test_the_command_line_flags_an_arm_over_its_ratings(tmp_path: Path) -> None:
    """``uvms compare --scenario FILE``: a warning line per label over its rating, and the JSON keys."""
    from typer.testing import CliRunner

    from uvms.cli import app

    model = _rated_model(tmp_path, (RATED,) * 4)
    scenario = tmp_path / "s.toml"
    result = CliRunner().invoke(app, ["scenario", "new", str(scenario), "--spatial"])
    assert result.exit_code == 0, result.output
    text = scenario.read_text(encoding="utf-8")
    lines = [f'model = "{model}"' if ln.startswith("model =") else ln for ln in text.splitlines()]
    lines = ["duration = 1.0" if ln.startswith("duration =") else ln for ln in lines]
    scenario.write_text("\n".join(lines) + "\n", encoding="utf-8")
    out = CliRunner().invoke(app, ["compare", "--scenario", str(scenario), "--labels", "csmc", "--json"])
    assert out.exit_code == 0, out.output
    assert "warning: csmc: a joint above its rated speed" in out.stderr
    row = json.loads(out.stdout)["rows"][0]
    assert row["max_joint_speed_ratio"] > 1.0
    assert 0.0 < row["overspeed_share"] <= 1.0
    assert row["fastest_joint"] in {b.name for b in preset("bluerov2-heavy-alpha").bodies[1:]}
