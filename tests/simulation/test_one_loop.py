"""The planar run through the general loop: ``Scenario.to_spatial`` and ``spatial_run``, bit for bit.

The planar scenario mapped onto the general one (:func:`uvms.scenario.to_spatial.spatial_of`) and
run by the general kernel on the planar backend gives the planar kernel's run: every logged
number and every shared metric equal, not close (docs/one-loop.md). The cases cover the noise
presets (a bias, zero-mean, off, velocity noise) and noise per coordinate, the three null-space
modes (torque units, wrapped angles) and a posture reference, the three planar path kinds, the
planar uncertainty draw, a start off the path (ψ, offset, velocity) and the actuators' limits and
lag. The settings that make this possible are refused where they cannot apply, and the trapezoid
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

from uvms.model.multibody import Multibody
from uvms.model.multibody.tables import compile_spec
from uvms.models import from_planar_params
from uvms.scenario import Actuators, Noise, NullSpace, Trajectory, paper
from uvms.scenario.spatial_scenario import DirectSettings, SensorNoise, SpatialScenario
from uvms.simulation import closed_loop
from uvms.simulation.closed_loop import nominal_params, resolve, run_spec, simulate
from uvms.simulation.log import span
from uvms.simulation.one_loop import spatial_run
from uvms.simulation.spatial import controller_model, initial_state, null_reference, run_spatial

LOGGED = {
    "q": ("q", 5),
    "dq": ("v", 5),
    "tau": ("tau_cmd", 5),
    "mu": ("mu", 2),
    "mu_d": ("mu_d", 2),
    "e": ("e", 2),
    "e_meas": ("e_meas", 2),
    "s": ("s", 2),
    "tau_dis_hat": ("tau_hat", 2),
    "tau_dis": ("tau_dis", 2),
}
"""Planar log field → (general log field, its width on this plant)."""
SHARED = ("l2", "max", "iae", "rms_meas", "l2_meas", "max_meas", "reach_time", "settle_time", "observer_rms")
"""The per-axis metrics both results carry under the planar names (``l2_x``, ...)."""

CASES = {
    "paper-noise": ("nftsmc+do", {"noise": Noise.preset("paper")}),
    "velocity-noise": (
        "csmc",
        {
            "noise": Noise(velocity_std=(0.01, 0.01, 0.002, 0.003, 0.003)),
            "null_space": NullSpace(mode="damping"),
            "trajectory": Trajectory(kind="circle"),
        },
    ),
    "off": (
        "ntsmc",
        {
            "noise": Noise.preset("off"),
            "null_space": NullSpace(mode="none"),
            "trajectory": Trajectory(kind="figure8"),
        },
    ),
}


LIMITS = (20.0, 15.0, 3.0, 2.0, 1.0)
"""Actuator limits (x, y, ψ, θ1, θ2) [N, N m] that the paper's command reaches on every coordinate."""
SETTINGS = {
    "start": (
        "csmc",
        {
            "initial_posture": (0.3, 0.7, -0.7),
            "initial_offset": (0.02, -0.01),
            "initial_velocity": (0.05, -0.1),
        },
    ),
    "posture": (
        "nftsmc+do",
        {"null_space": NullSpace(posture=(0.1, 0.2, 0.3, 0.5, -0.5), stiffness=(5.0, 5.0, 20.0, 5.0, 5.0))},
    ),
    "limits": ("csmc", {"actuators": Actuators(limits=LIMITS)}),
    "lag": ("nftsmc+do", {"actuators": Actuators(limits=(60.0, 60.0, 10.0, 10.0, 5.0), time_constant=0.05)}),
    "noise-per-coordinate": (
        "nftsmc+do",
        {
            "noise": Noise(
                mean=(0.01, -0.02, 0.003, 0.001, 0.0),
                std=(0.01, 0.02, 0.0035, 0.001, 0.002),
                velocity_std=(0.0, 0.01, 0.0, 0.1, 0.2),
            )
        },
    ),
}
"""The planar settings that once had no general counterpart (docs/one-loop.md, "The mapper"), one run each."""


def both(sc: Any, label: str, seed: int) -> tuple[Any, Any]:
    """The run on the planar kernel, and on the general one."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run = resolve(sc, label, seed=seed)
        planar = run_spec(run, kernel="planar")
        general = run_spatial(spatial_run(run))
    return planar, general


def nan_equal(a: float, b: float) -> bool:
    return a == b or (math.isnan(a) and math.isnan(b))


@pytest.mark.parametrize("case", list(CASES))
def test_the_general_loop_runs_the_planar_run_bit_for_bit(case: str) -> None:
    label, changes = CASES[case]
    planar, general = both(paper(duration=2.0).replace(**changes), label, seed=1)
    assert general.completed
    assert len(general.log) == len(planar.log) == 200
    for name, (field, n) in LOGGED.items():
        np.testing.assert_array_equal(general.log[field][:, :n], planar.log[:, span(name)], err_msg=name)
    np.testing.assert_array_equal(general.log["V"], planar.column("V"))
    np.testing.assert_array_equal(general.q_end, planar.q_end)
    p, g = planar.metrics.to_dict(), general.metrics.to_dict()
    keys = [f"{k}_{a}" for k in SHARED for a in "xy"] + ["control_energy", "peak_tau", "hf_share"]
    differ = {k: (p[k], g[k]) for k in keys if not nan_equal(p[k], g[k])}
    assert not differ
    assert general.metrics.rms_axes == (planar.metrics.rms_x, planar.metrics.rms_y)


@pytest.mark.parametrize("setting", list(SETTINGS))
def test_every_planar_setting_runs_on_the_one_loop_bit_for_bit(setting: str) -> None:
    """The planar face's own path (``run_spec``, no fallback) against the planar kernel, 1 s each."""
    label, changes = SETTINGS[setting]
    sc = paper(duration=1.0).replace(**changes)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run = resolve(sc, label, seed=1)
        planar = run_spec(run, kernel="planar")
        general = run_spec(run)
    assert general.completed
    np.testing.assert_array_equal(general.log, planar.log)
    np.testing.assert_array_equal(general.q_end, planar.q_end)
    np.testing.assert_array_equal(general.dq_end, planar.dq_end)
    p, g = planar.metrics.to_dict(), general.metrics.to_dict()
    assert p.keys() == g.keys()
    assert {k: (p[k], g[k]) for k in p if not nan_equal(p[k], g[k])} == {}
    tau = np.abs(general.log[:, span("tau")])
    if setting == "limits":  # the command reached every limit, and the log holds it there
        np.testing.assert_array_equal(tau.max(axis=0), LIMITS)
    if setting == "start":
        assert abs(general.q[0, 2] - 0.3) < 1e-15
        np.testing.assert_allclose(general.error[0], (-0.02, 0.01), atol=1e-12)


def test_a_path_rate_without_its_exact_period_runs_to_rounding() -> None:
    """ω = 0.39 rad/s: 2π/(2π/ω) is a neighbouring float; the run is the planar one but for its last bits."""
    omega = 0.39
    assert 2.0 * math.pi / (2.0 * math.pi / omega) != omega
    sc = paper(duration=0.5, trajectory=Trajectory(kind="circle", params={"r": 0.3, "omega": omega}))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run = resolve(sc, "csmc", seed=0)
        planar = run_spec(run, kernel="planar")
        general = run_spec(run)
    np.testing.assert_allclose(general.log, planar.log, rtol=1e-12, atol=1e-12)
    assert not np.array_equal(general.log, planar.log)


def test_the_planar_draw_is_the_planar_scenarios_controller_model() -> None:
    sc = paper(uncertainty=0.3, uncertainty_model="normal")
    general = sc.to_spatial()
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
        SpatialScenario(model="paper-planar", **changes)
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
            SpatialScenario(model="alpha5-fixed", **changes)
    with pytest.raises(ValueError, match=r"DirectSettings\.joint_limit = -1\.0: must be greater than 0"):
        DirectSettings(joint_limit=-1.0)
    with pytest.raises(
        ValueError, match=r"SensorNoise\.rate_std\[0\] = -0\.1: must be greater than or equal to 0"
    ):
        SensorNoise(rate_std=(-0.1,))


def test_parameters_off_the_planar_backend_are_refused() -> None:
    """Other parameters map (tests/simulation/test_batch_planar.py), but not a drag rule of another form."""
    sc = paper()
    params = replace(sc.params, water=replace(sc.params.water, drag_points=4))
    with pytest.raises(ValueError, match=r"^scenario\.params = .*drag_points = 4") as info:
        sc.replace(params=params).to_spatial()
    assert "\n" not in str(info.value)


def test_the_settings_refuse_bad_input_by_field() -> None:
    with pytest.raises(ValueError, match=r"uncertainty_draw.*planar machine"):
        SpatialScenario(uncertainty_draw="planar")  # the BlueROV2 Heavy with the Alpha
    with pytest.raises(ValueError, match="uncertainty_draw"):
        SpatialScenario(uncertainty_draw="per-parameter")
    with pytest.raises(ValueError, match="null_weighting"):
        SpatialScenario(null_weighting="mass")
    with pytest.raises(ValueError, match=r"current_velocity.*current_speed"):
        SpatialScenario(current_velocity=(0.1, 0.2, 0.0), current_speed=0.5)
    with pytest.raises(ValueError, match="position_bias"):
        SensorNoise(position_bias=math.inf)
    sc = SpatialScenario(current_velocity=(0.1, 0.2, 0.05))
    np.testing.assert_array_equal(sc.current(), [0.1, 0.2, 0.05])
    assert SensorNoise.off().on is False
    assert replace(SensorNoise.off(), position_bias=-0.01).on is True


def test_the_error_integrals_are_the_trapezoid_rule_of_the_run() -> None:
    """``∫ e² dt`` and ``∫ |e| dt`` of the general kernel: the trapezoid rule over its RK4 steps.

    With the log at every RK4 step, the trapezoid rule of the logged true error plus the error
    at the final state (from ``q_end``) is what the kernel must have summed, to rounding.
    """
    sc = SpatialScenario(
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
        r = run_spatial(_resolved(sc))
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


def _resolved(sc: SpatialScenario) -> Any:
    from uvms.simulation.spatial import resolve_spatial

    return resolve_spatial(sc, "csmc", seed=0)


def test_simulate_runs_the_one_loop_and_returns_the_planar_result(monkeypatch: pytest.MonkeyPatch) -> None:
    """The planar face (:func:`~uvms.simulation.closed_loop.simulate`) goes through the general kernel.

    Its result is the planar kernel's to the bit, and there is no fallback: with the planar kernel
    made to fail, a scenario that once fell back to it (an initial offset) still runs.
    """
    sc = paper(duration=1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        face = simulate(sc, "nftsmc+do", seed=2)
        planar = run_spec(resolve(sc, "nftsmc+do", seed=2), kernel="planar")

        def no_planar_kernel(spec: Any) -> None:
            raise AssertionError("the planar kernel ran")

        monkeypatch.setattr(closed_loop, "_run_planar_kernel", no_planar_kernel)
        offset = simulate(sc.replace(initial_offset=(0.02, 0.0)), "csmc", seed=0)
    np.testing.assert_array_equal(face.log, planar.log)
    f, p = face.metrics.to_dict(), planar.metrics.to_dict()
    assert f.keys() == p.keys()
    assert all(nan_equal(f[k], p[k]) for k in f)
    np.testing.assert_array_equal(face.q_end, planar.q_end)
    assert offset.completed
    assert abs(offset.error[0, 0] + 0.02) < 1e-12  # it starts 2 cm off, as asked
    with pytest.raises(ValueError, match="kernel = 'c'"):
        run_spec(resolve(sc, "csmc"), kernel="c")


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
    sc = SpatialScenario(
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
