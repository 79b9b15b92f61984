"""Prescribed joint motion: physics, the core's forward and inverse dynamics, RK4's order, bad input."""

from __future__ import annotations

import dataclasses
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from uvms import Multibody
from uvms.errors import SimulationDiverged, SimulationInterrupted
from uvms.models import Base, ModelSpec, preset
from uvms.simulation.joint_trajectory import GapWarning, JointTrajectory
from uvms.simulation.prescribed import JointSpeedWarning, initial_pose, replay

ROOT = Path(__file__).resolve().parents[2]

FAST = pytest.mark.filterwarnings("ignore::uvms.simulation.prescribed.JointSpeedWarning")
"""For the physics tests: motions faster than the Alpha's rated 0.5 rad/s, warned by design."""

ALPHA = ("m2_1_1_link", "m2_joint_link", "m2_1_2_link", "m1_link")


@pytest.fixture(scope="module")
def rov() -> ModelSpec:
    return preset("bluerov2-heavy-alpha")


def fixed_base(spec: ModelSpec) -> ModelSpec:
    return dataclasses.replace(spec, base=Base(body=spec.base.body, joint="fixed"), thrusters=(), curves={})


def sines(t: np.ndarray, amp: float = 0.3, w: float = 2.0) -> dict[str, np.ndarray]:
    """A smooth motion of every Alpha joint about a pose, each joint its own phase."""
    return {n: 0.2 + amp * np.sin(w * t + k) * (1 - np.exp(-t)) for k, n in enumerate(ALPHA)}


def trajectory(t_end: float = 2.0, step: float = 0.01, **kw: float) -> JointTrajectory:
    t = np.arange(0.0, t_end + step / 2, step)
    return JointTrajectory.from_samples(t, sines(t, **kw), smoothing="cubic")


# --- the trajectory --------------------------------------------------------------------------------


def test_cubic_spline_reproduces_a_cubic_polynomial_and_its_derivatives() -> None:
    t = np.linspace(0.0, 3.0, 31)
    traj = JointTrajectory.from_samples(t, {"a": 1 + 2 * t - t**2 + 0.5 * t**3}, smoothing="cubic")
    tt = np.linspace(0.0, 3.0, 97)
    q, qd, qdd = traj.evaluate(tt)
    np.testing.assert_allclose(q[:, 0], 1 + 2 * tt - tt**2 + 0.5 * tt**3, atol=1e-12)
    np.testing.assert_allclose(qd[:, 0], 2 - 2 * tt + 1.5 * tt**2, atol=1e-10)
    np.testing.assert_allclose(qdd[:, 0], -2 + 3 * tt, atol=1e-9)


def test_smoothing_spline_filters_noise_that_the_interpolant_passes_to_the_acceleration() -> None:
    rng = np.random.default_rng(0)
    t = np.arange(0.0, 10.0, 0.04)
    truth = np.sin(t)
    noisy = {"a": truth + 1e-3 * rng.standard_normal(t.size)}
    inner = (t > 1.0) & (t < 9.0)
    errors = {}
    for s in ("smooth", "cubic"):
        _, _, qdd = JointTrajectory.from_samples(t, noisy, smoothing=s).evaluate(t[inner])
        errors[s] = float(np.sqrt(np.mean((qdd[:, 0] + np.sin(t[inner])) ** 2)))
    assert errors["smooth"] < 0.1 * errors["cubic"], errors


@pytest.mark.parametrize(
    ("t", "q", "match"),
    [
        ([0.0, 1.0, 1.0, 2.0, 3.0], [0.0] * 5, r"t: time does not increase at row 2 \(1 s then 1 s"),
        ([0.0, 1.0, 0.5, 2.0, 3.0], [0.0] * 5, "time does not increase at row 2"),
        (
            [0.0, 1.0, 2.0, 3.0, 4.0],
            [0.0, np.nan, np.nan, 0.0, np.nan],
            r"3 missing .* rows 1-2, 4 \(t = 1 s first\)",
        ),
        ([0.0, 1.0, 2.0], [0.0] * 3, "at least 4"),
    ],
)
def test_bad_samples_are_refused_in_one_line(t: list[float], q: list[float], match: str) -> None:
    with pytest.raises(ValueError, match=match) as info:
        JointTrajectory.from_samples(t, {"a": q})
    assert "\n" not in str(info.value)


def test_a_gap_in_time_is_warned_and_evaluation_outside_the_log_refused() -> None:
    t = np.r_[np.arange(0.0, 1.0, 0.1), np.arange(3.0, 4.0, 0.1)]
    with pytest.warns(GapWarning, match="1 gaps"):
        traj = JointTrajectory.from_samples(t, {"a": np.sin(t)}, smoothing="cubic")
    with pytest.raises(ValueError, match="outside the trajectory's span"):
        traj.evaluate([4.5])


# --- the dynamics ----------------------------------------------------------------------------------


def test_fixed_base_torques_are_the_cores_inverse_dynamics(rov: ModelSpec) -> None:
    spec = fixed_base(rov)
    traj = trajectory()
    res = replay(spec, traj, dt=0.005, log_period=0.05, current=(0.1, -0.2, 0.05))
    mb = Multibody(spec)
    q, qd, qdd = traj.evaluate(res.t)
    for k in range(0, res.t.size, 7):
        np.testing.assert_allclose(res.q[k], q[k], atol=1e-12)
        expected = mb.inverse_dynamics(q[k], qd[k], qdd[k], current=(0.1, -0.2, 0.05))
        np.testing.assert_allclose(res.tau_joint[k], expected, rtol=1e-9, atol=1e-12)


def test_a_base_held_in_all_six_is_the_fixed_base_and_its_hold_force_the_cores(rov: ModelSpec) -> None:
    traj = trajectory(t_end=1.0)
    q0 = initial_pose(rov, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    held = replay(rov, traj, dt=0.005, hold=("u", "v", "w", "roll", "pitch", "yaw"), q0=q0)
    fixed = replay(fixed_base(rov), traj, dt=0.005)
    np.testing.assert_allclose(held.q[:, :7], np.tile(q0[:7], (held.t.size, 1)), atol=1e-14)
    np.testing.assert_allclose(held.tau_joint, fixed.tau_joint, rtol=1e-9, atol=1e-12)
    mb = Multibody(rov)
    k = held.t.size // 2
    _, _, qdd = traj.evaluate(held.t[k : k + 1])
    vdot = np.r_[np.zeros(6), qdd[0]]
    np.testing.assert_allclose(
        held.tau_hold[k], mb.inverse_dynamics(held.q[k], held.v[k], vdot)[:6], rtol=1e-9
    )


def _earth_momentum(mb: Multibody, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Linear and angular momentum (about the earth origin) of the whole system, earth frame."""
    h = mb.mass_matrix(q)[:6] @ v  # the base rows: the system's momentum at the base origin, base axes
    R, p = mb.frame_pose(q, mb.spec.base.body)
    lin = R @ h[:3]
    return np.r_[lin, R @ h[3:] + np.cross(p, lin)]


@FAST
def test_in_vacuum_a_free_floating_base_conserves_the_systems_momentum(rov: ModelSpec) -> None:
    spec = rov.rigid_body_only()
    spec = dataclasses.replace(spec, water=dataclasses.replace(spec.water, gravity=0.0))
    mb = Multibody(spec)
    res = replay(
        spec,
        trajectory(t_end=3.0, amp=0.8),
        dt=0.002,
        log_period=0.02,
        q0=initial_pose(spec, (1, 2, 3), (10, -20, 30)),
    )
    moments = np.array([_earth_momentum(mb, q, v) for q, v in zip(res.q, res.v, strict=True)])
    moments -= moments[0]  # the joints start moving: what they carry at t = 0 is kept
    # the arm's share of the base rows, the scale the motion would give if nothing cancelled it
    scale = max(np.linalg.norm(mb.mass_matrix(q)[:6, 6:] @ v[6:]) for q, v in zip(res.q, res.v, strict=True))
    assert scale > 0.01
    assert np.abs(moments).max() < 1e-6 * scale
    assert np.ptp(res.roll) > 0.5  # the base did respond


def _forward(
    mb: Multibody, q0: np.ndarray, v0: np.ndarray, tau, t: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The free machine under joint torques ``tau(t)``, by the core's forward dynamics.

    Integrated by scipy's DOP853 to 1e-11 with the quaternion as four numbers (``q̇ = ½ q ⊗ [0; ω]``), an
    integrator independent of the replay's.
    """
    nq = mb.nq

    def rhs(time: float, y: np.ndarray) -> np.ndarray:
        q, v = y[:nq].copy(), y[nq:]
        q[3:7] /= np.linalg.norm(q[3:7])
        w, x, yq, z = q[3:7]
        R, _ = mb.frame_pose(q, mb.spec.base.body)
        p, qq, r = v[3:6]
        quat_dot = 0.5 * np.array(
            [
                -x * p - yq * qq - z * r,
                w * p + yq * r - z * qq,
                w * qq + z * p - x * r,
                w * r + x * qq - yq * p,
            ]
        )
        return np.r_[R @ v[:3], quat_dot, v[6:], mb.forward_dynamics(q, v, tau(time))]

    sol = solve_ivp(rhs, (t[0], t[-1]), np.r_[q0, v0], method="DOP853", t_eval=t, rtol=1e-11, atol=1e-12)
    assert sol.success
    return sol.y[:nq].T, sol.y[nq:].T


@FAST
def test_replaying_a_forward_runs_joints_gives_back_its_base_motion_and_its_torques(rov: ModelSpec) -> None:
    mb = Multibody(rov)
    q0 = initial_pose(rov, (0.0, 0.0, 0.5), (2.0, -3.0, 10.0))
    q0[7:] = (0.3, 0.8, 1.2, 0.1)
    v0 = np.zeros(mb.nv)
    # the torques that hold the arm against its weight at q0, plus a slow swing
    hold = mb.restoring_forces(q0)[6:]
    amp = np.array([0.3, 0.5, 0.3, 0.002])

    def tau(t: float) -> np.ndarray:
        return np.r_[np.zeros(6), hold + amp * np.sin(3.0 * t)]

    dt = 0.002
    t = dt * np.arange(501)
    qs, vs = _forward(mb, q0, v0, tau, t)
    assert np.ptp(qs[:, 7:], axis=0).min() > 0.01  # every joint moved
    traj = JointTrajectory.from_samples(
        t, {n_: qs[:, 7 + i] for i, n_ in enumerate(ALPHA)}, smoothing="cubic"
    )
    res = replay(rov, traj, dt=dt, log_period=0.01, q0=q0, v0=v0)
    rows = np.rint(res.t / dt).astype(int)
    np.testing.assert_allclose(res.q[:, :3], qs[rows, :3], atol=1e-8)
    np.testing.assert_allclose(res.q[:, 3:7], qs[rows, 3:7], atol=1e-8)
    np.testing.assert_allclose(res.v[:, :6], vs[rows, :6], atol=1e-6)
    inner = (res.t > 0.05) & (res.t < t[-1] - 0.05)  # the not-a-knot ends fit q̈ less well
    expected = np.array([tau(x)[6:] for x in res.t[inner]])
    np.testing.assert_allclose(res.tau_joint[inner], expected, atol=2e-3 * np.abs(expected).max())


@FAST
def test_rk4_error_falls_sixteenfold_when_the_step_halves(rov: ModelSpec) -> None:
    # knots every 0.04 s, steps that divide it: within a step the prescribed motion is smooth. The
    # quadratic damping and the cylinder drag (|v| v) are only C¹ where a velocity crosses zero,
    # which lowers the order there; added mass, linear damping, restoring forces and the current stay.
    smooth = dataclasses.replace(
        rov,
        bodies=tuple(dataclasses.replace(b, quadratic_damping=(0.0,) * 6, cylinder=None) for b in rov.bodies),
    )
    traj = trajectory(t_end=1.6, step=0.04, amp=0.8, w=3.0)
    q0 = initial_pose(smooth, (0.0, 0.0, 0.0), (5.0, 5.0, 0.0))

    def end(dt: float) -> np.ndarray:
        r = replay(smooth, traj, dt=dt, log_period=1.6, q0=q0, current=(0.2, 0.1, 0.0))
        return np.r_[r.q[-1, :7], r.v[-1, :6]]

    ref = end(0.04 / 64)
    errors = [float(np.abs(end(0.04 / k) - ref).max()) for k in (1, 2, 4)]
    ratios = [errors[i] / errors[i + 1] for i in range(2)]
    assert all(12.0 < r < 20.0 for r in ratios), (errors, ratios)


def test_settle_holds_the_arm_and_starts_on_the_trajectory_clock(rov: ModelSpec) -> None:
    traj = trajectory(t_end=1.0)
    res = replay(rov, traj, dt=0.005, settle=2.0, log_period=0.1)
    assert res.t[0] == pytest.approx(-2.0)
    assert res.t[-1] == pytest.approx(1.0)
    before = res.t < 0
    first, _, _ = traj.evaluate([0.0])
    np.testing.assert_allclose(res.q[before, 7:], np.tile(first[0], (int(before.sum()), 1)), atol=1e-15)
    assert np.abs(res.v[before, 6:]).max() == 0.0
    assert np.abs(res.v[before, :6]).max() > 0.0  # the base moved under weight and buoyancy


# --- checks ----------------------------------------------------------------------------------------


def test_a_joint_beyond_its_limit_is_refused_and_a_fast_one_warned(rov: ModelSpec) -> None:
    body = rov.bodies[1]
    assert body.joint is not None
    limited = dataclasses.replace(
        rov,
        bodies=(
            rov.bodies[0],
            dataclasses.replace(body, joint=dataclasses.replace(body.joint, lower=-0.1, upper=0.3)),
            *rov.bodies[2:],
        ),
    )
    traj = trajectory(t_end=1.0)
    with pytest.raises(
        ValueError,
        match=r"joint 'm2_1_1_link': 0.3\d* at t = .* is above its upper limit 0.3 \(\d+ samples\)",
    ) as info:
        replay(limited, traj)
    assert "\n" not in str(info.value)
    fast = trajectory(t_end=1.0, amp=1.0, w=5.0)
    with pytest.warns(JointSpeedWarning, match=r"rated speed 0.5; replayed as given"):
        replay(rov, fast, dt=0.01)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"hold": ("z",)}, r"hold: 'z' is not a coordinate of the free base; allowed: u, v, w, p, q, r"),
        ({"dt": 0.0}, r"dt = 0.0: must be > 0"),
        ({"t_start": 1.5, "t_end": 0.5}, r"t_start = 1.5, t_end = 0.5: must satisfy"),
        ({"settle": -1.0}, r"settle = -1.0: must be >= 0"),
    ],
)
def test_bad_settings_are_refused_in_one_line(rov: ModelSpec, kw: dict[str, object], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        replay(rov, trajectory(t_end=1.0), **kw)  # type: ignore[arg-type]


def test_an_unknown_joint_is_refused_with_the_models_joints(rov: ModelSpec) -> None:
    t = np.linspace(0, 1, 11)
    traj = JointTrajectory.from_samples(t, {"elbow": t}, smoothing="cubic")
    with pytest.raises(
        ValueError,
        match=r"joint 'elbow': the model 'bluerov2-heavy-alpha' has no such joint; joints: m2_1_1_link",
    ):
        replay(rov, traj)


def test_the_frame_names_every_column(rov: ModelSpec) -> None:
    res = replay(rov, trajectory(t_end=0.5), dt=0.01, hold=("p",))
    df = res.to_frame()
    assert {"t", "roll_deg", "q_x", "q_qw", "nu_u", "nu_m1_link", "tau_m1_link", "tau_hold_p"} <= set(
        df.columns
    )
    assert len(df) == res.t.size
    assert math.isclose(df["t"].iloc[-1], 0.5)


@FAST
def test_a_diverging_replay_stops_with_its_time_and_keeps_its_log(rov: ModelSpec) -> None:
    t = np.linspace(0.0, 2.0, 401)
    # the wrist spins up as e^(10 t): its rate leaves the divergence bound (1e6) at t = 1.15 s
    traj = JointTrajectory.from_samples(t, {"m1_link": np.exp(10.0 * t)}, smoothing="cubic")
    with pytest.raises(SimulationDiverged) as info:
        replay(rov, traj, dt=0.005, log_period=0.1)
    assert 0.5 < info.value.time < 1.2
    kept = info.value.result
    assert kept.status == "diverged"
    assert kept.t[-1] <= info.value.time
    assert kept.t.size >= 10


def test_a_raised_stop_flag_ends_the_replay_as_interrupted(
    rov: ModelSpec, monkeypatch: pytest.MonkeyPatch
) -> None:
    import uvms.simulation.prescribed as P

    monkeypatch.setattr(P, "stop_flag", lambda: np.ones(1, dtype=np.int64))
    with pytest.raises(SimulationInterrupted) as info:
        replay(rov, trajectory(t_end=0.5), dt=0.01)
    assert info.value.result.status == "interrupted"
    assert info.value.time == 0.0


def test_a_planar_base_replays_a_forward_run_of_the_paper_system() -> None:
    spec = preset("paper-planar")
    mb = Multibody(spec)
    q0 = np.array([0.0, 0.0, 0.3, 0.7, -0.5])
    amp = np.array([2.0, 1.0])

    def tau(time: float) -> np.ndarray:
        return np.r_[np.zeros(3), amp * np.sin(2.0 * time)]

    def rhs(time: float, y: np.ndarray) -> np.ndarray:
        return np.r_[y[5:], mb.forward_dynamics(y[:5], y[5:], tau(time), current=(0.1, 0.2))]

    t = 0.002 * np.arange(1001)
    sol = solve_ivp(
        rhs, (0.0, 2.0), np.r_[q0, np.zeros(5)], method="DOP853", t_eval=t, rtol=1e-11, atol=1e-12
    )
    assert sol.success
    qs = sol.y[:5].T
    assert np.ptp(qs[:, :3], axis=0).min() > 1e-3  # the base moved in x, y and yaw
    traj = JointTrajectory.from_samples(t, {"link1": qs[:, 3], "link2": qs[:, 4]}, smoothing="cubic")
    res = replay(spec, traj, dt=0.002, log_period=0.02, q0=q0, current=(0.1, 0.2))
    rows = np.rint(res.t / 0.002).astype(int)
    np.testing.assert_allclose(res.q[:, :3], qs[rows, :3], atol=1e-7)
    np.testing.assert_allclose(res.yaw, np.degrees(qs[rows, 2]), atol=1e-5)
    inner = (res.t > 0.05) & (res.t < 1.95)
    expected = np.array([tau(x)[3:] for x in res.t[inner]])
    np.testing.assert_allclose(res.tau_joint[inner], expected, atol=2e-3 * np.abs(expected).max())


SCRIPT = """
import sys, warnings
import numpy as np
warnings.simplefilter("ignore")
from uvms.simulation.joint_trajectory import JointTrajectory
from uvms.simulation.prescribed import initial_pose, replay
t = np.linspace(0.0, 0.2, 21)
angles = {"m2_joint_link": 0.3 + np.sin(5 * t), "m1_link": t * t}
traj = JointTrajectory.from_samples(t, angles, smoothing="cubic")
r = replay("bluerov2-heavy-alpha", traj, dt=0.01, log_period=0.02, hold=("p",), settle=0.05,
           q0=initial_pose("bluerov2-heavy-alpha", (0, 0, 1), (3, -4, 20)), current=(0.2, 0.1, 0.0))
np.save(sys.argv[1], np.hstack([r.t[:, None], r.q, r.v, r.tau_joint, r.tau_hold]))
"""


def test_compiled_and_interpreted_replays_agree(tmp_path: Path) -> None:
    out = []
    for disable in ("0", "1"):
        env = dict(os.environ, NUMBA_DISABLE_JIT=disable)
        path = tmp_path / f"rep{disable}.npy"
        subprocess.run([sys.executable, "-c", SCRIPT, str(path)], env=env, cwd=ROOT, check=True)
        out.append(np.load(path))
    assert out[0].shape == (14, 1 + 11 + 10 + 2 + 1)  # every 2nd of 25 steps, and the end
    assert np.abs(out[0][:, 1:4]).max() > 0.0
    np.testing.assert_allclose(out[0], out[1], rtol=1e-10, atol=1e-12)
