"""The planar scenario through the one loop: each planar setting held against what it must do.

The general kernel's paper run is held bit for bit against the C yardstick (``test_yardstick.py``);
here each planar setting is held against a closed form that can fail without any second kernel:
a clipped command never passes its limit and is the raw one clipped where that would; the
first-order lag is its exact step response; the start is placed as asked; the measured error
carries the asked noise mean and spread; the logged reference is the path's formula; the posture
is the null-space reference. The settings are refused where they cannot apply, and the trapezoid
end correction of the general kernel is held against the trapezoid rule of its own log.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import replace
from typing import Any

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from uvms.controllers import CSMCGains
from uvms.model.multibody import Multibody
from uvms.model.multibody.tables import compile_spec
from uvms.models import from_planar_params
from uvms.params import UVMSParams
from uvms.scenario import Actuators, Noise, NullSpace, Trajectory, planar_paper
from uvms.scenario.general import DirectSettings, GeneralScenario, SensorNoise
from uvms.simulation.closed_loop import nominal_params, resolve, simulate
from uvms.simulation.general import (
    controller_model,
    initial_state,
    null_reference,
    run_general,
    simulate_general,
)
from uvms.simulation.one_loop import general_run_of

FINE = 1e-3
"""A log at every control sample (= every RK4 step, the paper's 1 ms) [s]: each row one sample."""
LIMITS = (20.0, 15.0, 3.0, 2.0, 1.0)
"""Actuator limits (x, y, ψ, θ1, θ2) [N, N m] that the paper's command reaches on every coordinate."""


def general(sc: Any, label: str, seed: int = 1) -> Any:
    """The planar scenario's run on the general kernel (its own log, with ``tau_ach``)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return run_general(general_run_of(resolve(sc, label, seed=seed)))


def test_a_clipped_command_never_exceeds_its_limit_and_equals_it_when_the_raw_one_would() -> None:
    """``τ_cmd = clip(τ_raw, −τ_max, τ_max)`` per coordinate (the paper's actuators).

    Against the same run without limits: every sample before the raw command first passes a limit
    is the same run, and at that sample the logged command is the raw one clipped; over the run
    the command never passes a limit and sits on each of them.
    """
    sc = planar_paper(duration=1.0, log_period=FINE)
    free = general(sc, "csmc")
    held = general(sc.replace(actuators=Actuators(limits=LIMITS)), "csmc")
    raw, cmd = free.log["tau_cmd"][:, :5], held.log["tau_cmd"][:, :5]
    assert len(cmd) == 1000
    k = int(np.argmax(np.any(np.abs(raw) > LIMITS, axis=1)))
    assert np.any(np.abs(raw[k]) > LIMITS)
    np.testing.assert_array_equal(cmd[:k], raw[:k])
    np.testing.assert_array_equal(held.log["q"][: k + 1], free.log["q"][: k + 1])  # the same run so far
    np.testing.assert_array_equal(cmd[k], np.clip(raw[k], -np.array(LIMITS), LIMITS))
    assert np.all(np.abs(cmd) <= LIMITS)
    np.testing.assert_array_equal(np.abs(cmd).max(axis=0), LIMITS)
    np.testing.assert_array_equal(held.log["tau_ach"][:, :5], cmd)  # no lag: applied as commanded


def test_the_lag_is_the_exact_first_order_step_response() -> None:
    """``T τ̇ = τ_cmd − τ`` with the command held over each step ``dt``, solved exactly.

    From rest, the force applied over step k is the lag's mean over it,
    ``τ_cmd + (τ_k − τ_cmd) (1 − e^(−dt/T)) T/dt``, and ``τ_{k+1} = τ_cmd + (τ_k − τ_cmd) e^(−dt/T)``:
    the logged applied force is this recursion of the logged commands (the first row the step
    response's mean, ``τ_cmd (1 − (1 − e^(−dt/T)) T/dt)``).
    """
    T, limits = 0.05, (60.0, 60.0, 10.0, 10.0, 5.0)
    sc = planar_paper(duration=0.5, log_period=FINE, actuators=Actuators(limits=limits, time_constant=T))
    r = general(sc, "nftsmc+do")
    cmd, applied = r.log["tau_cmd"][:, :5], r.log["tau_ach"][:, :5]
    decay = math.exp(-sc.dt / T)
    gain = (1.0 - decay) * T / sc.dt
    np.testing.assert_allclose(applied[0], cmd[0] * (1.0 - gain), rtol=1e-12)
    state, expect = np.zeros(5), np.empty_like(cmd)
    for k in range(len(cmd)):
        expect[k] = cmd[k] + (state - cmd[k]) * gain
        state = cmd[k] + (state - cmd[k]) * decay
    np.testing.assert_allclose(applied, expect, rtol=1e-12, atol=1e-12)
    assert np.all(np.abs(applied) <= limits)
    assert np.abs(applied - cmd).max() > 0.1 * np.abs(cmd).max()  # it lags visibly


def test_the_start_is_placed_as_asked() -> None:
    """ψ, θ1, θ2 as given; the end-effector ``initial_offset`` off the path, ``initial_velocity`` faster."""
    sc = planar_paper(
        duration=0.1,
        initial_posture=(0.3, 0.7, -0.7),
        initial_offset=(0.02, -0.01),
        initial_velocity=(0.05, -0.1),
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        face = simulate(sc, "csmc", seed=1)
    np.testing.assert_array_equal(face.q[0, 2:], (0.3, 0.7, -0.7))
    np.testing.assert_allclose(face.error[0], (-0.02, 0.01), atol=1e-12)
    general_sc = sc.to_general()
    body = Multibody(general_sc.spec())
    q0, v0 = face.q[0], face.v[0]
    mu_dot_d = sc.trajectory.evaluate(0.0)[0, 2:4]
    np.testing.assert_allclose(
        body.frame_jacobian(q0, general_sc.end_effector)[:2] @ v0, mu_dot_d + np.array((0.05, -0.1))
    )


@pytest.mark.parametrize(
    "noise",
    [
        Noise(mean=(0.01, -0.02, 0.0, 0.0, 0.0), std=(0.01, 0.02, 0.0, 0.0, 0.0)),
        Noise(std=(0.0,) * 5, velocity_std=(0.01, 0.01, 0.002, 0.003, 0.003)),
    ],
    ids=["position", "velocity-only"],
)
def test_the_measured_error_carries_the_asked_noise(noise: Noise) -> None:
    """Noise on the base's x, y moves the measured end-effector by exactly that much: ``e − e_meas = n``.

    Over 1000 independent samples its mean is the asked bias within 4 σ/√N, its spread the asked σ
    within 10 % (the estimate's own spread is 2.2 %), and neighbouring samples are uncorrelated;
    with velocity noise only, the measured position is the true one.
    """
    r = general(planar_paper(duration=1.0, log_period=FINE).replace(noise=noise), "nftsmc+do")
    n = (r.log["e"] - r.log["e_meas"])[:, :2]
    assert len(n) == 1000
    if not max(noise.std) > 0.0:
        np.testing.assert_array_equal(n, 0.0)
        assert r.completed
        return
    mean, std = np.array(noise.mean[:2]), np.array(noise.std[:2])
    assert np.all(np.abs(n.mean(axis=0) - mean) < 4.0 * std / math.sqrt(len(n)))
    np.testing.assert_allclose(n.std(axis=0), std, rtol=0.1)
    for a in range(2):
        c = n[:, a] - n[:, a].mean()
        assert abs(np.dot(c[1:], c[:-1]) / np.dot(c, c)) < 4.0 / math.sqrt(len(n))


@pytest.mark.parametrize(
    "trajectory",
    [
        Trajectory(),
        Trajectory(kind="circle"),
        Trajectory(kind="figure8"),
        Trajectory(kind="circle", params={"r": 0.3, "omega": 0.39}),  # 2π/(2π/ω) is not ω
    ],
    ids=["paper", "circle", "figure8", "inexact-period"],
)
def test_the_logged_reference_is_the_paths_closed_form(trajectory: Trajectory) -> None:
    """``μ_d(t)`` of the one loop is the planar path's formula (``Trajectory.evaluate``) at every row."""
    sc = planar_paper(duration=0.5, trajectory=trajectory, null_space=NullSpace(mode="damping"))
    r = general(sc, "csmc")
    assert r.completed
    np.testing.assert_allclose(
        r.log["mu_d"][:, :2], trajectory.evaluate(r.log["t"])[:, :2], rtol=0, atol=1e-12
    )
    np.testing.assert_allclose(r.log["e"][:, :2], (r.log["mu_d"] - r.log["mu"])[:, :2], atol=1e-15)


@pytest.mark.parametrize(
    ("trajectory", "kind", "held"),
    [(Trajectory(kind="circle"), "circle", "rise"), (Trajectory(kind="figure8"), "figure8", "tilt")],
    ids=["circle", "figure8"],
)
def test_the_general_circle_and_figure_eight_run_the_planar_kinds_run(
    trajectory: Trajectory, kind: str, held: str
) -> None:
    """The general ``circle`` (``figure8``) runs the converted planar kind's run, bit for bit.

    A planar circle (figure eight) converts to a helix without rise (a lemniscate without tilt).
    """
    converted = planar_paper(duration=2.0, trajectory=trajectory).to_general()
    params = {k: v for k, v in converted.path_params.items() if k != held}
    named = converted.replace(path=kind, path_params=params)
    assert converted.path != kind
    a, b = (simulate_general(sc, "csmc", seed=1) for sc in (converted, named))
    assert a.completed
    assert b.completed
    for key in ("mu_d", "mu", "q", "tau_cmd"):
        np.testing.assert_array_equal(a.log[key], b.log[key], err_msg=key)


def test_the_planar_posture_is_the_null_space_reference() -> None:
    """A planar ``null_space.posture`` (x, y, ψ, θ1, θ2) is the general null-space command's ``q_ref``."""
    posture = (0.1, 0.2, 0.3, 0.5, -0.5)
    sc = planar_paper(null_space=NullSpace(posture=posture, stiffness=(5.0, 5.0, 20.0, 5.0, 5.0)))
    general_sc = sc.to_general()
    spec = general_sc.spec()
    q0, _ = initial_state(general_sc, compile_spec(spec), spec)
    np.testing.assert_array_equal(null_reference(general_sc, spec, q0), posture)
    assert general_sc.null_stiffness == (5.0, 5.0, 0.0, 0.0, 0.0, 20.0)
    assert general_sc.joint_stiffness == (5.0, 5.0)
    # left out: the start's posture
    start = planar_paper().to_general()
    np.testing.assert_array_equal(null_reference(start, spec, q0), q0)


def test_the_planar_draw_is_the_planar_scenarios_controller_model() -> None:
    sc = planar_paper(uncertainty=0.3, uncertainty_model="normal")
    general = sc.to_general()
    assert general.uncertainty_draw == "planar"
    for seed in (0, 7):
        drawn = controller_model(general, seed)
        assert drawn.bodies == from_planar_params(nominal_params(sc, seed)).bodies
    # the general draw (5 factors per body) is another model
    assert controller_model(replace(general, uncertainty_draw="bodies"), 0).bodies != drawn.bodies


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        (
            {"initial_attitude": (0.1, 0.0, 0.2)},
            r"initial_attitude = \[0\.1, 0\.0, 0\.2\]: must be 0 on roll, pitch",
        ),
        ({"initial_offset": (0.0, 0.0, 0.1)}, r"initial_offset = .*: must be 0 on z: a planar base"),
        ({"initial_velocity": (0.0, 0.0, 0.1)}, r"initial_velocity = .*: must be 0 on z"),
        (
            {"null_base_pose": (0.0, 0.0, 0.5, 0.0, 0.0, 0.0)},
            r"null_base_pose = .*: must be 0 on z, roll, pitch",
        ),
        ({"null_posture": (0.1, 0.2, 0.3)}, r"null_posture = .*: must be one number .* or a list of 1 or 2"),
        (
            {"direct": DirectSettings(joint_limit=(1.0, 2.0, 3.0))},
            r"direct\.joint_limit = .*: must be one number or 2",
        ),
        (
            {"noise": replace(SensorNoise(), coordinate_std=(0.1, 0.2))},
            r"noise\.coordinate_std = .*: must be one number or 5",
        ),
    ],
)
def test_the_new_settings_are_refused_where_the_machine_cannot_have_them(
    changes: dict[str, Any], match: str
) -> None:
    with pytest.raises(ValueError, match=match) as info:
        GeneralScenario(model="paper-planar", **changes)
    assert "\n" not in str(info.value)


def test_a_fixed_base_refuses_a_start_or_station_of_its_own() -> None:
    for changes, match in (
        (
            {"initial_velocity": (0.1, 0.0, 0.0)},
            r"initial_velocity = .*: must be 0 on x, y, z: a fixed base does not move",
        ),
        (
            {"null_base_pose": (0.0,) * 6},
            r"null_base_pose = .*: must be left out: a fixed base has no station",
        ),
    ):
        with pytest.raises(ValueError, match=match):
            GeneralScenario(model="alpha5-fixed", **changes)
    with pytest.raises(ValueError, match=r"DirectSettings\.joint_limit = -1\.0: must be greater than 0"):
        DirectSettings(joint_limit=-1.0)
    with pytest.raises(
        ValueError, match=r"SensorNoise\.rate_std\[0\] = -0\.1: must be greater than or equal to 0"
    ):
        SensorNoise(rate_std=(-0.1,))


def test_parameters_off_the_planar_backend_are_refused() -> None:
    """Other parameters map (tests/simulation/test_batch_planar.py), but not a drag rule of another form."""
    sc = planar_paper()
    params = replace(sc.params, water=replace(sc.params.water, drag_points=4))
    with pytest.raises(ValueError, match=r"^scenario\.params = .*drag_points = 4") as info:
        sc.replace(params=params).to_general()
    assert "\n" not in str(info.value)


def test_the_settings_refuse_bad_input_by_field() -> None:
    with pytest.raises(ValueError, match=r"uncertainty_draw.*planar machine"):
        GeneralScenario(uncertainty_draw="planar")  # the BlueROV2 Heavy with the Alpha
    with pytest.raises(ValueError, match="uncertainty_draw"):
        GeneralScenario(uncertainty_draw="per-parameter")
    with pytest.raises(ValueError, match="null_weighting"):
        GeneralScenario(null_weighting="mass")
    with pytest.raises(ValueError, match=r"current_velocity.*current_speed"):
        GeneralScenario(current_velocity=(0.1, 0.2, 0.0), current_speed=0.5)
    with pytest.raises(ValueError, match="position_bias"):
        SensorNoise(position_bias=math.inf)
    sc = GeneralScenario(current_velocity=(0.1, 0.2, 0.05))
    np.testing.assert_array_equal(sc.current(), [0.1, 0.2, 0.05])
    assert SensorNoise.off().on is False
    assert replace(SensorNoise.off(), position_bias=-0.01).on is True


def test_the_error_integrals_are_the_trapezoid_rule_of_the_run() -> None:
    """``∫ e² dt`` and ``∫ |e| dt`` of the general kernel: the trapezoid rule over its RK4 steps.

    With the log at every RK4 step, the trapezoid rule of the logged true error plus the error
    at the final state (from ``q_end``) is what the kernel must have summed, to rounding.
    """
    sc = GeneralScenario(
        model="paper-planar",
        dt=1e-3,
        control_period=1e-3,
        log_period=1e-3,
        duration=0.3,
        noise=SensorNoise.off(),
        null_weighting="none",
        null_bias=False,
        joint_servo=False,
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = run_general(_resolved(sc))
    T = r.t_end
    end = sc.path_spec().evaluate(T)[0, :2] - Multibody(sc.spec()).frame_position(r.q_end, "end_effector")[:2]
    e = np.vstack([r.error, end])
    assert len(e) == 301
    dt = sc.dt
    np.testing.assert_allclose(r.metrics.l2_axes, np.sqrt(np.trapezoid(e * e, dx=dt, axis=0)), rtol=1e-12)
    np.testing.assert_allclose(r.metrics.iae_axes, np.trapezoid(np.abs(e), dx=dt, axis=0), rtol=1e-12)
    # not the left sum: the correction is visible at this length
    left = np.sqrt(np.sum(e[:-1] ** 2, axis=0) * dt)
    assert np.all(np.abs(np.asarray(r.metrics.l2_axes) - left) > 1e-9 * left)


def _resolved(sc: GeneralScenario) -> Any:
    from uvms.simulation.general import resolve_general

    return resolve_general(sc, "csmc", seed=0)


@pytest.mark.parametrize("label", ["csmc", "ntsmc", "nftsmc", "csmc+do", "ntsmc+do", "nftsmc+do"])
def test_the_general_face_on_the_papers_machine_runs_the_planar_faces_run(label: str) -> None:
    """``simulate_general(sc.to_general(), L, seed=s)`` is ``simulate(sc, L, seed=s)`` bit for bit.

    The general face takes its defaults from the machine (:mod:`uvms.simulation.defaults`): on
    ``paper-planar`` the paper's gains, Γ, coupling and the diagonal form, which the planar face
    passes explicitly. Every logged column, the end state and every measure are the same; the
    spatial defaults (another Γ, other gains) would change each of them. The paper's noise, current
    and constant disturbance are on, so every term of the run enters.
    """
    sc = planar_paper(duration=0.4)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        face = simulate(sc, label, seed=2)
        g = simulate_general(sc.to_general(), label, seed=2)
    assert type(face) is type(g)  # the one Result
    for field in g.log.dtype.names:
        np.testing.assert_array_equal(face.log[field], g.log[field], err_msg=field)
    np.testing.assert_array_equal(face.column("V"), g.log["V"])
    np.testing.assert_array_equal(face.q_end, g.q_end)
    np.testing.assert_equal(face.metrics.to_dict(), g.metrics.to_dict())  # every field (NaN is NaN)


def test_a_from_planar_params_machine_takes_the_papers_defaults_and_other_machines_the_spatial() -> None:
    """The table of machine defaults: the paper's family by its name, every other machine the spatial."""
    from uvms.controllers.base import pack_axes
    from uvms.models import preset
    from uvms.observers import DOGains
    from uvms.scenario.general import SPATIAL_GAINS, SPATIAL_OBSERVER_GAMMA
    from uvms.simulation.general import resolve_general

    params = UVMSParams.default()
    spec = from_planar_params(replace(params, vehicle=replace(params.vehicle, mass=300.0)))
    paper_run = resolve_general(planar_paper().to_general().replace(model=spec), "csmc+do")
    assert paper_run.observer_gain == "diagonal"
    assert paper_run.coupling == DOGains().coupling
    np.testing.assert_array_equal(paper_run.gamma, DOGains().Gamma)
    np.testing.assert_array_equal(paper_run.gains, np.asarray(CSMCGains().pack(), dtype=np.float64))
    other = replace(preset("paper-planar"), name="my-planar")
    run = resolve_general(planar_paper().to_general().replace(model=other), "csmc+do")
    np.testing.assert_array_equal(run.gamma, SPATIAL_OBSERVER_GAMMA[:2])
    np.testing.assert_array_equal(run.gains, pack_axes(CSMCGains, SPATIAL_GAINS["csmc"], 2, "gains"))
    assert not np.array_equal(run.gains, paper_run.gains)


@pytest.mark.parametrize("model", ["bluerov2-heavy-alpha", "paper-planar"])
def test_the_start_and_station_settings_place_a_free_and_a_planar_base(model: str) -> None:
    """The end-effector starts at the path's start + ``initial_offset``, moving at ``initial_velocity``.

    A rigid translation: the end-effector's velocity ``J v0`` is the one asked for, the base at
    ``initial_attitude``; the null-space reference is ``null_base_pose`` and ``null_posture``.
    """
    free = model != "paper-planar"
    attitude = (0.1, -0.2, 0.3) if free else (0.0, 0.0, 0.3)
    offset = (0.05, -0.02, 0.01 if free else 0.0)
    velocity = (0.2, -0.1, 0.05 if free else 0.0)
    station = (1.0, 2.0, 3.0 if free else 0.0, 0.1 if free else 0.0, 0.0, -0.4)
    sc = GeneralScenario(
        model=model,
        initial_attitude=attitude,
        initial_offset=offset,
        initial_velocity=velocity,
        null_base_pose=station,
        null_posture=0.25,
    )
    spec = sc.spec()
    q0, v0 = initial_state(sc, compile_spec(spec), spec)
    body = Multibody(spec)
    k = 3 if free else 2
    start = sc.path_spec().evaluate(0.0)[0, :3]
    np.testing.assert_allclose(body.frame_position(q0, sc.end_effector)[:k], (start + offset)[:k], atol=1e-12)
    np.testing.assert_allclose(body.frame_jacobian(q0, sc.end_effector)[:3] @ v0, velocity, atol=1e-12)
    R = body.frame_pose(q0, "vehicle")[0]
    np.testing.assert_allclose(R, Rotation.from_euler("ZYX", attitude[::-1]).as_matrix(), atol=1e-12)
    ref = null_reference(sc, spec, q0)
    n = len(spec.bodies) - 1
    np.testing.assert_array_equal(ref[len(ref) - n :], 0.25)
    if free:
        np.testing.assert_array_equal(ref[:3], station[:3])
        np.testing.assert_allclose(
            Rotation.from_quat(np.roll(ref[3:7], -1)).as_euler("ZYX")[::-1], station[3:], atol=1e-12
        )
    else:
        np.testing.assert_array_equal(ref[:3], (1.0, 2.0, -0.4))
