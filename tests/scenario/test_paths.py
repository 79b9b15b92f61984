"""Spatial paths: the formulas' derivatives by finite differences, their shapes, and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uvms.scenario.paths import PATH_KINDS, GeneralPath


@pytest.mark.parametrize("kind", list(PATH_KINDS))
@pytest.mark.parametrize("tilt", [0.0, 0.7])
def test_velocity_and_acceleration_are_the_derivatives(kind: str, tilt: float) -> None:
    """Central differences of the position (and velocity) converge to the formula at order h²."""
    path = GeneralPath(kind, {"tilt": tilt} if kind == "lemniscate" else {})
    t = np.linspace(0.3, 57.0, 23)
    errors = []
    for h in (1e-2, 5e-3):
        ahead, here, behind = path.evaluate(t + h), path.evaluate(t), path.evaluate(t - h)
        dv = (ahead[:, 0:3] - behind[:, 0:3]) / (2 * h) - here[:, 3:6]
        da = (ahead[:, 3:6] - behind[:, 3:6]) / (2 * h) - here[:, 6:9]
        errors.append(max(np.abs(dv).max(), np.abs(da).max()))
    assert errors[1] < 1e-6
    assert errors[0] / errors[1] == pytest.approx(4.0, rel=0.05)  # second order


def test_helix_geometry() -> None:
    path = GeneralPath("helix", {"cx": 1.0, "cy": 2.0, "cz": 3.0, "r": 0.2, "rise": 0.1, "period": 20.0})
    x = path.evaluate(np.linspace(0.0, 40.0, 401))
    radius = np.hypot(x[:, 0] - 1.0, x[:, 1] - 2.0)
    assert np.allclose(radius, 0.2, rtol=0, atol=1e-15)
    assert x[0, :3].tolist() == pytest.approx([1.2, 2.0, 3.0])
    assert x[-1, 2] == pytest.approx(3.0 - 2 * 0.1)  # two laps, 0.1 m up (−z) each
    speed = np.linalg.norm(x[:, 3:6], axis=1)
    assert np.allclose(speed, math.hypot(0.2 * 2 * math.pi / 20.0, 0.1 / 20.0))


def test_lemniscate_lies_in_its_tilted_plane_and_closes() -> None:
    tilt = 0.5
    path = GeneralPath("lemniscate", {"cy": 1.0, "cz": 2.0, "tilt": tilt, "period": 10.0})
    x = path.evaluate(np.linspace(0.0, 10.0, 201))
    normal = np.array([0.0, -math.sin(tilt), math.cos(tilt)])
    assert np.allclose((x[:, :3] - [0.5, 1.0, 2.0]) @ normal, 0.0, atol=1e-15)
    assert np.allclose(x[0, :3], x[-1, :3], atol=1e-12)
    assert np.allclose(x[0, :3], [0.5, 1.0, 2.0])  # starts at its centre


@pytest.mark.parametrize(
    ("kind", "params", "match"),
    [
        ("helix", {"period": 0.0}, r"path.params.period = 0.0: the period must be > 0"),
        ("helix", {"period": -5.0}, r"path.params.period = -5.0: the period must be > 0"),
        ("helix", {"r": 0.0}, r"path.params.r = 0.0: the radius must be > 0"),
        ("lemniscate", {"a": -1.0}, r"path.params.a = -1.0: the half length must be > 0"),
        ("helix", {"tilt": 0.1}, r"path.params.tilt: not a parameter of a helix"),
        ("helix", {"r": float("nan")}, r"path.params.r = nan: must be a finite number"),
        ("spiral", {}, r"path.kind = 'spiral': must be one of helix, lemniscate"),
        (
            "circle",
            {"rise": 0.1},
            r"path.params.rise: not a parameter of a circle \(it has cx, cy, cz, r, period\)",
        ),
        ("figure8", {"tilt": 0.1}, r"path.params.tilt: not a parameter of a figure8"),
        ("circle", {"r": -0.1}, r"path.params.r = -0.1: the radius must be > 0"),
    ],
)
def test_bad_paths_are_refused(kind: str, params: dict[str, float], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        GeneralPath(kind, params)


def test_the_paper_path_is_the_planar_scenario_s_at_its_depth() -> None:
    """The ``paper`` kind is :mod:`uvms.scenario.trajectories`' paper path (its x, y and their rates)."""
    from uvms.scenario.trajectories import Trajectory

    t = np.linspace(0.0, 400.0, 97)
    here = GeneralPath("paper", {"cz": 0.25}).evaluate(t)
    planar = Trajectory().evaluate(t)  # the paper's kind and numbers
    np.testing.assert_allclose(here[:, [0, 1, 3, 4, 6, 7]], planar, rtol=0, atol=1e-12)
    assert np.all(here[:, 2] == 0.25)
    assert np.all(here[:, [5, 8]] == 0.0)
    assert here[0, :2].tolist() == pytest.approx([-1.5, 0.0])  # the paper's start, at rest


@pytest.mark.parametrize(
    ("kind", "planar", "params"),
    [
        ("circle", {"cx": 1.3, "cy": -0.4, "r": 0.7}, {"cx": 1.3 - 0.7, "cy": -0.4, "r": 0.7}),
        ("figure8", {"cx": 1.3, "cy": -0.4, "a": 0.9, "b": 0.5}, {"cx": 1.3, "cy": -0.4, "a": 0.9, "b": 0.5}),
    ],
)
def test_the_circle_and_figure_eight_are_the_planar_scenario_s_at_their_depth(
    kind: str, planar: dict[str, float], params: dict[str, float]
) -> None:
    """The general ``circle`` and ``figure8`` are the planar kinds' formulas in the plane z = cz.

    The general circle's centre is r behind the planar ``cx``, which names the planar circle's start.
    """
    from uvms.scenario.trajectories import Trajectory

    omega = 2 * math.pi / 25.0
    t = np.linspace(0.0, 60.0, 121)
    here = GeneralPath(kind, {**params, "cz": 0.4, "period": 25.0}).evaluate(t)
    there = Trajectory(kind, {**planar, "omega": omega}).evaluate(t)
    np.testing.assert_allclose(here[:, [0, 1, 3, 4, 6, 7]], there, rtol=0, atol=1e-12)
    assert np.all(here[:, 2] == 0.4)
    assert np.all(here[:, [5, 8]] == 0.0)


@pytest.mark.parametrize(
    ("kind", "base", "held"), [("circle", "helix", "rise"), ("figure8", "lemniscate", "tilt")]
)
def test_a_held_kind_packs_its_base_kind_with_the_held_parameter(kind: str, base: str, held: str) -> None:
    """What the compiled formula reads: the base kind's array with the held parameter at 0."""
    params = dict(zip(PATH_KINDS[kind].names, (0.3, -0.2, 1.1, 0.25, 17.0, 33.0), strict=False))
    index, packed = GeneralPath(kind, params).pack()
    base_index, base_packed = GeneralPath(base, {**params, held: 0.0}).pack()
    assert index == base_index
    assert packed.tolist() == base_packed.tolist()
    assert GeneralPath(kind).params == dict(
        zip(PATH_KINDS[kind].names, PATH_KINDS[kind].defaults, strict=True)
    )
