"""The general closed loop on every machine: free, planar or fixed base; thrusters or direct actuation."""

from __future__ import annotations

import math
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from uvms.controllers import GainWarning
from uvms.fields import Invalid
from uvms.model.multibody.system import Multibody
from uvms.models import PRESETS, preset, to_toml
from uvms.scenario import spatial
from uvms.scenario.general import REFERENCE_REACH, DirectSettings, SensorNoise, arm_geometry
from uvms.simulation.general import simulate_general

QUIET = {"current_speed": 0.0, "joint_disturbance": 0.0, "noise": SensorNoise.off()}
"""Still water, no joint disturbance, exact sensors (the base's disturbance is the machine's)."""
SHORT = {"duration": 2.0}
ARM = {"model": "alpha5-fixed"}
PLANAR = {"model": "paper-planar"}


@pytest.fixture(autouse=True)
def _no_gain_warning() -> None:
    warnings.simplefilter("ignore", GainWarning)


# --- the defaults follow the machine ----------------------------------------------------------------


@pytest.mark.parametrize(
    ("model", "actuation", "task_dim", "disturbance"),
    [
        ("bluerov2-heavy-alpha", "thrusters", 3, (4.0, 2.0, -1.0, 0.2, 0.2, 0.3)),
        ("alpha5-fixed", "direct", 3, (0.0,) * 6),
        ("paper-planar", "direct", 2, (4.0, 2.0, 0.0, 0.0, 0.0, 0.3)),
        ("paper-planar-thrusters", "thrusters", 2, (4.0, 2.0, 0.0, 0.0, 0.0, 0.3)),
    ],
)
def test_the_defaults_follow_the_machine(
    model: str, actuation: str, task_dim: int, disturbance: tuple[float, ...]
) -> None:
    sc = spatial(model=model)
    assert (sc.actuation, sc.task_dim, sc.disturbance) == (actuation, task_dim, disturbance)


def test_a_new_model_by_replace_takes_its_own_defaults_unless_given() -> None:
    """``replace(model=...)`` re-derives the defaults left out; a value given stays (and is checked)."""
    moved = spatial().replace(model="paper-planar")
    assert (moved.actuation, moved.task_dim, moved.disturbance[2]) == ("direct", 2, 0.0)
    with pytest.raises(
        Invalid, match=r"disturbance = \[4\.0, 2\.0, -1\.0, 0\.2, 0\.2, 0\.3\]: must be 0 on "
    ):
        spatial(disturbance=(4.0, 2.0, -1.0, 0.2, 0.2, 0.3)).replace(model="alpha5-fixed")


def test_the_alpha_s_reach_is_the_reference_and_a_fixed_base_path_starts_at_the_end_effector() -> None:
    spec = preset("alpha5-fixed")
    sc = spatial(**ARM)
    p_ee, _, reach = arm_geometry(spec, sc.joint_posture(spec), "end_effector")
    assert reach == pytest.approx(REFERENCE_REACH, abs=0.005)  # the Alpha 5's, joint E to the jaw tip
    start = sc.path_spec().evaluate(0.0)[0, :3]
    assert np.allclose(start, p_ee, atol=1e-12)
    assert sc.path_spec().params["r"] == pytest.approx(0.1 * reach / REFERENCE_REACH)
    for kind in ("circle", "figure8", "lemniscate"):  # every kind left out starts there too
        assert np.allclose(sc.replace(path=kind).path_spec().evaluate(0.0)[0, :3], p_ee, atol=1e-12), kind


# --- bad input, one line each, before any work ------------------------------------------------------


def test_thrusters_on_a_machine_without_them_are_refused() -> None:
    with pytest.raises(
        Invalid,
        match=r"actuation = \"thrusters\": 'alpha5-fixed' has no thrusters \(fixed base\): use direct",
    ):
        spatial(model="alpha5-fixed", actuation="thrusters")


def test_thrusters_that_lack_rank_for_the_base_are_refused(tmp_path: Path) -> None:
    """A BlueROV2 Heavy whose thrusters control surge, sway and heave alone cannot turn to hold yaw."""
    spec = replace(preset("bluerov2-heavy-alpha"), thruster_dofs=("surge", "sway", "heave"))
    path = tmp_path / "m.toml"
    path.write_text(to_toml(spec), encoding="utf-8")
    with pytest.raises(
        Invalid,
        match=r"must control surge, sway, heave, yaw .*: its thruster_dofs are surge, sway, heave, "
        r"without yaw$",
    ):
        spatial(model=str(path))


def test_thrusters_whose_allocation_lacks_rank_are_refused_with_the_rank(tmp_path: Path) -> None:
    """The Heavy's four vertical thrusters alone give heave, roll and pitch: rank 3 of 6, one line."""
    from typer.testing import CliRunner

    from uvms.cli import app

    spec = preset("bluerov2-heavy-alpha")
    vertical = tuple(t for t in spec.thrusters if abs(t.direction[2]) > 0.9)
    assert len(vertical) == 4
    declared = to_toml(replace(spec, thrusters=vertical, thruster_dofs=("heave", "roll", "pitch")))
    path = tmp_path / "m.toml"
    path.write_text(declared.replace('thruster_dofs = ["heave", "roll", "pitch"]\n', ""), encoding="utf-8")
    result = CliRunner().invoke(app, ["simulate", "--model", str(path), "--duration", "1"])
    assert result.exit_code == 1
    assert "Traceback" not in result.output
    line = " ".join(result.output.split())
    assert (
        "the allocation matrix has rank 3 on the controlled degrees of freedom (surge, sway, heave, roll"
        in line
    )
    # declared to control what they can, they still lack what the task and the station need
    path.write_text(declared, encoding="utf-8")
    with pytest.raises(
        Invalid,
        match=r"must control surge, sway, heave, yaw .*: its thruster_dofs are heave, roll, pitch, "
        r"without surge, sway, yaw$",
    ):
        spatial(model=str(path))


def test_a_fixed_base_asked_to_move_is_refused() -> None:
    with pytest.raises(
        Invalid, match=r"disturbance = .*: must be 0 on every row: a fixed base does not move"
    ):
        spatial(model="alpha5-fixed", disturbance=(1.0, 0.0, 0.0, 0.0, 0.0, 0.0))


def test_a_planar_base_asked_for_z_is_refused() -> None:
    with pytest.raises(Invalid, match=r"task_dim = 3: must be 2 \(x, y\) on 'paper-planar': a planar base"):
        spatial(model="paper-planar", task_dim=3)
    with pytest.raises(Invalid, match=r"disturbance = .*: must be 0 on Z, M: a planar base moves in x, y, ψ"):
        spatial(model="paper-planar", disturbance=(1.0, 0.0, 2.0, 0.0, 1.0, 0.0))


def test_a_pose_task_off_a_free_base_is_refused() -> None:
    with pytest.raises(
        Invalid, match=r"task_dim = 6: .*'alpha5-fixed' has a fixed base .* needs a free base"
    ):
        spatial(model="alpha5-fixed", task_dim=6)


def test_a_direct_limit_of_the_wrong_length_is_refused() -> None:
    with pytest.raises(Invalid, match=r"direct\.limit = \[1\.0, 2\.0\]: must be one number or 3"):
        spatial(model="paper-planar", direct=DirectSettings(limit=(1.0, 2.0)))
    with pytest.raises(Invalid, match=r"DirectSettings\.limit = -1\.0: must be greater than 0"):
        DirectSettings(limit=-1.0)


def test_a_path_out_of_the_fixed_arm_s_reach_is_refused() -> None:
    with pytest.raises(
        Invalid,
        match=r"path_params = \{cx = 1\.0\}: the path starts at \(1\.1, .*beyond the arm's reach of 0\.4",
    ):
        spatial(model="alpha5-fixed", path_params={"cx": 1.0})


# --- every base ---------------------------------------------------------------------------------------


@pytest.mark.slow
@pytest.mark.parametrize("label", ["csmc", "nftsmc+do"])
def test_a_fixed_base_never_moves_and_the_arm_tracks(label: str) -> None:
    r = simulate_general(spatial(**ARM, **QUIET, duration=10.0), label, seed=0)
    assert r.completed
    body = Multibody(r.spec)
    assert r.q.shape[1] == body.nq == 4  # the joints alone: there is no base coordinate to move
    for q in r.q[::20]:
        R, p = body.frame_pose(q, "base")
        assert np.array_equal(R, np.eye(3))
        assert np.array_equal(p, np.zeros(3))
    assert (
        r.metrics.rms < 1e-3
    )  # [m] on a 10 cm helix in still water: measured 0.074 mm (csmc), 0.058 (nftsmc+do)
    assert r.metrics.max_roll_pitch_deg == 0.0
    assert r.metrics.thrust_energy == 0.0


@pytest.mark.parametrize("model", ["paper-planar", "paper-planar-thrusters"])
def test_a_planar_base_stays_in_its_plane(model: str) -> None:
    r = simulate_general(spatial(model=model, **SHORT), "csmc", seed=0)
    assert r.completed
    body = Multibody(r.spec)
    for q in r.q[::5]:
        R, p = body.frame_pose(q, "vehicle")
        assert p[2] == 0.0
        assert np.array_equal(R[2], [0.0, 0.0, 1.0])
        assert R[0, 2] == R[1, 2] == 0.0
    assert np.ptp(r.q[:, 0]) > 0.0
    assert np.ptp(r.q[:, 2]) > 0.0
    assert r.metrics.max_roll_pitch_deg == 0.0


# --- direct actuation ---------------------------------------------------------------------------------


def test_the_direct_lag_is_its_closed_form() -> None:
    """A held command τ_c from rest gives τ_c (1 − e^{−t/T}); each RK4 step applies its mean.

    The plant's first step gets the mean over [0, dt], ``τ_c (1 − T/dt (1 − e^{−dt/T}))``; at the next
    control sample the actuator has reached ``τ_0 (1 − e^{−T_c/T})`` and its first step's mean is
    ``τ_1 + (τ_0 (1 − e^{−T_c/T}) − τ_1) T/dt (1 − e^{−dt/T})``.
    """
    T = 0.05
    sc = spatial(**PLANAR, **QUIET, duration=0.1, log_period=0.01, direct=DirectSettings(time_constant=T))
    r = simulate_general(sc, "csmc", seed=0)
    dt, Tc = sc.dt, sc.control_period
    g = T / dt * (1.0 - math.exp(-dt / T))
    c0, c1 = r.tau_commanded[0, :3], r.tau_commanded[1, :3]
    assert np.all(np.abs(c0) > 1.0)  # a command to follow
    np.testing.assert_allclose(r.tau_achieved[0, :3], c0 * (1.0 - g), rtol=1e-12)
    reached = c0 * (1.0 - math.exp(-Tc / T))
    np.testing.assert_allclose(r.tau_achieved[1, :3], c1 + (reached - c1) * g, rtol=1e-12)
    np.testing.assert_array_equal(r.tau_achieved[:, 3:], r.tau_commanded[:, 3:])  # the joints: no lag


def test_direct_limits_clip_and_count_in_the_saturation_share() -> None:
    free = simulate_general(spatial(**PLANAR, **SHORT), "csmc", seed=0)
    assert free.metrics.saturation_share == 0.0
    peak = np.abs(free.tau_commanded[:, :3]).max(axis=0)
    limit = tuple(0.5 * peak)
    r = simulate_general(spatial(**PLANAR, **SHORT, direct=DirectSettings(limit=limit)), "csmc", seed=0)
    assert r.completed
    # the command itself saturates (as the paper's planar kernel logs it), and the plant gets it unlagged
    assert np.all(np.abs(r.tau_commanded[:, :3]) <= np.array(limit))
    np.testing.assert_array_equal(np.abs(r.tau_commanded[:, :3]).max(axis=0), limit)
    np.testing.assert_array_equal(r.tau_achieved, r.tau_commanded)
    assert 0.0 < r.metrics.saturation_share <= 1.0


# --- every shipped machine ----------------------------------------------------------------------------


@pytest.mark.parametrize("name", PRESETS)
def test_every_shipped_machine_completes_a_short_run(name: str) -> None:
    changes: dict[str, object] = {"model": name, "duration": 1.0}
    if name == "rexrov":
        changes["dt"] = 2e-4  # its forearm roll's friction (uvms.simulation.general.warn_stiff_joints)
    if name == "bluerov2-heavy":
        changes["end_effector"] = "vehicle"  # no arm: the vehicle's own position is the task
    r = simulate_general(spatial(**changes), "nftsmc+do", seed=1)
    assert r.completed
    assert r.metrics.rms < 0.05
