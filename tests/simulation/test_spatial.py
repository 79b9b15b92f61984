"""The spatial closed loop (issue 9): bad input, compiled against Python, allocation, the plant, the hold."""

from __future__ import annotations

import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import uvms
from uvms.controllers import GainWarning
from uvms.fields import Invalid
from uvms.scenario import spatial
from uvms.scenario.general import SensorNoise, ThrusterSettings
from uvms.simulation import kernel as SK
from uvms.simulation.general import kernel_tables, pack_general, resolve_general, simulate_general
from uvms.simulation.interrupt import stop_flag
from uvms.simulation.orientation import rpy_quaternion

ROOT = Path(__file__).resolve().parents[2]
QUIET = {
    "current_speed": 0.0,
    "disturbance": (0.0,) * 6,
    "joint_disturbance": 0.0,
    "noise": SensorNoise.off(),
}


@pytest.fixture(autouse=True)
def _no_gain_warning() -> None:
    warnings.simplefilter("ignore", GainWarning)


# --- bad input, before any work ------------------------------------------------------------------


def test_a_task_dimension_the_loop_cannot_provide_is_refused() -> None:
    with pytest.raises(Invalid, match=r"task_dim = 4: must be 2 \(x, y\), 3 \(position\) or 6 \(pose\)"):
        spatial(task_dim=4)
    assert spatial(task_dim=6).task_dim == 6


def test_a_pose_task_the_model_cannot_provide_is_refused() -> None:
    """The planar paper system (x, y, ψ and two joints: 5 DOFs) has no pose to control."""
    with pytest.raises(
        Invalid,
        match=r"task_dim = 6: must be at most what the model provides: 'paper-planar' has a planar base "
        r"and 5 degrees of freedom; a pose \(6\) needs a free base",
    ):
        spatial(model="paper-planar", task_dim=6)


def test_pose_settings_out_of_place_are_refused() -> None:
    with pytest.raises(Invalid, match=r"orientation = \[0\.0, 0\.0, 0\.1\]: is the pose task's"):
        spatial(orientation=(0.0, 0.0, 0.1))
    with pytest.raises(Invalid, match=r"orientation = .*: must be a list of 3 finite numbers"):
        spatial(task_dim=6, orientation=(0.0, 0.1))
    with pytest.raises(ValueError, match=r"orientation_gains = \{'K': 3\.0\}: only a pose task"):
        resolve_general(spatial(), "csmc", orientation_gains={"K": 3.0})


def test_gains_of_the_wrong_length_for_a_pose_task_name_the_field() -> None:
    sc = spatial(task_dim=6)
    with pytest.raises(ValueError, match=r"gains\.csmc\.K = \[1\.0, 2\.0, 3\.0\]: must be one number or 6"):
        resolve_general(sc, "csmc", gains={"K": [1.0, 2.0, 3.0]})
    with pytest.raises(
        ValueError, match=r"orientation_gains\.ctc\.kp = \[1\.0, 2\.0\]: must be one number or 3"
    ):
        resolve_general(sc, "ctc", orientation_gains={"kp": [1.0, 2.0]})
    with pytest.raises(ValueError, match=r"orientation_gains\.ntsmc\.p: not a per-axis gain of NTSMCGains"):
        resolve_general(sc, "ntsmc", orientation_gains={"p": 7})
    with pytest.raises(ValueError, match=r"observer_gamma = \[1\.0, 2\.0, 3\.0\]: must be one number or 6"):
        resolve_general(sc, "nftsmc+do", observer_gamma=[1.0, 2.0, 3.0])


def test_a_pose_task_packs_the_position_and_the_orientation_gains() -> None:
    sc = spatial(task_dim=6)
    run = resolve_general(sc, "csmc", gains={"lam": 3.0}, orientation_gains={"K": [4.0, 5.0, 6.0]})
    np.testing.assert_array_equal(run.gains[:, 0], [2.0, 2.0, 2.0, 4.0, 5.0, 6.0])  # K
    np.testing.assert_array_equal(run.gains[:, 2], [3.0] * 6)  # λ given for every axis
    assert resolve_general(sc, "nftsmc+do").gamma.tolist() == [5.0, 5.0, 5.0, 0.02, 0.02, 0.02]  # γ [1/s]
    assert resolve_general(sc, "nftsmc+do", observer_gain="rate").gamma.tolist() == [5.0] * 6
    np.testing.assert_array_equal(
        resolve_general(sc, "nftsmc+do", observer_gain="diagonal").gamma,
        (1.0, 15.0, 25.0, 2.0, 0.025, 0.0004),
    )
    assert resolve_general(spatial(), "nftsmc+do").gamma.tolist() == [1.0, 15.0, 25.0]


def test_gains_of_the_wrong_length_name_the_field() -> None:
    with pytest.raises(ValueError, match=r"gains\.csmc\.K = \[1\.0, 2\.0\]: must be one number or 3 numbers"):
        resolve_general(spatial(), "csmc", gains={"K": [1.0, 2.0]})
    with pytest.raises(
        ValueError, match=r"observer_gamma = \[1\.0, 2\.0, 3\.0, 4\.0\]: must be one number or 3"
    ):
        resolve_general(spatial(), "nftsmc+do", observer_gamma=[1.0, 2.0, 3.0, 4.0])
    with pytest.raises(ValueError, match=r"gains\.ctc\.lam: not a gain of CTCGains"):
        resolve_general(spatial(), "ctc", gains={"lam": 1.0})
    with pytest.raises(Invalid, match=r"K = -1"):
        resolve_general(spatial(), "csmc", gains={"K": [1.0, -1.0, 1.0]})


def test_gains_per_axis_pack_as_the_planar_rows() -> None:
    run = resolve_general(spatial(), "csmc", gains={"K": [1.0, 2.0, 3.0], "lam": 0.5})
    assert run.gains.shape == (3, 8)
    np.testing.assert_array_equal(run.gains[:, 0], [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(run.gains[:, 2], [0.5, 0.5, 0.5])
    planar = uvms.controllers.CSMCGains(K=(1.0, 2.0), lam=0.5).pack()
    np.testing.assert_array_equal(run.gains[:2], planar)


def test_a_helix_with_no_period_is_refused() -> None:
    for period in (0.0, -3.0):
        with pytest.raises(Invalid, match=r"path\.params\.period = .*: the period must be > 0"):
            spatial(path_params={"period": period})


def test_thruster_settings_out_of_range_are_refused() -> None:
    with pytest.raises(Invalid, match=r"ThrusterSettings\.time_constant = 2\.0: must be less than 1"):
        ThrusterSettings(time_constant=2.0)
    with pytest.raises(Invalid, match=r"thrust_fraction = 1\.5: must be <= 1"):
        ThrusterSettings(thrust_fraction=1.5)
    with pytest.raises(Invalid, match=r'allocation = "ls": must be one of'):
        ThrusterSettings(allocation="ls")
    with pytest.raises(Invalid, match=r"model = \"nope\": must be a preset"):
        spatial(model="nope")


# --- the kernel ----------------------------------------------------------------------------------

SCRIPT = """
import sys, warnings
import numpy as np
warnings.simplefilter("ignore")
from uvms.scenario import spatial
from uvms.simulation.general import simulate_general
m = int(sys.argv[2])
r = simulate_general(spatial(duration=0.1, log_period=0.01, task_dim=m), "nftsmc+do", seed=2)
np.save(sys.argv[1], r.log)
"""


@pytest.mark.parametrize("m", [3, 6])
def test_compiled_and_interpreted_spatial_loop_agree(tmp_path: Path, m: int) -> None:
    logs = []
    for disable in ("0", "1"):
        env = dict(os.environ, NUMBA_DISABLE_JIT=disable)
        path = tmp_path / f"log{disable}.npy"
        subprocess.run([sys.executable, "-c", SCRIPT, str(path), str(m)], env=env, cwd=ROOT, check=True)
        logs.append(np.load(path))
    assert np.abs(logs[0]["e"][:, m - 1]).max() > 0.0
    assert logs[0].size == 10
    for name in logs[0].dtype.names:
        np.testing.assert_allclose(logs[0][name], logs[1][name], rtol=1e-10, atol=1e-12, err_msg=name)


def _rotation(q: np.ndarray) -> np.ndarray:
    from uvms.model.spatial import quat_rotation

    return np.array(quat_rotation(*q)).reshape(3, 3)


@pytest.mark.parametrize("label", ["csmc", "ctc"])
def test_the_pose_loop_holds_a_constant_orientation_while_tracking_the_helix(label: str) -> None:
    """No noise, current, disturbance or model error: the end-effector keeps its initial orientation.

    The oracle is the true end-effector's orientation from the logged q (Multibody's kinematics,
    not the kernel's), against the initial one, next to the same run on a position task, which
    lets it turn.
    """
    mb = uvms.Multibody(spatial().spec())
    turn = {}
    for m in (3, 6):
        sc = spatial(task_dim=m, duration=8.0, log_period=0.05, uncertainty=0.0, **QUIET)
        r = simulate_general(sc, label, seed=0)
        assert r.completed
        R0 = mb.frame_pose(r.q[0], "end_effector")[0]
        angles = []
        for q in r.q:
            Rt = mb.frame_pose(q, "end_effector")[0]
            angles.append(np.degrees(np.arccos(np.clip((np.trace(R0.T @ Rt) - 1) / 2, -1, 1))))
        turn[m] = max(angles)
        if m == 6:
            assert r.metrics.rms < 2e-3  # still on the helix [m]
            assert turn[m] < 0.1, turn
            assert r.metrics.max_orientation_deg == pytest.approx(turn[m], abs=0.02)
            assert r.metrics.rms_orientation_deg < 0.05
    assert turn[3] > 5.0, turn  # without the orientation rows the end-effector turns


def test_the_pose_loop_turns_to_a_given_orientation() -> None:
    """A desired orientation 20° in yaw from the initial one (roll, pitch, yaw in the earth frame)."""
    mb = uvms.Multibody(spatial().spec())
    sc0 = spatial(task_dim=6)
    q0 = pack_general(resolve_general(sc0, "ctc"))[0][0]["q0"][:11]
    R0 = mb.frame_pose(q0, "end_effector")[0]
    yaw0 = np.arctan2(R0[1, 0], R0[0, 0])
    pitch0 = -np.arcsin(R0[2, 0])
    roll0 = np.arctan2(R0[2, 1], R0[2, 2])
    target = (float(roll0), float(pitch0), float(yaw0 + np.radians(20.0)))
    sc = spatial(task_dim=6, orientation=target, duration=6.0, uncertainty=0.0, **QUIET)
    r = simulate_general(sc, "ctc", seed=0)
    Rd = _rotation(np.array(rpy_quaternion(*target)))
    Rt = mb.frame_pose(r.q[-1], "end_effector")[0]
    final = np.degrees(np.arccos(np.clip((np.trace(Rd.T @ Rt) - 1) / 2, -1, 1)))
    assert r.metrics.max_orientation_deg == pytest.approx(20.0, abs=0.5)  # it started 20° away
    assert final < 0.2


@pytest.mark.parametrize("form", ["scheduled", "rate"])
def test_the_pose_observer_with_a_posture_gain_is_stable_in_still_water(form: str) -> None:
    """nftsmc+do on the pose task in still water: the diagonal Γ diverges, Γ with the posture does not.

    No current, disturbance, noise or model error: without the wrist servo the diagonal Γ diverges
    within a second (T_c Γ Λ̂⁻¹ passes 2 as the arm winds; tests/observers/test_rate_gain.py); the
    scheduled form (the pose task's default) and the rate form complete, and with the wrist servo
    (the default) the diagonal Γ as well.
    """
    sc = spatial(task_dim=6, duration=3.0, uncertainty=0.0, **QUIET)
    assert resolve_general(sc, "nftsmc+do").observer_gain == "scheduled"
    assert resolve_general(spatial(), "nftsmc+do").observer_gain == "diagonal"  # m = 3: as before
    with pytest.raises(uvms.errors.SimulationDiverged) as exc:  # without the wrist servo
        simulate_general(sc.replace(joint_servo=False), "nftsmc+do", seed=3, observer_gain="diagonal")
    assert exc.value.result.t_end < 1.5
    # with it (the default) the wrist does not wind (it had turned 303° at the divergence), and the
    # diagonal Γ completes too
    assert exc.value.result.metrics.max_posture_deviation_deg > 200.0
    d = simulate_general(sc, "nftsmc+do", seed=3, observer_gain="diagonal")
    assert d.completed
    assert d.metrics.max_posture_deviation_deg < 30.0
    r = simulate_general(sc, "nftsmc+do", seed=3, observer_gain=form)
    assert r.completed
    assert r.metrics.rms < 2e-3  # [m]
    assert r.metrics.max_roll_pitch_deg < 1.0


@pytest.mark.slow
def test_nftsmc_do_on_the_pose_task_completes_the_scenario() -> None:
    """nftsmc+do (the scheduled form) completes the pose task's scenario, joint_disturbance = 0.

    60 s, seeds 0-4, with a position RMS under 3 mm and below CSMC's on the same seed (the
    observer-less labels measured in docs/spatial.md: 7-21 mm).
    """
    sc = spatial(task_dim=6, joint_disturbance=0.0)
    for seed in range(5):
        r = simulate_general(sc, "nftsmc+do", seed=seed)
        assert r.completed, seed
        assert r.metrics.rms < 3e-3, (seed, r.metrics.rms)  # [m]
        other = simulate_general(sc, "csmc", seed=seed)
        assert r.metrics.rms < other.metrics.rms, seed


def test_an_unknown_observer_gain_is_refused_by_name() -> None:
    with pytest.raises(
        ValueError, match=r"observer_gain = 'fast': must be one of 'diagonal', 'rate', 'scheduled'"
    ):
        resolve_general(spatial(task_dim=6), "nftsmc+do", observer_gain="fast")
    with pytest.raises(ValueError, match=r"observer_gamma = 3.0 on a pose task .* needs observer_gain"):
        resolve_general(spatial(task_dim=6), "nftsmc+do", observer_gamma=3.0)  # 3 kg/s or 3/s?
    assert resolve_general(spatial(), "nftsmc+do", observer_gamma=3.0).gamma.tolist() == [3.0] * 3


@pytest.mark.parametrize("method", ["pseudo-inverse", "bounded"])
def test_with_saturation_no_thrust_exceeds_its_limit(method: str) -> None:
    th = ThrusterSettings(allocation=method, thrust_fraction=0.05)
    sc = spatial(duration=2.0, log_period=0.01, thrusters=th)
    try:
        r = simulate_general(sc, "csmc", seed=0)
    except uvms.errors.SimulationDiverged as exc:  # a saturated run may drift away; its log holds
        r = exc.result
    spec = sc.spec()
    hi = np.array([0.05 * spec.curves[t.curve].max_forward for t in spec.thrusters])
    lo = np.array([-0.05 * spec.curves[t.curve].max_reverse for t in spec.thrusters])
    for T in (r.thrust_commanded, r.thrust):
        assert np.all(hi + 1e-12 >= T)
        assert np.all(lo - 1e-12 <= T)
    assert np.any(np.isclose(r.thrust_commanded, hi) | np.isclose(r.thrust_commanded, lo))
    assert r.metrics.saturation_share > 0.1
    assert r.metrics.saturated


def _python_rk4(mb: uvms.Multibody, q: np.ndarray, v: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """RK4 in Python, a free base by Runge-Kutta-Munthe-Kaas (scipy's rotations, not the kernel's).

    Joints as vectors; the base's position as ``ẋ = R ν₁``, its attitude as ``R = R₀ exp(Θ)`` with
    ``Θ̇ = ω + ½ Θ × ω + (1/12) Θ × (Θ × ω)`` (Munthe-Kaas 1999).
    """
    zero = np.zeros(mb.nv)
    R0 = Rotation.from_quat(q[[4, 5, 6, 3]])

    def pose(h: float, k: np.ndarray, rates: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        theta = h * k[3:]
        out = q.copy()
        out[:3] += h * k[:3]
        x, y, z, w = (R0 * Rotation.from_rotvec(theta)).as_quat()
        out[3:7] = (w, x, y, z)
        out[7:] += h * rates[6:]
        return out, theta

    def base_rate(qs: np.ndarray, vs: np.ndarray, theta: np.ndarray) -> np.ndarray:
        omega = vs[3:6]
        c = np.cross(theta, omega)
        return np.r_[
            Rotation.from_quat(qs[[4, 5, 6, 3]]).as_matrix() @ vs[:3],
            omega + 0.5 * c + np.cross(theta, c) / 12,
        ]

    a1 = mb.forward_dynamics(q, v, zero)
    k1 = base_rate(q, v, np.zeros(3))
    v2 = v + 0.5 * dt * a1
    q2, th = pose(0.5 * dt, k1, v)
    a2 = mb.forward_dynamics(q2, v2, zero)
    k2 = base_rate(q2, v2, th)
    v3 = v + 0.5 * dt * a2
    q3, th = pose(0.5 * dt, k2, v2)
    a3 = mb.forward_dynamics(q3, v3, zero)
    k3 = base_rate(q3, v3, th)
    v4 = v + dt * a3
    q4, th = pose(dt, k3, v3)
    a4 = mb.forward_dynamics(q4, v4, zero)
    k4 = base_rate(q4, v4, th)
    q_next, _ = pose(dt, (k1 + 2 * k2 + 2 * k3 + k4) / 6, (v + 2 * v2 + 2 * v3 + v4) / 6)
    return q_next, v + dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4)


def test_with_control_off_the_plant_is_multibody_and_rk4() -> None:
    """No command, current, disturbance or noise: the kernel's plant against Multibody (CRBA) + RK4 (RKMK)."""
    sc = spatial(duration=0.2, log_period=0.01, posture=(0.3, -0.8, -0.2, 0.5), **QUIET)
    C, true, model = pack_general(resolve_general(sc, "csmc"))
    c = C[0]
    c["control"] = 0
    c["v0"][:10] = [0.1, -0.05, 0.02, 0.1, -0.2, 0.15, 0.5, -0.4, 0.3, 1.0]
    log = np.zeros(20, SK.LOG)
    out = np.zeros(1, SK.OUT)
    tables = kernel_tables(true, model)
    state = np.zeros(1, SK.WORK)
    rng = uvms.rng.seed_state(0)
    assert SK.run(*tables, C, state, rng, log, out, C[0]["n_ctrl"], stop_flag()) == 0
    mb = uvms.Multibody(sc.spec())
    q = c["q0"][:11].copy()
    v = c["v0"][:10].copy()
    for step in range(100):
        if step % 5 == 0:
            row = log[step // 5]
            np.testing.assert_allclose(row["q"][:11], q, rtol=0, atol=1e-11)
            np.testing.assert_allclose(row["v"][:10], v, rtol=0, atol=1e-10)
        q, v = _python_rk4(mb, q, v, sc.dt)
    np.testing.assert_allclose(out[0]["q_end"][:11], q, rtol=0, atol=1e-11)
    assert np.abs(q - c["q0"][:11]).max() > 0.01  # it moved
    assert abs(np.linalg.norm(q[3:7]) - 1.0) < 1e-14


def test_roll_pitch_hold_does_something() -> None:
    tilt = {}
    for hold in (True, False):
        r = simulate_general(spatial(duration=15.0, roll_pitch_hold=hold), "nftsmc+do", seed=0)
        tilt[hold] = r.metrics.max_roll_pitch_deg
    assert tilt[True] < 0.7 * tilt[False], tilt


def test_ctrl_c_keeps_what_was_computed() -> None:
    C, true, model = pack_general(resolve_general(spatial(duration=1.0), "csmc"))
    stop = stop_flag()
    stop[0] = 1
    out = np.zeros(1, SK.OUT)
    status = SK.run(
        *kernel_tables(true, model),
        C, np.zeros(1, SK.WORK), uvms.rng.seed_state(0), np.zeros(5, SK.LOG), out, C[0]["n_ctrl"], stop,
    )  # fmt: skip
    assert status == SK.STATUS["interrupted"]
    assert out[0]["t_end"] == 0.0
    np.testing.assert_array_equal(out[0]["q_end"][:11], C[0]["q0"][:11])


def test_a_diverging_run_stops_and_keeps_its_state() -> None:
    # 3 kN on the vehicle, 60 times what its thrusters can push: it leaves |v| <= 5 m/s within 0.1 s
    sc = spatial(duration=5.0, divergence_bound=5.0, disturbance=(3000.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    with pytest.raises(uvms.errors.SimulationDiverged) as info:
        simulate_general(sc, "csmc", seed=0)
    r = info.value.result
    assert not r.completed
    assert r.status == "diverged"
    assert 0.0 < r.t_end < 0.1
    assert np.all(np.isfinite(r.q_end))
    assert np.all(np.abs(r.v_end) <= 5.0)
    assert np.abs(r.v_end).max() > 4.0
    assert r.t[-1] <= r.t_end


# --- the joint servos and the posture metric ------------------------------------------------------

WRIST = 3  # joint B, the Alpha's wrist (q[10], v[9])
STILL_PATH = {"r": 1e-4, "rise": 0.0, "period": 1000.0}  # a helix that barely moves: a station


def _wrist_run(**changes: object) -> uvms.simulation.general.SpatialResult:
    """Still water, exact sensors and model, the scenario's 0.05 N m on every joint, CTC on a station."""
    quiet = {**QUIET, "joint_disturbance": 0.05}
    sc = spatial(duration=20.0, uncertainty=0.0, path_params=STILL_PATH, **quiet).replace(**changes)
    return simulate_general(sc, "ctc", seed=0)


def test_the_wrist_servo_s_steady_state_is_its_closed_form() -> None:
    """At rest, the wrist's torques balance: ``d − K_p dev_w − K (M dev)_w = 0`` without the integral.

    The wrist lies on the end-effector's axis, outside the position task (its column of J is zero,
    its row of P_N the unit row), and with an exact model the bias forces cancel: what is left is
    the servo, the rates' stiffness ``K (M̂ dev)_w`` (M from Multibody at the final state) and the
    disturbance d. The oracle gives ``dev_w = (d − K Σ_{j≠w} M_wj dev_j) / (K_p + K M_ww)``; with
    the servo off the same balance puts the wrist tens of radians away.
    """
    d = 0.05
    kp = 0.2
    K = spatial().joint_stiffness
    mb = uvms.Multibody(spatial().spec())
    posture = spatial().joint_posture()
    for servo, gains in ((True, {"joint_kp": (0.0, 0.0, 0.0, kp), "joint_ki": (0.0,) * 4}), (False, {})):
        r = _wrist_run(joint_servo=servo, **gains)
        assert r.completed
        dev = r.q_end[7:] - posture
        M = mb.mass_matrix(r.q_end)[6:, 6:]
        rest = K * (M[WRIST] @ dev - M[WRIST, WRIST] * dev[WRIST])
        stiffness = (kp if servo else 0.0) + K * M[WRIST, WRIST]
        if servo:
            assert abs(r.v_end[6 + WRIST]) < 1e-4  # at rest (the pitch joints settle more slowly)
            assert dev[WRIST] == pytest.approx((d - rest) / stiffness, rel=1e-3)
            assert dev[WRIST] == pytest.approx(d / kp, rel=0.01)  # the servo's share: 99.6 %
        else:  # 20 s is not yet rest at the rates' 2 rad/s (wrist rate ~0.03 rad/s)
            assert dev[WRIST] == pytest.approx((d - rest) / stiffness, rel=3e-3)
            assert dev[WRIST] > 100.0  # [rad]: ~ d / (K M_ww) = 144 rad, the winding the servo stops


def test_the_wrist_servo_s_integral_leaves_no_deviation() -> None:
    """With the default servo (K_i > 0) the constant torque leaves none; its peak is the transient's."""
    r = _wrist_run()
    assert r.completed
    dev = r.q_end[7:] - spatial().joint_posture()
    assert abs(dev[WRIST]) < 1e-5, dev  # against d / K_p = 0.48 rad without the integral
    wrist = np.degrees(np.abs(r.q[:, 7 + WRIST] - spatial().joint_posture()[WRIST]))
    # the transient of the step at t = 0: 24.6° (the sampled loop alone on 0.82 M_ww: 21.5°; the
    # coupling with the moving arm adds the rest); the log is at 20 Hz
    assert 15.0 < wrist.max() < 30.0, wrist.max()


def test_the_posture_metric_is_the_max_over_the_joints_at_every_step() -> None:
    """``max_posture_deviation_deg`` against the q logged every control period, with and without servo.

    The kernel takes it at every RK4 step: at least the logged rows' max, at most a period's motion
    above it, and the same whatever the log's period (a sweep logs at its trace period).
    """
    posture = spatial().joint_posture()
    values = {}
    for servo in (True, False):
        sc = spatial(duration=5.0, joint_servo=servo, log_period=0.01)
        r = simulate_general(sc, "nftsmc+do", seed=0)
        q = np.vstack([r.q[:, 7:], r.q_end[7:]])
        logged = float(np.degrees(np.abs(q - posture).max()))
        assert logged <= r.metrics.max_posture_deviation_deg <= 1.05 * logged
        sparse = simulate_general(sc.replace(log_period=0.5), "nftsmc+do", seed=0)
        assert sparse.metrics.max_posture_deviation_deg == r.metrics.max_posture_deviation_deg
        values[servo] = r.metrics.max_posture_deviation_deg
    assert values[False] > 1000.0  # the wrist winding, 5 s in: no longer silent
    assert values[True] < 100.0, values
    from uvms.comparison import compare_spatial

    row = compare_spatial(spatial(duration=0.5), ("csmc",), seed=0).rows()[0]
    r = simulate_general(spatial(duration=0.5), "csmc", seed=0)
    assert row["max_posture_deviation_deg"] == r.metrics.max_posture_deviation_deg > 0.0


def _sampled_pid_radius(J: float, kp: float, kd: float, ki: float, T: float) -> float:
    """Spectral radius of the sampled PID on ``J q̈ = u`` (exact ZOH; the integral with the sample)."""
    A = np.array([[1.0, T, 0.0], [0.0, 1.0, 0.0], [T, 0.0, 1.0]])  # (dev, rate, ∫dev before the sample)
    B = np.array([T * T / (2 * J), T / J, 0.0])
    gain = np.array([kp + ki * T, kd, ki])  # u = −K_p dev − K_d v − K_i (S + T dev)
    return float(np.abs(np.linalg.eigvals(A - np.outer(B, gain))).max())


def test_the_default_wrist_servo_is_its_rule_and_stable_at_the_control_period() -> None:
    """The defaults: the triple pole at ω on the wrist's M_ww (from the model), stable down to 0.4 M_ww."""
    from uvms.scenario.general import JOINT_SERVO_BANDWIDTH, WRIST_INERTIA

    sc = spatial()
    mb = uvms.Multibody(sc.spec())
    for posture in ((0.0, -0.5, -0.5, 0.0), (1.0, 0.3, -1.2, 2.0)):
        q = np.zeros(11)
        q[3] = 1.0
        q[7:] = posture
        assert mb.mass_matrix(q)[9, 9] == pytest.approx(WRIST_INERTIA, rel=2e-3)
    w = JOINT_SERVO_BANDWIDTH
    J = WRIST_INERTIA
    gains = sc.servo_gains()
    kp, kd, ki = (float(g[WRIST]) for g in gains)
    assert (kp, kd, ki) == pytest.approx((3 * J * w**2, 3 * J * w, J * w**3), rel=5e-3)
    assert all(tuple(g[:3]) == (0.0, 0.0, 0.0) for g in gains)
    T = sc.control_period
    for share in (1.0, 0.82, 0.5, 0.4):
        assert _sampled_pid_radius(share * J, kp, kd, ki, T) < 0.9, share
    assert _sampled_pid_radius(0.25 * J, kp, kd, ki, T) > 1.0  # the margin is finite: the oracle can fail
    # effective wrist inertia 1/(M⁻¹)_ww at the posture, the share quoted in the docs
    q = pack_general(resolve_general(sc, "csmc"))[0][0]["q0"][:11]
    share = 1.0 / np.linalg.inv(mb.mass_matrix(q))[9, 9] / J
    assert 0.75 < share < 0.9, share


def test_joint_servo_gains_of_the_wrong_shape_name_the_field() -> None:
    for name, value in (("joint_kp", (1.0, 2.0)), ("joint_kd", (0.0, 0.0, 0.0, -1.0))):
        with pytest.raises(Invalid) as info:
            spatial(**{name: value})
        assert name in str(info.value)


# --- the figures -------------------------------------------------------------------------

LABELS = ("csmc", "ntsmc", "nftsmc", "nftsmc+do", "ctc")


@pytest.mark.slow
def test_every_controller_completes_the_spatial_scenario_and_the_observer_wins() -> None:
    rms = {label: [] for label in LABELS}
    for seed in range(5):
        for label in LABELS:
            r = simulate_general(spatial(), label, seed=seed)
            assert r.completed
            assert r.t_end == pytest.approx(60.0)
            assert r.metrics.max_roll_pitch_deg < 5.0, (label, seed, r.metrics)
            assert r.metrics.thrust_energy > 0.0
            wrist = np.degrees(np.abs(r.q[:, 7 + WRIST] - spatial().joint_posture()[WRIST])).max()
            assert wrist < 30.0, (label, seed, wrist)  # the servo holds it (without: thousands of degrees)
            assert r.metrics.max_posture_deviation_deg >= wrist
            rms[label].append(r.metrics.rms)
        best = min(LABELS, key=lambda lab: rms[lab][-1])
        assert best == "nftsmc+do", (seed, {k: v[-1] for k, v in rms.items()})


def test_a_pose_run_reports_its_orientation_apart_in_rows_and_log_columns() -> None:
    from uvms.comparison import compare_spatial
    from uvms.io import spatial_log_frame

    sc = spatial(task_dim=6, duration=0.5, uncertainty=0.0, **QUIET)
    rows = compare_spatial(sc, ("csmc",), seed=0).rows()
    r = simulate_general(sc, "csmc", seed=0)
    assert rows[0]["rms"] == r.metrics.rms
    assert rows[0]["rms_orientation_deg"] == r.metrics.rms_orientation_deg
    assert rows[0]["max_orientation_deg"] >= rows[0]["rms_orientation_deg"] > 0.0
    assert {"rms_x", "rms_y", "rms_z"} <= set(rows[0])
    # rms is the position's alone: the norm of the first three axes' RMS
    assert r.metrics.rms == pytest.approx(float(np.hypot.reduce(r.metrics.rms_axes[:3])), rel=1e-12)
    frame = spatial_log_frame(r)
    assert list(frame.columns[frame.columns.str.startswith("e_o")]) == ["e_ox", "e_oy", "e_oz"]
    assert "rms_orientation_deg" not in compare_spatial(spatial(duration=0.1), ("csmc",), seed=0).rows()[0]


def test_a_position_run_s_metrics_have_no_pose_fields() -> None:
    """Rows and sweep tables built from ``to_dict`` keep their columns on a position task."""
    r = simulate_general(spatial(duration=0.1), "csmc", seed=0)
    d = r.metrics.to_dict()
    assert "rms_orientation_deg" not in d
    assert "max_orientation_deg" not in d
    assert r.metrics.rms_orientation_deg is None
